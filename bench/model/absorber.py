"""The ring absorber's elastic elements: tuning (Eq. 25), rod stiffness (Eq. 26) and rod stress.

Each of the ``n_rods`` steel rods is a clamped-clamped (guided) Euler-Bernoulli beam whose free end moves
with the ring: stiffness ``12 E I / l^3`` (Eq. 26) and, for a tip deflection ``delta``, end moment
``6 E I delta / l^2`` and peak bending stress ``sigma = 3 E d delta / l^2``. Eq. (26) and the tie of ``k_a``
to the rods are owned by :mod:`bench.cases` (floor 2); :func:`rod_stiffness`, :func:`rod_length` and
:func:`rod_second_moment` are imported from there and re-exported here. The ring whirls with the
basket, so a forward circular relative orbit is a *static* deflection in the basket's frame: the rods
yield (as the 105 mm set did, Fig. 10) rather than fatigue, and the check is against the yield strength.

References
----------
Campos & Nicoletti (2014), section 8, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
Hibbeler, R. C. (1994). Mechanics of Materials, Prentice-Hall (the paper's ref. [8]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, TypeVar

from numpy.typing import NDArray

from bench.cases import Params, rod_length, rod_second_moment, rod_stiffness
from bench.errors import ParameterError

__all__ = [
    "DEFAULT_YIELD",
    "RodStress",
    "absorber_frequency_hz",
    "rod_bending_stress",
    "rod_length",
    "rod_second_moment",
    "rod_stiffness",
    "rod_stress",
    "tuning_stiffness",
]

#: default yield strength of the rod wire [Pa]; see docs/model.md (assumed spring-steel wire)
DEFAULT_YIELD = 1.5e9


def tuning_stiffness(m_a: float, frequency_hz: float) -> float:
    """Absorber stiffness that tunes mass ``m_a`` [kg] to ``frequency_hz``: ``m_a omega_a^2`` [N/m].

    Examples
    --------
    >>> round(tuning_stiffness(5.0, 13.0))  # Eq. (25): 33,359.3 N/m in the paper
    33359
    """
    return m_a * (2.0 * math.pi * frequency_hz) ** 2  # Eq. (25)


def absorber_frequency_hz(k_a: float, m_a: float) -> float:
    """Natural frequency of the absorber on a fixed base, ``sqrt(k_a / m_a) / 2 pi`` [Hz]."""
    return math.sqrt(k_a / m_a) / (2.0 * math.pi)


_Deflection = TypeVar("_Deflection", float, NDArray)


def rod_bending_stress(E: float, diameter: float, length: float, deflection: _Deflection) -> _Deflection:
    """Peak bending stress of a guided rod with tip deflection ``deflection`` [m]: ``3 E d delta / l^2``.

    ``deflection`` may be an array (one stress per element).

    Returns
    -------
    float
        Stress at the clamped ends [Pa].
    """
    return 3.0 * E * diameter * deflection / length**2


@dataclass(frozen=True)
class RodStress:
    """Bending stress in the absorber rods for a given ring deflection, and the yield check."""

    #: ring deflection relative to the basket (semi-major axis of its orbit) [m]
    deflection: float
    #: peak bending stress at the rod ends [Pa]
    stress: float
    #: yield strength used [Pa]
    yield_strength: float
    #: rod length [m]
    rod_length: float

    @property
    def safety_factor(self) -> float:
        """``yield_strength / stress`` [-] (infinite for zero stress)."""
        return math.inf if self.stress == 0 else self.yield_strength / self.stress

    @property
    def yields(self) -> bool:
        """True when the stress reaches the yield strength."""
        return self.stress >= self.yield_strength

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary in SI units."""
        return {
            "deflection_m": self.deflection,
            "stress_pa": self.stress,
            "yield_strength_pa": self.yield_strength,
            "rod_length_m": self.rod_length,
            "safety_factor": self.safety_factor,
            "yields": self.yields,
        }


def rod_stress(params: Params, deflection: float, *, yield_strength: float = DEFAULT_YIELD) -> RodStress:
    """Rod stress for the case's rods (``params.rod_*``, ``E_rod``) at a ring deflection [m].

    Raises
    ------
    ParameterError
        If ``yield_strength`` is not a positive finite stress or ``deflection`` is negative.
    """
    if not (math.isfinite(yield_strength) and yield_strength > 0):
        raise ParameterError(f"yield strength must be > 0 Pa, got {yield_strength!r}")
    if not (math.isfinite(deflection) and deflection >= 0):
        raise ParameterError(f"rod deflection must be >= 0 m, got {deflection!r}")
    stress = rod_bending_stress(params.E_rod, params.rod_diameter, params.rod_length, deflection)
    return RodStress(
        deflection=deflection,
        stress=stress,
        yield_strength=yield_strength,
        rod_length=params.rod_length,
    )
