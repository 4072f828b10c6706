"""Orbits from displacement: synchronous harmonics, the 1X ellipse, Smax and the two-plane whirl mode.

Conventions (``docs/orbits.md``): a harmonic of one axis is the complex amplitude ``C`` with
``x(t) = Re(C exp(j h omega t))``, ``t`` the record's time. The spin turns from x to y. Per plane the 1X
orbit ``z = x + j y = R_f exp(j omega t) + R_b exp(-j omega t)`` splits into the forward and backward
components ``R_f = (C_x + j C_y) / 2`` and ``R_b = conj(C_x - j C_y) / 2``; the ellipse has semi-axes
``|R_f| + |R_b|`` and ``||R_f| - |R_b||``, its major axis at ``arg(R_f R_b) / 2`` and it precesses forward
when ``|R_f| > |R_b|`` (Bently full spectrum; ROSS's signed ellipticity). The direct-orbit size is
``Smax(pk)``, ISO 7919-1 Annex B method C: the largest distance from the time-averaged centre. The
two-plane whirl mode is :mod:`bench.signal.whirl`'s (re-exported here).

References
----------
ISO 7919-1:1996 Annex B (ISO 20816-1:2016). Goldman, P. & Muszynska, A., "Application of full spectrum to
rotating machinery diagnostics", Orbit (Bently Nevada). Campos & Nicoletti (2014), section 8 (whirl modes
"inverse cone", "upside cone", "bi-conical"), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.signal.whirl import WhirlMode, WhirlThresholds, node_height, whirl_mode, wrap_deg

__all__ = [
    "DEFAULT_HARMONICS",
    "Ellipse",
    "Orbits",
    "PlaneOrbit",
    "WhirlMode",
    "WhirlThresholds",
    "ellipse",
    "ellipse_stderr",
    "node_height",
    "peak_to_peak",
    "smax_pk",
    "whirl_mode",
    "wrap_deg",
]

#: harmonics fitted: 1X, 2X, 3X
DEFAULT_HARMONICS = 3


@dataclass(frozen=True)
class Ellipse:
    """The 1X orbit of one plane as an ellipse (SI units)."""

    #: forward component R_f [m], complex
    forward: complex
    #: backward component R_b [m], complex
    backward: complex

    @property
    def semi_major(self) -> float:
        """``|R_f| + |R_b|`` [m] (= Smax(pk) of the 1X orbit)."""
        return abs(self.forward) + abs(self.backward)

    @property
    def semi_minor(self) -> float:
        """``||R_f| - |R_b||`` [m]."""
        return abs(abs(self.forward) - abs(self.backward))

    @property
    def ellipticity(self) -> float:
        """``semi_minor / semi_major`` [-] (0: a line, 1: a circle)."""
        a = self.semi_major
        return self.semi_minor / a if a > 0 else float("nan")

    @property
    def angle_deg(self) -> float:
        """Major-axis angle from x towards y [deg], in [0, 180)."""
        return float(np.degrees(np.angle(self.forward * self.backward)) / 2.0) % 180.0

    @property
    def precession(self) -> str:
        """``"forward"`` (with the spin, x -> y) when ``|R_f| > |R_b|``, else ``"reverse"``."""
        return "forward" if abs(self.forward) > abs(self.backward) else "reverse"

    def path(self, n: int = 361) -> NDArray:
        """Points around the ellipse over one revolution [m], shape (n, 2) (x, y)."""
        theta = np.linspace(0.0, 2.0 * np.pi, n)
        z = self.forward * np.exp(1j * theta) + self.backward * np.exp(-1j * theta)
        return np.stack([z.real, z.imag], axis=1)


def ellipse(cx: complex, cy: complex) -> Ellipse:
    """The ellipse of the 1X orbit from the complex amplitudes of x and y [m].

    Parameters
    ----------
    cx, cy : complex
        Complex 1X amplitudes of x and y [m], ``x(t) = Re(cx e^{j w t})``.

    Returns
    -------
    Ellipse
        Forward ``(cx + j cy) / 2`` and backward ``conj(cx - j cy) / 2`` whirl components [m].

    Examples
    --------
    >>> e = ellipse(1.0, -1j)  # x = cos wt, y = sin wt: a forward circle
    >>> round(e.semi_major, 12), round(e.semi_minor, 12), e.precession
    (1.0, 1.0, 'forward')
    >>> ellipse(2.0, 0.0).angle_deg, ellipse(2.0, 0.0).semi_minor  # a line along x
    (0.0, 0.0)
    """
    rf = (cx + 1j * cy) / 2.0
    rb = np.conj(cx - 1j * cy) / 2.0
    return Ellipse(forward=complex(rf), backward=complex(rb))


def ellipse_stderr(cx: complex, cy: complex, sx: float, sy: float) -> tuple[float, float]:
    """Standard errors of the 1X semi-major and semi-minor axes [m], to first order.

    Parameters
    ----------
    cx, cy : complex
        1X amplitudes of x and y [m].
    sx, sy : float
        Standard error of the real and of the imaginary part of ``cx`` and of ``cy`` [m] (independent).

    Notes
    -----
    The gradient of each semi-axis with respect to ``(Re cx, Im cx, Re cy, Im cy)`` is taken by central
    differences. First order: where the backward (or forward) component is within a few standard errors
    of zero, a nearly circular orbit like the axisymmetric machine's, its magnitude is Rayleigh- rather
    than Gaussian-distributed and these errors are conservative (up to 1.5x the scatter,
    ``tests/signal/test_simulated.py``); the components' own errors stay exact.

    Examples
    --------
    >>> a, b = ellipse_stderr(1.0, -0.5j, 0.01, 0.01)
    >>> round(a, 4), round(b, 4)
    (0.01, 0.01)
    """
    step = 1e-6 * max(abs(cx), abs(cy), sx, sy, 1e-300)
    base = np.array([cx.real, cx.imag, cy.real, cy.imag])
    sigma = np.array([sx, sx, sy, sy])
    grads = np.zeros((2, 4))
    for i in range(4):
        hi, lo = base.copy(), base.copy()
        hi[i] += step
        lo[i] -= step
        e_hi, e_lo = (
            ellipse(complex(hi[0], hi[1]), complex(hi[2], hi[3])),
            ellipse(complex(lo[0], lo[1]), complex(lo[2], lo[3])),
        )
        grads[0, i] = (e_hi.semi_major - e_lo.semi_major) / (2 * step)
        grads[1, i] = (e_hi.semi_minor - e_lo.semi_minor) / (2 * step)
    se = np.sqrt((grads**2) @ (sigma**2))
    return float(se[0]), float(se[1])


def smax_pk(x: NDArray, y: NDArray) -> float:
    """Smax(pk): largest distance of the orbit from its time-averaged centre [m] (ISO 7919-1 B, method C).

    Parameters
    ----------
    x, y : numpy.ndarray, shape (n_samples,)
        Displacement samples of the two axes [m].
    """
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.sqrt(np.max(dx * dx + dy * dy)))


def peak_to_peak(x: NDArray) -> float:
    """Peak-to-peak of one axis [m].

    Parameters
    ----------
    x : numpy.ndarray
        Displacement samples [m].
    """
    return float(np.max(x) - np.min(x))


@dataclass(frozen=True)
class PlaneOrbit:
    """The orbit of one measurement plane (SI units; ``to_dict`` gives mm and deg)."""

    #: ``"bottom"`` (point A) or ``"top"`` (point B)
    plane: str
    #: complex amplitudes of x [m], shape (harmonics,), harmonic h at index h - 1
    cx: NDArray
    #: complex amplitudes of y [m], shape (harmonics,)
    cy: NDArray
    #: the 1X ellipse
    ellipse: Ellipse
    #: Smax(pk) of the direct orbit on the kept window [m]
    smax: float
    #: peak-to-peak of x and y on the kept window [m]
    pp_x: float
    pp_y: float
    #: phase of the forward 1X component relative to the bottom-x 1X component [deg], (-180, 180]
    phase_deg: float
    #: direct orbit on the kept window [m], shape (n_kept, 2) (x, y)
    direct: NDArray = field(repr=False)
    #: height of the plane [m], None if not known
    z: float | None = None
    #: standard error of the real and of the imaginary part of each ``cx`` [m], shape (harmonics,)
    cx_stderr: NDArray | None = None
    #: standard error of the real and of the imaginary part of each ``cy`` [m], shape (harmonics,)
    cy_stderr: NDArray | None = None

    def __post_init__(self) -> None:
        if self.cx.shape != self.cy.shape or self.cx.ndim != 1:
            raise ValueError("cx and cy must have the same shape (harmonics,)")
        for key in ("cx_stderr", "cy_stderr"):
            value = getattr(self, key)
            if value is not None and value.shape != self.cx.shape:
                raise ValueError(f"{key} must have the shape of cx {self.cx.shape}")
        if self.direct.ndim != 2 or self.direct.shape[1] != 2:
            raise ValueError("direct must have shape (n_kept, 2)")

    @property
    def semi_axes_stderr(self) -> tuple[float, float] | None:
        """Standard errors of the 1X semi-major and semi-minor axes [m], None when unknown."""
        if self.cx_stderr is None or self.cy_stderr is None:
            return None
        return ellipse_stderr(
            complex(self.cx[0]), complex(self.cy[0]), float(self.cx_stderr[0]), float(self.cy_stderr[0])
        )

    @property
    def semi_major(self) -> float:
        """1X semi-major axis [m]."""
        return self.ellipse.semi_major

    @property
    def semi_minor(self) -> float:
        """1X semi-minor axis [m]."""
        return self.ellipse.semi_minor

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict in mm and degrees (the ``bench orbits --json`` plane entry)."""
        e = self.ellipse
        se = self.semi_axes_stderr

        def mm(values: NDArray | None, h: int) -> float | None:
            return None if values is None else 1e3 * float(values[h])

        return {
            "semi_major_mm": 1e3 * e.semi_major,
            "semi_minor_mm": 1e3 * e.semi_minor,
            "semi_major_stderr_mm": None if se is None else 1e3 * se[0],
            "semi_minor_stderr_mm": None if se is None else 1e3 * se[1],
            "precession": e.precession,
            "smax_mm": 1e3 * self.smax,
            "phase_deg": self.phase_deg,
            "ellipticity": e.ellipticity,
            "major_axis_angle_deg": e.angle_deg,
            "forward_mm": 1e3 * abs(e.forward),
            "backward_mm": 1e3 * abs(e.backward),
            "pp_x_mm": 1e3 * self.pp_x,
            "pp_y_mm": 1e3 * self.pp_y,
            "z_m": self.z,
            "harmonics": [
                {
                    "order": h + 1,
                    "x_mm": 1e3 * abs(self.cx[h]),
                    "x_phase_deg": float(np.degrees(np.angle(self.cx[h]))),
                    "y_mm": 1e3 * abs(self.cy[h]),
                    "y_phase_deg": float(np.degrees(np.angle(self.cy[h]))),
                    "x_re_mm": 1e3 * float(self.cx[h].real),
                    "x_im_mm": 1e3 * float(self.cx[h].imag),
                    "y_re_mm": 1e3 * float(self.cy[h].real),
                    "y_im_mm": 1e3 * float(self.cy[h].imag),
                    "x_stderr_mm": mm(self.cx_stderr, h),
                    "y_stderr_mm": mm(self.cy_stderr, h),
                }
                for h in range(len(self.cx))
            ],
        }


@dataclass(frozen=True)
class Orbits:
    """Orbits of a record at both planes, the two-plane comparison and every processing choice."""

    #: 1X frequency used [Hz]
    speed_hz: float
    #: plane name -> orbit (``"bottom"``, ``"top"``; those with both sensors)
    planes: Mapping[str, PlaneOrbit]
    #: whirl mode, None with fewer than two planes
    whirl_mode: WhirlMode | None
    #: ``|R_f top| / |R_f bottom|`` [-], None with fewer than two planes
    ratio: float | None
    #: phase of the top forward component minus the bottom one [deg], None with fewer than two planes
    phase_difference_deg: float | None
    #: node height of the forward whirl [m], see :func:`node_height`; None if unknown
    node_height: float | None
    #: instants of the kept window [s], shape (n_kept,)
    time: NDArray = field(repr=False)
    #: processing choices and the speed estimate (JSON-safe)
    settings: Mapping[str, Any] = field(default_factory=dict)
    #: ground truth of simulated records: plane name -> displacement on the kept window [m], (n_kept, 2)
    truth: Mapping[str, NDArray] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for name, orbit in self.planes.items():
            if orbit.direct.shape[0] != self.time.shape[0]:
                raise ValueError(f"plane {name}: direct orbit and time differ in length")
        if self.truth is not None:
            for name, arr in self.truth.items():
                if arr.shape != (self.time.shape[0], 2):
                    raise ValueError(f"truth {name} must have shape ({self.time.shape[0]}, 2)")

    def to_dict(self) -> dict[str, Any]:
        """The ``bench orbits --json`` document (mm, deg, Hz)."""
        return {
            "speed_hz": self.speed_hz,
            "planes": {name: orbit.to_dict() for name, orbit in self.planes.items()},
            "whirl_mode": self.whirl_mode,
            "ratio": self.ratio,
            "phase_difference_deg": self.phase_difference_deg,
            "node_height_m": self.node_height,
            "kept_window_s": [float(self.time[0]), float(self.time[-1])] if self.time.size else None,
            "settings": dict(self.settings),
        }
