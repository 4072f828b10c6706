"""Weighted nonlinear least squares of free case parameters, with profiles and identifiability.

Estimation: :func:`scipy.optimize.least_squares` (trust-region reflective) on the whitened residuals of
:mod:`bench.fit.residuals`, in scaled coordinates of order one: ``u = ln(theta / theta_0)`` for the
positive parameters (stiffnesses, dampings, masses, inertias, positive lengths, rod keys) and
``u = (theta - theta_0) / L_B`` for the signed lengths ``L`` and ``L_D``. Bounds from physics: positivity
through the logarithm; damping ratios below one (``d_a < 2 sqrt(k_a m_a)``, ``d < 2 sqrt(k m)``,
``d_t < 2 sqrt(k_t I_T)``, at the start values of the stiffness and mass); ``-L_B <= L <= L_B`` and
``0 <= L_D <= L_B`` (the unbalance inside the basket); log parameters within three decades of the start.
The rod clamp ``k_clamp`` (Eq. 26') is log-scaled too; a case with a perfect clamp (None) starts it at
:data:`CLAMP_START` times ``E I / l`` of its rods (clamp ratio 0.1, ``k_eq`` 21 % below Eq. 26), so its
bounds span 1e-2 to 1e4 ``E I / l``: from nearly pinned to within 0.03 % of the perfect clamp.

Uncertainty: the stated standard errors are taken as true standard deviations (``absolute_sigma=True``,
the default: the orbit pipeline's errors are checked to be right within 20 %), so the covariance is
``(J^T J)^-1`` and the 95 % profile interval is where the chi-square rises by 3.84; with
``absolute_sigma=False`` both are scaled by ``s^2 = chi2 / dof`` (errors known only up to a factor).
The reduced chi-square is reported either way as the check of model and errors.

Identifiability: a parameter is *not identifiable* when its profile is flat on a side (no rise of the
threshold within a decade, or within its bounds), when its correlation with another free parameter
exceeds 0.95 in magnitude, or when the Jacobian is rank deficient. Its estimate is reported, its
standard error and interval are None: never a number the data do not support.

References
----------
Campos & Nicoletti (2014), Eqs. (14), (24)-(26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from bench.cases import Params, rod_second_moment
from bench.errors import BenchError
from bench.fit.confirm import confirm_nonlinear
from bench.fit.observations import Observation
from bench.fit.profile import CHI2_95, Profile, profile_parameter
from bench.fit.residuals import Problem, build_problem
from bench.fit.result import FitResult, ParameterEstimate, RunResiduals
from bench.model.absorber import absorber_frequency_hz
from bench.model.eom import Formulation

__all__ = ["CLAMP_START", "CORRELATION_LIMIT", "POOR_FIT", "fit"]

#: |correlation| above which two free parameters are not separately identifiable.
CORRELATION_LIMIT = 0.95
#: reduced chi-square above which the fit is warned about: the model misses the runs by more than ten
#: times their standard errors (a local minimum from a far start, or a model that does not hold)
POOR_FIT = 100.0
#: start of a free ``k_clamp`` on a perfectly clamped case, in units of the rods' ``E I / l`` [1]
CLAMP_START = 10.0
_LINEAR_KEYS = ("L", "L_D")
_DAMPING = {"d": ("k", "m"), "d_t": ("k_t", "I_T"), "d_a": ("k_a", "m_a")}
_DECADES = 3.0
_PROFILE_SPAN_LOG = math.log(10.0)  # a profile still below the threshold a decade away is flat


@dataclass(frozen=True)
class _Scale:
    """Map between a parameter [SI] and its scaled coordinate ``u``."""

    key: str
    log: bool
    x0: float
    scale: float
    lower: float
    upper: float

    def value(self, u: float) -> float:
        return self.x0 * math.exp(u) if self.log else self.x0 + self.scale * u

    def dvalue(self, u: float) -> float:
        """d value / d u [SI]."""
        return self.value(u) if self.log else self.scale


def _start(params: Params, key: str) -> float:
    """Start value of a free key [SI]: the case's, or :data:`CLAMP_START` ``E I / l`` for a perfect clamp."""
    value = getattr(params, key)
    if key == "k_clamp" and value is None:
        return CLAMP_START * params.E_rod * rod_second_moment(params.rod_diameter) / params.rod_length
    return float(value)


def _scale_for(params: Params, key: str) -> _Scale:
    x0 = _start(params, key)
    if key in _LINEAR_KEYS:
        lo, hi = (-params.L_B, params.L_B) if key == "L" else (0.0, params.L_B)
        return _Scale(key, False, x0, params.L_B, (lo - x0) / params.L_B, (hi - x0) / params.L_B)
    upper = _DECADES * math.log(10.0)
    if key in _DAMPING:
        k, m = (float(getattr(params, name)) for name in _DAMPING[key])
        critical = 2.0 * math.sqrt(k * m)
        x0 = min(max(x0, 1e-3 * critical), 0.999 * critical)
        upper = math.log(critical / x0)  # damping ratio < 1
    return _Scale(key, True, x0, x0, -_DECADES * math.log(10.0), upper)


def _stopped_at_bounds(scales: Sequence[_Scale], res: scipy.optimize.OptimizeResult) -> list[str]:
    """The free parameters the solver left on an edge of their search range with the chi-square still
    falling outwards (by more than 1 per unit of ``u``), each as a phrase; a flat parameter resting on
    an edge is not named (its profile says it is not identifiable)."""
    from bench.cases import UNITS

    slope = 2.0 * (res.jac.T @ res.fun)  # d chi2 / d u
    out = []
    for i, s in enumerate(scales):
        side = int(res.active_mask[i])
        if (side == -1 and slope[i] > 1.0) or (side == 1 and slope[i] < -1.0):
            lo, hi = s.value(s.lower), s.value(s.upper)
            edge = "lower" if side == -1 else "upper"
            unit = UNITS[s.key]
            out.append(
                f"{s.key} stopped at the {edge} edge of its search range ({lo:.4g} to {hi:.4g} {unit})"
            )
    return out


def _values(scales: Sequence[_Scale], u: NDArray) -> dict[str, float]:
    return {s.key: s.value(float(ui)) for s, ui in zip(scales, u, strict=True)}


def _covariance(jac: NDArray, s2: float) -> tuple[NDArray, bool]:
    """Covariance of ``u`` from the Jacobian, ``s2 (J^T J)^-1``; flag False when rank deficient."""
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    full_rank = bool(sv.size and sv[-1] > 1e-10 * sv[0])
    inv = np.where(sv > 1e-10 * sv[0], 1.0 / np.where(sv > 0, sv, 1.0) ** 2, 0.0)
    cov = (vt.T * inv) @ vt * s2
    return cov, full_rank


def _correlation(cov: NDArray) -> NDArray:
    sd = np.sqrt(np.diag(cov))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(cov / np.outer(sd, sd))


def _profiles(
    problem: Problem, scales: Sequence[_Scale], u_hat: NDArray, chi2: float, cov: NDArray, threshold: float
) -> dict[str, Profile]:
    lower = np.array([s.lower for s in scales])
    upper = np.array([s.upper for s in scales])

    def fun(u: NDArray) -> NDArray:
        return problem.residual(_values(scales, u))

    out = {}
    for i, s in enumerate(scales):
        span = _PROFILE_SPAN_LOG if s.log else float(upper[i] - lower[i])
        out[s.key] = profile_parameter(
            fun,
            i,
            u_hat,
            chi2_min=chi2,
            sigma_u=float(np.sqrt(cov[i, i])),
            bounds=(lower, upper),
            span=span,
            threshold=threshold,
            key=s.key,
            to_value=s.value,
        )
    return out


def _estimates(
    scales: Sequence[_Scale],
    u_hat: NDArray,
    cov: NDArray,
    corr: NDArray,
    full_rank: bool,
    profiles: Mapping[str, Profile],
) -> dict[str, ParameterEstimate]:
    out = {}
    for i, s in enumerate(scales):
        others = [abs(corr[i, j]) for j in range(len(scales)) if j != i]
        reason = ""
        if not full_rank or not np.isfinite(cov[i, i]):
            reason = "the Jacobian is rank deficient"
        elif others and not max(others) <= CORRELATION_LIMIT:
            reason = f"|correlation| {max(others):.3f} > {CORRELATION_LIMIT} with another free parameter"
        elif s.key in profiles and profiles[s.key].flat:
            reason = "flat profile: the chi-square does not rise by the threshold on both sides"
        ok = not reason
        out[s.key] = ParameterEstimate(
            key=s.key,
            estimate=s.value(float(u_hat[i])),
            stderr=abs(s.dvalue(float(u_hat[i]))) * math.sqrt(cov[i, i]) if ok else None,
            ci95=profiles[s.key].ci95 if ok and s.key in profiles else None,
            identifiable=ok,
            start=s.x0,
            reason=reason,
        )
    return out


def _omega_a(
    fitted: Params,
    scales: Sequence[_Scale],
    u_hat: NDArray,
    cov: NDArray,
    estimates: Mapping[str, ParameterEstimate],
) -> dict[str, object] | None:
    """omega_a [Hz] (Eq. 25) and its 95 % interval.

    With one driving parameter (``k_a`` or a rod key) the interval is its profile interval mapped through
    Eqs. (25)-(26); with several (e.g. ``m_a`` too), the delta method on ``ln omega_a``.
    """
    drivers = [
        i
        for i, s in enumerate(scales)
        if s.key in ("k_a", "m_a", "rod_diameter", "rod_length", "E_rod", "k_clamp")
    ]
    if not drivers or not fitted.absorber:
        return None
    estimate = _omega_of(fitted)
    chosen = [estimates[scales[i].key] for i in drivers]
    if not all(est.identifiable for est in chosen):
        return {"estimate": estimate, "ci95": None}
    if len(chosen) == 1 and chosen[0].ci95 is not None:
        ends = sorted(_omega_of(fitted.with_overrides(**{chosen[0].key: v})) for v in chosen[0].ci95)
        return {"estimate": estimate, "ci95": (ends[0], ends[1])}
    grad = np.zeros(len(scales))
    for i in drivers:  # d ln omega_a / d u_i by central differences through the Eq. 26 tie
        h = 1e-6
        vals = [_values(scales, u_hat + sign * h * np.eye(len(scales))[i]) for sign in (1.0, -1.0)]
        w = [math.log(_omega_of(fitted.with_overrides(**v))) for v in vals]
        grad[i] = (w[0] - w[1]) / (2 * h)
    sd = math.sqrt(float(grad @ cov @ grad))
    return {"estimate": estimate, "ci95": (estimate * math.exp(-1.96 * sd), estimate * math.exp(1.96 * sd))}


def _omega_of(p: Params) -> float:
    return absorber_frequency_hz(float(p.k_a or 0.0), float(p.m_a or 1.0))


def _run_residuals(problem: Problem, values: Mapping[str, float]) -> tuple[RunResiduals, ...]:
    preds = problem.predictions(values)
    return tuple(
        RunResiduals(
            source=run.observation.source,
            spin_hz=run.observation.spin_hz,
            names=run.names,
            measured=run.measured,
            predicted=pred,
            stderr=run.stderr,
        )
        for run, pred in zip(problem.runs, preds, strict=True)
    )


def fit(
    params: Params,
    observations: Sequence[Observation],
    free: Sequence[str],
    *,
    formulation: Formulation = "paper",
    absolute_sigma: bool = True,
    profiles: bool = True,
    confirm: bool = True,
) -> FitResult:
    """Identify free case parameters from measured 1X data by weighted nonlinear least squares.

    Parameters
    ----------
    params : Params
        Starting case (its values of the free keys are the start point; the others stay fixed).
    observations : sequence of Observation
        The runs (any spins in ``bench.fit.residuals.VALID_SPIN_HZ``, any unbalances).
    free : sequence of str
        Keys to fit (paper symbols, ``bench.fit.residuals.FREE_KEYS``).
    formulation : {"paper", "consistent"}
        Equations of motion of the linear response.
    absolute_sigma : bool
        Take the stated standard errors as true (covariance ``(J^T J)^-1``, threshold 3.84); else scale
        both by ``chi2 / dof``.
    profiles : bool
        Compute the profile likelihood of each free parameter (the 95 % intervals need it; without it
        ``ci95`` is None and only the correlation rule decides identifiability).
    confirm : bool
        Solve the nonlinear periodic steady state at the fitted point for every run.

    Returns
    -------
    FitResult
        Estimates [SI], standard errors, profile intervals, correlation, chi-square, residuals per
        observation, convergence flag and solver message. A fit that does not converge is returned
        with ``converged=False`` and the best point found.

    Raises
    ------
    ParameterError
        For a bad free key, no runs, a spin outside the model's validity, or too few observations.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24)-(26), DOI 10.1007/s40430-014-0161-1.
    """
    problem = build_problem(params, observations, free, formulation=formulation)
    scales = [_scale_for(params, key) for key in problem.free]
    lower, upper = np.array([s.lower for s in scales]), np.array([s.upper for s in scales])
    u0 = np.array([math.log(_start(params, s.key) / s.x0) if s.log else 0.0 for s in scales])

    def fun(u: NDArray) -> NDArray:
        return problem.residual(_values(scales, u))

    res = scipy.optimize.least_squares(
        fun,
        np.clip(u0, lower, upper),
        bounds=(lower, upper),
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=2000,
    )
    chi2, dof = float(np.sum(res.fun**2)), problem.n_observations - len(scales)
    s2 = 1.0 if absolute_sigma else chi2 / dof
    cov, full_rank = _covariance(res.jac, s2)
    corr = _correlation(cov)
    profs = _profiles(problem, scales, res.x, chi2, cov, CHI2_95 * s2) if profiles else {}
    estimates = _estimates(scales, res.x, cov, corr, full_rank, profs)
    values = _values(scales, res.x)
    fitted = params.with_overrides(**values)
    stopped = _stopped_at_bounds(scales, res)
    converged = bool(res.success) and not any(p.lower_minimum for p in profs.values()) and not stopped
    message = str(res.message)
    if any(p.lower_minimum for p in profs.values()):
        message += "; a profile found a lower chi-square: the optimum was not reached"
    if stopped:
        message += f"; {'; '.join(stopped)}: the optimum lies beyond, start the fit nearer it"
    nonlinear = None
    if confirm:
        try:
            nonlinear = confirm_nonlinear(fitted, observations, formulation=formulation)
        except BenchError as err:  # reported, not fatal: the linear fit stands on its own
            message += f"; nonlinear confirmation failed: {err}"
    warnings = []
    if dof > 0 and chi2 / dof > POOR_FIT:
        warnings.append(
            f"chi2_reduced {chi2 / dof:.4g}: the model misses the runs by {math.sqrt(chi2 / dof):.3g} times "
            "their standard errors at this point (a local minimum if the start was far off: start the fit "
            "elsewhere); the standard errors and intervals, which assume a model that holds, are too narrow"
        )
    return FitResult(
        params=fitted,
        start=params,
        free=problem.free,
        parameters=estimates,
        correlation=corr,
        chi2=chi2,
        dof=dof,
        converged=converged,
        message=message,
        runs=_run_residuals(problem, values),
        omega_a_hz=_omega_a(fitted, scales, res.x, cov, estimates),
        profiles=profs,
        absolute_sigma=absolute_sigma,
        formulation=formulation,
        nonlinear=nonlinear,
        warnings=tuple(warnings),
    )
