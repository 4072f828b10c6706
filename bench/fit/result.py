"""Result objects of the fit: per-parameter estimates, per-run residuals, the nonlinear check, the whole.

:meth:`FitResult.to_dict` follows the ``bench fit --json`` contract of issue 11 (keys ``converged``,
``chi2_reduced``, ``parameters`` with ``estimate``/``stderr``/``ci95``/``identifiable``, ``omega_a_hz``
when the absorber's stiffness or mass is free, ``runs`` with ``file``/``spin_hz``/``residuals``), in SI,
and adds ``chi2``, ``dof``, ``message``, ``free``, ``observables``, ``correlation``, ``absolute_sigma``,
``formulation``, ``profiles`` and ``nonlinear``.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from numpy.typing import NDArray

from bench.cases import Params
from bench.fit.profile import Profile

__all__ = ["FitResult", "NonlinearCheck", "ParameterEstimate", "RunResiduals"]


@dataclass(frozen=True)
class ParameterEstimate:
    """One free parameter: estimate [SI], and its uncertainty only when identifiable."""

    #: parameter key (paper symbol)
    key: str
    #: estimate [SI unit of the key]; reported even when not identifiable
    estimate: float
    #: standard error from the covariance [SI]; None when not identifiable
    stderr: float | None
    #: 95 % profile-likelihood interval [SI]; None when not identifiable
    ci95: tuple[float, float] | None
    #: False for a flat profile, |correlation| > 0.95 with another free parameter, or a singular Jacobian
    identifiable: bool
    #: start value [SI]
    start: float
    #: why it is not identifiable ("" when it is)
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The contract's ``{"estimate", "stderr", "ci95", "identifiable"}`` (plus ``start``, ``reason``)."""
        return {
            "estimate": self.estimate,
            "stderr": self.stderr,
            "ci95": None if self.ci95 is None else list(self.ci95),
            "identifiable": self.identifiable,
            "start": self.start,
            "reason": self.reason,
        }


@dataclass(frozen=True)
class RunResiduals:
    """Measured and fitted observables of one run."""

    #: the run's source (record file, or TOML file and label)
    source: str
    #: spin [Hz]
    spin_hz: float
    #: observable names, shape (n,)
    names: tuple[str, ...]
    #: measured values [SI; 1 for ratios and reductions], shape (n,)
    measured: NDArray
    #: fitted model values, shape (n,)
    predicted: NDArray
    #: propagated standard errors, shape (n,)
    stderr: NDArray

    @property
    def normalized(self) -> NDArray:
        """``(measured - predicted) / stderr`` [1], shape (n,)."""
        return (self.measured - self.predicted) / self.stderr

    def to_dict(self) -> dict[str, Any]:
        """``{"file", "spin_hz", "residuals": {name: {measured, predicted, stderr, normalized}}}``."""
        rows = zip(self.names, self.measured, self.predicted, self.stderr, self.normalized, strict=True)
        return {
            "file": self.source,
            "spin_hz": self.spin_hz,
            "residuals": {
                name: {
                    "measured": float(m),
                    "predicted": float(p),
                    "stderr": float(s),
                    "normalized": float(r),
                }
                for name, m, p, s, r in rows
            },
        }


@dataclass(frozen=True)
class NonlinearCheck:
    """The fitted point through the nonlinear model: 1X of the periodic steady state vs the linear one."""

    #: per run source -> largest |nonlinear - linear| of x, y at A, B over the largest |linear| [1]
    relative_difference: Mapping[str, float]
    #: unbalance used per run [kg] (the run's, else the fitted case's)
    m_D: Mapping[str, float]
    #: solver failures per run source ("" when the steady state was found)
    errors: Mapping[str, str] = field(default_factory=dict)

    @property
    def max_relative_difference(self) -> float:
        """Largest relative difference over the runs [1] (nan when no run was solved)."""
        values = list(self.relative_difference.values())
        return float(max(values)) if values else float("nan")

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict."""
        return {
            "max_relative_difference": self.max_relative_difference,
            "relative_difference": dict(self.relative_difference),
            "m_D": dict(self.m_D),
            "errors": dict(self.errors),
        }


@dataclass(frozen=True)
class FitResult:
    """Weighted least-squares identification of a case from measured 1X data (:func:`bench.fit.fit`)."""

    #: fitted case (free parameters at their estimates, Eq. 26 tie applied)
    params: Params
    #: starting case
    start: Params
    #: free keys, in order
    free: tuple[str, ...]
    #: estimates by key
    parameters: Mapping[str, ParameterEstimate]
    #: correlation matrix of the free parameters (scaled coordinates), shape (n_free, n_free)
    correlation: NDArray
    #: chi-square at the optimum [1]
    chi2: float
    #: degrees of freedom, real observables minus free parameters [1]
    dof: int
    #: the least-squares solver reached a convergence criterion (and no profile found a lower minimum)
    converged: bool
    #: what the solver said (and any warning of the fit)
    message: str
    #: per-run residuals
    runs: tuple[RunResiduals, ...]
    #: absorber natural frequency ``sqrt(k_a / m_a) / 2 pi``: {"estimate" [Hz], "ci95" [Hz] or None}, or None
    omega_a_hz: Mapping[str, Any] | None
    #: profiles by key (empty when not computed)
    profiles: Mapping[str, Profile]
    #: the standard errors are taken as true (True) or scaled by chi2_reduced (False)
    absolute_sigma: bool
    #: equations of motion used
    formulation: str
    #: the nonlinear confirmation, or None when not asked
    nonlinear: NonlinearCheck | None = None
    #: what the user should know about the fit (a reduced chi-square far above 1), one sentence each
    warnings: tuple[str, ...] = ()

    @property
    def chi2_reduced(self) -> float:
        """``chi2 / dof`` [1]; near 1 when the model and the stated errors fit the data."""
        return self.chi2 / self.dof

    @property
    def identifiable(self) -> bool:
        """True when every free parameter is identifiable."""
        return all(est.identifiable for est in self.parameters.values())

    @property
    def observables(self) -> tuple[str, ...]:
        """Kinds of observable used, in order of first use (names without ``.re``/``.im``)."""
        seen: dict[str, None] = {}
        for run in self.runs:
            for name in run.names:
                seen[name.split(".")[0]] = None
        return tuple(seen)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict following the ``bench fit --json`` contract (see the module docstring)."""
        out: dict[str, Any] = {
            "converged": self.converged,
            "chi2_reduced": self.chi2_reduced,
            "parameters": {key: est.to_dict() for key, est in self.parameters.items()},
        }
        if self.omega_a_hz is not None:
            ci = self.omega_a_hz["ci95"]
            out["omega_a_hz"] = {
                "estimate": self.omega_a_hz["estimate"],
                "ci95": None if ci is None else list(ci),
            }
        out["runs"] = [run.to_dict() for run in self.runs]
        out |= {
            "chi2": self.chi2,
            "dof": self.dof,
            "message": self.message,
            "free": list(self.free),
            "observables": list(self.observables),
            "correlation": self.correlation.tolist(),  # NaN where undefined (JSON null via bench.outputs)
            "absolute_sigma": self.absolute_sigma,
            "formulation": self.formulation,
            "profiles": {key: prof.to_dict() for key, prof in self.profiles.items()},
            "nonlinear": None if self.nonlinear is None else self.nonlinear.to_dict(),
            "warnings": list(self.warnings),
        }
        return out
