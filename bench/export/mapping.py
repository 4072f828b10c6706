"""A channel map applied to a record read from a UFF or ``.mat`` file, by the import's own rules.

UFF files of modal and NVH software name a channel by its response node and direction (``3:+Y``),
often with an empty or generic ``id1``; a ``.mat`` file names it by its variable. :func:`map_record`
lets a channel map (``docs/channel-map.md``) select, rename and calibrate those channels as it does the
columns of a text export: the map's keys are resolved by
:meth:`bench.replay.channelmap.ChannelMap.resolve` (a name, ``#N``, or an alias such as the node and
direction), and the units, sensitivities, signs, ranges and clipping are decided by
:func:`bench.replay.channels.channels_of` on the record's channels, so both paths share one
implementation. What the file said and the map does not touch (positions, delays, chain, codes) stays.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from bench.records import ChannelInfo, PlaneGeometry, Record
from bench.replay.channelmap import ChannelMap, ChannelSpec
from bench.replay.channels import channels_of
from bench.replay.export import Channel, Export, Segment

__all__ = ["map_record", "uff_alias"]

_DIRECTIONS = {1: "X", 2: "Y", 3: "Z", 4: "RX", 5: "RY", 6: "RZ"}


def uff_alias(node: int, direction: int) -> str:
    """The name a channel map may give a UFF channel by: its node and direction, ``"3:+Y"``.

    Parameters
    ----------
    node : int
        The response node.
    direction : int
        The response direction (1-6 for +X ... +RZ, negative when reversed, 0 scalar).

    Examples
    --------
    >>> uff_alias(3, -2), uff_alias(12, 0)
    ('3:-Y', '12:0')
    """
    if direction == 0 or abs(direction) not in _DIRECTIONS:
        return f"{node}:{direction}"
    return f"{node}:{'+' if direction > 0 else '-'}{_DIRECTIONS[abs(direction)]}"


def _pseudo_export(record: Record, names: Sequence[str], source: Path, fmt: str) -> tuple[Export, Segment]:
    """The record's channels as the import's reader would have read them (named as the map's keys)."""
    codes = record.codes
    seg = Segment(
        channels=tuple(
            Channel(
                name=names[k],
                values=record.data[:, k],
                unit_label=ch.unit,
                index=k,
                codes=None if codes is None else codes[:, k],
                code_scale=ch.code_scale,
                code_offset=ch.code_offset,
            )
            for k, ch in enumerate(record.channels)
        ),
        label="the file",
    )
    return Export(path=source, format=fmt, segments=(seg,)), seg


def _merged(orig: ChannelInfo, mapped: ChannelInfo, spec: ChannelSpec) -> ChannelInfo:
    """The file's channel with what the map decides (name, unit, sensitivity, axis, range)."""
    extra: dict[str, Any] = {**orig.extra, "column": orig.name, "sign": spec.sign}
    if spec.sensor:
        extra["sensor"] = spec.sensor
    if spec.sensitivity_text:
        extra["sensitivity_text"] = spec.sensitivity_text
    renamed = bool(spec.sensor) and spec.sensor != orig.name
    return replace(
        orig,
        name=mapped.name if spec.sensor else orig.name,
        unit=mapped.unit,
        axis=mapped.axis if spec.sensor else orig.axis,
        position=None if renamed else orig.position,  # the file's position was another sensor's
        sensitivity=orig.sensitivity if spec.sensitivity is None else spec.sensitivity,
        range_v=orig.range_v if mapped.range_v is None else mapped.range_v,
        clipped=mapped.clipped if spec.range is not None or orig.clipped is None else orig.clipped,
        extra=extra,
    )


def map_record(
    record: Record, channel_map: ChannelMap, *, source: Path, aliases: Sequence[str] = ()
) -> Record:
    """``record`` with ``channel_map`` applied to its channels (module docstring).

    Parameters
    ----------
    record : Record
        A record read from a UFF or ``.mat`` file.
    channel_map : ChannelMap
        The loaded map.
    source : pathlib.Path
        The file, for messages.
    aliases : sequence of str, optional
        Another name of each channel the map may use (UFF: :func:`uff_alias`).

    Returns
    -------
    Record
        Mapped channels renamed to their sensors (the file's name in ``extra["column"]``), with the
        map's sensitivity, sensing axis (the sensor's tank axis times its sign) and range; the map's
        plane heights as the geometry; ``metadata["import"]`` names the map and adds its notes.

    Raises
    ------
    InputFormatError
        As for a text export: a key the file does not have (listing its channels), a volt channel
        mapped to a sensor without a sensitivity, a channel already in g given one, ...
    """
    names = list(record.channel_names)
    specs = channel_map.resolve(names, source=source, aliases=aliases)
    keyed = [specs[k].column if k in specs and specs[k].position is None else n for k, n in enumerate(names)]
    export, seg = _pseudo_export(record, keyed, source, str(record.metadata["import"].get("format", "")))
    chans = channels_of(export, seg, channel_map)
    channels = tuple(
        _merged(orig, chans.infos[k], specs[k]) if k in specs else orig
        for k, orig in enumerate(record.channels)
    )
    meta = dict(record.metadata["import"])
    meta["channel_map"] = str(channel_map.path)
    meta["notes"] = [*meta.get("notes", []), *chans.notes]
    meta["warnings"] = [*meta.get("warnings", []), *chans.warnings]
    fields: dict[str, Any] = {}
    if channel_map.geometry:
        g = channel_map.geometry
        fields["geometry"] = PlaneGeometry(bottom_z=g.get("bottom_z_m"), top_z=g.get("top_z_m"))
    return replace(record, channels=channels, metadata={**record.metadata, "import": meta}, **fields)
