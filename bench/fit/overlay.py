"""Measured against fitted 1X orbits, per run and plane: what ``bench fit --plot`` draws.

The fitted case's linear unbalance response at the run's spin gives the four complex 1X amplitudes per
unit unbalance, ``z_u = (x_A, y_A, x_B, y_B)``. Without a tachometer the measured phase reference is
arbitrary, so the model is put in the measurement's phase: with the unbalance known (the run's ``m_D``, or
``m_D`` free) ``z = m_D e_D e^{j phi} z_u`` with the one angle ``phi`` that best matches the data; with it
unknown, ``z = c z_u`` with the complex ``c`` of least squares (the fit used only ratios then, so only the
orbits' shapes and their ratio between planes are tested, not their size).

References
----------
Campos & Nicoletti (2014), Eqs. (14), (24), Figs. 8 and 11, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

from bench.fit.observations import PLANES, Observation
from bench.fit.result import FitResult
from bench.model.eom import Formulation
from bench.model.response import unbalance_response

__all__ = ["OrbitOverlay", "orbit_overlays"]


@dataclass(frozen=True)
class OrbitOverlay:
    """One run's measured and fitted 1X amplitudes, in the measurement's phase reference [m]."""

    #: the run's source (file)
    source: str
    #: spin [Hz]
    spin_hz: float
    #: plane -> (x, y) complex 1X amplitudes measured [m]
    measured: Mapping[str, tuple[complex, complex]]
    #: plane -> (x, y) complex 1X amplitudes of the fitted case [m]
    fitted: Mapping[str, tuple[complex, complex]]
    #: the unbalance was known (only the phase aligned) or not (scale and phase aligned)
    known_unbalance: bool


def _by_plane(z: np.ndarray) -> dict[str, tuple[complex, complex]]:
    """``(x_A, y_A, x_B, y_B)`` -> ``{"bottom": (x, y), "top": (x, y)}``."""
    return {plane: (complex(z[2 * k]), complex(z[2 * k + 1])) for k, plane in enumerate(PLANES)}


def orbit_overlays(result: FitResult, observations: Sequence[Observation]) -> tuple[OrbitOverlay, ...]:
    """Measured vs fitted 1X amplitudes of every complex-form run (records; notebook runs have none).

    Parameters
    ----------
    result : FitResult
        The fit (its fitted case and formulation are used).
    observations : sequence of Observation
        The runs fitted; those without complex amplitudes are skipped.

    Returns
    -------
    tuple of OrbitOverlay
        In the order of ``observations``.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1.
    """
    runs = [obs for obs in observations if obs.kind == "complex" and obs.x is not None and obs.y is not None]
    if not runs:
        return ()
    p = result.params
    r = unbalance_response(
        p, [obs.spin_hz for obs in runs], formulation=cast(Formulation, result.formulation)
    )
    zu = np.stack([r.x["A"], r.y["A"], r.x["B"], r.y["B"]], axis=1)
    out = []
    for i, obs in enumerate(runs):
        x, y = cast(Mapping[str, complex], obs.x), cast(Mapping[str, complex], obs.y)
        z = np.array([x["bottom"], y["bottom"], x["top"], y["top"]], dtype=complex)
        inner = complex(np.vdot(zu[i], z))  # sum conj(z_u) z
        known = obs.m_D is not None or "m_D" in result.free
        if known:
            m_D = obs.m_D if obs.m_D is not None else p.m_D
            scale = m_D * p.e_D * (inner / abs(inner) if inner != 0 else 1.0)
        else:
            scale = inner / float(np.vdot(zu[i], zu[i]).real)
        zf = scale * zu[i]
        out.append(
            OrbitOverlay(
                source=obs.source,
                spin_hz=obs.spin_hz,
                measured=_by_plane(z),
                fitted=_by_plane(zf),
                known_unbalance=known,
            )
        )
    return tuple(out)
