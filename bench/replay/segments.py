"""Which segments of an export make the record: choose one, or join the compatible ones that follow.

A record has one rate. Files with several segments (LVM segments and appended sessions, TDMS groups,
channels of different intervals) are imported one time base at a time: by default the first segment
with data, joined with the following segments while they continue it (same channels, units and
interval, time going forward), or the segment that holds the mapped columns, or ``--segment N``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError
from bench.replay.channelmap import ChannelMap
from bench.replay.export import Export, Segment

__all__ = ["choose_segment"]


def _compatible(a: Segment, b: Segment) -> bool:
    """Whether ``b`` continues ``a``: same channels, units and interval, and timing that proves it."""
    same = a.names == b.names and all(
        x.unit_label == y.unit_label and x.delta_x_text == y.delta_x_text and x.delta_x == y.delta_x
        for x, y in zip(a.channels, b.channels, strict=True)
    )
    if not same or (a.time is None) != (b.time is None):
        return False
    return b.continues or _continuous(a, b)


def _continuous(a: Segment, b: Segment) -> bool:
    """``b`` starts one sample after ``a`` ends: by the X columns, else by X0 / start times + n * interval."""
    if a.time is not None and b.time is not None:
        ta, tb = a.time[~np.isnan(a.time)], b.time[~np.isnan(b.time)]
        if ta.size < 2 or not tb.size:
            return False
        step = float(np.median(np.diff(ta)))
        return bool(step > 0 and 0 < tb[0] - ta[-1] <= 1.5 * step)
    ca, cb = a.channels[0], b.channels[0]
    dx = ca.delta_x
    if not dx or dx <= 0:
        return False
    span = a.n_rows * dx
    if ca.start_datetime and cb.start_datetime:  # absolute starts (TDMS wf_start_time)
        gap = (np.datetime64(cb.start_datetime) - np.datetime64(ca.start_datetime)) / np.timedelta64(1, "us")
        return bool(abs(float(gap) * 1e-6 - span) <= dx / 2)
    if ca.x0 is not None and cb.x0 is not None and not (ca.start_datetime or cb.start_datetime):
        return abs(cb.x0 - (ca.x0 + span)) <= dx / 2
    return False


def _join(parts: list[Segment]) -> Segment:
    """The parts end to end, as one segment."""
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    channels = tuple(
        replace(
            ch,
            values=np.concatenate([p.channels[k].values for p in parts]),
            time=_cat([p.channels[k].time for p in parts]),
        )
        for k, ch in enumerate(first.channels)
    )
    return replace(
        first,
        channels=channels,
        time=_cat([p.time for p in parts]),
        lines=_cat([p.lines for p in parts]),
        label=f"{first.label} to {parts[-1].label.split(',')[0]} (joined)",
        comments=tuple(c for p in parts for c in p.comments),
        notes=tuple(n for p in parts for n in p.notes),
        warnings=tuple(w for p in parts for w in p.warnings),
    )


def _cat(arrays: list[NDArray | None]) -> NDArray | None:
    """The arrays end to end; None when a part has none."""
    given = [a for a in arrays if a is not None]
    return np.concatenate(given) if len(given) == len(arrays) else None


def choose_segment(
    export: Export, cmap: ChannelMap | None, segment: int | None
) -> tuple[int, Segment, list[str]]:
    """The segment to import, by the module's rules: ``(index of its first part, the segment, warnings)``.

    Parameters
    ----------
    export : Export
        The export read.
    cmap : ChannelMap or None
        The channel map, whose columns the segment must hold.
    segment : int or None
        1-based segment asked for (``--segment``), or None to choose.

    Raises
    ------
    InputFormatError
        If ``segment`` is out of range, a mapped column is absent, or mapped columns sit in
        segments of different time bases.
    """
    segs = export.segments
    labels = "; ".join(
        f"{k + 1}: {s.label} ({len(s.channels)} ch, {s.n_rows} rows)" for k, s in enumerate(segs)
    )
    if segment is not None:
        if not 1 <= segment <= len(segs):
            raise InputFormatError(
                f"{export.path}: --segment {segment}: the file has {len(segs)} segment(s): {labels}"
            )
        chosen = [f"imported segment {segment} of {len(segs)} ({labels})"] if len(segs) > 1 else []
        return segment - 1, segs[segment - 1], chosen
    if cmap is not None:
        start = _first_mapped(export, cmap)
    else:
        start = next((k for k, s in enumerate(segs) if any(ch.n_finite for ch in s.channels)), 0)
    parts = [segs[start]]
    for seg in segs[start + 1 :]:
        if not _compatible(parts[-1], seg):
            break
        parts.append(seg)
    warnings = []
    if len(parts) < len(segs):
        warnings.append(
            f"the file has {len(segs)} segments; imported {parts[0].label}"
            f"{f' to {parts[-1].label}' if len(parts) > 1 else ''} "
            f"(choose another with bench import --segment N): {labels}"
        )
    return start, _join(parts), warnings


def _first_mapped(export: Export, cmap: ChannelMap) -> int:
    """Index of the first segment holding every mapped column (else the first segment's error)."""
    errors: list[InputFormatError] = []
    for k, seg in enumerate(export.segments):
        try:
            cmap.resolve(seg.names, source=export.path, aliases=seg.aliases)
        except InputFormatError as err:
            errors.append(err)
            continue
        return k
    _mixed_rates(export, cmap)
    if len(export.segments) > 1:  # the error names the columns of every segment, not the first one's
        segs = export.segments
        names, aliases = [n for s in segs for n in s.names], [a for s in segs for a in s.aliases]
        cmap.resolve(names, source=export.path, aliases=aliases)
    raise errors[0]


def _mixed_rates(export: Export, cmap: ChannelMap) -> None:
    """Raise when the mapped columns exist, but in different segments (rates / time bases)."""
    where: dict[str, str] = {}
    for spec in cmap.channels:
        for seg in export.segments:
            if spec.column in seg.names or spec.column in seg.aliases:
                where[spec.column] = seg.label
                break
    if len(where) == len(cmap.channels) and len(set(where.values())) > 1:
        listed = ", ".join(f"{c!r} in {s}" for c, s in where.items())
        raise InputFormatError(
            f"{cmap.path}: line {cmap.channels[0].line}: the mapped channels have different rates or time "
            f"bases in {export.path} ({listed}); one orbit needs one rate: map one segment, or use --segment"
        )
