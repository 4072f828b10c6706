"""Reader of LabVIEW Measurement Files (``.lvm``), tolerant of what LabVIEW and SignalExpress write.

After NI's "Specification for the LabVIEW Measurement File (.lvm)" (ni.com/tutorial/4139): a file
header, then segments, each a segment header and a table under the column line
``X_Value<sep>name...<sep>Comment``. Also read: stripped headers, any separator, a decimal comma (in
data, header numbers and times) or no ``Decimal_Separator``, ``X_Columns`` No/One/Multi, ``Notes``,
several segments and sessions, one-header-only appends, ``Samples`` that disagrees with the rows,
the Comment column, ``***Start_Special***`` blocks, empty cells (NaN) and a time-string ``X0``
(SignalExpress). Each variant in full: ``docs/replay.md``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import takewhile
from pathlib import Path

import numpy as np

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment, split_by_time_base
from bench.replay.table import LineReader, Rows, scan_rows
from bench.replay.text import Lines, TextFile, cell_number, parse_stamp, sniff_decimal
from bench.replay.timeaxis import check_forward, loop_segments, print_resolution

__all__ = ["SEGMENT_TAGS", "read_lvm"]

MAGIC = "LabVIEW Measurement"
END = "***End_of_Header***"
SPECIAL = "***Start_Special***"
#: tags that may open a segment header
SEGMENT_TAGS = frozenset(
    {"Notes", "Test_Name", "Test_Numbers", "Test_Series", "UUT_M/N", "UUT_Name", "UUT_S/N", "Channels"}
    | {"Samples", "Date", "Time", "Y_Unit_Label", "X_Dimension", "X0", "Delta_X", "X_Unit_Label"}
    | {"Y_Dimension"}
)
#: first cells of the lines that end a block of rows (as a blank line does)
_STOPS = SEGMENT_TAGS | {MAGIC, END, SPECIAL, "X_Value"}
_SEPARATORS = {"Tab": "\t", "Comma": ",", "Semicolon": ";", "Space": " "}
_UNESCAPES = {"\\\\": "\\", "\\09": "\t", "\\2C": ",", "\\0D": "\r", "\\0A": "\n"}


@dataclass
class _State:
    """Mutable state while reading one file."""

    path: Path
    lines: Lines
    sep: str
    decimal: str | None = None
    file_header: dict[str, str] = field(default_factory=dict)
    first_header: dict[str, str] = field(default_factory=dict)
    segments: list[Segment] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    layout: _Layout | None = None


@dataclass(frozen=True)
class _Layout:
    """The column line of a segment: which cells are X values, channels and the comment."""

    rows: dict[str, list[str]]
    names: list[str]
    chan_cols: list[int]
    x_cols: list[int]
    comment_col: int | None
    column_line: int
    #: cells per row without the comment: the X and channel columns are ``range(width)``
    width: int


def _blank(line: str, sep: str) -> bool:
    return not line.replace(sep, "").strip()


def _is_stop(line: str, sep: str) -> bool:
    """A line that ends a block of rows: blank, a header tag, a column line, a special block."""
    return _blank(line, sep) or line.split(sep, 1)[0] in _STOPS


def _sniff_separator(lines: Sequence[str]) -> str:
    first = lines[0] if lines else ""
    if first.startswith(MAGIC) and len(first) > len(MAGIC):
        return first[len(MAGIC)]  # the magic line ends with the separator
    for line in lines[:30]:
        head = line.split("\t", 1)[0].split(",", 1)[0]
        if head == "Separator":
            value = line[len("Separator") + 1 :].strip("\t,; ")
            return _SEPARATORS.get(value, value[:1] or "\t")
    return "," if "," in first and "\t" not in first else "\t"


def _tags(st: _State, i: int, what: str) -> tuple[dict[str, list[str]], int]:
    """The tag rows (tag -> cells) from line index ``i`` to the next end tag, and the index after it."""
    lines, start = st.lines, i
    rows: dict[str, list[str]] = {}
    while lines.has(i) and (cells := lines[i].split(st.sep))[0] != END:
        if cells[0]:
            rows[cells[0]] = cells
        i += 1
    if not lines.has(i):
        raise InputFormatError(f"{st.path}: line {start + 1}: {what} has no {END} line")
    return rows, i + 1


def _file_header(st: _State, i: int) -> int:
    """Read a file header starting at line index ``i``; return the index after its end tag."""
    rows, end = _tags(st, i, "file header")
    header = {t: st.sep.join(cells[1:]).rstrip(st.sep).strip() for t, cells in rows.items() if t != MAGIC}
    if (
        "Decimal_Separator" in header
        and not header["Decimal_Separator"]
        and len(rows["Decimal_Separator"]) > 2
    ):
        header["Decimal_Separator"] = st.sep  # "Decimal_Separator,," in a comma file: the value is the comma
    if header.get("Separator") and _SEPARATORS.get(header["Separator"], header["Separator"]) != st.sep:
        raise InputFormatError(
            f"{st.path}: line {i + 1}: Separator {header['Separator']!r} but the lines are split by "
            f"{st.sep!r}"
        )
    if not st.first_header:
        st.first_header = header
    else:
        st.notes.append(f"file header repeated at line {i + 1} (a later session appended)")
    st.file_header = header
    declared = header.get("Decimal_Separator")
    st.decimal = declared if declared in (".", ",") else None
    return end


def _segment(st: _State, i: int) -> int:
    """Read a segment (header, column line, rows) from line index ``i``; return the next index."""
    lines = st.lines
    rows: dict[str, list[str]] = {}
    if lines[i].split(st.sep)[0] != "X_Value":
        rows, i = _tags(st, i, "segment header")
        while lines.has(i) and _blank(lines[i], st.sep):
            i += 1
    if not lines.has(i) or lines[i].split(st.sep)[0] != "X_Value":
        where = i + 1 if lines.has(i) else len(lines)
        raise InputFormatError(f"{st.path}: line {where}: expected the column line 'X_Value...' here")
    names = lines[i].split(st.sep)
    while names[-1] == "":  # names[0] is X_Value
        names.pop()
    comment_col = len(names) - 1 if names[-1] == "Comment" else None
    cols = [c for c in range(len(names)) if c != comment_col]
    # X_Columns One or No: only the first column is an X column (a channel may be named X_Value);
    # else (Multi, or not stated) an X_Value column before a channel's column
    single = st.file_header.get("X_Columns", "").strip().lower() in ("one", "no")
    x_cols = [
        c
        for c in cols
        if names[c] == "X_Value" and (c == 0 or (not single and c + 1 in cols and names[c + 1] != "X_Value"))
    ]
    chan_cols = [c for c in cols if c not in x_cols]
    if not chan_cols:
        raise InputFormatError(f"{st.path}: line {i + 1}: the column line names no channel")
    st.layout = _Layout(rows, names, chan_cols, x_cols, comment_col, i + 1, len(cols))
    return _rows(st, i + 1, st.layout, appended=False)


def _block_end(st: _State, i: int) -> int | None:
    """Index of the first line from ``i`` on that ends the rows (:func:`_is_stop`), found in the bytes;
    None for the end of the file, or when lone CRs make line counting by LF unsafe."""
    lines = st.lines
    if lines.has_cr and lines.ends[2]:
        return None
    sep = re.escape(st.sep.encode())
    tags = b"|".join(re.escape(t.encode()) for t in sorted(_STOPS))
    pattern = re.compile(rb"^(?:[" + sep + rb" ]*\r?$|(?:" + tags + rb")(?:" + sep + rb"|\r?$))", re.M)
    a = lines.offset(i)
    m = pattern.search(lines.data, a)
    return None if m is None else i + lines.data.count(b"\n", a, m.start())


def _rows(st: _State, i: int, layout: _Layout, *, appended: bool) -> int:
    """Read the data rows of a segment from line index ``i`` into segments; return the index after them."""
    width = layout.width
    # the first rows, as text: the decimal separator and the X print resolution are read from them
    head = takewhile(lambda line: not _is_stop(line, st.sep), st.lines[i : i + 200])
    sample_rows = [line.split(st.sep)[:width] for line in head]
    if not sample_rows:
        raise InputFormatError(f"{st.path}: line {layout.column_line}: column line with no data rows")
    notes: list[str] = []
    sample = [c for row in sample_rows for c in row if c]
    decimal = "." if st.sep == "," else sniff_decimal(sample, st.decimal)
    if st.decimal is not None and decimal != st.decimal:
        notes.append(
            f"Decimal_Separator says {st.decimal!r} but the data use {decimal!r}; read as {decimal!r}"
        )
    elif st.decimal is None:
        notes.append(f"no Decimal_Separator line; data decimal sniffed as {decimal!r}")
    comments: list[str] = []
    slow = _slow(st, layout, decimal, comments)
    rows = scan_rows(st.lines, i, sep=st.sep, width=width, decimal=decimal, slow=slow, stop=_block_end(st, i))
    if appended:
        notes.append(
            f"rows at lines {i + 1}-{rows.stop} follow a blank line without a header: appended with the "
            f"layout of the column line at line {layout.column_line}"
        )
    if layout.x_cols and rows.values.size and np.isnan(rows.values[:, layout.x_cols]).all():
        notes.append(
            "the X_Value column is empty in every row (LabVIEW's placeholder, X_Columns No): dropped"
        )
    resolution = print_resolution([row[c] for row in sample_rows[:50] for c in layout.x_cols if row[c]])
    blocks = _blocks(rows, layout, resolution, notes)
    label = len(st.segments) + 1
    for k, (a, b) in enumerate(blocks):
        channels, time = _channels(st, layout, rows.values[a:b], rows.lines[a:b])
        if not appended and k == 0:
            notes += _header_notes(layout, channels, b - a)
        seg = Segment(
            channels=channels,
            time=time,
            time_resolution=resolution,
            lines=rows.lines[a:b],
            label=f"segment {label}" + (f", block {k + 1}" if len(blocks) > 1 else ""),
            header={t: st.sep.join(v[1:]).rstrip(st.sep) for t, v in layout.rows.items()},
            file_header=dict(st.file_header),
            comments=tuple(comments) if k == 0 else (),
            notes=tuple(notes),
            continues=appended and k == 0,
        )
        st.segments.extend(split_by_time_base(seg))
    return rows.stop


def _slow(st: _State, layout: _Layout, decimal: str, comments: list[str]) -> LineReader:
    """The line-by-line reading of a segment's rows: the block's end, comments, ragged rows, text."""
    width = layout.width

    def inspect(number: int, cells: list[str]) -> list[str]:
        if layout.comment_col is None or len(cells) <= width:
            return cells
        if text := cells[width]:
            for key, value in _UNESCAPES.items():
                text = text.replace(key, value)
            comments.append(f"line {number}: {text}")
        return cells[:width] + cells[width + 1 :]

    comment = " + Comment" if layout.comment_col is not None else ""
    return LineReader(
        st.path,
        width,
        lambda line: line.split(st.sep),
        lambda cell: cell_number(cell, decimal),
        lambda col: layout.names[col] if col < len(layout.names) else f"#{col}",
        expected=f"{comment} (the column line, line {layout.column_line})",
        stop=lambda line: _is_stop(line, st.sep),
        inspect=inspect,
    )


def _blocks(rows: Rows, layout: _Layout, resolution: float, notes: list[str]) -> list[tuple[int, int]]:
    """Row ranges of the segments of a table: one per block when the (single) X column falls back to
    its first value (:func:`~bench.replay.timeaxis.loop_segments`), else one."""
    n = rows.values.shape[0]
    if len(layout.x_cols) != 1 or n < 2:
        return [(0, n)]
    x = rows.values[:, layout.x_cols[0]]
    return loop_segments(x, resolution, rows.lines, "X column", notes) or [(0, n)]


def _header_number(text: str) -> float | None:
    """A header number (decimal point or comma); None for text or an empty cell."""
    try:
        value = cell_number(text, ",")
    except ValueError:
        return None
    return None if np.isnan(value) else value


def _channels(
    st: _State, layout: _Layout, values: np.ndarray, lines: np.ndarray
) -> tuple[tuple[Channel, ...], np.ndarray | None]:
    """The channels of a block of rows, with their header cells, and the shared X column if any."""
    names, x_cols = layout.names, layout.x_cols
    multi = len(x_cols) > 1
    shared_time = None
    if not multi and x_cols and np.any(~np.isnan(values[:, x_cols[0]])):
        shared_time = values[:, x_cols[0]]
        check_forward(shared_time, lines, st.path, what="X_Value")
    channels = []
    for k, c in enumerate(layout.chan_cols):
        time = None
        before = [x for x in x_cols if x < c]
        if multi and before and np.any(~np.isnan(values[:, before[-1]])):
            time = values[:, before[-1]].copy()
            check_forward(time, lines, st.path, what=f"X_Value of {names[c]!r}")
        header = {
            t: v
            for t, cells in layout.rows.items()
            if t not in ("Notes", "Channels") and c < len(cells) and (v := cells[c].strip())
        }
        x0 = _header_number(header.get("X0", ""))
        start, unset = parse_stamp(header.get("Date", ""), header.get("Time", ""))
        if x0 is None and "X0" in header:  # SignalExpress: X0 is an absolute time string
            start, unset = parse_stamp(header["X0"])[0] or start, False
        dx_text = header.get("Delta_X", "")
        channels.append(
            Channel(
                name=names[c],
                values=values[:, c].copy(),
                unit_label=header.get("Y_Unit_Label", ""),
                time=time,
                x0=x0,
                delta_x=_header_number(dx_text),
                delta_x_text=dx_text,
                start_datetime="" if unset else start,
                index=k,
                line=layout.column_line,
                header=header,
            )
        )
    return tuple(channels), shared_time


def _header_notes(layout: _Layout, channels: tuple[Channel, ...], n_rows: int) -> list[str]:
    """Notes on a segment header that disagrees with the table, or is missing."""
    notes = []
    declared = layout.rows.get("Channels")
    if declared and declared[1:2] and declared[1].strip().isdigit() and int(declared[1]) != len(channels):
        notes.append(f"Channels says {declared[1]} but the column line names {len(channels)}")
    samples = {ch.header.get("Samples", "") for ch in channels if ch.n_finite}
    if bad := next((s for s in samples if s.isdigit() and int(s) != n_rows), None):
        notes.append(f"Samples says {bad} but the segment holds {n_rows} rows; the rows are taken")
    if any(ch.x0 is None and "X0" in ch.header for ch in channels):
        notes.append("X0 is an absolute time string (SignalExpress), used as the start time")
    if not layout.rows:
        notes.append(
            f"no segment header before the column line (line {layout.column_line}): headers stripped"
        )
    return notes


def read_lvm(tf: TextFile, *, fmt: str = "lvm") -> Export:
    """Read an LVM file (full, header-stripped, or a SignalExpress header block) into an :class:`Export`.

    Parameters
    ----------
    tf : TextFile
        The decoded file, from :func:`~bench.replay.text.read_text`.
    fmt : str, optional
        Format name stored in :attr:`Export.format` (``"lvm"``, ``"lvm-noheader"``,
        ``"signalexpress-csv"``); the parsing is the same for all.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        Naming the file, the line and the cause: a header without its end tag, a missing column
        line, ragged rows, text in numeric cells, a time axis that goes backwards, no data rows.
    """
    lines = tf.lines
    st = _State(tf.path, lines, _sniff_separator(lines))
    i, n = 0, len(lines)
    while i < n:
        line = lines[i]
        if _blank(line, st.sep):
            i += 1
            continue
        head = line.split(st.sep)[0]
        if head == MAGIC:
            i = _file_header(st, i)
        elif head == SPECIAL:
            end = next((j for j in range(i, n) if lines[j].startswith("***End_Special***")), None)
            if end is None:
                raise InputFormatError(f"{st.path}: line {i + 1}: {SPECIAL} without its end")
            st.notes.append(f"special block at lines {i + 1}-{end + 1} skipped")
            i = end + 1
        elif head in SEGMENT_TAGS or head == "X_Value":
            i = _segment(st, i)
        elif head == END:
            raise InputFormatError(f"{st.path}: line {i + 1}: {END} without a header before it")
        else:
            try:
                cell_number(head or line.split(st.sep)[1], ",")
            except (ValueError, IndexError):
                raise InputFormatError(
                    f"{st.path}: line {i + 1}: unexpected {head!r}: not an LVM tag, column line or data row"
                ) from None
            if st.layout is None:  # bare rows after a blank line: a one-header-only append
                raise InputFormatError(f"{st.path}: line {i + 1}: data row before any column line")
            i = _rows(st, i, st.layout, appended=True)
    if not st.segments:
        raise InputFormatError(f"{st.path}: line {n}: no segment with data (no 'X_Value' column line)")
    notes = [*tf.notes, f"line ends {tf.newline}, separator {'Tab' if st.sep == chr(9) else repr(st.sep)}"]
    if st.first_header.get("Writer_Version"):
        notes.append(f"Writer_Version {st.first_header['Writer_Version']}")
    notes += st.notes
    return Export(
        path=tf.path,
        format=fmt,
        segments=tuple(st.segments),
        header=st.first_header,
        notes=tuple(notes),
        warnings=tuple(_cut(st.segments[-1])),
    )


def _cut(last: Segment) -> list[str]:
    """A warning when the file's last segment holds fewer rows than its ``Samples`` states: the file
    may have been cut (at a line end, so no row is broken)."""
    stated = [int(s) for ch in last.channels if (s := ch.header.get("Samples", "").strip()).isdigit()]
    if not stated or max(stated) <= last.n_rows:
        return []
    return [
        f"{last.label} holds {last.n_rows} rows but its Samples says {max(stated)}: the file may have been "
        "cut short (the rows there are imported)"
    ]
