"""Cases: built-in and user parameter sets -> a frozen, validated :class:`Params` (SI).

A case is a TOML file whose keys are the symbols of Campos & Nicoletti (2014): top-level
``description``, ``absorber = "locked" | "free"``, the machine parameters (``m``, ``I_P``, ...,
``spin_hz``, and ``m_a``, ``L_C``, ``k_a``, ``d_a`` for the absorber) and a ``[rods]`` table
(``n_rods``, ``rod_diameter``, ``rod_length``, ``E_rod`` and the optional ``k_clamp``) describing the
absorber's elastic elements for the rod stress check. All values are plain SI numbers; :data:`UNITS`
gives each unit, derived from the quantity kind of each key (:data:`KINDS`), which ``--set`` uses to
parse values with units.

This module owns the tie between ``k_a`` and the rods, ``k_a = n_rods 12 E I / l^3`` with
``I = pi d^4 / 64`` (Eq. 26; the rod equations themselves live in :mod:`bench.rods`: :func:`rod_stiffness`,
:func:`rod_length`), and its extension to a compliant clamp,
Eq. (26') of ``docs/model.md``: with a rotational spring ``k_clamp`` [N m/rad] at the basket end of every
rod (the ring end stays guided), ``k_eq = 12 E I / l^3 (1 + phi) / (1 + 4 phi)``, ``phi = E I / (k_clamp l)``
(:func:`clamp_ratio`). ``k_clamp`` omitted (or ``inf``; ``None`` in :class:`Params` and JSON) is the
perfect clamp of the paper, for which Eq. (26') is Eq. (26) exactly. A case file may omit ``k_a``: it is then
derived from the rods; a ``k_a`` that disagrees with its rods by more than :data:`EQ26_RTOL` is refused.
:meth:`Params.with_overrides` is the one override function and keeps the tie: setting ``k_a``
re-derives ``rod_length`` (for the case's ``k_clamp``), setting a rod key (``k_clamp`` included)
re-derives ``k_a``, setting both ``k_a`` and ``rod_length``
is refused.

Built-in cases live in ``bench/data/cases``: ``mistuned`` (Table 1), ``tuned`` (Table 2, 95 mm
rods) and ``tuned-105mm`` (Eq. 25, the 105 mm rods that collapsed, Fig. 10).

References
----------
Campos, R. O. and Nicoletti, R. (2014). Vibration reduction in vertical washing machine using a
rotating dynamic absorber. J. Braz. Soc. Mech. Sci. Eng. DOI 10.1007/s40430-014-0161-1
"""

import dataclasses
import difflib
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Final

from bench.errors import ParameterError, UnitError
from bench.inputs import parse_side_toml, read_side_text, side_file_kind
from bench.rods import clamp_ratio, rod_length, rod_second_moment, rod_stiffness
from bench.units import SI_UNITS, UNIT_FACTORS, Kind, parse_quantity

__all__ = [
    "EQ26_RTOL",
    "KINDS",
    "PARAMETER_KEYS",
    "PERFECT_CLAMP",
    "ROD_KEYS",
    "UNITS",
    "Params",
    "apply_overrides",
    "builtin_cases",
    "clamp_ratio",
    "did_you_mean",
    "load_case",
    "parse_override",
    "rod_length",
    "rod_second_moment",
    "rod_stiffness",
    "with_unbalance",
]

#: Quantity kind of every parameter key (:data:`bench.units.SI_UNITS`), in the order of :class:`Params`;
#: the one declaration of what each key measures.
KINDS: Final[dict[str, Kind]] = {
    "m": "mass",
    "I_P": "inertia",
    "I_T": "inertia",
    "L": "length",
    "L_B": "length",
    "k": "stiffness",
    "k_t": "angular_stiffness",
    "d": "damping",
    "d_t": "angular_damping",
    "m_D": "mass",
    "e_D": "length",
    "L_D": "length",
    "spin_hz": "frequency",
    "m_a": "mass",
    "L_C": "length",
    "k_a": "stiffness",
    "d_a": "damping",
    "n_rods": "dimensionless",
    "rod_diameter": "length",
    "rod_length": "length",
    "E_rod": "stress",
    "k_clamp": "angular_stiffness",
}
#: Numeric parameter keys, in the order of :class:`Params`; also the keys ``--set`` accepts.
PARAMETER_KEYS: Final[tuple[str, ...]] = tuple(KINDS)
#: SI unit of every parameter key, for documentation and printed tables.
UNITS: Final[dict[str, str]] = {key: SI_UNITS[kind] for key, kind in KINDS.items()}
#: The rod keys (the ``[rods]`` table of a case file); with ``k_a`` they are tied by Eq. (26) (Eq. 26'
#: with ``k_clamp``, the rotational stiffness of the rod-to-basket joint, optional: perfect clamp).
ROD_KEYS: Final = ("n_rods", "rod_diameter", "rod_length", "E_rod", "k_clamp")
#: Spellings of an infinite ``k_clamp`` (the perfect clamp) that ``--set`` accepts; a case file may write
#: TOML's ``inf`` or omit the key. :class:`Params` stores the perfect clamp as ``None`` (JSON ``null``).
PERFECT_CLAMP: Final = ("inf", "infinity")
#: Relative tolerance of a case file's ``k_a`` against Eq. (26) for its rods [1]. The built-in
#: ``tuned-105mm`` states Eq. 25's 33,359.3 N/m with the paper's rounded 105 mm rods (Eq. 26 gives
#: 33,392.8 N/m, 1.0e-3 apart; 105.04 mm would agree); 2e-3 admits that rounding (0.07 % in length)
#: and refuses real disagreements (1 mm in 100 mm is 3 % in ``k_a``).
EQ26_RTOL: Final = 2e-3

_ABSORBER_KEYS: Final = ("m_a", "L_C", "k_a", "d_a")
#: keys a case file may omit whatever the absorber mode: k_a follows from the rods, k_clamp is perfect
_OPTIONAL_KEYS: Final = ("k_a", "k_clamp")
_TOP_KEYS: Final = (
    "description",
    "absorber",
    *(key for key in PARAMETER_KEYS if key not in ROD_KEYS),
    "rods",
)
_POSITIVE: Final = frozenset(
    {"m", "I_P", "I_T", "k", "k_t", "m_D", "spin_hz", "L_B", "e_D", "m_a", "k_a", "L_C"} | set(ROD_KEYS)
)
_NON_NEGATIVE: Final = frozenset({"d", "d_t", "d_a"})
#: upper bounds of plausibility (a domestic or industrial washer, generously): beyond them a value is
#: a slip of the unit (1e9 kg, 1e9 Hz), refused before any computation, in the key's SI unit
_PLAUSIBLE_MAX: Final = {
    "m": 1e4, "m_a": 1e4, "m_D": 1e3, "spin_hz": 1e4,
    "L": 100.0, "L_B": 100.0, "L_D": 100.0, "L_C": 100.0, "e_D": 100.0,
    "rod_length": 100.0, "rod_diameter": 1.0, "n_rods": 1e4,
    "I_P": 1e4, "I_T": 1e4, "k": 1e12, "k_t": 1e12, "k_a": 1e12, "E_rod": 1e13,
    "d": 1e9, "d_t": 1e9, "d_a": 1e9,
}  # fmt: skip
#: lower bounds of plausibility, SI: a rod of 1e-238 m made Eq. (26) divide by zero, a basket of
#: 1e-308 kg filled the linear algebra with NaN (both found by the long fuzz run)
_PLAUSIBLE_MIN: Final = {
    "rod_length": 1e-4, "rod_diameter": 1e-5, "m": 1e-3, "m_a": 1e-3, "m_D": 1e-6,
    "I_P": 1e-6, "I_T": 1e-6, "k": 1e-3, "k_t": 1e-3, "k_a": 1e-3, "E_rod": 1e3,
    "L_B": 1e-4, "L_C": 1e-4, "e_D": 1e-4, "spin_hz": 1e-3,
}  # fmt: skip
_ABSORBER_MODES: Final = {"locked": False, "free": True}
_CASES_PACKAGE: Final = "bench"
_CASES_DIR: Final = ("data", "cases")


@dataclass(frozen=True, kw_only=True)
class Params:
    """Parameters of the washing machine with rotating dynamic absorber, all in SI.

    Field names are the paper's symbols; see ``docs/glossary.md``. Instances are validated on
    construction and never change; use :meth:`with_overrides` for a modified copy.

    Raises
    ------
    ParameterError
        On construction, if a value is not finite, breaks its sign rule, or an absorber
        parameter is missing for a free absorber.

    References
    ----------
    Campos & Nicoletti (2014), Tables 1 and 2, Eqs. 25-26. DOI 10.1007/s40430-014-0161-1

    Examples
    --------
    >>> p = load_case("tuned")
    >>> p.n_dof, round(p.spin, 2)
    (6, 81.68)
    """

    #: Case name (built-in name or file stem).
    name: str
    #: One-line description of the case.
    description: str
    #: True: free absorber, 6 DOF (Eq. 24). False: absorber locked to the basket, 4 DOF (Eq. 14).
    absorber: bool
    #: Total mass of the system [kg] (without the absorber ring when it is free).
    m: float
    #: Polar mass moment of inertia [kg m^2].
    I_P: float
    #: Lateral (transverse) mass moment of inertia about A [kg m^2].
    I_T: float
    #: Distance between point A and the centre of gravity [m] (may be negative).
    L: float
    #: Distance between point A and point B, the basket top [m].
    L_B: float
    #: Suspension linear stiffness coefficient [N/m].
    k: float
    #: Suspension angular stiffness coefficient [N m/rad].
    k_t: float
    #: Suspension linear damping coefficient [N s/m].
    d: float
    #: Suspension angular damping coefficient [N m s/rad].
    d_t: float
    #: Unbalance mass [kg].
    m_D: float
    #: Unbalance eccentricity [m].
    e_D: float
    #: Distance between point A and the unbalance plane [m].
    L_D: float
    #: Basket spin (whirling) frequency [Hz].
    spin_hz: float
    #: Mass of the dynamic absorber [kg]; required when ``absorber`` is True.
    m_a: float | None = None
    #: Distance between point A and point C, the absorber plane [m]; required when free.
    L_C: float | None = None
    #: Stiffness coefficient of the absorber (all rods) [N/m]; required when free.
    k_a: float | None = None
    #: Damping coefficient of the absorber [N s/m]; required when free.
    d_a: float | None = None
    #: Number of absorber rods [1].
    n_rods: int
    #: Rod diameter [m].
    rod_diameter: float
    #: Free rod length between ring and basket top [m] (Eq. 26).
    rod_length: float
    #: Young modulus of the rod material [Pa].
    E_rod: float
    #: Rotational stiffness of each rod's joint to the basket top [N m/rad] (Eq. 26'); None is the
    #: perfect clamp of Eq. (26) (``inf`` given here, in a case file or ``--set`` is stored as None).
    k_clamp: float | None = None
    #: Where the case came from: built-in name or file path.
    source: str = ""

    def __post_init__(self) -> None:
        where = f"case {self.name!r}"
        if isinstance(self.k_clamp, float) and self.k_clamp == math.inf:
            object.__setattr__(self, "k_clamp", None)  # the perfect clamp has one spelling: None
        if not isinstance(self.absorber, bool):
            raise ParameterError(f"{where}: absorber must be a bool, got {self.absorber!r}")
        n_rods = self.n_rods
        if isinstance(n_rods, bool) or not isinstance(n_rods, int):
            raise ParameterError(f"{where}: n_rods must be an integer, got {n_rods!r}")
        for key in PARAMETER_KEYS:
            value = getattr(self, key)
            if value is None:
                if key == "k_clamp" or (key in _ABSORBER_KEYS and not self.absorber):
                    continue
                raise ParameterError(f"{where}: {key} [{UNITS[key]}] is required when the absorber is free")
            _check_value(where, key, value)

    @property
    def spin(self) -> float:
        """Basket spin speed [rad/s], ``2*pi*spin_hz`` (the paper's phi-dot)."""
        return 2.0 * math.pi * self.spin_hz

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom [1]: 6 with a free absorber (Eq. 24), else 4 (Eq. 14)."""
        return 6 if self.absorber else 4

    def to_dict(self) -> dict[str, Any]:
        """Return the fields as a JSON-safe dict; ``Params(**p.to_dict()) == p``.

        Examples
        --------
        >>> load_case("mistuned").to_dict()["k"]
        2100.0
        """
        return dataclasses.asdict(self)

    def with_overrides(self, **values: float) -> "Params":
        """Return a validated copy with some numeric parameters replaced, ``k_a`` and the rods tied.

        The one override function of bench (``--set``, :func:`apply_overrides`, design and sweep
        points all come here). With a free absorber, Eq. (26) ``k_a = n_rods 12 E I / l^3`` (Eq. 26'
        with a compliant clamp ``k_clamp``) is kept: a new ``k_a`` re-derives ``rod_length`` (the rods
        that give this stiffness with the case's clamp, so the rod stress is theirs); a new rod key
        (``n_rods``, ``rod_diameter``, ``rod_length``, ``E_rod``, ``k_clamp``) re-derives ``k_a``.
        ``k_clamp=math.inf`` restores the perfect clamp. A locked absorber has no ``k_a`` to tie: the
        rods change alone.

        Parameters
        ----------
        **values : float
            New values, SI, keyed by :data:`PARAMETER_KEYS` (``n_rods`` must be integral).

        Returns
        -------
        Params
            The modified copy (same name and source).

        Raises
        ------
        ParameterError
            If a key is not in :data:`PARAMETER_KEYS`, an absorber key is set on a locked absorber,
            both ``k_a`` and ``rod_length`` are given (Eq. 26 ties them), or a new value breaks
            validation.

        References
        ----------
        Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1.

        Examples
        --------
        >>> load_case("tuned").with_overrides(m_D=0.5).m_D
        0.5
        >>> round(load_case("tuned").with_overrides(rod_length=0.105).k_a, 1)
        33392.8
        >>> round(1e3 * load_case("tuned").with_overrides(k_a=33359.3).rod_length, 2)
        105.04
        >>> round(load_case("tuned").with_overrides(k_clamp=30.0).k_a, 1)  # Eq. (26'): 95 mm rods, 12.9 Hz
        32876.7
        """
        unknown = sorted(set(values) - set(PARAMETER_KEYS))
        if unknown:
            raise ParameterError(
                f"case {self.name!r}: unknown parameter(s) {', '.join(unknown)}"
                f"{did_you_mean(unknown[0], PARAMETER_KEYS)}; allowed keys: {', '.join(PARAMETER_KEYS)}"
            )
        inert = sorted(set(values) & set(_ABSORBER_KEYS)) if not self.absorber else []
        if inert:
            raise ParameterError(
                f"case {self.name!r} has a locked absorber (4 DOF): {', '.join(inert)} would have no effect; "
                'use a case with a free absorber (absorber = "free"), e.g. tuned'
            )
        if "k_a" in values and "rod_length" in values:
            raise ParameterError(
                f"case {self.name!r}: k_a and rod_length are tied by Eq. 26 (k_a = n_rods 12 E I / l^3): "
                "give one of them, not both"
            )
        changes: dict[str, Any] = dict(values)
        if "n_rods" in changes:
            changes["n_rods"] = _as_count(self.name, changes["n_rods"])
        new = dataclasses.replace(self, **changes)  # validates the given values before deriving
        if not new.absorber:
            return new
        if "k_a" in values:
            assert new.k_a is not None  # a free absorber has k_a (validated)
            per_rod = new.k_a / new.n_rods
            length = rod_length(new.E_rod, new.rod_diameter, per_rod, new.k_clamp)  # Eq. (26') inverted
            return dataclasses.replace(new, rod_length=length)
        if any(key in values for key in ROD_KEYS):
            return dataclasses.replace(new, k_a=_rods_k_a(new))  # Eq. (26')
        return new


def _check_value(where: str, key: str, value: object) -> None:
    """Refuse a value of ``key`` that is not a finite number, breaks the key's sign rule or is beyond
    plausibility (:data:`_PLAUSIBLE_MAX`)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{where}: {key} must be a number, got {value!r}")
    if isinstance(value, int) and value.bit_length() > 63:
        raise ParameterError(f"{where}: {key} = {value} is out of range")
    hint = " (omit it or give inf for a perfect clamp)" if key == "k_clamp" else ""
    if not math.isfinite(value):
        raise ParameterError(f"{where}: {key} must be finite{hint}, got {value!r}")
    if key in _POSITIVE and not value > 0:
        raise ParameterError(f"{where}: {key} must be > 0 {UNITS[key]}{hint}, got {value!r}")
    if key in _NON_NEGATIVE and not value >= 0:
        raise ParameterError(f"{where}: {key} must be >= 0 {UNITS[key]}, got {value!r}")
    if key in _PLAUSIBLE_MAX and abs(value) > _PLAUSIBLE_MAX[key]:
        raise ParameterError(
            f"{where}: {key} = {value:g} {UNITS[key]} is implausible (at most {_PLAUSIBLE_MAX[key]:g} "
            f"{UNITS[key]}); check the unit"
        )
    if key in _PLAUSIBLE_MIN and abs(value) < _PLAUSIBLE_MIN[key]:
        raise ParameterError(
            f"{where}: {key} = {value:g} {UNITS[key]} is implausible (at least {_PLAUSIBLE_MIN[key]:g} "
            f"{UNITS[key]}); check the unit"
        )


def _rods_k_a(p: Params) -> float:
    """``k_a`` of the case's rods [N/m]: ``n_rods`` rods of Eq. (26'), Eq. (26) when perfectly clamped."""
    return p.n_rods * rod_stiffness(p.E_rod, p.rod_diameter, p.rod_length, p.k_clamp)  # Eq. (26')


def _as_count(name: str, value: object) -> object:
    """Turn an integral float (as ``--set n_rods=8`` gives) into an int; leave others for checks."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, float):
        raise ParameterError(f"case {name!r}: n_rods must be an integer, got {value!r}")
    return value


def _as_float(value: object) -> object:
    """TOML integers (``k = 2100``) become floats; anything else is left for validation."""
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _cases_dir() -> Any:
    return resources.files(_CASES_PACKAGE).joinpath(*_CASES_DIR)


def builtin_cases() -> list[str]:
    """Names of the built-in cases, sorted.

    Examples
    --------
    >>> builtin_cases()
    ['mistuned', 'tuned', 'tuned-105mm']
    """
    return sorted(
        entry.name.removesuffix(".toml") for entry in _cases_dir().iterdir() if entry.name.endswith(".toml")
    )


def load_case(name_or_path: str | os.PathLike[str]) -> Params:
    """Load a built-in case by name, or a user case from a TOML file.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A name from :func:`builtin_cases`, else the path of a TOML case file.

    Returns
    -------
    Params
        The validated parameters; ``source`` is the built-in name or the file path.

    Raises
    ------
    ParameterError
        If the name is neither built in nor an existing file; or the file has unknown or missing
        keys, a bad ``absorber`` value or an invalid parameter value.
    InputFormatError
        If the file is not valid UTF-8 TOML (the message names the file and line).

    References
    ----------
    Campos & Nicoletti (2014), Tables 1 and 2, Eq. 25. DOI 10.1007/s40430-014-0161-1

    Examples
    --------
    >>> load_case("mistuned").n_dof
    4
    """
    if isinstance(name_or_path, str) and name_or_path in builtin_cases():
        text = _cases_dir().joinpath(f"{name_or_path}.toml").read_text(encoding="utf-8")
        return _from_toml(text, name=name_or_path, source=name_or_path)
    path = Path(name_or_path)
    if not os.path.lexists(path):
        raise ParameterError(
            f"unknown case {str(name_or_path)!r}{did_you_mean(str(name_or_path), builtin_cases())}: not a "
            f"built-in case ({', '.join(builtin_cases())}) nor an existing file"
        )
    text = read_side_text(path, "case file")  # a FIFO, device, directory, non-UTF-8 file: one line
    return _from_toml(text, name=path.stem, source=str(path))


def _from_toml(text: str, *, name: str, source: str) -> Params:
    return _from_mapping(parse_side_toml(text, where=source), name=name, source=source)


def _from_mapping(data: Mapping[str, Any], *, name: str, source: str) -> Params:
    where = f"case {name!r} ({source})"
    unknown = [key for key in data if key not in _TOP_KEYS]
    if unknown:
        kind = "" if "absorber" in data else side_file_kind(dict(data))
        if kind:
            raise ParameterError(f"{where}: not a case file{kind}")
        raise ParameterError(
            f"{where}: unknown key(s) {', '.join(unknown)}{did_you_mean(unknown[0], _TOP_KEYS)}; "
            f"allowed: {', '.join(_TOP_KEYS)}"
        )
    rods = data.get("rods", {})
    if not isinstance(rods, Mapping):
        raise ParameterError(f"{where}: rods must be a table, got {rods!r}")
    unknown = [key for key in rods if key not in ROD_KEYS]
    if unknown:
        raise ParameterError(
            f"{where}: unknown key(s) in [rods] {', '.join(unknown)}{did_you_mean(unknown[0], ROD_KEYS)}; "
            f"allowed: {', '.join(ROD_KEYS)}"
        )
    mode = data.get("absorber")
    if not isinstance(mode, str) or mode not in _ABSORBER_MODES:
        raise ParameterError(
            f"{where}: absorber must be one of {', '.join(map(repr, _ABSORBER_MODES))}, got {mode!r}"
        )
    free = _ABSORBER_MODES[mode]
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ParameterError(f"{where}: description must be a string, got {description!r}")
    values: dict[str, Any] = {key: _as_float(data[key]) for key in PARAMETER_KEYS if key in data}
    values |= {key: _as_float(value) for key, value in rods.items() if key != "n_rods"}
    if "n_rods" in rods:
        values["n_rods"] = _as_count(name, rods["n_rods"])
    # The absorber keys are optional when the absorber is locked; k_a may follow from the rods.
    required = [
        key for key in PARAMETER_KEYS if key not in _OPTIONAL_KEYS and (free or key not in _ABSORBER_KEYS)
    ]
    missing = [key for key in required if key not in values]
    if missing:
        raise ParameterError(f"{where}: missing required key(s) {', '.join(missing)}")
    if free and "k_a" not in values:
        for key in ROD_KEYS:
            if key in values and not (key == "k_clamp" and values[key] == math.inf):
                _check_value(f"case {name!r}", key, values[key])
        values["k_a"] = values["n_rods"] * rod_stiffness(
            values["E_rod"], values["rod_diameter"], values["rod_length"], values.get("k_clamp")
        )  # Eq. (26')
    elif "k_a" in values:
        _check_tie(Params(name=name, description=description, absorber=free, source=source, **values), where)
    return Params(name=name, description=description, absorber=free, source=source, **values)


def _check_tie(p: Params, where: str) -> None:
    """Refuse a case whose ``k_a`` disagrees with its rods (Eq. 26') by more than :data:`EQ26_RTOL`."""
    assert p.k_a is not None  # given in the file and validated
    rods = _rods_k_a(p)  # Eq. (26')
    if abs(p.k_a - rods) > EQ26_RTOL * rods:
        clamp = "" if p.k_clamp is None else f", k_clamp = {p.k_clamp:g} N m/rad (Eq. 26')"
        raise ParameterError(
            f"{where}: k_a = {p.k_a:g} N/m disagrees with the rods: Eq. 26 gives {rods:.1f} N/m for "
            f"{p.n_rods} rods of {p.rod_diameter * 1e3:g} mm x {p.rod_length * 1e3:g} mm "
            f"(E_rod = {p.E_rod / 1e9:g} GPa{clamp}); remove k_a to derive it from the rods, "
            f"or make the two agree within {EQ26_RTOL:.1%}"
        )


def parse_override(text: str) -> tuple[str, float]:
    """Parse one ``--set KEY=VALUE`` override; the value takes a unit of the key's kind, else is SI.

    Parameters
    ----------
    text : str
        ``KEY=VALUE`` with ``KEY`` in :data:`PARAMETER_KEYS`; ``VALUE`` a plain number in the SI unit
        of the key (:data:`UNITS`) or a number with a unit of its kind (:data:`KINDS`), as for
        ``--vary``: ``rod_length=100mm``, ``k_a=40kN/m``, ``spin_hz=780rpm``, ``m_D=250g``;
        ``k_clamp=inf`` (:data:`PERFECT_CLAMP`) is the perfect clamp.

    Returns
    -------
    key : str
        The parameter key.
    value : float
        The new value, in the SI unit of ``key`` (:data:`UNITS`).

    Raises
    ------
    ParameterError
        If there is no ``=``, the key is unknown, or the value is not a finite number with a unit
        of the key's kind (the message lists the accepted units).

    Examples
    --------
    >>> parse_override("k_a=40000")
    ('k_a', 40000.0)
    >>> parse_override("rod_length=100mm")
    ('rod_length', 0.1)
    >>> parse_override("spin_hz=780rpm")
    ('spin_hz', 13.0)
    >>> parse_override("k_clamp=inf")
    ('k_clamp', inf)
    """
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key:
        raise ParameterError(
            f"bad override {text!r}: expected KEY=VALUE, e.g. 'k_a=40000' or 'rod_length=100mm'"
        )
    if key not in PARAMETER_KEYS:
        raise ParameterError(
            f"bad override {text!r}: unknown key {key!r}{did_you_mean(key, PARAMETER_KEYS)}; "
            f"allowed keys: {', '.join(PARAMETER_KEYS)}"
        )
    if key == "k_clamp" and raw.lower() in PERFECT_CLAMP:
        return key, math.inf  # the perfect clamp of Eq. (26), stored as None by Params
    try:
        value = parse_quantity(raw, KINDS[key])
    except UnitError:
        units = ", ".join(UNIT_FACTORS[KINDS[key]])
        raise ParameterError(
            f"bad override {text!r}: {key} needs a finite number in {UNITS[key]}, got {raw!r}"
            + (f"; units accepted: {units}" if units else "")
        ) from None
    return key, value


def apply_overrides(params: Params, overrides: Sequence[str]) -> Params:
    """Apply ``KEY=VALUE`` overrides in order (a repeated key: the last one wins), ``k_a`` and rods tied.

    The texts are parsed by :func:`parse_override` and applied at once by :meth:`Params.with_overrides`
    (so ``k_a`` and ``rod_length`` together are refused, Eq. 26).

    Parameters
    ----------
    params : Params
        The case to modify.
    overrides : sequence of str
        Overrides as accepted by :func:`parse_override`.

    Returns
    -------
    Params
        The validated modified copy.

    Raises
    ------
    ParameterError
        If an override does not parse or the result breaks validation.

    Examples
    --------
    >>> apply_overrides(load_case("tuned"), ["d_a=20", "m_D=0.5"]).d_a
    20.0
    """
    return params.with_overrides(**dict(parse_override(text) for text in overrides))


def with_unbalance(params: Params, m_D: float) -> Params:
    """Return a copy of ``params`` with unbalance mass ``m_D`` [kg] (the paper tests 0.25 and 0.5).

    Examples
    --------
    >>> with_unbalance(load_case("mistuned"), 0.5).m_D
    0.5
    """
    return params.with_overrides(m_D=m_D)


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A hint for a near-miss name: ``" (did you mean 'mistuned'?)"``, or ``""`` when nothing is close.

    Parameters
    ----------
    word : str
        The name given (a case name, a parameter key).
    choices : iterable of str
        The names allowed.

    Returns
    -------
    str
        The hint, to append to an error message (:func:`difflib.get_close_matches`, cutoff 0.6).

    Examples
    --------
    >>> did_you_mean("mistunde", ["mistuned", "tuned", "tuned-105mm"])
    " (did you mean 'mistuned'?)"
    >>> did_you_mean("xyz", ["mistuned"])
    ''
    """
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""
