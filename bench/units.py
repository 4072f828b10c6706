"""Units at the edges: every unit table and alias of bench, gravity, and quantity parsing.

bench computes in SI throughout and has no unit library. Strings with units are parsed once, where
they enter (command-line options, ``--set``, channel maps), by :func:`parse_quantity` and
:func:`parse_range`; the unit tables of recorded samples (:data:`ACCELERATION_UNITS`,
:data:`VOLTAGE_UNITS`) and of lab-export labels (:data:`UNIT_LABELS`, :data:`COLUMN_UNITS`) live here
too. A plain number is taken to be already in the SI unit of its kind (see :data:`SI_UNITS`), except
where a caller asks for a unit (``require_unit=True``, the command-line options): there a bare number
is accepted only for frequencies (Hz), counts and zero, and otherwise refused with a hint
("did you mean 250g?"). Frequencies are returned in Hz (the paper gives the spin as 13 Hz); use
``2*pi*f`` for rad/s.
"""

import math
import re
from typing import Final, Literal, get_args

from bench.errors import UnitError

__all__ = [
    "ACCELERATION_UNITS",
    "BARE_UNITS",
    "COLUMN_ACCELERATION_UNITS",
    "COLUMN_UNITS",
    "G_N",
    "MAX_RANGE_COUNT",
    "SI_UNITS",
    "TIME_LABELS",
    "UNIT_FACTORS",
    "UNIT_LABELS",
    "VOLTAGE_UNITS",
    "Kind",
    "parse_quantity",
    "parse_range",
]

Kind = Literal[
    "mass",
    "length",
    "frequency",
    "stress",
    "stiffness",
    "damping",
    "time",
    "voltage",
    "sensitivity",
    "acceleration",
    "noise_density",
    "inertia",
    "angular_stiffness",
    "angular_damping",
    "dimensionless",
]

#: Standard acceleration of gravity [m/s^2], used for sensitivities given per g.
G_N: Final = 9.80665

#: The unit a plain number of each kind is taken to be in, and the unit every result is returned in.
SI_UNITS: Final[dict[str, str]] = {
    "mass": "kg",
    "length": "m",
    "frequency": "Hz",
    "stress": "Pa",
    "stiffness": "N/m",
    "damping": "N s/m",
    "time": "s",
    "voltage": "V",
    "sensitivity": "V/(m/s^2)",
    "acceleration": "m/s^2",
    "noise_density": "m/s^2/rtHz",
    "inertia": "kg m^2",
    "angular_stiffness": "N m/rad",
    "angular_damping": "N m s/rad",
    "dimensionless": "1",
}

#: Accepted unit spellings per kind and the factor that converts a value in that unit to SI.
UNIT_FACTORS: Final[dict[str, dict[str, float]]] = {
    "mass": {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "frequency": {
        "Hz": 1.0,
        "hz": 1.0,
        "kHz": 1e3,
        "rpm": 1.0 / 60.0,
        "rad/s": 1.0 / (2.0 * math.pi),
    },
    "stress": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9},
    "stiffness": {"N/m": 1.0, "kN/m": 1e3},
    "damping": {"N s/m": 1.0, "Ns/m": 1.0},
    "time": {"s": 1.0, "ms": 1e-3},
    "voltage": {"V": 1.0, "mV": 1e-3, "uV": 1e-6, "\u00b5V": 1e-6, "\u03bcV": 1e-6},
    "sensitivity": {
        "V/(m/s^2)": 1.0,
        "mV/(m/s^2)": 1e-3,
        "V/g": 1.0 / G_N,
        "mV/g": 1e-3 / G_N,
    },
    "acceleration": {"m/s^2": 1.0, "m/s2": 1.0, "g": G_N, "mg": 1e-3 * G_N, "ug": 1e-6 * G_N},
    "noise_density": {
        "m/s^2/rtHz": 1.0,
        "g/rtHz": G_N,
        "mg/rtHz": 1e-3 * G_N,
        "ug/rtHz": 1e-6 * G_N,
        "ug/sqrt(Hz)": 1e-6 * G_N,
    },
    "inertia": {"kg m^2": 1.0},
    "angular_stiffness": {"N m/rad": 1.0},
    "angular_damping": {"N m s/rad": 1.0},
    "dimensionless": {},
}

#: Factor to m/s^2 of each unit acceleration samples may be in (a record channel's ``unit``).
ACCELERATION_UNITS: Final = UNIT_FACTORS["acceleration"]
#: Factor to V of each unit voltage samples may be in (a record channel's ``unit``).
VOLTAGE_UNITS: Final = UNIT_FACTORS["voltage"]

#: The units bench gives a lab-export column (and a channel map may state): volts or an acceleration.
COLUMN_UNITS: Final = ("V", "g", "m/s^2")
#: The acceleration units among :data:`COLUMN_UNITS`.
COLUMN_ACCELERATION_UNITS: Final = ("g", "m/s^2")
#: Unit labels found in lab exports (lower case) -> the unit of :data:`COLUMN_UNITS` they mean
#: (``""``: an acceleration of unstated unit).
UNIT_LABELS: Final[dict[str, str]] = {
    "v": "V",
    "volt": "V",
    "volts": "V",
    "voltage": "V",
    "g": "g",
    "gs": "g",
    "g's": "g",
    "gn": "g",
    "acceleration": "",
    "m/s^2": "m/s^2",
    "m/s2": "m/s^2",
    "m/s\u00b2": "m/s^2",
    "m/s/s": "m/s^2",
    "m s^-2": "m/s^2",
    "m/(s^2)": "m/s^2",
    "m/sec^2": "m/s^2",
}
#: Unit labels of a time column in a lab export.
TIME_LABELS: Final = ("s", "sec")

#: Kinds whose bare number is accepted even where a unit is required, and the unit it is taken in:
#: a speed or frequency in Hz (the paper's unit), a count or ratio as is.
BARE_UNITS: Final[dict[str, str]] = {"frequency": "Hz", "dimensionless": "1"}
#: Unit suggested for a bare number that needs one: (threshold, unit for magnitudes >= threshold,
#: unit below it), so that "250" as a mass suggests 250g and "0.5" suggests 0.5kg.
_SUGGESTED: Final[dict[str, tuple[float, str, str]]] = {
    "mass": (1.0, "g", "kg"),
    "length": (1.0, "mm", "m"),
    "stress": (100.0, "MPa", "GPa"),
    "stiffness": (1.0, "N/m", "N/m"),
    "damping": (1.0, "N s/m", "N s/m"),
    "time": (1.0, "s", "s"),
    "voltage": (1.0, "V", "V"),
    "sensitivity": (1.0, "mV/g", "V/g"),
    "acceleration": (1.0, "mg", "g"),
    "noise_density": (1.0, "ug/rtHz", "mg/rtHz"),
}

_KINDS: Final = get_args(Kind)
_QUANTITY = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*")


def _accepted(kind: str) -> str:
    units = list(UNIT_FACTORS[kind])
    if not units:
        return "a plain number"
    return f"a plain number in {SI_UNITS[kind]} or a number with one of {', '.join(units)}"


def _suggest(value: float, kind: str) -> str:
    threshold, big, small = _SUGGESTED.get(kind, (1.0, SI_UNITS[kind], SI_UNITS[kind]))
    return big if abs(value) >= threshold else small


def parse_quantity(text: str | float, kind: Kind, *, require_unit: bool = False) -> float:
    """Parse a quantity with an optional unit into an SI float.

    Parameters
    ----------
    text : str or float
        A number (taken as SI for ``kind``), or a string such as ``"250g"``, ``"95 mm"``,
        ``"13Hz"``, ``"100 mV/g"``. Whitespace between number and unit is allowed.
    kind : {'mass', 'length', 'frequency', 'stress', 'stiffness', 'damping', 'time', 'voltage', \
'sensitivity', 'acceleration', 'noise_density', 'inertia', 'angular_stiffness', 'angular_damping', \
'dimensionless'}
        What the quantity measures; selects the accepted units (:data:`UNIT_FACTORS`).
    require_unit : bool
        Refuse a string holding a bare number, unless ``kind`` is in :data:`BARE_UNITS` (a frequency
        in Hz, a count) or the number is zero; the message suggests a unit ("did you mean 250g?").
        Numbers passed as ``int``/``float`` are always SI. Default False: a bare number is SI.

    Returns
    -------
    float
        The value in the SI unit of ``kind`` (:data:`SI_UNITS`): [kg], [m], [Hz], [Pa], [N/m],
        [N s/m], [s], [V], [V/(m/s^2)], [m/s^2], [m/s^2/sqrt(Hz)], [kg m^2], [N m/rad],
        [N m s/rad] or [1].

    Raises
    ------
    UnitError
        If the text is empty, not a number, not finite, or carries a unit not valid for ``kind``;
        the message names the text, the kind and the accepted units. With ``require_unit``, also for
        a bare number of a kind that needs a unit.

    Examples
    --------
    >>> parse_quantity("250g", "mass")
    0.25
    >>> parse_quantity("95 mm", "length")
    0.095
    >>> parse_quantity("780 rpm", "frequency")
    13.0
    >>> round(parse_quantity("100 mV/g", "sensitivity"), 6)
    0.010197
    >>> parse_quantity(2100, "stiffness")
    2100.0
    >>> round(parse_quantity("10ug/rtHz", "noise_density"), 10)
    9.80665e-05
    >>> parse_quantity("13", "frequency", require_unit=True)
    13.0
    >>> parse_quantity("250", "mass", require_unit=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    bench.errors.UnitError: '250' needs a unit (...): did you mean 250g?
    """
    if kind not in _KINDS:
        raise UnitError(f"unknown quantity kind {kind!r}; expected one of {', '.join(_KINDS)}")
    if isinstance(text, bool) or not isinstance(text, str | int | float):
        raise UnitError(f"cannot parse {text!r} as {kind}: expected {_accepted(kind)}")
    if isinstance(text, str):
        match = _QUANTITY.fullmatch(text)
        if match is None:
            raise UnitError(f"cannot parse {text!r} as {kind}: expected {_accepted(kind)}")
        number, unit = match.groups()
        unit = " ".join(unit.split())
        value = float(number)
        if unit:
            factors = UNIT_FACTORS[kind]
            if unit not in factors:
                raise UnitError(
                    f"cannot parse {text!r} as {kind}: unknown unit {unit!r}; expected {_accepted(kind)}"
                )
            value *= factors[unit]
        elif require_unit and kind not in BARE_UNITS and value != 0:
            raise UnitError(
                f"{text!r} needs a unit (a bare number is taken as Hz only for speeds and frequencies): "
                f"did you mean {number}{_suggest(value, kind)}?"
            )
    else:
        value = float(text)
    if not math.isfinite(value):
        raise UnitError(f"cannot parse {text!r} as {kind}: value must be finite")
    return value


#: most points a ``START:STOP:COUNT`` range may hold (``--sweep``): 10^5 spins take seconds
MAX_RANGE_COUNT: Final = 100_000


def parse_range(text: str, kind: Kind) -> tuple[float, float, int]:
    """Parse a ``"START:STOP:COUNT"`` range, such as a frequency sweep ``"1Hz:30Hz:500"``.

    Parameters
    ----------
    text : str
        ``START`` and ``STOP`` are quantities as accepted by :func:`parse_quantity` (units allowed);
        ``COUNT`` is an integer number of points, at least 2.
    kind : str
        Kind of ``START`` and ``STOP``, as for :func:`parse_quantity`.

    Returns
    -------
    start : float
        First value, SI unit of ``kind``.
    stop : float
        Last value (inclusive), SI unit of ``kind``, greater than ``start``.
    count : int
        Number of points [1], at least 2.

    Raises
    ------
    UnitError
        If the text does not have three ``:``-separated fields, a bound does not parse, ``COUNT`` is
        not an integer >= 2 (or above :data:`MAX_RANGE_COUNT`), or ``START >= STOP``.

    Examples
    --------
    >>> parse_range("1Hz:30Hz:500", "frequency")
    (1.0, 30.0, 500)
    >>> parse_range("60 rpm : 1800 rpm : 3", "frequency")
    (1.0, 30.0, 3)
    """
    parts = text.split(":")
    if len(parts) != 3:
        raise UnitError(f"cannot parse range {text!r}: expected START:STOP:COUNT, e.g. '1Hz:30Hz:500'")
    start = parse_quantity(parts[0], kind)
    stop = parse_quantity(parts[1], kind)
    try:
        count = int(parts[2].strip())
    except ValueError:
        raise UnitError(
            f"cannot parse range {text!r}: COUNT must be an integer >= 2, got {parts[2].strip()!r}"
        ) from None
    if count < 2:
        raise UnitError(f"cannot parse range {text!r}: COUNT must be an integer >= 2, got {count}")
    if count > MAX_RANGE_COUNT:
        raise UnitError(
            f"cannot parse range {text!r}: COUNT {count} is more points than any plot or table needs "
            f"(at most {MAX_RANGE_COUNT:,})"
        )
    if not start < stop:
        raise UnitError(
            f"cannot parse range {text!r}: START must be less than STOP, got {start} >= {stop} "
            f"{SI_UNITS[kind]}"
        )
    return start, stop, count
