"""The channel map: which column of a lab export is which accelerometer (``docs/channel-map.md``).

A TOML file of ``[channels."COLUMN"]`` tables (``sensor``, ``sensitivity``, ``sign``, ``unit``,
``range``, and ``pulses_per_rev`` for the tachometer; the column by its name as written, or ``"#N"``
by position) and an optional ``[geometry]`` (plane heights ``bottom_z``, ``top_z`` above point A).
Quantities are parsed once here (:func:`bench.units.parse_quantity`); errors name the map file, the
line of the offending table and the allowed values.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from bench.errors import InputFormatError, UnitError
from bench.inputs import parse_side_toml, read_side_text
from bench.records import SENSOR_NAMES
from bench.units import COLUMN_ACCELERATION_UNITS, COLUMN_UNITS, parse_quantity

__all__ = ["TACHOMETER", "ChannelMap", "ChannelSpec", "load_channel_map"]

#: the once-per-revolution pulse channel (``bench track``: speed and angle from its edges)
TACHOMETER: Final = "tachometer"
_CHANNEL_KEYS: Final = ("sensor", "sensitivity", "sign", "unit", "range", "pulses_per_rev")
_GEOMETRY_KEYS: Final = {"bottom_z": "bottom_z_m", "top_z": "top_z_m"}
#: the largest plane height a map may give [m] (the paper's machine: 0.46 m between the planes)
MAX_HEIGHT_M: Final = 5.0


@dataclass(frozen=True)
class ChannelSpec:
    """One ``[channels."COLUMN"]`` table of a map."""

    #: the key as written: a column name, or ``"#N"`` for the N-th channel (0-based)
    column: str
    #: bottom-x | bottom-y | top-x | top-y, or None to keep the file's name
    sensor: str | None
    #: sensitivity [V/(m/s^2)], for volt columns
    sensitivity: float | None
    #: the sensitivity as written ("100 mV/g")
    sensitivity_text: str
    #: +1, or -1 for a sensor mounted the other way (applied by the analysis, not by the import)
    sign: int
    #: the column's unit when the map states it (V, g, m/s^2), else None
    unit: str | None
    #: line of the map where this table starts
    line: int
    #: the input range, +-range in the column's unit (``range = 10``): clipping is judged against it
    range: float | None = None
    #: marks on the shaft of a tachometer (``pulses_per_rev = 2``), else None (one)
    pulses_per_rev: int | None = None

    @property
    def position(self) -> int | None:
        """N for a ``"#N"`` key, else None."""
        if self.column.startswith("#") and self.column[1:].isdigit():
            return int(self.column[1:])
        return None


@dataclass(frozen=True)
class ChannelMap:
    """A loaded channel map."""

    #: the map file
    path: Path
    #: channel tables in file order
    channels: tuple[ChannelSpec, ...]
    #: plane heights above point A [m]: ``{"bottom_z_m": ..., "top_z_m": ...}`` (keys present if given)
    geometry: Mapping[str, float] = field(default_factory=dict)

    def error(self, spec: ChannelSpec, message: str) -> InputFormatError:
        """An error naming the map, the line of ``spec`` and ``message``."""
        return InputFormatError(f"{self.path}: line {spec.line}: [channels.{spec.column!r}]: {message}")

    def resolve(
        self, names: Sequence[str], *, source: Path, aliases: Sequence[str] = ()
    ) -> dict[int, ChannelSpec]:
        """Channel index -> spec for the channel ``names`` of an export (``source``).

        A name matches exactly, or one of ``aliases`` does (a TDMS channel's ``group/channel``), else
        a name ignoring case and ``/`` versus ``_`` (``Dev1/ai0`` is SignalExpress's ``Dev1_ai0``)
        when that is unambiguous.

        Parameters
        ----------
        names : sequence of str
            The segment's channel names.
        source : pathlib.Path
            The export, for messages.
        aliases : sequence of str, optional
            Another name of each channel (TDMS: ``group/channel``).

        Raises
        ------
        InputFormatError
            If a map entry names a column the export does not have (listing the columns), or two
            entries name the same column.
        """
        out: dict[int, ChannelSpec] = {}
        for spec in self.channels:
            index = spec.position
            if index is not None:
                if index >= len(names):
                    raise self.error(
                        spec, f"{source} has only {len(names)} channels (#0 to #{len(names) - 1})"
                    )
            elif spec.column in names:
                twice = [i for i, n in enumerate(names) if n == spec.column]
                if len(twice) > 1:
                    where = " and ".join(f"#{i}" for i in twice)  # "#N" counts channels, as the map does
                    raise self.error(
                        spec,
                        f"{source} has {len(twice)} columns named {spec.column!r} ({where}): use a position",
                    )
                index = twice[0]
            elif spec.column in aliases:
                index = list(aliases).index(spec.column)
            else:
                loose = [i for i, n in enumerate(names) if _loose(n) == _loose(spec.column)]
                if len(loose) != 1:
                    listed = ", ".join(  # with the other name: TDMS group/channel, UFF node:direction
                        repr(n) + (f" ({a})" if a and a != n else "")
                        for n, a in zip(names, [*aliases, *[""] * len(names)], strict=False)
                    )
                    raise self.error(spec, f"no column {spec.column!r} in {source} (columns: {listed})")
                index = loose[0]
            if index in out:
                raise self.error(spec, f"column {names[index]!r} is already mapped by line {out[index].line}")
            out[index] = spec
        return out


def _loose(name: str) -> str:
    return name.strip().casefold().replace("/", "_")


def _table_line(lines: list[str], column: str) -> int:
    """Line number of the table ``[channels."column"]`` (or of a ``column = ...`` key) in the map."""
    for i, line in enumerate(lines):
        text = line.strip()
        if text.startswith("[channels."):
            rest = text[len("[channels.") :]
            quoted = rest[:1] in ("'", '"')
            key = rest[1:].split(rest[0], 1)[0] if quoted else rest.split("]", 1)[0].strip()
            if key == column:
                return i + 1
        elif (text.startswith("[") and text.strip("[] ") == column) or (
            "=" in text and text.split("=", 1)[0].strip().strip("'\"") == column
        ):
            return i + 1
    return 1


def _quantity(value: Any, kind: Any, where: str) -> float:
    try:
        return parse_quantity(value, kind)
    except UnitError as err:
        raise InputFormatError(f"{where}: {err}") from err


def load_channel_map(path: str | os.PathLike[str]) -> ChannelMap:
    """Read and validate a channel map.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML channel map (``docs/channel-map.md``); a UTF-8 byte-order mark is accepted.

    Returns
    -------
    ChannelMap

    Raises
    ------
    InputFormatError
        If the file is missing or not TOML (with the parser's line), or a table holds an unknown key,
        an unknown sensor, a sensor twice, a sign other than +1/-1, a sensitivity or length that does
        not parse, or a unit other than V, g, m/s^2.
    """
    path = Path(path)
    text = read_side_text(path, "channel map")  # not a regular file, too large, not UTF-8: one line
    doc = parse_side_toml(text, where=str(path), what="channel map")
    lines = text.splitlines()
    unknown = sorted(set(doc) - {"channels", "geometry", "runs"})  # [runs]: bench.pairing (bench batch)
    if unknown:
        raise InputFormatError(
            f"{path}: line {_table_line(lines, unknown[0])}: unknown table {unknown[0]!r}; "
            "allowed: channels, geometry, runs"
        )
    tables = doc.get("channels", {})
    # a map of [runs] tables only (bench batch's pairs) maps no column: channels as written
    if not isinstance(tables, dict) or not (tables or "runs" in doc):
        raise InputFormatError(f'{path}: line 1: no [channels."COLUMN"] table')
    seen: dict[str, int] = {}  # sensor -> line
    specs = [_spec(column, table, _table_line(lines, column), path, seen) for column, table in tables.items()]
    return ChannelMap(path=path, channels=tuple(specs), geometry=_geometry(doc, lines, path))


def _spec(column: str, table: Any, line: int, path: Path, seen: dict[str, int]) -> ChannelSpec:
    """One ``[channels."COLUMN"]`` table, checked (``seen``: sensors mapped so far, and their lines)."""
    where = f"{path}: line {line}: [channels.{column!r}]"
    if not isinstance(table, dict):
        raise InputFormatError(f"{where}: expected a table of {', '.join(_CHANNEL_KEYS)}")
    bad = sorted(set(table) - set(_CHANNEL_KEYS))
    if bad:
        raise InputFormatError(f"{where}: unknown key {bad[0]!r}; allowed: {', '.join(_CHANNEL_KEYS)}")
    sensor = table.get("sensor")
    if sensor is not None and sensor not in (*SENSOR_NAMES, TACHOMETER):
        raise InputFormatError(
            f"{where}: sensor {sensor!r} unknown; expected one of {', '.join(SENSOR_NAMES)}, {TACHOMETER}"
        )
    if sensor is not None:
        if sensor in seen:
            raise InputFormatError(f"{where}: sensor {sensor!r} is already mapped at line {seen[sensor]}")
        seen[sensor] = line
    sign = table.get("sign", 1)
    if isinstance(sign, bool) or sign not in (1, -1):
        raise InputFormatError(f"{where}: sign must be 1 or -1, got {sign!r}")
    unit = table.get("unit")
    if unit is not None and unit not in COLUMN_UNITS:
        raise InputFormatError(f"{where}: unit {unit!r} unknown; expected one of {', '.join(COLUMN_UNITS)}")
    raw = table.get("sensitivity")
    sensitivity = None if raw is None else _quantity(raw, "sensitivity", where)
    if sensitivity is not None and not sensitivity > 0:
        raise InputFormatError(f"{where}: sensitivity must be > 0, got {raw!r} (use sign = -1 to flip)")
    if sensitivity is not None and sensor == TACHOMETER:
        raise InputFormatError(
            f"{where}: a tachometer takes no sensitivity (its pulses are read in any unit)"
        )
    if sensitivity is not None and unit in COLUMN_ACCELERATION_UNITS:
        raise InputFormatError(f"{where}: a sensitivity is for volt columns, but unit is {unit!r}")
    stated = table.get("range")
    if stated is not None and (
        isinstance(stated, bool) or not isinstance(stated, int | float) or stated <= 0
    ):
        raise InputFormatError(f"{where}: range must be a positive number (+-range, column's unit)")
    pulses = table.get("pulses_per_rev")
    if pulses is not None and sensor != TACHOMETER:
        raise InputFormatError(f'{where}: pulses_per_rev is for the tachometer (sensor = "{TACHOMETER}")')
    if pulses is not None and (isinstance(pulses, bool) or not isinstance(pulses, int) or pulses < 1):
        raise InputFormatError(f"{where}: pulses_per_rev must be an integer >= 1, got {pulses!r}")
    return ChannelSpec(
        column=column,
        sensor=sensor,
        sensitivity=sensitivity,
        sensitivity_text="" if raw is None else str(raw),
        sign=int(sign),
        unit=unit,
        line=line,
        range=None if stated is None else float(stated),
        pulses_per_rev=pulses,
    )


def _geometry(doc: dict[str, Any], lines: list[str], path: Path) -> dict[str, float]:
    """The ``[geometry]`` table: plane heights [m], checked."""
    geometry: dict[str, float] = {}
    geo = doc.get("geometry", {})
    if not isinstance(geo, dict):
        raise InputFormatError(f"{path}: line {_table_line(lines, 'geometry')}: [geometry] must be a table")
    for key, value in geo.items():
        where = f"{path}: line {_table_line(lines, key)}: [geometry]"
        if key not in _GEOMETRY_KEYS:
            raise InputFormatError(f"{where}: unknown key {key!r}; allowed: {', '.join(_GEOMETRY_KEYS)}")
        z = geometry[_GEOMETRY_KEYS[key]] = _quantity(value, "length", f"{where} {key}")
        if not abs(z) <= MAX_HEIGHT_M:  # 460 meant in mm, or a typo: no plane of a washer
            raise InputFormatError(
                f"{where}: {key} = {value!r} is {z:g} m above point A, not a plane of a machine (at most "
                f'{MAX_HEIGHT_M:g} m); give a unit, e.g. "460 mm"'
            )
    if len(geometry) == 1:  # the pipeline needs both heights: one alone was ignored without a word
        (given,) = [k for k in _GEOMETRY_KEYS if k in geo]
        other = "top_z" if given == "bottom_z" else "bottom_z"
        raise InputFormatError(
            f"{path}: line {_table_line(lines, given)}: [geometry]: {given} without {other}; give both "
            '(bottom_z = "0 m" when the bottom plane is point A)'
        )
    if len(geometry) == 2 and not geometry["top_z_m"] > geometry["bottom_z_m"]:
        raise InputFormatError(
            f"{path}: line {_table_line(lines, 'top_z')}: [geometry]: top_z must be above bottom_z"
        )
    return geometry
