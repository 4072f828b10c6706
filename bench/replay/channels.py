"""The record channels of an imported segment: units and sensors from the map, clipping, empty cells.

What :mod:`bench.replay.importer` makes of each column: its unit (``V``, ``g``, ``m/s^2`` from the file's
label or the map), the mapped sensor's name, sensitivity and axis, the count of possible clipping
(``docs/replay.md``, "Possible clipping") and of empty cells, and the warnings about them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.records import SENSOR_NAMES, ChannelInfo
from bench.replay.channelmap import TACHOMETER, ChannelMap, ChannelSpec
from bench.replay.export import Channel, Export, Segment
from bench.replay.text import canonical_unit
from bench.units import COLUMN_ACCELERATION_UNITS as _ACCEL_UNITS

__all__ = ["CLIP_PLATEAU", "CLIP_RUN", "Channels", "channels_of", "sample_warnings"]

#: longest run of identical extreme values that is still not called clipping
CLIP_RUN = 3
#: a run at an extreme longer than this fraction of the samples is a plateau, not clipping
CLIP_PLATEAU = 0.2


@dataclass(frozen=True)
class Channels:
    """The segment's channels as record channels, with what was seen in them."""

    infos: list[ChannelInfo]
    data: NDArray
    codes: NDArray | None
    notes: list[str]
    warnings: list[str]


def _nan_count(values: NDArray) -> int:
    """NaN samples (the maximum is NaN exactly when one is, and finding it needs no temporary array)."""
    if not values.size or not np.isnan(values.max()):
        return 0
    return int(np.count_nonzero(np.isnan(values)))


def _clipping(values: NDArray, codes: NDArray | None, stated: float | None = None) -> int:
    """Samples at the range limit: codes at the integer type's ends, samples at or beyond +-``stated``,
    else recurring short flat tops at the extremes (``docs/replay.md``, "Possible clipping")."""
    if codes is not None and np.issubdtype(codes.dtype, np.integer):
        info = np.iinfo(codes.dtype)
        return int(np.count_nonzero((codes == info.min) | (codes == info.max)))
    if stated is not None:
        return int(np.count_nonzero(np.abs(values) >= stated))
    v = values[~np.isnan(values)] if _nan_count(values) else values
    if v.size < 2 * CLIP_RUN:
        return 0
    high, low = v.max(), v.min()
    at_ends = [np.flatnonzero(v == extreme) for extreme in (high, low)]
    if high == low or at_ends[0].size + at_ends[1].size == v.size:
        return 0  # a binary (0/1) or constant channel
    count = 0
    for at in at_ends:
        if at.size < 2 * CLIP_RUN:
            continue  # too few for two runs of CLIP_RUN
        # runs of consecutive positions: a new run starts where the position jumps
        starts = np.concatenate([[0], np.flatnonzero(np.diff(at) != 1) + 1, [at.size]])
        runs = np.diff(starts)
        if np.count_nonzero(runs >= CLIP_RUN) >= 2 and runs.max() <= CLIP_PLATEAU * v.size:
            count += int(at.size)
    return count


def _unit(export: Export, cmap: ChannelMap | None, spec: ChannelSpec | None, ch: Channel) -> str:
    unit = canonical_unit(ch.unit_label)
    if spec is None or cmap is None:
        return unit
    here = f"column {ch.name!r} of {export.path}" + (f" (line {ch.line})" if ch.line else "")
    if spec.unit is not None:
        if unit in ("V", *_ACCEL_UNITS) and unit != spec.unit:
            raise cmap.error(spec, f"unit = {spec.unit!r}, but {here} is labelled {ch.unit_label!r}")
        unit = spec.unit
    if spec.sensor is None or spec.sensor == TACHOMETER:  # a pulse train: any unit, no sensitivity
        return unit
    if not unit:
        if spec.sensitivity is None:
            raise cmap.error(spec, f'{here} states no unit: give unit = "g" or "m/s^2", or a sensitivity')
        return "V"
    if unit == "V" and spec.sensitivity is None:
        raise cmap.error(spec, f'{here} is in volts: sensor {spec.sensor!r} needs sensitivity = "100 mV/g"')
    if unit in _ACCEL_UNITS and spec.sensitivity is not None:
        raise cmap.error(spec, f"{here} is already in {unit}: remove the sensitivity")
    if unit not in ("V", *_ACCEL_UNITS):
        raise cmap.error(spec, f"{here} is in {unit!r}, not an acceleration (g, m/s^2) or a voltage (V)")
    return unit


def _channel_info(
    export: Export, cmap: ChannelMap | None, spec: ChannelSpec | None, ch: Channel, clipped: int, n_nan: int
) -> ChannelInfo:
    unit = _unit(export, cmap, spec, ch)
    extra: dict[str, Any] = {
        "column": ch.name,
        "column_index": ch.index,
        "unit_label": ch.unit_label,
        "x0_s": ch.x0,
        "delta_x_s": ch.delta_x,
        "delta_x_text": ch.delta_x_text,
        "start_datetime": ch.start_datetime,
        "nan_samples": n_nan,
    }
    extra.update({f"header_{k}": v for k, v in ch.header.items()})
    if spec is not None:
        extra.update({"sensor": spec.sensor, "sign": spec.sign, "sensitivity_text": spec.sensitivity_text})
        extra["pulses_per_rev"] = spec.pulses_per_rev  # None (dropped below) but for a tachometer
    axis: tuple[float, float, float] | None = None
    if spec is not None and spec.sensor in SENSOR_NAMES:
        # the sensing axis in tank axes; a sensor mounted the other way points along -x or -y
        s = float(spec.sign)
        axis = (s, 0.0, 0.0) if spec.sensor.endswith("-x") else (0.0, s, 0.0)
    return ChannelInfo(
        name=(spec.sensor if spec is not None and spec.sensor else ch.name),
        unit=unit,
        axis=axis,
        sensitivity=None if spec is None else spec.sensitivity,
        code_scale=ch.code_scale,
        code_offset=ch.code_offset,
        range_v=spec.range if spec is not None and unit == "V" else None,
        clipped=clipped,
        extra={k: v for k, v in extra.items() if v is not None},
    )


def _unique(infos: list[ChannelInfo]) -> tuple[list[ChannelInfo], list[str]]:
    seen: set[str] = set()
    out, warnings = [], []
    for info in infos:
        name, n = info.name, 1
        while name in seen:
            name = f"{info.name} {n}"
            n += 1
        if name != info.name:
            warnings.append(f"duplicate channel name {info.name!r} renamed {name!r}")
            info = replace(info, name=name)
        seen.add(name)
        out.append(info)
    return out, warnings


def channels_of(export: Export, seg: Segment, channel_map: ChannelMap | None) -> Channels:
    """Record channels of the segment: names, units and sensors from the map, clipping and gaps.

    Parameters
    ----------
    export : Export
        The export read.
    seg : Segment
        The segment imported.
    channel_map : ChannelMap or None
        The map naming sensors, sensitivities and ranges.

    Returns
    -------
    Channels
        Channel facts, the samples (n_samples, n_channels) as read, raw codes when every channel has
        them, notes and warnings.
    """
    specs = (
        {} if channel_map is None else channel_map.resolve(seg.names, source=export.path, aliases=seg.aliases)
    )
    infos, warnings, notes = [], [], []
    for i, ch in enumerate(seg.channels):
        spec = specs.get(i)
        pulses = spec is not None and spec.sensor == TACHOMETER  # two levels by design: never clipping
        clipped = 0 if pulses else _clipping(ch.values, ch.codes, None if spec is None else spec.range)
        n_nan = _nan_count(ch.values)
        warnings += sample_warnings(ch, ch.values, clipped)
        infos.append(_channel_info(export, channel_map, spec, ch, clipped, n_nan))
    infos, renamed = _unique(infos)
    warnings += renamed
    if channel_map is not None:
        mapped = {s.sensor for s in specs.values() if s.sensor}
        missing = [s for s in SENSOR_NAMES if s not in mapped]
        if missing:
            notes.append(f"the channel map names no column for {', '.join(missing)}")
    codes = [ch.codes for ch in seg.channels if ch.codes is not None]
    return Channels(
        infos=infos,
        data=np.column_stack([ch.values for ch in seg.channels]),
        codes=np.column_stack(codes) if len(codes) == len(seg.channels) else None,
        notes=notes,
        warnings=warnings,
    )


def sample_warnings(ch: Channel | ChannelInfo, values: NDArray, clipped: int = 0) -> list[str]:
    """What is wrong with the ``values`` of channel ``ch`` (named in the words): empty cells, ``clipped``
    samples, infinities; the same words for every import (text, TDMS, bench's own ``.mat`` and UFF)."""
    out = []
    n_nan = _nan_count(values)
    if n_nan == values.size:
        out.append(f"channel {ch.name!r} holds no samples (every cell empty)")
    elif n_nan:
        out.append(f"channel {ch.name!r}: {n_nan} of {values.size} samples are empty or NaN")
    if clipped:
        out.append(f"channel {ch.name!r}: {clipped} samples at its extreme values (possible clipping)")
    n_inf = int(np.count_nonzero(np.isinf(values)))
    if n_inf:
        out.append(
            f"channel {ch.name!r}: {n_inf} samples are infinite (Inf in the file, or a number too large "
            "for a double)"
        )
    return out
