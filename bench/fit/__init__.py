"""Identification of a case from measured 1X data: the model side of ``bench fit`` (floor 5).

Measured orbits (or lab-notebook numbers) become a fitted case: :mod:`~bench.fit.observations` (one run's
1X data and the TOML of runs), :mod:`~bench.fit.residuals` (phase-free observables of the linear
unbalance response, weighted by propagated standard errors), :mod:`~bench.fit.estimate` (weighted least
squares, covariance, identifiability), :mod:`~bench.fit.profile` (profile-likelihood intervals),
:mod:`~bench.fit.confirm` (nonlinear steady state at the fitted point) and :mod:`~bench.fit.casefile`
(the fitted case TOML). The measurement side: :mod:`~bench.fit.records` (records and exports through the
orbit pipeline's stages to complex 1X observations, spin and unbalance sources, same-machine check) and
:mod:`~bench.fit.overlay` (measured vs fitted 1X orbits for the figure); import them from their modules
(they bring in bench.signal and bench.records). See ``docs/fit.md``. Never click, never plotting.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1.
"""

from bench.fit.casefile import fitted_case_text, write_fitted_case
from bench.fit.confirm import confirm_nonlinear
from bench.fit.estimate import CORRELATION_LIMIT, fit
from bench.fit.observations import PLANES, Observation, read_observations
from bench.fit.profile import CHI2_95, Profile
from bench.fit.residuals import FREE_KEYS, VALID_SPIN_HZ, build_problem, check_free
from bench.fit.result import FitResult, NonlinearCheck, ParameterEstimate, RunResiduals

__all__ = [
    "CHI2_95",
    "CORRELATION_LIMIT",
    "FREE_KEYS",
    "PLANES",
    "VALID_SPIN_HZ",
    "FitResult",
    "NonlinearCheck",
    "Observation",
    "ParameterEstimate",
    "Profile",
    "RunResiduals",
    "build_problem",
    "check_free",
    "confirm_nonlinear",
    "fit",
    "fitted_case_text",
    "read_observations",
    "write_fitted_case",
]
