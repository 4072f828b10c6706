"""Profile likelihood of one free parameter: re-optimise the others along a grid of it.

With Gaussian errors of known standard deviation, ``-2 ln L = chi2 + const``; the profile
``chi2_p(theta_i) = min over the others of chi2`` exceeds its minimum by 3.84 (the 95 % quantile of
chi-square with one degree of freedom) at the ends of the 95 % interval (Wilks). The grid walks out of
the estimate on each side (first to where a quadratic profile with the linearized standard error would
cross, then by quadratic extrapolation of the rise) until it passes the threshold, and the crossing is
refined by Brent's method on the profile itself. A side that does not rise by the threshold within a
decade of the estimate (log-scaled parameters) or within the physical bounds (linear ones) is *flat*:
the data do not bound the parameter there.

References
----------
Venzon, D. J. and Moolgavkar, S. H. (1988). A method for computing profile-likelihood-based confidence
intervals. Appl. Statist. 37:87-94. Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1 (the model).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

__all__ = ["CHI2_95", "Profile", "profile_parameter"]

#: Rise of the chi-square at the ends of a 95 % profile interval (chi-square, 1 dof, 0.95 quantile).
CHI2_95 = 3.841458820694124

_MAX_STEPS = 40


@dataclass(frozen=True)
class Profile:
    """The profile of one free parameter, in the optimizer's scaled coordinate and in SI."""

    #: parameter key
    key: str
    #: grid of the parameter, ascending [SI], shape (n,)
    values: NDArray
    #: profile chi-square at each grid value (others re-optimised) [1], shape (n,)
    chi2: NDArray
    #: rise that bounds the interval (3.84, times s^2 when the errors are scaled by chi2_reduced) [1]
    threshold: float
    #: 95 % interval [SI], None when a side is flat
    ci95: tuple[float, float] | None
    #: the profile does not reach the threshold on at least one side
    flat: bool
    #: the profile found a chi-square below the fit's minimum (the fit stopped short of the optimum)
    lower_minimum: bool = False
    #: the scaled-coordinate interval, for internal mapping (omega_a)
    ci95_scaled: tuple[float, float] | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict: grid, profile chi-square, threshold, interval, flat."""
        return {
            "values": self.values.tolist(),
            "chi2": self.chi2.tolist(),
            "threshold": self.threshold,
            "ci95": None if self.ci95 is None else list(self.ci95),
            "flat": self.flat,
            "lower_minimum": self.lower_minimum,
        }


class _Profiler:
    """chi2 with parameter ``i`` held at a value, the others re-optimised from the nearest point."""

    def __init__(
        self, fun: Callable[[NDArray], NDArray], i: int, u_hat: NDArray, bounds: tuple[NDArray, NDArray]
    ):
        self.fun, self.i, self.bounds = fun, i, bounds
        self.others = [j for j in range(len(u_hat)) if j != i]
        self.points: dict[float, tuple[float, NDArray]] = {}
        self.u_hat = u_hat

    def full(self, ui: float, rest: NDArray) -> NDArray:
        u = np.empty(len(self.u_hat))
        u[self.i], u[self.others] = ui, rest
        return u

    def __call__(self, ui: float) -> float:
        if not self.others:
            chi2 = float(np.sum(self.fun(np.array([ui])) ** 2))
            self.points[ui] = (chi2, np.array([ui]))
            return chi2
        near = min(self.points, key=lambda v: abs(v - ui)) if self.points else None
        start = self.u_hat[self.others] if near is None else self.points[near][1][self.others]
        lo, hi = self.bounds[0][self.others], self.bounds[1][self.others]
        res = scipy.optimize.least_squares(
            lambda rest: self.fun(self.full(ui, rest)),
            np.clip(start, lo, hi),
            bounds=(lo, hi),
            xtol=1e-10,
            ftol=1e-10,
            gtol=1e-10,
        )
        chi2 = float(np.sum(res.fun**2))
        self.points[ui] = (chi2, self.full(ui, res.x))
        return chi2


def _walk(
    prof: _Profiler, sign: float, first: float, reach: float, chi2_min: float, threshold: float
) -> float | None:
    """Walk from the estimate until the rise passes ``threshold``; return the crossing [u] or None.

    Steps: ``first`` (the crossing of a quadratic profile), then quadratic extrapolation of the rise seen
    so far (between 1.5 and 4 times the last distance), at most ``reach`` away; then Brent's method
    in the last bracket.
    """
    u0 = float(prof.u_hat[prof.i])
    inside, t = 0.0, min(first, reach)
    for _ in range(_MAX_STEPS):
        rise = prof(u0 + sign * t) - chi2_min
        if rise >= threshold:
            ends = sorted((u0 + sign * inside, u0 + sign * t))
            return float(
                scipy.optimize.brentq(
                    lambda v: prof(v) - chi2_min - threshold, ends[0], ends[1], xtol=1e-4 * first
                )
            )
        if t >= reach:
            return None
        growth = math.sqrt(threshold / rise) * 1.05 if rise > 0 else 4.0
        inside, t = t, min(reach, t * min(max(growth, 1.5), 4.0))
    return None


def profile_parameter(
    fun: Callable[[NDArray], NDArray],
    i: int,
    u_hat: NDArray,
    *,
    chi2_min: float,
    sigma_u: float,
    bounds: tuple[NDArray, NDArray],
    span: float,
    threshold: float,
    key: str,
    to_value: Callable[[float], float],
) -> Profile:
    """Profile the chi-square along scaled parameter ``i`` and find its 95 % interval.

    Parameters
    ----------
    fun : callable
        Whitened residual vector of the scaled parameters ``u`` [1].
    i : int
        Index of the profiled parameter.
    u_hat : numpy.ndarray
        Scaled estimate, shape (n_free,).
    chi2_min : float
        Chi-square at ``u_hat`` [1].
    sigma_u : float
        Linearized standard error of ``u_i`` (sets the first step; may be inf or nan).
    bounds : (numpy.ndarray, numpy.ndarray)
        Lower and upper bounds of ``u``.
    span : float
        Largest distance from ``u_hat[i]`` searched on each side (within the bounds) [scaled units].
    threshold : float
        Rise of chi-square bounding the interval (:data:`CHI2_95`, possibly scaled) [1].
    key : str
        Parameter key, for the result.
    to_value : callable
        Scaled coordinate -> SI value (monotonic increasing).

    Returns
    -------
    Profile

    References
    ----------
    Venzon & Moolgavkar (1988); the model: Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1.
    """
    prof = _Profiler(fun, i, u_hat, bounds)
    u0 = float(u_hat[i])
    prof.points[u0] = (chi2_min, u_hat.copy())
    first = math.sqrt(threshold) * sigma_u if math.isfinite(sigma_u) and 0 < sigma_u < span else 0.02 * span
    reach_lo = min(span, u0 - float(bounds[0][i]))
    reach_hi = min(span, float(bounds[1][i]) - u0)
    lo = _walk(prof, -1.0, first, reach_lo, chi2_min, threshold) if reach_lo > 0 else None
    hi = _walk(prof, 1.0, first, reach_hi, chi2_min, threshold) if reach_hi > 0 else None
    grid = np.array(sorted(prof.points))
    chi2 = np.array([prof.points[u][0] for u in grid])
    scaled = None if lo is None or hi is None else (lo, hi)
    return Profile(
        key=key,
        values=np.array([to_value(u) for u in grid]),
        chi2=chi2,
        threshold=threshold,
        ci95=None if scaled is None else (to_value(scaled[0]), to_value(scaled[1])),
        flat=scaled is None,
        lower_minimum=bool(np.min(chi2) < chi2_min - 1e-6 * max(1.0, chi2_min)),
        ci95_scaled=scaled,
    )
