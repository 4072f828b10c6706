"""What a reader makes of a lab export, before it becomes a record: channels, segments, the file.

Every reader (LVM, SignalExpress, NI CSV, delimited text, TDMS) returns an :class:`Export`: the
file's header fields as written, and one or more :class:`Segment` s, each a table of channels that
share one time base. Samples are kept as read (float64 of the text, unscaled); time stamps, units and
header fields as written, so that :mod:`bench.replay.importer` can state where each value came from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = ["Channel", "Export", "Segment", "split_by_time_base"]


@dataclass(frozen=True)
class Channel:
    """One column of samples as read from the file."""

    #: name as written in the file (a column header, a TDMS channel name, ``"#2"`` when unnamed)
    name: str
    #: samples as read, unscaled (``float()`` of the text), shape (n,); NaN for empty cells
    values: NDArray
    #: unit label as written ("Acceleration (g)", "Volts", ...), "" when the file gives none
    unit_label: str = ""
    #: this channel's own time column [s], shape (n,), when the file has one per channel
    time: NDArray | None = None
    #: X0: time of the first sample [s], when stated as a number
    x0: float | None = None
    #: Delta_X / dt / Interval / wf_increment: the stated sample interval [s]
    delta_x: float | None = None
    #: the interval as written (its printed digits bound its precision)
    delta_x_text: str = ""
    #: wall-clock start of this channel (ISO 8601, local time as written), "" if unknown or unset
    start_datetime: str = ""
    #: position among the file's channels (0-based, X columns and comments not counted)
    index: int = 0
    #: line of the file where this channel is named (0 for binary files)
    line: int = 0
    #: raw integer ADC codes (DAQmx raw TDMS), shape (n,), else None
    codes: NDArray | None = None
    #: volts per code [V] for :attr:`codes`
    code_scale: float | None = None
    #: volts at code 0 [V]
    code_offset: float = 0.0
    #: the file's per-channel header fields, as written
    header: Mapping[str, str] = field(default_factory=dict)
    #: the TDMS group holding the channel ("" for text files); ``group/channel`` names it in a map
    group: str = ""

    @property
    def n_finite(self) -> int:
        """Number of samples that are not NaN."""
        return int(np.count_nonzero(~np.isnan(self.values)))


@dataclass(frozen=True)
class Segment:
    """A table of channels sharing one time base (an LVM segment, a TDMS group, a rate group)."""

    #: the channels, in file order
    channels: tuple[Channel, ...]
    #: shared time column [s], shape (n,), when the file has one (LVM ``X_Columns One``, first column)
    time: NDArray | None = None
    #: print resolution of the time column [s]: half a unit in its last printed digit (0: exact)
    time_resolution: float = 0.0
    #: file line of each row, shape (n,), for messages (None for binary files)
    lines: NDArray | None = None
    #: a short name: "segment 2", "group 'Layer Data'", "segment 1, Delta_X 0.001"
    label: str = "segment 1"
    #: segment header fields that apply to all channels (Notes, Test_Name, ...), as written
    header: Mapping[str, str] = field(default_factory=dict)
    #: the file header in force for this segment (LVM: repeated by a later session), as written
    file_header: Mapping[str, str] = field(default_factory=dict)
    #: comment cells, ``"line N: text"``
    comments: tuple[str, ...] = ()
    #: observations for the record's metadata
    notes: tuple[str, ...] = ()
    #: problems the user should know about (kept in the record)
    warnings: tuple[str, ...] = ()
    #: rows appended under the previous segment's header (LVM one-header-only): continuity is given
    continues: bool = False

    @property
    def aliases(self) -> tuple[str, ...]:
        """Channel names qualified by their TDMS group (``group/channel``), else the names."""
        return tuple(f"{ch.group}/{ch.name}" if ch.group else ch.name for ch in self.channels)

    @property
    def n_rows(self) -> int:
        """Number of rows (samples per channel)."""
        return 0 if not self.channels else int(self.channels[0].values.shape[0])

    @property
    def names(self) -> tuple[str, ...]:
        """Channel names in order."""
        return tuple(ch.name for ch in self.channels)

    def rows(self, a: int, b: int, label: str) -> Segment:
        """Rows ``a`` to ``b - 1`` of the segment (every channel, time and line column), as ``label``."""
        return replace(
            self,
            channels=tuple(
                replace(ch, values=ch.values[a:b], time=None if ch.time is None else ch.time[a:b])
                for ch in self.channels
            ),
            time=None if self.time is None else self.time[a:b],
            lines=None if self.lines is None else self.lines[a:b],
            label=label,
        )

    @property
    def first_line(self) -> int:
        """File line of the first row (0 if unknown)."""
        return 0 if self.lines is None or not len(self.lines) else int(self.lines[0])


@dataclass(frozen=True)
class Export:
    """A lab export as read: its format, header fields and segments."""

    #: the file read (never written)
    path: Path
    #: format name (see :data:`bench.replay.detect.FORMATS`)
    format: str
    #: segments in file order
    segments: tuple[Segment, ...]
    #: file-level header fields as written (first file header for LVM)
    header: Mapping[str, str] = field(default_factory=dict)
    #: observations about the whole file (encoding, line ends, layout variants)
    notes: tuple[str, ...] = ()
    #: problems about the whole file
    warnings: tuple[str, ...] = ()

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Names of all channels of all segments (a name may repeat across segments)."""
        return tuple(name for seg in self.segments for name in seg.names)


def _time_key(ch: Channel) -> tuple[object, ...]:
    """Channels with equal keys share a time base: the same interval, and X columns that agree where both
    have values (a shorter channel of an ``X_Columns Multi`` file ends in empty cells, not a new base)."""
    time: object = None
    if ch.time is not None:
        t = ch.time[np.isfinite(ch.time)]
        if t.size:
            step = float(np.median(np.diff(t))) if t.size > 1 else 0.0
            # the start in whole samples: X columns a fraction of a sample apart are one scan, the
            # multiplexer's skew (the channels' X0 become their delays, importer._x0_delays)
            start = round(float(t[0]) / step) if step > 0 else float(f"{t[0]:.12g}")
            time = (start, float(f"{step:.9g}"))
    return (ch.delta_x_text or ch.delta_x, time, ch.values.shape[0])


def split_by_time_base(segment: Segment) -> list[Segment]:
    """Split a segment whose channels differ in interval or time column into one segment per time base.

    Channels without any sample follow the first group (their interval means nothing). The parts
    keep the segment's fields; their labels add the interval.
    """
    keys = list(dict.fromkeys(_time_key(ch) for ch in segment.channels if ch.n_finite))
    if len(keys) <= 1:
        return [segment]
    parts = []
    for i, key in enumerate(keys):
        members = [ch for ch in segment.channels if (_time_key(ch) == key) or (i == 0 and not ch.n_finite)]
        interval = members[0].delta_x_text or (f"{members[0].delta_x:g} s" if members[0].delta_x else "")
        names = ", ".join(ch.name for ch in members)
        label = f"{segment.label}, {'interval ' + interval if interval else f'time base {i + 1}'} ({names})"
        parts.append(_trimmed(replace(segment, channels=tuple(members), label=label)))
    return parts


def _trimmed(seg: Segment) -> Segment:
    """The segment without the rows after its last value or time (the empty cells under a shorter
    channel of an ``X_Columns Multi`` table, which belong to the other time base)."""
    ends = [
        int(k[-1]) + 1
        for ch in seg.channels
        for column in (ch.values, ch.time)
        if column is not None and (k := np.flatnonzero(np.isfinite(column))).size
    ]
    n = max(ends, default=seg.n_rows)
    return seg if n >= seg.n_rows else seg.rows(0, n, seg.label)
