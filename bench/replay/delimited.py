"""Reader of plain delimited exports: headerless LabVIEW spreadsheet files and Excel-saved CSV.

Accepts tab, semicolon or comma delimiters (sniffed from the first rows, or Excel's ``sep=;`` first
line), a decimal point or comma (a comma decimal needs a tab or semicolon delimiter; with it,
``1.234,5`` thousands grouping is read as 1234.5), a UTF-8 BOM, quoted cells, and zero, one or two
header rows (names, then optionally units such as ``s;V;V``). A unit at the end of a name
(``bottom-x (V)``, ``a [g]``) is taken as the channel's unit.

The first column is the time axis when its name says so (``time``, ``tempo``, ``t``, ``X_Value``, a
name ending in ``(s)``...) or, without names, when it increases on every row; otherwise every column
is a channel and the rate must come from ``--rate``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment
from bench.replay.table import LineReader, Rows, scan_rows
from bench.replay.text import NAN, Lines, TextFile, canonical_unit, split_quoted
from bench.replay.timeaxis import check_forward, loop_blocks, loop_segments, print_resolution
from bench.units import COLUMN_UNITS, TIME_LABELS

__all__ = ["TIME_NAMES", "one_column", "read_delimited", "sniff_delimiter", "whitespace_columns"]

#: first-column names that mean "time" (case-insensitive; units in brackets are ignored)
TIME_NAMES = frozenset(
    {"time", "t", "tempo", "tiempo", "temps", "zeit", "czas", "x_value", "x", "timestamp", "seconds", "s"}
)
_THOUSANDS = re.compile(r"^[+-]?[1-9]\d{0,2}(\.\d{3})+(,\d*)?([eE][+-]?\d+)?$")
_COMMA_NUMBER = re.compile(r"^\s*[+-]?\d+,\d+(?:[eE][+-]?\d+)?\s*$")
#: time units of a time column, in seconds each
_TIME_SCALES = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "\u00b5s": 1e-6, "\u03bcs": 1e-6, "min": 60.0}
_NAME_UNIT = re.compile(r"^(.*?)\s*[(\[]\s*([^()\[\]]+?)\s*[)\]]\s*$")


def sniff_delimiter(lines: list[str]) -> str | None:
    """The delimiter that splits the sample ``lines`` into the same number (> 1) of cells, else None.

    The last line is not counted when there are 50 or fewer (a file cut short ends in a partial row).

    Examples
    --------
    >>> sniff_delimiter(["1,5;2,5", "3,0;4,0"]), sniff_delimiter(["1\\t2", "3\\t4"]), sniff_delimiter(["x"])
    (';', '\\t', None)
    """
    sample = [line for line in lines[:50] if line.strip()]
    if len(lines) <= 50 and len(sample) > 2:
        sample.pop()  # the file's last line: it may be cut short, and be named by the reader instead
    for delimiter in ("\t", ";", ","):
        counts = {line.count(delimiter) for line in sample}
        if sample and min(counts) > 0 and len(counts) <= 2:
            return delimiter
    return None


def whitespace_columns(lines: Sequence[str]) -> bool:
    """Whether the sample lines are split by runs of spaces into the same number (> 1) of cells.

    Examples
    --------
    >>> whitespace_columns(["  0.0   1.5  -2", "  0.1   1.25  3"]), whitespace_columns(["a b", "c"])
    (True, False)
    """
    sample = [line.split() for line in lines[:50] if line.strip()]
    body = sample[1:] or sample  # the first line may be the names
    if not body or len({len(cells) for cells in body}) != 1 or len(body[0]) < 2:
        return False
    return all(_is_numeric_row(cells, ".") or _is_numeric_row(cells, ",") for cells in body)


def one_column(lines: Sequence[str]) -> bool:
    """Whether the sample ``lines`` hold one number each (under at most one names line).

    Examples
    --------
    >>> one_column(["accel [g]", "1.5", "-2,5"]), one_column(["1.5", "x"])
    (True, False)
    """
    sample = [line.strip() for line in lines[:50] if line.strip()]
    body = sample[1:] if sample and not _is_numeric_row([sample[0]], ".") else sample
    return bool(body) and all(_is_numeric_row([c], ".") or _is_numeric_row([c], ",") for c in body)


def _spaces_to_tabs(tf: TextFile) -> TextFile:
    """The file with each run of spaces and tabs made one tab (line ends and line count kept)."""
    data = re.sub(rb"(?m)^[ \t]+|[ \t]+(?=\r?$)", b"", tf.lines.data)
    data = re.sub(rb"[ \t]+", b"\t", data)
    return replace(
        tf, lines=Lines(data, tf.lines.encoding), notes=[*tf.notes, "cells split by runs of spaces"]
    )


def _number(cell: str, decimal: str) -> float:
    cell = cell.strip()
    if not cell:
        return NAN
    if decimal == ",":
        if "." in cell:
            if not _THOUSANDS.match(cell):
                raise ValueError(cell)
            cell = cell.replace(".", "")
        cell = cell.replace(",", ".")
    return float(cell)


def _is_numeric_row(cells: list[str], decimal: str) -> bool:
    try:
        for c in cells:
            _number(c, decimal)
    except ValueError:
        return False
    return any(c.strip() for c in cells)


def _any_number(cells: list[str], decimal: str) -> bool:
    """Whether a cell of ``cells`` is a number (with the ``decimal`` mark)."""
    return any(c.strip() and _is_numeric_row([c], decimal) for c in cells)


@dataclass(frozen=True)
class _Layout:
    """How a delimited file is laid out: its cells, decimal mark, header rows and first data line."""

    delimiter: str
    decimal: str
    names: list[str] | None
    units: list[str] | None
    start: int  # 0-based index of the first data line
    width: int
    name_line: int  # 1-based line of the names row (0: none)

    def split(self, line: str) -> list[str]:
        """The cells of one ``line`` of the file (without its line end); quoted cells on any line."""
        return split_quoted(line, self.delimiter) if '"' in line else line.split(self.delimiter)


def _layout(tf: TextFile, delimiter: str, offset: int) -> _Layout:
    """Sniff quoting, the decimal mark and up to two header rows (names, units) from the file's head."""
    lines = tf.lines
    head = lines[offset : offset + 200]
    probe = _Layout(delimiter, ".", None, None, 0, 0, 0)
    first = [offset + k for k, line in enumerate(head) if line.strip()][:60]
    comma = delimiter != "," and any(_COMMA_NUMBER.match(c) for i in first for c in probe.split(lines[i]))
    decimal = "," if comma else "."
    header: list[list[str]] = []
    start = first[0] if first else offset + len(head)
    while (
        len(header) < 2
        and lines.has(start)
        and not _is_numeric_row(cells := probe.split(_uncomment(lines[start])), decimal)
        and not (header and _any_number(cells, decimal))  # a units row holds no number: a bad data row
    ):
        header.append([c.strip() for c in cells])
        start += 1
        while lines.has(start) and not lines[start].strip():
            start += 1
    names = header[0] if header else None
    if not lines.has(start):
        raise InputFormatError(f"{tf.path}: line {len(lines)}: no data rows")
    units = header[1] if len(header) > 1 else None
    row = probe.split(lines[start])
    if names and len(names) > 1 and not names[-1] and len(row) == len(names) and not row[-1].strip():
        names, units = names[:-1], units and units[:-1]  # a separator ending every line: no column
    width = len(names) if names is not None else len(row)
    tail = [probe.split(line) for line in lines[start : start + 50] if line.strip()]
    if names is None and width > 1 and all(len(c) == width and not c[-1].strip() for c in tail):
        width -= 1  # headerless rows that all end in a separator: no column there
    return _Layout(delimiter, decimal, names, units, start, width, first[0] + 1 if names else 0)


def _uncomment(line: str) -> str:
    """A header line without the ``#`` that begins it (``# time a b``: numpy.savetxt's names)."""
    return re.sub(r"^\s*#\s*", "", line)


def _comments(
    tf: TextFile, offset: int, body: int, delimiter: str, notes: list[str]
) -> tuple[int, list[str]]:
    """The lines ``offset`` to ``body - 1``, which begin with ``#``, as comments; but the last one names
    the columns when the line after it is a row of numbers of as many cells (numpy.savetxt's header).
    Returns the index of the first line of the table (its names row) and the comments."""
    if body == offset:
        return offset, []
    names = [c.strip() for c in _uncomment(tf.lines[body - 1]).split(delimiter)]
    row = tf.lines[body].split(delimiter) if tf.lines.has(body) else []
    numeric = _is_numeric_row(row, ".") or _is_numeric_row(row, ",")
    if len(names) == len(row) > 1 and numeric and not _is_numeric_row(names, "."):
        body -= 1
    comments = [f"line {i + 1}: {_uncomment(tf.lines[i]).replace(chr(9), ' ')}" for i in range(offset, body)]
    if comments:
        notes.append(f"lines {offset + 1}-{body} begin with '#': comments, kept in the metadata")
    return body, comments


def _slow(tf: TextFile, lay: _Layout, ambiguous: list[tuple[int, str]]) -> LineReader:
    """The line-by-line reading of the block: blank lines skipped, thousands grouping, messages."""

    def inspect(number: int, cells: list[str]) -> list[str]:
        if lay.decimal == "," and len(ambiguous) < 100:
            ambiguous.extend((number, c.strip()) for c in cells if "." in c and "," not in c)
        return cells

    return LineReader(
        tf.path,
        lay.width,
        lay.split,
        lambda cell: _number(cell, lay.decimal),
        lambda col: lay.names[col] if lay.names and col < len(lay.names) else f"#{col}",
        inspect=inspect,
    )


def read_delimited(tf: TextFile, *, delimiter: str | None = None) -> Export:
    """Read the delimited text export ``tf`` (from :func:`~bench.replay.text.read_text`).

    The ``delimiter`` is taken from an Excel ``sep=`` line, or sniffed (tab, ``;``, ``,``, runs of
    spaces), when None. An InputFormatError names the file, the line and the cause: no delimiter
    found, a ragged row, text in a numeric cell, a time column that goes backwards, no data rows.
    """
    lines, notes, offset = tf.lines, list(tf.notes), 0
    if lines and lines[0].lower().startswith("sep=") and len(lines[0].strip()) == 5:
        delimiter = lines[0].strip()[4]
        notes.append(f"Excel 'sep={delimiter}' line")
        offset = 1
    body = offset
    while lines.has(body) and lines[body].lstrip().startswith("#"):  # numpy.savetxt's header, notes
        body += 1
    head = lines[body : body + 200]
    delimiter = delimiter or sniff_delimiter(head)
    if delimiter is None and whitespace_columns(head[2:] or head):
        return read_delimited(_spaces_to_tabs(tf), delimiter="\t")
    if delimiter is None and one_column(head):
        delimiter = "\t"  # one number a line (numpy.savetxt of a vector): one channel, no separator
    if delimiter is None:
        raise InputFormatError(
            f"{tf.path}: line {body + 1}: unknown layout: no tab, ';', ',' or run of spaces splits the "
            "lines into the same number of columns; save it from the software as CSV or LVM"
        )
    offset, comments = _comments(tf, offset, body, delimiter, notes)
    lay = _layout(tf, delimiter, offset)
    ambiguous: list[tuple[int, str]] = []  # (line, cell): '1.234' in a decimal-comma file
    rows = scan_rows(
        lines, lay.start, sep=delimiter, width=lay.width, decimal=lay.decimal, slow=_slow(tf, lay, ambiguous)
    )
    if not rows.values.shape[0]:
        raise InputFormatError(f"{tf.path}: line {len(lines)}: no data rows")
    warnings = []
    if ambiguous:
        line, cell = ambiguous[0]
        warnings.append(
            f"line {line}: {cell!r} read as {_number(cell, lay.decimal)!r}: in this decimal-comma file a "
            f"'.' is taken as a thousands separator ({len(ambiguous)} such cells in the first rows read; "
            "a decimal point would have meant otherwise)"
        )
    first, *more = _segment(tf, lay, rows, notes, warnings)
    segments = (replace(first, warnings=tuple(warnings), comments=tuple(comments)), *more)
    notes.append(f"line ends {tf.newline}")
    return Export(path=tf.path, format="delimited", segments=segments, notes=tuple(notes))


def _segment(tf: TextFile, lay: _Layout, rows: Rows, notes: list[str], warnings: list[str]) -> list[Segment]:
    """The channels (and time column) of the table read: one segment, or one per block of a loop."""
    table, names, units, width = rows.values, lay.names, lay.units or [""] * lay.width, lay.width
    dropped = 0
    if width > 1 and not (names and names[0]) and np.isnan(table[:, 0]).all():
        table, width, dropped = table[:, 1:], width - 1, 1  # LabVIEW's empty X placeholder (X_Columns No)
        names, units = (None if names is None else names[1:]), units[1:]
        notes.append("the first column is empty in every row (LabVIEW's X placeholder): dropped")
    labels = []
    for u, n in zip((_bare(u) for u in units), names or [""] * width, strict=False):
        named = _unit_in_name(n)
        if u and named and canonical_unit(u) != canonical_unit(named):
            warnings.append(f"column {n!r} says {named!r} but the units row says {u!r}: {u!r} is taken")
        labels.append(u or named)
    time_col = _time_column(names, labels, table)
    if names is None:  # "#N" counts channels, the time column excluded, as in the channel map
        names = ["time"] * time_col + [f"#{k}" for k in range(width - time_col)]
    else:  # "bottom-x (V)" is channel "bottom-x" in V
        names = [_NAME_UNIT.sub(r"\1", n) if _unit_in_name(n) else n for n in names]
    seg_notes = [f"delimiter {lay.delimiter!r}, decimal {lay.decimal!r}, data from line {int(rows.lines[0])}"]
    time, resolution, blocks = None, 0.0, None
    if time_col:
        time = table[:, 0]
        why = f"named {names[0]!r}" if lay.names is not None else "it rises on every row"
        seg_notes.append(f"the first column is the time axis ({why})")
        # the first and the last rows: a fixed number of significant digits (%.9g) prints late times
        # coarser (the last lines are read from the end of the bytes: no index of the whole file)
        head = [tf.lines[int(i) - 1] for i in rows.lines[:100]]
        tail = tf.lines.last(100) if rows.lines.size > 100 else []
        resolution = max(
            print_resolution(
                [cells[dropped].strip() for line in part if len(cells := lay.split(line)) > dropped]
            )
            for part in (head, tail)
        )
        blocks = loop_segments(time, resolution, rows.lines, "time column", seg_notes)  # class 4
        for a, b in blocks or [(0, time.size)]:
            check_forward(time[a:b], rows.lines[a:b], tf.path, what=f"{names[0]!r}")
        scale = _TIME_SCALES.get(labels[0].strip().lower(), 1.0) if labels else 1.0
        if scale != 1.0:  # the time in ms, us or min: the rate and start are worked in seconds
            time, resolution = time * scale, resolution * scale
            seg_notes.append(f"the time column is in {labels[0]}: read as {scale:g} s per unit")
    channels = [
        Channel(
            name=names[c] or f"#{c - time_col}",
            values=table[:, c],
            unit_label=labels[c] if c < len(labels) else "",
            index=c - (1 if time_col else 0),
            line=lay.name_line,
        )
        for c in range(1 if time_col else 0, width)
    ]
    if not channels:
        raise InputFormatError(f"{tf.path}: line {int(rows.lines[0])}: only a time column, no channel")
    seg = Segment(
        channels=tuple(channels),
        time=time,
        time_resolution=resolution,
        lines=rows.lines,
        notes=tuple(seg_notes),
    )
    return (
        [seg.rows(a, b, f"segment 1, block {k + 1}") for k, (a, b) in enumerate(blocks)] if blocks else [seg]
    )


def _bare(unit: str) -> str:
    """A units-row cell without the brackets around it (``[ms]`` -> ``ms``, ``[]`` -> no unit)."""
    m = re.fullmatch(r"\s*[\[(]\s*(.*?)\s*[\])]\s*", unit)
    return m[1] if m else unit.strip()


def _unit_in_name(name: str) -> str:
    """``"bottom-x (V)"`` -> ``"V"``: a known unit in brackets at the end of a name, else ""."""
    m = _NAME_UNIT.match(name)
    known = m and (canonical_unit(m[2]) in COLUMN_UNITS or m[2].strip().lower() in _TIME_SCALES)
    return m[2] if m and known else ""


def _time_column(names: list[str] | None, labels: list[str], table: np.ndarray) -> bool:
    """Whether the first column is time: by its name, its unit, or (no names) rising on every row."""
    if table.shape[1] < 2:
        return False
    if names is not None:
        m = _NAME_UNIT.match(names[0])
        base = (m[1] if m else names[0]).strip().lower()
        unit = labels[0].strip().lower()
        return base in TIME_NAMES or canonical_unit(labels[0]) == "s" or unit in (*TIME_LABELS, *_TIME_SCALES)
    col = table[:, 0]
    if col.size < 3 or np.all(np.diff(col) > 0):
        return bool(col.size >= 3)
    blocks = loop_blocks(col)  # or rising in every block of a loop, each restarting at the first value
    return (
        blocks is not None
        and len(blocks) <= col.size // 3
        and all(np.all(np.diff(col[a:b]) > 0) for a, b in blocks)
    )
