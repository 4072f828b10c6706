"""Residuals of the fit: model predictions of phase-free observables against the measured ones.

The model is the linear unbalance response (:func:`bench.model.response.unbalance_response`, Eqs. 14/24
linearized), evaluated for a :class:`~bench.cases.Params` whose free parameters are overridden, at every
run's spin in one vectorized call. Without a tachometer the unbalance phase is unknown, so every
observable is invariant to a common phase of the run's four complex amplitudes ``z = (x_A, y_A, x_B, y_B)``:

* ``ratio_top_bottom_x``, ``ratio_y_x_bottom``, ``ratio_y_x_top`` (real and imaginary parts): the complex
  ratios ``x_B / x_A``, ``y_A / x_A`` and ``y_B / x_B``, transmissibilities independent of the unbalance
  mass, radius and phase (three independent ratios are all that four complex numbers up to a complex
  scale hold);
* ``amplitude_rms`` [m]: ``sqrt(sum |z_k|^2 / 4)``, only when the unbalance ``m_D e_D`` is known;
* semi-major axes [m]: ``semi_major_ratio_top_bottom`` when the unbalance is unknown, ``semi_major_bottom``
  and ``semi_major_top`` when it is known;
* ``reduction_bottom``/``reduction_top`` [1]: ``1 - a / a_baseline`` with ``a_baseline`` the baseline
  case's model at the run's spin (independent of the unbalance in the linear model).

Weights: the standard errors of the measured data are propagated to the observables to first order, with
their correlations (the ratios share amplitudes), giving a covariance ``S`` per run evaluated at the
measured values; the residual vector is whitened by the Cholesky factor of ``S``, so that its sum of
squares is the chi-square.

References
----------
Campos & Nicoletti (2014), Eqs. (14), (24), Sect. 8, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final, TypeVar

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from bench.cases import PARAMETER_KEYS, Params, load_case
from bench.errors import ParameterError
from bench.fit.observations import PLANES, Observation
from bench.model.eom import Formulation
from bench.model.response import DEFAULT_SWEEP, unbalance_response

__all__ = [
    "FREE_KEYS",
    "VALID_SPIN_HZ",
    "Problem",
    "RunTerms",
    "build_problem",
    "check_free",
]

#: Keys that may be fitted: every numeric case key but the integral ``n_rods`` and the per-run spin;
#: ``k_clamp`` (Eq. 26') included, started at ``bench.fit.estimate.CLAMP_START`` E I / l when perfect.
FREE_KEYS: Final[tuple[str, ...]] = tuple(k for k in PARAMETER_KEYS if k not in ("n_rods", "spin_hz"))
#: Spins [Hz] where the fit trusts the model: the range over which the bench computes and tests the
#: linear response against the paper (``bench.model.response.DEFAULT_SWEEP``, Figs. 9/12 span ratios up
#: to 1.5, i.e. ~23 Hz); beyond it the rigid-body assumption (basket, tub, massless rods) is unchecked.
VALID_SPIN_HZ: Final[tuple[float, float]] = (DEFAULT_SWEEP[0], DEFAULT_SWEEP[1])

_T = TypeVar("_T")
_ABSORBER: Final = ("m_a", "L_C", "k_a", "d_a")
_RODS: Final = ("rod_diameter", "rod_length", "E_rod", "k_clamp")


def check_free(params: Params, free: Sequence[str]) -> tuple[str, ...]:
    """Validate the free parameter keys against the case.

    Parameters
    ----------
    params : Params
        The starting case.
    free : sequence of str
        Keys to fit, paper symbols from :data:`FREE_KEYS`.

    Returns
    -------
    tuple of str
        The keys, in the order given.

    Raises
    ------
    ParameterError
        If a key is unknown (the message lists the allowed ones), repeated, an absorber or rod key on a
        case with a locked absorber, or ``k_a`` together with a rod key, ``k_clamp`` included (Eq. 26 ties
        them; Eq. 26' with the clamp).

    Examples
    --------
    >>> check_free(load_case("tuned"), ["k_a", "d_a"])
    ('k_a', 'd_a')
    """
    keys = tuple(free)
    if not keys:
        raise ParameterError(f"no free parameter given; choose from {', '.join(FREE_KEYS)}")
    unknown = [key for key in keys if key not in FREE_KEYS]
    if unknown:
        raise ParameterError(
            f"free key(s) {', '.join(map(repr, unknown))} are not parameters; allowed: {', '.join(FREE_KEYS)}"
        )
    if len(set(keys)) != len(keys):
        raise ParameterError(f"free keys repeated: {', '.join(keys)}")
    inert = [key for key in keys if key in _ABSORBER + _RODS and not params.absorber]
    if inert:
        raise ParameterError(
            f"case {params.name!r} has a locked absorber: {', '.join(inert)} cannot be fitted; "
            "use a free-absorber case"
        )
    if "k_a" in keys and set(keys) & set(_RODS):
        raise ParameterError(
            "k_a and the rod keys are tied by Eq. 26 (k_a = n_rods 12 E I / l^3, Eq. 26' with k_clamp): "
            f"free one of them, not k_a with {', '.join(sorted(set(keys) & set(_RODS)))}"
        )
    return keys


def check_spin(obs: Observation) -> None:
    """Refuse a run whose spin lies outside :data:`VALID_SPIN_HZ` (one-line :class:`ParameterError`)."""
    lo, hi = VALID_SPIN_HZ
    if not lo <= obs.spin_hz <= hi:
        raise ParameterError(
            f"run {obs.source!r}: spin {obs.spin_hz:g} Hz is outside the model's validity ({lo:g}-{hi:g} Hz)"
        )


def _ratio_rows(z: NDArray, pairs: Sequence[tuple[int, int]]) -> tuple[NDArray, NDArray]:
    """Values [Re, Im per ratio] and their Jacobian wrt (Re z, Im z) of ``z[i] / z[j]``."""
    n = len(z)
    values, jac = [], []
    for i, j in pairs:
        r = z[i] / z[j]
        grad = np.zeros(n, dtype=complex)  # d r / d z_k (holomorphic)
        grad[i], grad[j] = 1.0 / z[j], -r / z[j]
        values += [r.real, r.imag]
        # d r = grad (da + j db): real part Re(g) da - Im(g) db, imaginary part Im(g) da + Re(g) db
        jac += [np.concatenate([grad.real, -grad.imag]), np.concatenate([grad.imag, grad.real])]
    return np.array(values), np.array(jac)


_RATIO_PAIRS: Final = ((2, 0), (1, 0), (3, 2))  # x_B/x_A, y_A/x_A, y_B/x_B in z = (x_A, y_A, x_B, y_B)
_RATIO_NAMES: Final = ("ratio_top_bottom_x", "ratio_y_x_bottom", "ratio_y_x_top")


def _complex_values(z: NDArray, known: bool) -> NDArray:
    """Values of the complex form's observables (see :func:`_complex_terms`), without the Jacobian."""
    r = z[[2, 1, 3]] / z[[0, 0, 2]]  # _RATIO_PAIRS
    values = np.stack([r.real, r.imag], axis=-1).ravel()
    if known:
        values = np.append(values, np.sqrt(np.sum(np.abs(z) ** 2) / 4.0))
    return values


def _complex_terms(z: NDArray, known: bool) -> tuple[list[str], NDArray, NDArray]:
    """Observable names, values and Jacobian wrt (Re z, Im z) for the complex form."""
    values, jac = _ratio_rows(z, _RATIO_PAIRS)
    names = [f"{name}.{part}" for name in _RATIO_NAMES for part in ("re", "im")]
    if known:
        rms = np.sqrt(np.sum(np.abs(z) ** 2) / 4.0)
        grad = np.concatenate([z.real, z.imag]) / (4.0 * rms)
        values, jac = np.append(values, rms), np.vstack([jac, grad])
        names.append("amplitude_rms")
    return names, values, jac


def _semi_major(x: NDArray, y: NDArray) -> NDArray:
    """Orbit semi-major axis ``|R_f| + |R_b|`` from complex x, y amplitudes [same unit]."""
    return (np.abs(x + 1j * y) + np.abs(x - 1j * y)) / 2.0


@dataclass(frozen=True)
class RunTerms:
    """The observables of one run: names, measured values, covariance and the model's prediction."""

    #: the run
    observation: Observation
    #: observable names (the keys of the per-run residuals)
    names: tuple[str, ...]
    #: measured values [SI; 1 for ratios], shape (n,)
    measured: NDArray
    #: first-order propagated standard errors, shape (n,)
    stderr: NDArray
    #: inverse of the lower Cholesky factor ``L`` of the propagated covariance ``S = L L^T``, shape (n, n)
    whitener: NDArray = field(repr=False)
    #: ``predict(z_unit, scale, baseline)`` -> predicted values: ``z_unit`` complex (x_A, y_A, x_B, y_B)
    #: per unit unbalance [m/(kg m)], ``scale`` the unbalance m_D e_D [kg m] (or None), ``baseline``
    #: the baseline's semi-major axes per unit unbalance (bottom, top) or None
    predict: Callable[[NDArray, float | None, NDArray | None], NDArray] = field(repr=False)
    #: the unbalance is known (the run's m_D, else the case's when m_D is free): amplitudes are used
    known_unbalance: bool = False

    def whitened(self, predicted: NDArray) -> NDArray:
        """Residual ``L^-1 (measured - predicted)`` (sum of squares = chi-square) [1]."""
        return np.asarray(self.whitener @ (self.measured - predicted))


_Terms = tuple[list[str], NDArray, NDArray, Callable[[NDArray, float | None, NDArray | None], NDArray]]


def _given(value: Mapping[str, _T] | None) -> Mapping[str, _T]:
    if value is None:  # guarded by Observation.__post_init__
        raise ParameterError("internal: an observation form is incomplete")
    return value


def _complex_form(obs: Observation, known: bool) -> _Terms:
    x, y, x_se, y_se = _given(obs.x), _given(obs.y), _given(obs.x_se), _given(obs.y_se)
    z = np.array([x["bottom"], y["bottom"], x["top"], y["top"]], dtype=complex)
    se = np.array([x_se["bottom"], y_se["bottom"], x_se["top"], y_se["top"]], dtype=float)
    names, values, jac = _complex_terms(z, known)
    cov = jac @ np.diag(np.concatenate([se, se]) ** 2) @ jac.T  # first-order propagation

    def predict(zu: NDArray, scale: float | None, base: NDArray | None) -> NDArray:
        return _complex_values(zu * (scale or 1.0), known)

    return names, values, cov, predict


def _semi_major_form(obs: Observation, known: bool) -> _Terms:
    planes = obs.planes
    index = [PLANES.index(plane) for plane in planes]
    s = np.array([_given(obs.semi_major)[p] for p in planes])
    ss = np.array([_given(obs.semi_major_se)[p] for p in planes])
    if known:

        def predict(zu: NDArray, scale: float | None, base: NDArray | None) -> NDArray:
            return np.asarray((scale or 1.0) * _semi_major(zu[0::2], zu[1::2])[index])

        return [f"semi_major_{p}" for p in planes], s, np.diag(ss**2), predict
    if len(planes) < 2:
        raise ParameterError(
            f"run {obs.source!r}: one semi-major axis says nothing with an unknown unbalance (give m_D)"
        )
    ratio = s[1] / s[0]
    rse = ratio * np.hypot(ss[1] / s[1], ss[0] / s[0])  # first-order propagation

    def predict_ratio(zu: NDArray, scale: float | None, base: NDArray | None) -> NDArray:
        a = _semi_major(zu[0::2], zu[1::2])
        return np.array([a[1] / a[0]])

    return ["semi_major_ratio_top_bottom"], np.array([ratio]), np.array([[rse**2]]), predict_ratio


def _reduction_form(obs: Observation) -> _Terms:
    planes = obs.planes
    index = [PLANES.index(plane) for plane in planes]
    red = np.array([_given(obs.reduction)[p] for p in planes])
    rse = np.array([_given(obs.reduction_se)[p] for p in planes])

    def predict(zu: NDArray, scale: float | None, base: NDArray | None) -> NDArray:
        if base is None:
            raise ParameterError(f"run {obs.source!r}: reductions need the baseline's response")
        return np.asarray(1.0 - _semi_major(zu[0::2], zu[1::2])[index] / base[index])

    return [f"reduction_{p}" for p in planes], red, np.diag(rse**2), predict


def _terms(obs: Observation, known: bool) -> _Terms:
    """Names, measured values, covariance and prediction function of one run's observables."""
    if obs.kind == "complex":
        return _complex_form(obs, known)
    if obs.kind == "semi_major":
        return _semi_major_form(obs, known)
    return _reduction_form(obs)


def run_terms(obs: Observation, *, known_unbalance: bool) -> RunTerms:
    """Build the observables of one run (see the module docstring for which ones are used).

    Parameters
    ----------
    obs : Observation
        The run.
    known_unbalance : bool
        The unbalance is known, so amplitudes are observables; else only unbalance-free ones are used.

    Returns
    -------
    RunTerms

    Raises
    ------
    ParameterError
        If the propagated covariance is singular (e.g. a zero measured amplitude in a ratio).
    """
    check_spin(obs)
    names, values, cov, predict = _terms(obs, known_unbalance)
    try:
        chol = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError as err:
        raise ParameterError(f"run {obs.source!r}: the observables' covariance is singular ({err})") from err
    return RunTerms(
        observation=obs,
        names=tuple(names),
        measured=values,
        stderr=np.sqrt(np.diag(cov)),
        whitener=scipy.linalg.solve_triangular(chol, np.eye(len(names)), lower=True),
        predict=predict,
        known_unbalance=known_unbalance,
    )


@dataclass(frozen=True)
class Problem:
    """A weighted least-squares problem: the case, the free keys and every run's observables."""

    #: starting case (free parameters at their start values)
    params: Params
    #: free keys
    free: tuple[str, ...]
    #: per-run observables
    runs: tuple[RunTerms, ...]
    #: equations of motion
    formulation: Formulation = "paper"
    #: per run: baseline semi-major axes per unit unbalance (bottom, top) [m/(kg m)], or None
    baselines: tuple[NDArray | None, ...] = ()

    @property
    def n_observations(self) -> int:
        """Number of real residuals [1]."""
        return sum(len(run.names) for run in self.runs)

    def predictions(self, values: Mapping[str, float]) -> list[NDArray]:
        """Predicted observables per run for the free parameters ``values`` [SI]."""
        p = self.params.with_overrides(**values)
        spins = np.array([run.observation.spin_hz for run in self.runs])
        r = unbalance_response(p, spins, formulation=self.formulation)
        zu = np.stack([r.x["A"], r.y["A"], r.x["B"], r.y["B"]], axis=1)
        out = []
        for i, run in enumerate(self.runs):
            m_D = run.observation.m_D if run.observation.m_D is not None else p.m_D
            scale = m_D * p.e_D if run.known_unbalance else None
            out.append(run.predict(zu[i], scale, self.baselines[i]))
        return out

    def residual(self, values: Mapping[str, float]) -> NDArray:
        """Whitened residual vector over all runs, shape (n_observations,) [1]."""
        preds = self.predictions(values)
        return np.concatenate([run.whitened(pred) for run, pred in zip(self.runs, preds, strict=True)])


def _baseline(obs: Observation, formulation: Formulation) -> NDArray | None:
    if obs.baseline is None:
        return None
    r = unbalance_response(load_case(obs.baseline), [obs.spin_hz], formulation=formulation)
    return np.array([r.amplitude("A")[0], r.amplitude("B")[0]])


def build_problem(
    params: Params,
    observations: Sequence[Observation],
    free: Sequence[str],
    *,
    formulation: Formulation = "paper",
) -> Problem:
    """Assemble the least-squares problem of :func:`bench.fit.estimate.fit`.

    Parameters
    ----------
    params : Params
        Starting case; the runs' spins replace its ``spin_hz``.
    observations : sequence of Observation
        The runs.
    free : sequence of str
        Free keys (:func:`check_free`).
    formulation : {"paper", "consistent"}
        Equations of motion.

    Returns
    -------
    Problem

    Raises
    ------
    ParameterError
        If there are no runs, a free key is bad, a spin is outside :data:`VALID_SPIN_HZ`, or there are no
        more real observables than free parameters.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1.
    """
    keys = check_free(params, free)
    if not observations:
        raise ParameterError("no runs to fit")
    runs = [run_terms(obs, known_unbalance=obs.m_D is not None or "m_D" in keys) for obs in observations]
    problem = Problem(
        params=params,
        free=keys,
        runs=tuple(runs),
        formulation=formulation,
        baselines=tuple(_baseline(obs, formulation) for obs in observations),
    )
    n = problem.n_observations
    if n <= len(keys):
        raise ParameterError(
            f"too few observations: {n} real observable(s) for {len(keys)} free parameter(s) "
            f"({', '.join(keys)}); need more than {len(keys)} (add runs, spins or a known unbalance)"
        )
    return problem
