"""Eqs. (25)-(26) both ways: the rod length that tunes a ring, and the frequency of a rod set.

* :func:`tuning_rod_length`: the rod length that tunes the ring to a frequency;
* :func:`rod_set_frequency_hz`: the frequency of a ring on a rod set.

Eq. (26) itself (and Eq. 26', its extension to a compliant clamp ``k_clamp``) is :mod:`bench.rods`'
(:func:`bench.rods.rod_stiffness`); the tie of ``k_a`` to the rods (:data:`ROD_GEOMETRY_KEYS`) in every
override is :mod:`bench.cases`' (:meth:`bench.cases.Params.with_overrides`).

References
----------
Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from typing import Final

from bench.cases import ROD_KEYS
from bench.model.absorber import absorber_frequency_hz, tuning_stiffness
from bench.rods import rod_length, rod_stiffness

__all__ = ["ROD_GEOMETRY_KEYS", "rod_set_frequency_hz", "tuning_rod_length"]

#: rod keys that set k_a through Eq. (26) (:data:`bench.cases.ROD_KEYS`)
ROD_GEOMETRY_KEYS: Final = ROD_KEYS


def tuning_rod_length(
    m_a: float, frequency_hz: float, *, n_rods: int, diameter: float, E: float, k_clamp: float | None = None
) -> float:
    """Rod length that tunes a ring of mass ``m_a`` [kg] to ``frequency_hz`` [Hz] (Eqs. 25-26, 26').

    Parameters
    ----------
    m_a : float
        Ring mass [kg].
    frequency_hz : float
        Target absorber frequency [Hz].
    n_rods : int
        Number of rods sharing the stiffness [1].
    diameter, E : float
        Rod diameter [m] and Young modulus [Pa].
    k_clamp : float or None
        Rotational stiffness of the rod-to-basket joint [N m/rad] (Eq. 26'); None: perfect clamp.

    Returns
    -------
    float
        Free rod length [m].

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> round(1e3 * tuning_rod_length(5.0, 13.0, n_rods=8, diameter=2.5e-3, E=210e9), 1)  # 105 mm
    105.0
    """
    k_a = tuning_stiffness(m_a, frequency_hz)  # Eq. (25)
    return rod_length(E, diameter, k_a / n_rods, k_clamp)  # Eq. (26') inverted


def rod_set_frequency_hz(
    m_a: float, *, n_rods: int, diameter: float, length: float, E: float, k_clamp: float | None = None
) -> float:
    """Natural frequency of a ring of mass ``m_a`` [kg] on ``n_rods`` rods [Hz] (Eq. 26 or 26', then Eq. 25).

    ``k_clamp`` is the rotational stiffness of each rod-to-basket joint [N m/rad]; None: perfect clamp.

    Examples
    --------
    >>> round(rod_set_frequency_hz(5.0, n_rods=8, diameter=2.5e-3, length=0.095, E=210e9), 2)
    15.11
    """
    return absorber_frequency_hz(n_rods * rod_stiffness(E, diameter, length, k_clamp), m_a)  # Eqs. (25)-(26')
