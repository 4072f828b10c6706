"""Cases: built-in and user parameter sets -> a frozen, validated :class:`Params` (SI).

A case is a TOML file whose keys are the symbols of Campos & Nicoletti (2014): top-level
``description``, ``absorber = "locked" | "free"``, the machine parameters (``m``, ``I_P``, ...,
``spin_hz``, and ``m_a``, ``L_C``, ``k_a``, ``d_a`` for the absorber) and a ``[rods]`` table
(``n_rods``, ``rod_diameter``, ``rod_length``, ``E_rod``) describing the absorber's elastic elements
for the rod stress check (Eq. 26). All values are plain SI numbers; :data:`UNITS` gives each unit.

Built-in cases live in ``bench/data/cases``: ``mistuned`` (Table 1), ``tuned`` (Table 2, 95 mm
rods) and ``tuned-105mm`` (Eq. 25, the 105 mm rods that collapsed, Fig. 10).

References
----------
Campos, R. O. and Nicoletti, R. (2014). Vibration reduction in vertical washing machine using a
rotating dynamic absorber. J. Braz. Soc. Mech. Sci. Eng. DOI 10.1007/s40430-014-0161-1
"""

import dataclasses
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Final

from bench.errors import InputFormatError, ParameterError

__all__ = [
    "PARAMETER_KEYS",
    "UNITS",
    "Params",
    "apply_overrides",
    "builtin_cases",
    "load_case",
    "parse_override",
    "with_unbalance",
]

#: Numeric parameter keys, in the order of :class:`Params`; also the keys ``--set`` accepts.
PARAMETER_KEYS: Final[tuple[str, ...]] = (
    "m",
    "I_P",
    "I_T",
    "L",
    "L_B",
    "k",
    "k_t",
    "d",
    "d_t",
    "m_D",
    "e_D",
    "L_D",
    "spin_hz",
    "m_a",
    "L_C",
    "k_a",
    "d_a",
    "n_rods",
    "rod_diameter",
    "rod_length",
    "E_rod",
)

#: SI unit of every parameter key, for documentation and printed tables.
UNITS: Final[dict[str, str]] = {
    "m": "kg",
    "I_P": "kg m^2",
    "I_T": "kg m^2",
    "L": "m",
    "L_B": "m",
    "k": "N/m",
    "k_t": "N m/rad",
    "d": "N s/m",
    "d_t": "N m s/rad",
    "m_D": "kg",
    "e_D": "m",
    "L_D": "m",
    "spin_hz": "Hz",
    "m_a": "kg",
    "L_C": "m",
    "k_a": "N/m",
    "d_a": "N s/m",
    "n_rods": "1",
    "rod_diameter": "m",
    "rod_length": "m",
    "E_rod": "Pa",
}

_ABSORBER_KEYS: Final = ("m_a", "L_C", "k_a", "d_a")
_ROD_KEYS: Final = ("n_rods", "rod_diameter", "rod_length", "E_rod")
_TOP_KEYS: Final = (
    "description",
    "absorber",
    *(key for key in PARAMETER_KEYS if key not in _ROD_KEYS),
    "rods",
)
_POSITIVE: Final = frozenset(
    {"m", "I_P", "I_T", "k", "k_t", "m_D", "spin_hz", "L_B", "e_D", "m_a", "k_a", "L_C"} | set(_ROD_KEYS)
)
_NON_NEGATIVE: Final = frozenset({"d", "d_t", "d_a"})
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
    #: Where the case came from: built-in name or file path.
    source: str = ""

    def __post_init__(self) -> None:
        where = f"case {self.name!r}"
        if not isinstance(self.absorber, bool):
            raise ParameterError(f"{where}: absorber must be a bool, got {self.absorber!r}")
        n_rods = self.n_rods
        if isinstance(n_rods, bool) or not isinstance(n_rods, int):
            raise ParameterError(f"{where}: n_rods must be an integer, got {n_rods!r}")
        for key in PARAMETER_KEYS:
            value = getattr(self, key)
            if value is None:
                if key in _ABSORBER_KEYS and not self.absorber:
                    continue
                raise ParameterError(f"{where}: {key} [{UNITS[key]}] is required when the absorber is free")
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParameterError(f"{where}: {key} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"{where}: {key} must be finite, got {value!r}")
            if key in _POSITIVE and not value > 0:
                raise ParameterError(f"{where}: {key} must be > 0 {UNITS[key]}, got {value!r}")
            if key in _NON_NEGATIVE and not value >= 0:
                raise ParameterError(f"{where}: {key} must be >= 0 {UNITS[key]}, got {value!r}")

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
        """Return a validated copy with some numeric parameters replaced.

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
            If a key is not in :data:`PARAMETER_KEYS` or a new value breaks validation.

        Examples
        --------
        >>> load_case("tuned").with_overrides(m_D=0.5).m_D
        0.5
        """
        unknown = sorted(set(values) - set(PARAMETER_KEYS))
        if unknown:
            raise ParameterError(
                f"case {self.name!r}: unknown parameter(s) {', '.join(unknown)}; "
                f"allowed keys: {', '.join(PARAMETER_KEYS)}"
            )
        inert = sorted(set(values) & set(_ABSORBER_KEYS)) if not self.absorber else []
        if inert:
            raise ParameterError(
                f"case {self.name!r} has a locked absorber (4 DOF): {', '.join(inert)} would have no effect; "
                'use a case with a free absorber (absorber = "free"), e.g. tuned'
            )
        changes: dict[str, Any] = dict(values)
        if "n_rods" in changes:
            changes["n_rods"] = _as_count(self.name, changes["n_rods"])
        return dataclasses.replace(self, **changes)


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
    if not path.is_file():
        raise ParameterError(
            f"unknown case {str(name_or_path)!r}: not a built-in case "
            f"({', '.join(builtin_cases())}) nor an existing file"
        )
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise InputFormatError(f"{path}: case file is not valid UTF-8: {err}") from err
    return _from_toml(text, name=path.stem, source=str(path))


def _from_toml(text: str, *, name: str, source: str) -> Params:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputFormatError(f"{source}: invalid TOML: {err}") from err
    return _from_mapping(data, name=name, source=source)


def _from_mapping(data: Mapping[str, Any], *, name: str, source: str) -> Params:
    where = f"case {name!r} ({source})"
    unknown = [key for key in data if key not in _TOP_KEYS]
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(_TOP_KEYS)}")
    rods = data.get("rods", {})
    if not isinstance(rods, Mapping):
        raise ParameterError(f"{where}: rods must be a table, got {rods!r}")
    unknown = [key for key in rods if key not in _ROD_KEYS]
    if unknown:
        raise ParameterError(
            f"{where}: unknown key(s) in [rods] {', '.join(unknown)}; allowed: {', '.join(_ROD_KEYS)}"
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
    # The absorber keys are optional when the absorber is locked.
    required = [key for key in PARAMETER_KEYS if free or key not in _ABSORBER_KEYS]
    missing = [key for key in required if key not in values]
    if missing:
        raise ParameterError(f"{where}: missing required key(s) {', '.join(missing)}")
    return Params(name=name, description=description, absorber=free, source=source, **values)


def parse_override(text: str) -> tuple[str, float]:
    """Parse one ``--set KEY=VALUE`` override; the value is a plain SI number.

    Parameters
    ----------
    text : str
        ``KEY=VALUE`` with ``KEY`` in :data:`PARAMETER_KEYS`.

    Returns
    -------
    key : str
        The parameter key.
    value : float
        The new value, in the SI unit of ``key`` (:data:`UNITS`).

    Raises
    ------
    ParameterError
        If there is no ``=``, the key is unknown, or the value is not a finite number.

    Examples
    --------
    >>> parse_override("k_a=40000")
    ('k_a', 40000.0)
    """
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key:
        raise ParameterError(f"bad override {text!r}: expected KEY=VALUE, e.g. 'k_a=40000'")
    if key not in PARAMETER_KEYS:
        raise ParameterError(
            f"bad override {text!r}: unknown key {key!r}; allowed keys: {', '.join(PARAMETER_KEYS)}"
        )
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ParameterError(
            f"bad override {text!r}: {key} needs a finite number in {UNITS[key]}, got {raw!r}"
        )
    return key, value


def apply_overrides(params: Params, overrides: Sequence[str]) -> Params:
    """Apply ``KEY=VALUE`` overrides in order (a repeated key: the last one wins).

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
