"""The ring absorber's elastic elements: tuning (Eq. 25), rod stiffness (Eq. 26) and rod stress.

Each of the ``n_rods`` steel rods is a clamped-clamped (guided) Euler-Bernoulli beam whose free end moves
with the ring: stiffness ``12 E I / l^3`` (Eq. 26) and, for a tip deflection ``delta``, end moment
``6 E I delta / l^2`` and peak bending stress ``sigma = 3 E d delta / l^2``. With a compliant clamp at the
basket (``k_clamp``, clamp ratio ``phi = E I / (k_clamp l)``, Eq. 26' of docs/model.md) the end moments
become ``6 E I delta / l^2 / (1 + 4 phi)`` at the basket and ``6 E I delta / l^2 (1 + 2 phi) / (1 + 4 phi)``
at the ring, which then carries the peak stress (:func:`rod_end_moments`, :func:`rod_bending_stress`).
Eq. (26) and Eq. (26') are owned by :mod:`bench.rods` and the tie of ``k_a`` to the rods by
:mod:`bench.cases`; :func:`rod_stiffness`, :func:`rod_length`, :func:`rod_second_moment` and
:func:`clamp_ratio` are imported from there and re-exported here. The ring whirls with the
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
from bench.rods import clamp_ratio, rod_length, rod_second_moment, rod_stiffness

__all__ = [
    "DEFAULT_YIELD",
    "RodStress",
    "absorber_frequency_hz",
    "clamp_ratio",
    "rod_bending_stress",
    "rod_end_moments",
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


def rod_end_moments(
    E: float, diameter: float, length: float, deflection: float, k_clamp: float | None = None
) -> tuple[float, float]:
    """Bending moments at the two ends of a rod with tip deflection ``deflection`` [m] (Eqs. 26, 26').

    Guided at the ring, clamped at the basket through a rotational spring ``k_clamp``; with
    ``m0 = 6 E I delta / l^2`` (the perfect clamp's end moment) and ``phi`` the clamp ratio
    (:func:`clamp_ratio`), the basket-end moment is ``m0 / (1 + 4 phi)`` (the joint turns by it over
    ``k_clamp``) and the ring-end moment ``m0 (1 + 2 phi) / (1 + 4 phi)``; they sum to the shear times ``l``.

    Parameters
    ----------
    E : float
        Young modulus [Pa].
    diameter, length : float
        Rod diameter and free length [m].
    deflection : float
        Tip (ring) deflection relative to the basket [m].
    k_clamp : float or None
        Rotational stiffness of the rod-to-basket joint [N m/rad]; None or ``inf``: perfect clamp.

    Returns
    -------
    basket, ring : float
        Magnitudes of the end moments [N m] at the basket (the joint's moment) and at the ring.

    References
    ----------
    Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1; Eq. (26'): docs/model.md.

    Examples
    --------
    >>> [round(m, 4) for m in rod_end_moments(210e9, 2.5e-3, 0.095, 1e-3)]  # perfect clamp: equal
    [0.2677, 0.2677]
    >>> [round(m, 4) for m in rod_end_moments(210e9, 2.5e-3, 0.095, 1e-3, k_clamp=42.387)]  # phi = 0.1
    [0.1912, 0.2295]
    """
    m0 = 6.0 * E * rod_second_moment(diameter) * deflection / length**2  # Eq. (26): guided-clamped beam
    phi = clamp_ratio(E, diameter, length, k_clamp)
    return m0 / (1.0 + 4.0 * phi), m0 * ((1.0 + 2.0 * phi) / (1.0 + 4.0 * phi))  # Eq. (26'), docs/model.md


def rod_bending_stress(
    E: float, diameter: float, length: float, deflection: _Deflection, k_clamp: float | None = None
) -> _Deflection:
    """Peak bending stress of a rod with tip deflection ``deflection`` [m]: ``3 E d delta / l^2`` (Eq. 26).

    With a compliant clamp (Eq. 26') the peak is at the ring end, ``3 E d delta / l^2 (1 + 2 phi) /
    (1 + 4 phi)`` (:func:`rod_end_moments`); the perfect clamp's value is returned bit for bit.
    ``deflection`` may be an array (one stress per element).

    Parameters
    ----------
    E : float
        Young modulus [Pa].
    diameter, length : float
        Rod diameter and free length [m].
    deflection : float or ndarray
        Tip (ring) deflection relative to the basket [m].
    k_clamp : float or None
        Rotational stiffness of the rod-to-basket joint [N m/rad]; None or ``inf``: perfect clamp.

    Returns
    -------
    float or ndarray
        Peak bending stress [Pa]: at both ends for a perfect clamp, at the ring end otherwise.

    References
    ----------
    Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1; Eq. (26'): docs/model.md.
    """
    phi = clamp_ratio(E, diameter, length, k_clamp)
    ring = (1.0 + 2.0 * phi) / (1.0 + 4.0 * phi)  # Eq. (26'): ring-end moment over 6 E I delta / l^2
    return 3.0 * E * diameter * deflection / length**2 * ring  # sigma = M (d / 2) / I, Eq. (26)


@dataclass(frozen=True)
class RodStress:
    """Bending stress in the absorber rods for a given ring deflection, and the yield check."""

    #: ring deflection relative to the basket (semi-major axis of its orbit) [m]
    deflection: float
    #: peak bending stress in the rods [Pa] (at both ends; at the ring end with a compliant clamp)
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
    """Rod stress for the case's rods (``params.rod_*``, ``E_rod``, ``k_clamp``) at a ring deflection [m].

    Raises
    ------
    ParameterError
        If ``yield_strength`` is not a positive finite stress or ``deflection`` is negative.
    """
    if not (math.isfinite(yield_strength) and yield_strength > 0):
        raise ParameterError(f"yield strength must be > 0 Pa, got {yield_strength!r}")
    if not (math.isfinite(deflection) and deflection >= 0):
        raise ParameterError(f"rod deflection must be >= 0 m, got {deflection!r}")
    p = params
    stress = rod_bending_stress(p.E_rod, p.rod_diameter, p.rod_length, deflection, p.k_clamp)  # Eq. (26')
    return RodStress(
        deflection=deflection,
        stress=stress,
        yield_strength=yield_strength,
        rod_length=params.rod_length,
    )
