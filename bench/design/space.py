"""The design space: value sets parsed from option text, and the candidate absorbers they span.

* :func:`parse_values`: one value, a comma list or a range ``START:STOP[:COUNT]``, with units (also the
  values of a sweep axis, :func:`bench.sweep.parse_vary`);
* :class:`DesignSpace`: the allowed rod lengths, diameters, rod counts, ring masses and dampings, and
  every combination of them as override values for :meth:`bench.cases.Params.with_overrides`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bench.cases import Params
from bench.errors import ParameterError
from bench.model.eom import absorber_values
from bench.units import Kind, parse_quantity

__all__ = ["DesignSpace", "parse_values"]


def parse_values(
    text: str, kind: Kind, *, count: int, integer: bool = False, require_unit: bool = False
) -> tuple[float, ...]:
    """Parse a value set: one value, a comma list, or a range ``START:STOP[:COUNT]`` (units allowed).

    Parameters
    ----------
    text : str
        ``"2.5mm"``, ``"6,8,10"`` or ``"80mm:130mm:101"``.
    kind : str
        Quantity kind of the values (:data:`bench.units.SI_UNITS`).
    count : int
        Number of points of a range given without ``COUNT``.
    integer : bool
        Values must be whole numbers (rod counts); a range then steps by one.
    require_unit : bool
        Refuse bare numbers where ``kind`` needs a unit (see :func:`bench.units.parse_quantity`);
        default False: a bare number is SI.

    Returns
    -------
    tuple of float
        The values, SI, ascending for a range.

    Raises
    ------
    UnitError
        If a value does not parse, or (``require_unit``) is a bare number of a kind that needs a unit.
    ParameterError
        If a range is empty or a count is not an integer >= 2, or an integer value is not whole.

    Examples
    --------
    >>> parse_values("80mm:130mm:6", "length", count=11)
    (0.08, 0.09, 0.1, 0.11, 0.12, 0.13)
    >>> parse_values("6:10", "dimensionless", count=5, integer=True)
    (6.0, 7.0, 8.0, 9.0, 10.0)
    >>> parse_values("2.5mm, 3mm", "length", count=2)
    (0.0025, 0.003)
    """
    parts = [part.strip() for part in text.split(":")]
    if len(parts) == 1:
        values = tuple(parse_quantity(item, kind, require_unit=require_unit) for item in text.split(","))
    elif len(parts) in (2, 3):
        start = parse_quantity(parts[0], kind, require_unit=require_unit)
        stop = parse_quantity(parts[1], kind, require_unit=require_unit)
        if not start < stop:
            raise ParameterError(f"bad range {text!r}: START must be less than STOP")
        if integer and len(parts) == 2:
            values = tuple(float(v) for v in range(round(start), round(stop) + 1))
        else:
            try:
                n = int(parts[2]) if len(parts) == 3 else count
            except ValueError:
                n = 0
            if n < 2:
                raise ParameterError(f"bad range {text!r}: COUNT must be an integer >= 2")
            values = tuple(float(v) for v in np.linspace(start, stop, n))
    else:
        raise ParameterError(f"bad value set {text!r}: expected VALUE, V1,V2,... or START:STOP[:COUNT]")
    if integer and any(not float(v).is_integer() for v in values):
        raise ParameterError(f"bad value set {text!r}: whole numbers expected")
    return values


@dataclass(frozen=True, kw_only=True)
class DesignSpace:
    """Candidate absorbers: every combination of the allowed values (SI)."""

    #: rod lengths [m]
    rod_length: tuple[float, ...]
    #: rod diameters [m]
    rod_diameter: tuple[float, ...]
    #: numbers of rods [1]
    n_rods: tuple[int, ...]
    #: ring masses [kg]
    m_a: tuple[float, ...]
    #: absorber damping coefficients [N s/m]
    d_a: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a"):
            values = getattr(self, name)
            if not values:
                raise ParameterError(f"design space: {name} needs at least one value")

    @classmethod
    def around(cls, params: Params, **allowed: Sequence[float]) -> DesignSpace:
        """The space with the case's own value for every variable not given in ``allowed``.

        Parameters
        ----------
        params : Params
            The case (its absorber must be free); supplies the values of the variables not given.
        **allowed : sequence of float
            Candidate values per design variable [SI], keyed by the variable's name.

        Returns
        -------
        DesignSpace

        Raises
        ------
        ParameterError
            If the case has no free absorber or a variable name is unknown.
        """
        if not params.absorber:
            raise ParameterError(
                f"case {params.name!r} has a locked absorber; the design needs a free one (e.g. tuned)"
            )
        m_a, _, _, d_a = absorber_values(params)
        own: dict[str, tuple[float, ...]] = {
            "rod_length": (params.rod_length,),
            "rod_diameter": (params.rod_diameter,),
            "n_rods": (params.n_rods,),
            "m_a": (m_a,),
            "d_a": (d_a,),
        }
        unknown = sorted(set(allowed) - set(own))
        if unknown:
            raise ParameterError(
                f"unknown design variable(s) {', '.join(unknown)}; allowed: {', '.join(own)}"
            )
        chosen = {key: tuple(allowed.get(key, value)) for key, value in own.items()}
        n_rods = tuple(round(v) for v in chosen.pop("n_rods"))
        return cls(n_rods=n_rods, **chosen)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (lengths, diameters, rod counts, ring masses, dampings)."""
        return tuple(len(getattr(self, k)) for k in ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a"))

    def candidates(self) -> list[dict[str, float]]:
        """Every combination as override values, in grid (C) order."""
        keys = ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a")
        return [
            dict(zip(keys, combo, strict=True))
            for combo in itertools.product(
                self.rod_length, self.rod_diameter, self.n_rods, self.m_a, self.d_a
            )
        ]
