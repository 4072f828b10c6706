"""The ring absorber's elastic elements: tuning (Eq. 25), rod stiffness (Eq. 26) and rod stress.

Each of the ``n_rods`` steel rods is a clamped-clamped (guided) Euler-Bernoulli beam whose free end moves
with the ring: stiffness ``12 E I / l^3`` (Eq. 26) and, for a tip deflection ``delta``, end moment
``6 E I delta / l^2`` and peak bending stress ``sigma = 3 E d delta / l^2``. The ring whirls with the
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

from bench.cases import Params
from bench.errors import ParameterError

#: default yield strength of the rod wire [Pa]; see docs/model.md (assumed spring-steel wire)
DEFAULT_YIELD = 1.5e9


def rod_second_moment(diameter: float) -> float:
    """Area moment of inertia of a round rod, ``pi d^4 / 64`` [m^4]; ``diameter`` [m]."""
    return math.pi * diameter**4 / 64.0


def rod_stiffness(E: float, diameter: float, length: float) -> float:
    """Lateral stiffness of one clamped-clamped rod, ``12 E I / l^3`` [N/m] (Eq. 26).

    Parameters
    ----------
    E : float
        Young modulus [Pa].
    diameter, length : float
        Rod diameter and free length between ring and basket top [m].

    Examples
    --------
    >>> round(rod_stiffness(210e9, 2.5e-3, 0.095), 1)  # the paper's 5,635.8 N/m
    5635.9
    """
    return 12.0 * E * rod_second_moment(diameter) / length**3  # Eq. (26)


def rod_length(E: float, diameter: float, stiffness: float) -> float:
    """Rod length giving a per-rod stiffness, ``l = (12 E I / k_eq)^(1/3)`` [m] (Eq. 26 inverted).

    Examples
    --------
    >>> round(rod_length(210e9, 2.5e-3, 4169.9) * 1e3, 1)  # the paper's 105 mm
    105.0
    """
    return (12.0 * E * rod_second_moment(diameter) / stiffness) ** (1.0 / 3.0)  # Eq. (26)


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
