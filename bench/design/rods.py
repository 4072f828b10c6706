"""Eqs. (25)-(26) both ways, and parameter overrides that keep ``k_a`` and the rods consistent.

* :func:`tuning_rod_length`: the rod length that tunes the ring to a frequency;
* :func:`rod_set_frequency_hz`: the frequency of a ring on a rod set;
* :func:`apply_design`: overrides of a case with ``k_a = n_rods * 12 E I / l^3`` kept whenever either
  ``k_a`` or a rod key (:data:`ROD_GEOMETRY_KEYS`) changes.

References
----------
Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Final

from bench.cases import Params
from bench.errors import ParameterError
from bench.model.absorber import absorber_frequency_hz, rod_length, rod_stiffness, tuning_stiffness

__all__ = ["ROD_GEOMETRY_KEYS", "apply_design", "rod_set_frequency_hz", "tuning_rod_length"]

#: rod keys that set k_a through Eq. (26)
ROD_GEOMETRY_KEYS: Final = ("n_rods", "rod_diameter", "rod_length", "E_rod")


def tuning_rod_length(m_a: float, frequency_hz: float, *, n_rods: int, diameter: float, E: float) -> float:
    """Rod length that tunes a ring of mass ``m_a`` [kg] to ``frequency_hz`` [Hz] (Eqs. 25-26).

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
    return rod_length(E, diameter, k_a / n_rods)  # Eq. (26) inverted


def rod_set_frequency_hz(m_a: float, *, n_rods: int, diameter: float, length: float, E: float) -> float:
    """Natural frequency of a ring of mass ``m_a`` [kg] on ``n_rods`` rods [Hz] (Eq. 26, then Eq. 25).

    Examples
    --------
    >>> round(rod_set_frequency_hz(5.0, n_rods=8, diameter=2.5e-3, length=0.095, E=210e9), 2)
    15.11
    """
    return absorber_frequency_hz(n_rods * rod_stiffness(E, diameter, length), m_a)  # Eqs. (25)-(26)


def apply_design(params: Params, values: Mapping[str, float]) -> Params:
    """Override parameters, keeping ``k_a`` and the rods consistent through Eq. (26).

    Parameters
    ----------
    params : Params
        The case.
    values : mapping of str to float
        New values, SI, keyed by :data:`bench.cases.PARAMETER_KEYS`.

    Returns
    -------
    Params
        The modified copy. With a free absorber: when ``k_a`` is given, ``rod_length`` follows from
        Eq. (26) inverted (the rods that give this stiffness, so that the stress is theirs); when a rod key
        (``n_rods``, ``rod_diameter``, ``rod_length``, ``E_rod``) is given, ``k_a = n_rods 12 E I / l^3``.

    Raises
    ------
    ParameterError
        If both ``k_a`` and ``rod_length`` are given (Eq. 26 ties them), or a value is invalid.

    Examples
    --------
    >>> from bench.cases import load_case
    >>> p = apply_design(load_case("tuned"), {"rod_length": 0.105})
    >>> round(p.k_a, 1)
    33392.8
    >>> round(1e3 * apply_design(load_case("tuned"), {"k_a": 33359.3}).rod_length, 2)
    105.04
    """
    if "k_a" in values and "rod_length" in values:
        raise ParameterError(
            "k_a and rod_length are tied by Eq. 26 (k_a = n_rods 12 E I / l^3): give one of them, not both"
        )
    if not params.absorber:
        return params.with_overrides(**values)
    merged = {key: values.get(key, getattr(params, key)) for key in ROD_GEOMETRY_KEYS}
    E, diameter, n_rods = float(merged["E_rod"]), float(merged["rod_diameter"]), merged["n_rods"]
    derived: dict[str, float] = {}
    if "k_a" in values:
        derived["rod_length"] = rod_length(E, diameter, float(values["k_a"]) / n_rods)  # Eq. (26) inverted
    elif any(key in values for key in ROD_GEOMETRY_KEYS):
        derived["k_a"] = n_rods * rod_stiffness(E, diameter, float(merged["rod_length"]))  # Eq. (26)
    return params.with_overrides(**values, **derived)
