"""Readers of LabVIEW SignalExpress exports that are not plain LVM files (jrbrodie77/AccelAnalysis).

* the CSV export: an LVM segment header block without the ``LabVIEW Measurement`` file header,
  comma separated, two-digit years, then ``X_Value,<names>`` and the rows (read by :mod:`bench.replay.lvm`);
* the text export: ``channel names:`` / ``start times:`` / ``dt:`` / ``data:`` blocks, one line per
  item (tab separated when there are several channels), then one row of values per line.
"""

from __future__ import annotations

from dataclasses import replace

from numpy.typing import NDArray

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment, split_by_time_base
from bench.replay.lvm import read_lvm
from bench.replay.table import LineReader, scan_rows
from bench.replay.text import NAN, TextFile, cell_number, parse_stamp, sniff_decimal

__all__ = ["TEXT_BLOCKS", "read_signalexpress_csv", "read_signalexpress_text"]

#: the block titles of the text export, in order
TEXT_BLOCKS = ("channel names:", "start times:", "dt:", "data:")
#: the quantity in a SignalExpress channel name -> its unit
_UNITS = {"voltage": "Volts", "acceleration": "Acceleration (g)"}


def read_signalexpress_csv(tf: TextFile) -> Export:
    """Read a SignalExpress CSV export (an LVM segment without the file header).

    Parameters
    ----------
    tf : TextFile
        The decoded file, from :func:`~bench.replay.text.read_text`.

    Returns
    -------
    Export
        As :func:`~bench.replay.lvm.read_lvm` reads it, with a note on the missing file header.
    """
    export = read_lvm(tf, fmt="signalexpress-csv")
    note = "SignalExpress header block without the 'LabVIEW Measurement' file header"
    return replace(export, notes=(*export.notes, note))


def read_signalexpress_text(tf: TextFile) -> Export:
    """Read a SignalExpress text export (``channel names:`` ... ``data:`` then one row per line).

    Parameters
    ----------
    tf : TextFile
        The decoded file, from :func:`~bench.replay.text.read_text`; tab separated.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        Naming file, line and cause: a block title missing or out of order, a ``dt`` that is not a
        positive number, a row with the wrong number of cells, text in a numeric cell.
    """
    path, lines = tf.path, tf.lines
    values, i = _blocks(tf)
    names = [n for n in values["channel names:"] if n] or ["#0"]
    decimal = sniff_decimal([c for line in lines[i : i + 200] for c in line.split("\t") if c.strip()])
    slow = LineReader(
        path,
        len(names),
        lambda line: line.split("\t"),
        lambda cell: cell_number(cell, decimal),
        lambda col: names[col],
        expected=" (one per channel)",
    )
    rows = scan_rows(lines, i, sep="\t", width=len(names), decimal=decimal, slow=slow)
    if not rows.values.shape[0]:
        raise InputFormatError(f"{path}: line {i}: 'data:' is followed by no values")
    channels = [_channel(tf, values, k, name, rows.values[:, k], decimal) for k, name in enumerate(names)]
    seg_notes = [f"values from line {i + 1}, decimal {decimal!r}"]
    if any(ch.unit_label for ch in channels):
        seg_notes.append(
            "unit taken from the quantity in the channel name "
            "(SignalExpress: Acceleration in g, Voltage in V)"
        )
    seg = Segment(channels=tuple(channels), lines=rows.lines, notes=tuple(seg_notes))
    notes = (
        *tf.notes,
        f"line ends {tf.newline}",
        "SignalExpress text export (channel names:/start times:/dt:/data:)",
    )
    segments = tuple(split_by_time_base(seg))  # steps of different dt: one segment each
    return Export(path=path, format="signalexpress-text", segments=segments, notes=notes)


def _blocks(tf: TextFile) -> tuple[dict[str, list[str]], int]:
    """The value line of each block title (tab-separated cells) and the index of the first data line."""
    lines, values, i = tf.lines, {}, 0
    for title in TEXT_BLOCKS:
        while lines.has(i) and not lines[i].strip():
            i += 1
        if not lines.has(i) or lines[i].strip().lower() != title:
            found = lines[i].strip() if lines.has(i) else "end of file"
            raise InputFormatError(
                f"{tf.path}: line {min(i + 1, len(lines))}: expected {title!r}, found {found!r}"
            )
        i += 1
        if title != "data:":
            if not lines.has(i):
                raise InputFormatError(f"{tf.path}: line {i}: {title!r} has no value line")
            values[title] = [c.strip() for c in lines[i].split("\t")]
            i += 1
    return values, i


def _channel(
    tf: TextFile, blocks: dict[str, list[str]], k: int, name: str, samples: NDArray, decimal: str
) -> Channel:
    """Channel ``k`` with its ``dt`` (checked) and start time (the first channel's when it has none)."""
    dts, starts = blocks["dt:"], blocks["start times:"]
    dt_text = dts[k] if k < len(dts) else dts[0]
    start_text = starts[k] if k < len(starts) else starts[0]
    try:
        dt = cell_number(dt_text, decimal)
    except ValueError:
        dt = NAN
    if not dt > 0:
        raise InputFormatError(f"{tf.path}: line 6: dt {dt_text!r} is not a positive number of seconds")
    start, unset = parse_stamp(start_text)
    parts = {p.strip().lower() for p in name.split(" - ")}  # <step> - <quantity> - <channel>
    return Channel(
        name=name,
        values=samples,
        unit_label=next((unit for quantity, unit in _UNITS.items() if quantity in parts), ""),
        delta_x=dt,
        delta_x_text=dt_text,
        start_datetime="" if unset else start,
        index=k,
        line=2,
        header={"channel name": name, "start time": start_text, "dt": dt_text},
    )
