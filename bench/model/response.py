"""Unbalance response functions (paper Figs. 9 and 12), their landmarks, and Campbell data.

The response is the linear synchronous response to the rotating unbalance, per unit unbalance
``m_D e_D`` [kg m]: at a spin ``phi'`` the point P moves on the orbit
``x_P = Re(X e^{j phi' t})``, ``y_P = Re(Y e^{j phi' t})`` with the force ``F_Dx = F cos(phi' t)``.
The amplitude reported is the orbit's semi-major axis ``|R_f| + |R_b|`` with the forward and backward
components ``R_f = (X + jY) / 2``, ``R_b = conj(X - jY) / 2`` (equal to ``|X|`` for the circular orbits
of this isotropic machine); the phase is that of ``X`` relative to the force, in degrees.

References
----------
Campos & Nicoletti (2014), sections 7-8, Figs. 9 and 12, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.cases import Params
from bench.errors import ParameterError
from bench.model.absorber import absorber_frequency_hz
from bench.model.eom import Formulation, absorber_values, check_formulation
from bench.model.linear import complex_response, linear_system, output_rows, output_rows_y

#: default spin sweep for landmarks [Hz]: start, stop, count
DEFAULT_SWEEP = (0.1, 30.0, 10_000)


@dataclass(frozen=True)
class UnbalanceResponse:
    """Synchronous response per unit unbalance at points A, B and the absorber over spin."""

    params: Params
    formulation: Formulation
    #: spin (= excitation) frequencies [Hz], shape (n_freq,)
    spin_hz: NDArray
    #: complex x amplitude per unit unbalance [m/(kg m)] by point ("A", "B", "absorber")
    x: dict[str, NDArray] = field(repr=False)
    #: complex y amplitude per unit unbalance [m/(kg m)] by point
    y: dict[str, NDArray] = field(repr=False)

    def __post_init__(self) -> None:
        for name, arr in {**self.x, **self.y}.items():
            if arr.shape != self.spin_hz.shape:
                raise ValueError(f"response of {name!r} must have shape {self.spin_hz.shape}")

    @property
    def points(self) -> tuple[str, ...]:
        """Point names: ``A``, ``B`` and, with a free absorber, ``absorber`` (relative motion)."""
        return tuple(self.x)

    @property
    def frequency_ratio(self) -> NDArray | None:
        """``phi' / omega_a`` [-] for cases with a free absorber, else None."""
        if not self.params.absorber:
            return None
        m_a, _, k_a, _ = absorber_values(self.params)
        return self.spin_hz / absorber_frequency_hz(k_a, m_a)

    def forward(self, point: str) -> NDArray:
        """Forward whirl component ``|R_f|`` per unit unbalance [m/(kg m)].

        Parameters
        ----------
        point : {"A", "B", "absorber"}
            The point (``"absorber"`` only for a case with one).
        """
        return np.abs(self.x[point] + 1j * self.y[point]) / 2.0

    def backward(self, point: str) -> NDArray:
        """Backward whirl component ``|R_b|`` per unit unbalance [m/(kg m)].

        Parameters
        ----------
        point : {"A", "B", "absorber"}
            The point (``"absorber"`` only for a case with one).
        """
        return np.abs(self.x[point] - 1j * self.y[point]) / 2.0

    def amplitude(self, point: str) -> NDArray:
        """Orbit semi-major axis per unit unbalance [m/(kg m)].

        Parameters
        ----------
        point : {"A", "B", "absorber"}
            The point (``"absorber"`` only for a case with one).

        Returns
        -------
        numpy.ndarray, shape (n_freq,)
            ``|R_f| + |R_b|`` [m/(kg m)].
        """
        return self.forward(point) + self.backward(point)

    def phase_deg(self, point: str) -> NDArray:
        """Phase of the x motion relative to the x force [deg], unwrapped, starting in (-180, 180].

        Parameters
        ----------
        point : {"A", "B", "absorber"}
            The point (``"absorber"`` only for a case with one).
        """
        return np.degrees(np.unwrap(np.angle(self.x[point])))

    def whirl(self, point: str) -> NDArray:
        """``"forward"`` or ``"backward"`` at each frequency (forward: x -> y, the spin direction).

        A tie counts as forward.

        Parameters
        ----------
        point : {"A", "B", "absorber"}
            The point (``"absorber"`` only for a case with one).

        Returns
        -------
        numpy.ndarray of str, shape (n_freq,)
        """
        return np.where(self.forward(point) >= self.backward(point), "forward", "backward")

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict: amplitudes in mm/(kg m) (the paper's unit), phases in degrees."""
        out: dict[str, Any] = {
            "spin_hz": self.spin_hz.tolist(),
            "formulation": self.formulation,
            "points": {
                p: {
                    "amplitude_mm_per_kg_m": (1e3 * self.amplitude(p)).tolist(),
                    "phase_deg": self.phase_deg(p).tolist(),
                    "whirl": self.whirl(p).tolist(),
                }
                for p in self.points
            },
        }
        ratio = self.frequency_ratio
        if ratio is not None:
            out["frequency_ratio"] = ratio.tolist()
        return out


def unbalance_response(
    params: Params, spin_hz: ArrayLike | None = None, *, formulation: Formulation = "paper"
) -> UnbalanceResponse:
    """Linear unbalance response function over spin frequency (vectorized; Figs. 9 and 12).

    Parameters
    ----------
    params : Params
        The case.
    spin_hz : array_like, optional
        Spin frequencies [Hz]; default :data:`DEFAULT_SWEEP`.
    formulation : {"paper", "consistent"}
        Equations of motion.

    Returns
    -------
    UnbalanceResponse
    """
    check_formulation(formulation)
    if spin_hz is None:
        spin_hz = np.linspace(*DEFAULT_SWEEP[:2], DEFAULT_SWEEP[2])
    f = np.atleast_1d(np.asarray(spin_hz, dtype=float))
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ParameterError("spin frequencies must be finite and > 0 Hz")
    q = complex_response(params, f, formulation=formulation)
    x = {name: q @ row for name, row in output_rows(params).items()}
    y = {name: q @ row for name, row in output_rows_y(params).items()}
    return UnbalanceResponse(params=params, formulation=formulation, spin_hz=f, x=x, y=y)


@dataclass(frozen=True)
class Landmarks:
    """Resonances, anti-resonances and |A| = |B| crossings of an unbalance response [Hz]."""

    #: local maxima of the machine's response ``sqrt(|A|^2 + |B|^2)`` [Hz]
    resonances_hz: list[float]
    #: local minima of the response at each point [Hz]
    antiresonances_hz: dict[str, list[float]]
    #: spins where the orbits at A and B have the same size (cylindrical whirl) [Hz]
    crossings_hz: list[float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (keys as the fields)."""
        return {
            "resonances_hz": self.resonances_hz,
            "antiresonances_hz": self.antiresonances_hz,
            "crossings_hz": self.crossings_hz,
        }


def _refine_extremum(fun: Any, lo: float, hi: float) -> float:
    import scipy.optimize  # here, not at the top: bench record loads this module but never refines

    res = scipy.optimize.minimize_scalar(fun, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
    return float(res.x)


def landmarks(response: UnbalanceResponse) -> Landmarks:
    """Find the landmarks on the response's grid and refine each one to ~1e-6 Hz.

    Extrema are bracketed by the grid and refined with a bounded scalar search on the exact response;
    crossings by Brent's method. Extrema at the ends of the grid are not reported.
    """
    f = response.spin_hz
    p, form = response.params, response.formulation

    def amp(point: str, freq: float) -> float:
        r = unbalance_response(p, [freq], formulation=form)
        return float(r.amplitude(point)[0])

    def machine(freq: float) -> float:
        return float(np.hypot(amp("A", freq), amp("B", freq)))

    def interior(values: NDArray, sign: float) -> list[int]:
        v = sign * values
        return [i for i in range(1, len(v) - 1) if v[i] > v[i - 1] and v[i] >= v[i + 1]]

    total = np.hypot(response.amplitude("A"), response.amplitude("B"))
    resonances = [_refine_extremum(lambda s: -machine(s), f[i - 1], f[i + 1]) for i in interior(total, 1.0)]
    anti: dict[str, list[float]] = {}
    for point in ("A", "B"):
        a = response.amplitude(point)
        anti[point] = [
            _refine_extremum(lambda s, pt=point: amp(pt, s), f[i - 1], f[i + 1]) for i in interior(a, -1.0)
        ]
    import scipy.optimize  # lazily, as in _refine_extremum

    diff = response.amplitude("A") - response.amplitude("B")
    idx = np.nonzero(np.sign(diff[:-1]) * np.sign(diff[1:]) < 0)[0]
    crossings = [
        float(scipy.optimize.brentq(lambda s: amp("A", s) - amp("B", s), f[i], f[i + 1], xtol=1e-9))
        for i in idx
    ]
    return Landmarks(resonances_hz=resonances, antiresonances_hz=anti, crossings_hz=crossings)


@dataclass(frozen=True)
class Campbell:
    """Damped natural frequencies versus spin, each labelled forward or backward whirl."""

    #: spin frequencies [Hz], shape (n_spin,)
    spin_hz: NDArray
    #: damped natural frequencies [Hz], ascending per spin, shape (n_spin, n_modes); NaN if overdamped
    frequency_hz: NDArray
    #: damping ratios [-], shape (n_spin, n_modes)
    damping_ratio: NDArray
    #: True for forward whirl (x -> y, with the spin), shape (n_spin, n_modes)
    forward: NDArray

    def critical_speeds_hz(self) -> list[float]:
        """Spins where a forward mode's frequency equals the spin (linear interpolation) [Hz]."""
        out = []
        s = self.spin_hz[:, None]
        g = self.frequency_hz - s
        for k in range(g.shape[1]):
            for i in range(len(self.spin_hz) - 1):
                a, b = g[i, k], g[i + 1, k]
                if self.forward[i, k] and self.forward[i + 1, k] and a * b < 0:
                    t = a / (a - b)
                    out.append(float(self.spin_hz[i] + t * (self.spin_hz[i + 1] - self.spin_hz[i])))
        return sorted(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (NaN written as None)."""

        def clean(a: NDArray) -> list[Any]:
            return [[None if np.isnan(v) else float(v) for v in row] for row in a]

        return {
            "spin_hz": self.spin_hz.tolist(),
            "frequency_hz": clean(self.frequency_hz),
            "damping_ratio": clean(self.damping_ratio),
            "forward": self.forward.tolist(),
            "critical_speeds_hz": self.critical_speeds_hz(),
        }


def campbell(params: Params, spin_hz: ArrayLike, *, formulation: Formulation = "paper") -> Campbell:
    """Eigenvalues of the linearized system at each spin (gyroscopic coupling splits the modes).

    A mode is forward when its eigenvector's forward components ``|X + jY|`` at A and B (summed in
    quadrature) exceed the backward ones.

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI); its own ``spin_hz`` is not used.
    spin_hz : array_like
        Spins [Hz]; a scalar counts as one.
    formulation : {"paper", "consistent"}, optional
        See :mod:`bench.model.linear`.

    Returns
    -------
    Campbell
        Damped natural frequencies [Hz], damping ratios [-] and whirl direction per spin and mode.
    """
    check_formulation(formulation)
    s = np.atleast_1d(np.asarray(spin_hz, dtype=float))
    sys = linear_system(params, formulation=formulation)
    n = params.n_dof
    rx, ry = output_rows(params), output_rows_y(params)
    freq = np.full((len(s), n), np.nan)
    zeta = np.full((len(s), n), np.nan)
    fwd = np.zeros((len(s), n), dtype=bool)
    for i, spin in enumerate(s):
        lam, vec = np.linalg.eig(sys.state_matrix(2.0 * np.pi * spin))
        keep = np.nonzero(lam.imag > 1e-9)[0]
        keep = keep[np.argsort(lam.imag[keep])][:n]
        for k, j in enumerate(keep):
            v = vec[:n, j]
            f_comp = sum(abs(v @ rx[pt] + 1j * (v @ ry[pt])) ** 2 for pt in ("A", "B"))
            b_comp = sum(abs(v @ rx[pt] - 1j * (v @ ry[pt])) ** 2 for pt in ("A", "B"))
            freq[i, k] = lam[j].imag / (2.0 * np.pi)
            zeta[i, k] = -lam[j].real / abs(lam[j])
            fwd[i, k] = f_comp > b_comp
    return Campbell(spin_hz=s, frequency_hz=freq, damping_ratio=zeta, forward=fwd)
