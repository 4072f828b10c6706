"""Reader of LabVIEW Measurement Files (``.lvm``), tolerant of what LabVIEW and SignalExpress write.

Follows NI's "Specification for the LabVIEW Measurement File (.lvm)" (ni.com/tutorial/4139): a file
header (``LabVIEW Measurement`` ... ``***End_of_Header***``), then segments, each a segment header
(``Channels``, ``Samples``, ``Date``, ``Time``, ``Y_Unit_Label``, ``X0``, ``Delta_X``, one cell per
channel) and a table under the column line ``X_Value<sep>name...<sep>Comment``. Also read: files
whose headers were stripped (the first line is the column line), ``Tab``/``Comma``/other separators,
a decimal comma in data, header numbers and times, a missing ``Decimal_Separator`` (Writer_Version
0.92), ``X_Columns`` No/One/Multi (and X values present although ``No``), a ``Notes`` line, several
segments, a file header repeated by a second session, one-header-only appends after a blank line,
``Samples`` that disagrees with the rows (the rows win), the Comment column, ``***Start_Special***``
blocks, empty cells (NaN), and ``X0`` written as an absolute time string (SignalExpress).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from itertools import pairwise
from pathlib import Path

import numpy as np

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment, split_by_time_base
from bench.replay.table import LineReader, Rows, scan_rows
from bench.replay.text import TextFile, cell_number, parse_stamp, sniff_decimal
from bench.replay.timeaxis import check_forward, print_resolution

__all__ = ["SEGMENT_TAGS", "read_lvm"]

MAGIC = "LabVIEW Measurement"
END = "***End_of_Header***"
#: tags that may open a segment header
SEGMENT_TAGS = frozenset(
    {"Notes", "Test_Name", "Test_Numbers", "Test_Series", "UUT_M/N", "UUT_Name", "UUT_S/N", "Channels"}
    | {"Samples", "Date", "Time", "Y_Unit_Label", "X_Dimension", "X0", "Delta_X", "X_Unit_Label"}
    | {"Y_Dimension"}
)
_SEPARATORS = {"Tab": "\t", "Comma": ",", "Semicolon": ";", "Space": " "}
_UNESCAPES = {"\\\\": "\\", "\\09": "\t", "\\2C": ",", "\\0D": "\r", "\\0A": "\n"}


@dataclass
class _State:
    """Mutable state while reading one file."""

    tf: TextFile
    sep: str
    decimal: str | None = None
    file_header: dict[str, str] = field(default_factory=dict)
    first_header: dict[str, str] = field(default_factory=dict)
    segments: list[Segment] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    layout: _Layout | None = None

    @property
    def path(self) -> Path:
        return self.tf.path


def _blank(line: str, sep: str) -> bool:
    return not line.replace(sep, "").strip()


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
    lines, start = st.tf.lines, i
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
    start = i
    rows, i = _tags(st, i, "file header")
    header = {t: st.sep.join(cells[1:]).rstrip(st.sep).strip() for t, cells in rows.items() if t != MAGIC}
    if header.get("Separator") and _SEPARATORS.get(header["Separator"], header["Separator"]) != st.sep:
        raise InputFormatError(
            f"{st.path}: line {start + 1}: Separator {header['Separator']!r} but the lines are split by "
            f"{st.sep!r}"
        )
    if not st.first_header:
        st.first_header = header
    else:
        st.notes.append(f"file header repeated at line {start + 1} (a later session appended)")
    st.file_header = header
    declared = header.get("Decimal_Separator")
    st.decimal = declared if declared in (".", ",") else None
    return i


@dataclass(frozen=True)
class _Layout:
    """The column line of a segment: which cells are X values, channels and the comment."""

    rows: dict[str, list[str]]
    names: list[str]
    chan_cols: list[int]
    x_cols: list[int]
    comment_col: int | None
    column_line: int
    header_line: int

    @property
    def width(self) -> int:
        return max(self.chan_cols + self.x_cols, default=0) + 1


def _segment(st: _State, i: int) -> int:
    """Read a segment (header, column line, rows) from line index ``i``; return the next index."""
    lines, start = st.tf.lines, i
    rows: dict[str, list[str]] = {}
    if lines[i].split(st.sep)[0] != "X_Value":
        rows, i = _tags(st, i, "segment header")
        while lines.has(i) and _blank(lines[i], st.sep):
            i += 1
    if not lines.has(i) or lines[i].split(st.sep)[0] != "X_Value":
        where = i + 1 if lines.has(i) else len(lines)
        raise InputFormatError(f"{st.path}: line {where}: expected the column line 'X_Value...' here")
    names = lines[i].split(st.sep)
    while names and names[-1] == "":
        names.pop()
    comment_col = len(names) - 1 if names and names[-1] == "Comment" else None
    cols = [c for c in range(len(names)) if c != comment_col]
    # X_Columns One or No: only the first column is an X column (a channel may be named X_Value);
    # else (Multi, or not stated) an X_Value column before a channel's column
    single = st.file_header.get("X_Columns", "").strip().lower() in ("one", "no")
    x_cols = [
        c
        for c in cols
        if names[c] == "X_Value" and (c == 0 or (not single and c + 1 in cols and names[c + 1] != "X_Value"))
    ]
    layout = _Layout(
        rows=rows,
        names=names,
        chan_cols=[c for c in cols if c not in x_cols],
        x_cols=x_cols,
        comment_col=comment_col,
        column_line=i + 1,
        header_line=start + 1,
    )
    if not layout.chan_cols:
        raise InputFormatError(f"{st.path}: line {i + 1}: the column line names no channel")
    st.layout = layout
    return _rows(st, i + 1, layout, appended=False)


def _is_stop(line: str, sep: str) -> bool:
    """A line that ends a block of rows: blank, a header tag, a column line, a special block."""
    if _blank(line, sep):
        return True
    head = line.split(sep, 1)[0]
    return head in (MAGIC, END, "***Start_Special***", "X_Value") or head in SEGMENT_TAGS


def _block_end(st: _State, i: int) -> int | None:
    """Index of the first line from ``i`` on that ends the rows (:func:`_is_stop`), found in the bytes;
    None for the end of the file, or when lone CRs make line counting by LF unsafe."""
    lines = st.tf.lines
    if lines.has_cr and lines.ends[2]:
        return None
    sep = re.escape(st.sep.encode())
    heads = (MAGIC, END, "***Start_Special***", "X_Value", *SEGMENT_TAGS)
    tags = b"|".join(re.escape(t.encode()) for t in heads)
    pattern = re.compile(rb"^(?:[" + sep + rb" ]*\r?$|(?:" + tags + rb")(?:" + sep + rb"|\r?$))", re.M)
    a = lines.offset(i)
    m = pattern.search(lines.data, a)
    return None if m is None else i + lines.data.count(b"\n", a, m.start())


def _rows(st: _State, i: int, layout: _Layout, *, appended: bool) -> int:
    """Read the data rows of a segment from line index ``i``; return the index after them."""
    lines = st.tf.lines
    n = len(lines)
    width = layout.width
    first = i
    # the first rows, as text: the decimal separator and the X print resolution are read from them
    sample_rows: list[list[str]] = []
    k = i
    while k < n and len(sample_rows) < 200:
        line = lines[k]
        if _is_stop(line, st.sep):
            break
        sample_rows.append(line.split(st.sep)[:width])
        k += 1
    if not sample_rows:
        raise InputFormatError(f"{st.path}: line {layout.column_line}: column line with no data rows")
    notes: list[str] = []
    cols = layout.chan_cols + layout.x_cols
    sample = [c for row in sample_rows for c in (row[k] for k in cols if k < len(row)) if c]
    decimal = "." if st.sep == "," else sniff_decimal(sample, st.decimal)
    if st.decimal is not None and decimal != st.decimal:
        notes.append(
            f"Decimal_Separator says {st.decimal!r} but the data use {decimal!r}; read as {decimal!r}"
        )
    elif st.decimal is None:
        notes.append(f"no Decimal_Separator line; data decimal sniffed as {decimal!r}")
    comments: list[str] = []

    slow = _slow(st, layout, decimal, comments)
    rows = scan_rows(lines, i, sep=st.sep, width=width, decimal=decimal, slow=slow, stop=_block_end(st, i))
    if appended:
        notes.append(
            f"rows at lines {first + 1}-{rows.stop} follow a blank line without a header: appended with the "
            f"layout of the column line at line {layout.column_line}"
        )
    _add_segments(st, layout, rows, sample_rows, notes, comments, appended=appended)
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


def _add_segments(
    st: _State,
    layout: _Layout,
    rows: Rows,
    sample_rows: list[list[str]],
    notes: list[str],
    comments: list[str],
    *,
    appended: bool,
) -> None:
    """The segments of a table read: one, or one per block when the X column restarts."""
    if layout.x_cols and rows.values.size and np.isnan(rows.values[:, layout.x_cols]).all():
        notes.append(
            "the X_Value column is empty in every row (LabVIEW's placeholder, X_Columns No): dropped"
        )
    blocks = _restarts(rows.values, layout)
    where = f"lines {', '.join(str(int(rows.lines[a])) for a, _ in blocks[1:6])}..."
    x_texts = [row[c] for row in sample_rows[:50] for c in layout.x_cols if row[c]]
    if len(blocks) > 1 and _continue_clock(
        rows.values[:, layout.x_cols[0]], blocks, print_resolution(x_texts)
    ):
        notes.append(
            f"the X column restarts every {blocks[0][1]} rows ({len(blocks)} blocks appended by a loop, "
            f"{where}), each block of the same length and step: read as one series, the X of each block "
            "continuing the previous one"
        )
        blocks = [(0, rows.values.shape[0])]
    elif len(blocks) > 1:
        notes.append(
            f"the X column restarts at {len(blocks) - 1} rows (blocks appended by a loop, {where}), "
            "blocks of different lengths or steps: each block is a segment"
        )
    label = len(st.segments) + 1
    for k, (a, b) in enumerate(blocks):
        seg = _build_segment(st, layout, rows.values[a:b], rows.lines[a:b], sample_rows)
        if not appended and k == 0:
            notes += _header_notes(layout.rows, seg, layout.header_line)
        seg = replace(
            seg,
            label=f"segment {label}" + (f", block {k + 1}" if len(blocks) > 1 else ""),
            header={t: st.sep.join(v[1:]).rstrip(st.sep) for t, v in layout.rows.items()},
            file_header=dict(st.file_header),
            comments=tuple(comments) if k == 0 else (),
            notes=tuple(notes),
            continues=appended and k == 0,
        )
        st.segments.extend(split_by_time_base(seg))


def _restarts(values: np.ndarray, layout: _Layout) -> list[tuple[int, int]]:
    """Row ranges of the blocks of a table whose (single) X column falls back to its first value."""
    n = values.shape[0]
    if len(layout.x_cols) != 1 or n < 2:
        return [(0, n)]
    x = values[:, layout.x_cols[0]]
    back = np.flatnonzero(np.diff(x) < 0) + 1
    edges = [0, *back.tolist(), n]
    if not back.size or not np.all(x[back] == x[0]) or min(np.diff(edges)) < 2:
        return [(0, n)]  # no restart to the first X value (a step back is reported by check_forward)
    return list(pairwise(edges))


def _continue_clock(x: np.ndarray, blocks: list[tuple[int, int]], resolution: float) -> bool:
    """Whether restarting blocks are regular (equal lengths, the same X values, one uniform step): if
    so, ``x`` is rewritten in place so that each block continues the previous one's sample clock."""
    n = blocks[0][1] - blocks[0][0]
    if any(b - a != n for a, b in blocks):
        return False
    table = x.reshape(len(blocks), n)
    steps = np.diff(table[0])
    step = float(np.median(steps))
    if not (step > 0 and np.all(table == table[0]) and np.ptp(steps) <= 2 * resolution + 1e-9 * step):
        return False
    x[:] = (table + (np.arange(len(blocks)) * (n * step))[:, None]).ravel()
    return True


def _header_value(rows: dict[str, list[str]], tag: str, col: int) -> str:
    cells = rows.get(tag)
    if cells is None or col >= len(cells):
        return ""
    return cells[col].strip()


def _header_number(text: str) -> float | None:
    try:
        value = cell_number(text, ",")
    except ValueError:
        return None
    return None if np.isnan(value) else value


def _build_segment(
    st: _State, layout: _Layout, values: np.ndarray, row_lines: np.ndarray, table: list[list[str]]
) -> Segment:
    rows, names, chan_cols, x_cols = layout.rows, layout.names, layout.chan_cols, layout.x_cols
    lines_arr = np.asarray(row_lines, dtype=np.int64)
    x_texts = [row[c] for row in table[:50] for c in x_cols if row[c]]
    resolution = print_resolution(x_texts)
    shared_time = None
    x_of: dict[int, int] = {}
    for c in chan_cols:
        before = [x for x in x_cols if x < c]
        if before:
            x_of[c] = before[-1]
    multi = len(x_cols) > 1
    if not multi and x_cols:
        col = x_cols[0]
        if np.any(~np.isnan(values[:, col])):
            shared_time = values[:, col]
            check_forward(shared_time, lines_arr, st.path, what="X_Value")
    channels = []
    for k, c in enumerate(chan_cols):
        time = None
        if multi and c in x_of and np.any(~np.isnan(values[:, x_of[c]])):
            time = values[:, x_of[c]]
            check_forward(time, lines_arr, st.path, what=f"X_Value of {names[c]!r}")
        header = {tag: _header_value(rows, tag, c) for tag in rows if tag not in ("Notes", "Channels")}
        header = {t: v for t, v in header.items() if v}
        x0_text = header.get("X0", "")
        x0 = _header_number(x0_text)
        start, unset = parse_stamp(header.get("Date", ""), header.get("Time", ""))
        if x0 is None and x0_text:
            stamp, _ = parse_stamp(x0_text)  # SignalExpress: X0 is an absolute time string
            start = stamp or start
            unset = False
        dx_text = header.get("Delta_X", "")
        channels.append(
            Channel(
                name=names[c],
                values=values[:, c].copy(),
                unit_label=header.get("Y_Unit_Label", ""),
                time=None if time is None else time.copy(),
                x0=x0,
                delta_x=_header_number(dx_text),
                delta_x_text=dx_text,
                start_datetime="" if unset else start,
                index=k,
                line=layout.column_line,
                header=header,
            )
        )
    return Segment(channels=tuple(channels), time=shared_time, time_resolution=resolution, lines=lines_arr)


def _header_notes(rows: dict[str, list[str]], seg: Segment, start: int) -> list[str]:
    notes = []
    declared = rows.get("Channels")
    if declared and declared[1:2] and declared[1].strip().isdigit() and int(declared[1]) != len(seg.channels):
        notes.append(f"Channels says {declared[1]} but the column line names {len(seg.channels)}")
    samples = {ch.header.get("Samples", "") for ch in seg.channels if ch.n_finite}
    for s in samples:
        if s.isdigit() and int(s) != seg.n_rows:
            notes.append(f"Samples says {s} but the segment holds {seg.n_rows} rows; the rows are taken")
            break
    x0s = [ch.header.get("X0", "") for ch in seg.channels]
    if any(x and _header_number(x) is None for x in x0s):
        notes.append("X0 is an absolute time string (SignalExpress), used as the start time")
    if not rows:
        notes.append(f"no segment header before the column line (line {start}): headers stripped")
    return notes


def _continuation(st: _State, i: int) -> int:
    """Bare rows after a blank line: a one-header-only append, read with the previous layout."""
    if st.layout is None:
        raise InputFormatError(f"{st.path}: line {i + 1}: data row before any column line")
    return _rows(st, i, st.layout, appended=True)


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
    st = _State(tf=tf, sep=_sniff_separator(lines))
    i, n = 0, len(lines)
    while i < n:
        line = lines[i]
        if _blank(line, st.sep):
            i += 1
            continue
        head = line.split(st.sep)[0]
        if head == MAGIC:
            i = _file_header(st, i)
        elif head == "***Start_Special***":
            end = next((j for j in range(i, n) if lines[j].startswith("***End_Special***")), None)
            if end is None:
                raise InputFormatError(f"{st.path}: line {i + 1}: ***Start_Special*** without its end")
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
            i = _continuation(st, i)
    if not st.segments:
        raise InputFormatError(f"{st.path}: line {n}: no segment with data (no 'X_Value' column line)")
    notes = list(tf.notes)
    notes.append(f"line ends {tf.newline}, separator {'Tab' if st.sep == chr(9) else repr(st.sep)}")
    if st.first_header.get("Writer_Version"):
        notes.append(f"Writer_Version {st.first_header['Writer_Version']}")
    notes += st.notes
    return Export(
        path=tf.path, format=fmt, segments=tuple(st.segments), header=st.first_header, notes=tuple(notes)
    )
