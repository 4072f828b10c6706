"""Nonlinear confirmation of a fitted point: the periodic steady state's 1X against the linear response.

The fit runs on the linear unbalance response; this solves the nonlinear equations of motion (Eqs. 14/24)
at each run's spin and unbalance by harmonic balance (:func:`bench.model.steady.periodic_steady_state`)
and compares the 1X harmonic of ``x`` and ``y`` at A and B with the linear prediction. A small
difference (the model's own check is 7e-5 on the built-in cases) says the linearization used by the fit
holds at the fitted parameters and the runs' unbalances.

References
----------
Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bench.cases import Params
from bench.errors import BenchError
from bench.fit.observations import Observation
from bench.fit.result import NonlinearCheck
from bench.model.eom import Formulation
from bench.model.linear import complex_response, output_rows, output_rows_y
from bench.model.steady import periodic_steady_state

__all__ = ["confirm_nonlinear"]


def _points(params: Params, q: np.ndarray) -> np.ndarray:
    """Complex (x_A, y_A, x_B, y_B) [m] from generalized amplitudes ``q``."""
    rx, ry = output_rows(params), output_rows_y(params)
    return np.array([q @ rx["A"], q @ ry["A"], q @ rx["B"], q @ ry["B"]])


def confirm_nonlinear(
    params: Params, observations: Sequence[Observation], *, formulation: Formulation = "paper"
) -> NonlinearCheck:
    """Compare the nonlinear steady-state 1X with the linear response at every run.

    Parameters
    ----------
    params : Params
        The fitted case.
    observations : sequence of Observation
        The runs: each one's spin [Hz] and unbalance ``m_D`` [kg] (the case's when unknown).
    formulation : {"paper", "consistent"}
        Equations of motion.

    Returns
    -------
    NonlinearCheck
        Per run, ``max |z_nl - z_lin| / max |z_lin|`` over x, y at A and B [1]; solver failures are
        recorded per run, not raised.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> from bench.cases import load_case
    >>> obs = Observation(source="a", spin_hz=13.0, semi_major={"top": 5e-4}, semi_major_se={"top": 1e-5})
    >>> confirm_nonlinear(load_case("tuned"), [obs]).max_relative_difference < 1e-3
    True
    """
    diffs: dict[str, float] = {}
    masses: dict[str, float] = {}
    errors: dict[str, str] = {}
    for obs in observations:
        m_D = obs.m_D if obs.m_D is not None else params.m_D
        masses[obs.source] = m_D
        p = params.with_overrides(spin_hz=obs.spin_hz, m_D=m_D)
        try:
            ss = periodic_steady_state(p, formulation=formulation)
        except BenchError as err:
            errors[obs.source] = str(err)
            continue
        nonlinear = _points(p, ss.harmonics(1)[1])
        linear = _points(p, complex_response(p, [obs.spin_hz], formulation=formulation)[0] * p.m_D * p.e_D)
        diffs[obs.source] = float(np.max(np.abs(nonlinear - linear)) / np.max(np.abs(linear)))
    return NonlinearCheck(relative_difference=diffs, m_D=masses, errors=errors)
