"""Reader of NI waveform CSV exports with ``Timestamp``/``Interval``/``Channel name``/``Unit`` rows.

The layout (LabVIEW NXG / DAQExpress style) gives every channel two columns, its relative time and
its value, under four header rows that repeat ``tag,value`` per channel::

    Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM
    Interval,0.0001,Interval,0.0001
    Channel name,"Frame",Channel name,"Button"
    Unit,"V",Unit,"V"
    0,0.13845624891109765,0,0.025044171372428536

Names may be quoted; values are full-precision doubles; channels may end early (empty pairs) and
may differ in interval, in which case they form separate segments (one per time base).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment, split_by_time_base
from bench.replay.table import LineReader, scan_rows
from bench.replay.text import NAN, TextFile, cell_number, parse_stamp, sniff_decimal, split_quoted
from bench.replay.timeaxis import check_forward, print_resolution

__all__ = ["HEADER_TAGS", "read_nicsv"]

#: the four header rows, in order
HEADER_TAGS = ("Timestamp", "Interval", "Channel name", "Unit")


def read_nicsv(tf: TextFile) -> Export:
    """Read an NI waveform CSV (time and value column per channel) into an :class:`Export`.

    Parameters
    ----------
    tf : TextFile
        The decoded file, from :func:`~bench.replay.text.read_text`; ``,`` or ``;`` separated.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        Naming file, line and cause: header rows missing or out of order, ragged rows, text in a
        numeric cell, a channel's time going backwards.
    """
    path, lines = tf.path, tf.lines
    delimiter = ";" if lines and lines[0].count(";") > lines[0].count(",") else ","
    header = _header(tf, delimiter)
    n_ch = len(header[0]) // 2
    # a decimal comma only beside a ';' delimiter (a German or Brazilian PC), read off the first rows
    sample = [c for line in lines[len(HEADER_TAGS) : len(HEADER_TAGS) + 50] for c in line.split(delimiter)]
    decimal = sniff_decimal([c.strip() for c in sample + header[1][1::2]]) if delimiter == ";" else "."
    slow = LineReader(
        path,
        2 * n_ch,
        lambda line: split_quoted(line, delimiter),
        lambda cell: cell_number(cell, decimal),
        lambda col: header[2][2 * (col // 2) + 1],
        expected=f" (time and value for {n_ch} channels)",
    )
    rows = scan_rows(lines, len(HEADER_TAGS), sep=delimiter, width=2 * n_ch, decimal=decimal, slow=slow)
    if not rows.values.shape[0]:
        raise InputFormatError(f"{path}: line {len(lines)}: no data rows under the header")
    time_texts = [
        c for i in rows.lines[:50] for c in split_quoted(lines[int(i) - 1], delimiter)[::2] if c.strip()
    ]
    channels = [
        _channel(tf, header, k, rows.values[:, 2 * k], rows.values[:, 2 * k + 1], rows.lines, decimal)
        for k in range(n_ch)
    ]
    seg = Segment(channels=tuple(channels), lines=rows.lines, time_resolution=print_resolution(time_texts))
    notes = (
        *tf.notes,
        f"line ends {tf.newline}, delimiter {delimiter!r}, decimal {decimal!r}",
        f"{n_ch} channels, a time column each",
    )
    return Export(path=path, format="nicsv", segments=tuple(split_by_time_base(seg)), notes=notes)


def _header(tf: TextFile, delimiter: str) -> list[list[str]]:
    """The four header rows, each ``tag, value`` per channel, checked."""
    header: list[list[str]] = []
    for k, tag in enumerate(HEADER_TAGS):
        cells = split_quoted(tf.lines[k], delimiter, f"{tf.path}: line {k + 1}") if tf.lines.has(k) else []
        while cells and not cells[-1].strip():
            cells.pop()
        if not cells or cells[0].strip() != tag or len(cells) % 2:
            raise InputFormatError(
                f"{tf.path}: line {k + 1}: expected the header row '{tag},<value>,...' (one pair per channel)"
            )
        header.append(cells)
    if any(len(h) != len(header[0]) for h in header):
        raise InputFormatError(f"{tf.path}: line 1: the four header rows name different numbers of channels")
    return header


def _channel(
    tf: TextFile,
    header: list[list[str]],
    k: int,
    time: NDArray,
    values: NDArray,
    lines: NDArray,
    decimal: str,
) -> Channel:
    """Channel ``k``: its samples up to its last row with a value (the rest NaN) and its header pairs."""
    live = np.flatnonzero(~(np.isnan(time) & np.isnan(values)))
    n = int(live[-1]) + 1 if live.size else 0
    stamp_text, interval, name, unit = (row[2 * k + 1].strip() for row in header)
    check_forward(time[:n], lines, tf.path, what=f"time of {name!r}")
    try:
        dx: float | None = cell_number(interval, decimal)
    except ValueError:
        dx = None
    start, unset = parse_stamp(stamp_text)
    return Channel(
        name=name,
        values=np.concatenate([values[:n], np.full(len(values) - n, NAN)]),
        unit_label=unit,
        time=time,
        x0=float(time[0]) if n else None,
        delta_x=dx,
        delta_x_text=interval,
        start_datetime="" if unset else start,
        index=k,
        line=3,
        header={"Timestamp": stamp_text, "Interval": interval, "samples_in_file": str(n)},
    )
