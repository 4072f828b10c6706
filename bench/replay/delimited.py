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

import csv
import re

import numpy as np

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment
from bench.replay.table import scan_rows
from bench.replay.text import NAN, TextFile, canonical_unit
from bench.replay.timeaxis import check_forward, print_resolution
from bench.units import COLUMN_UNITS, TIME_LABELS

__all__ = ["TIME_NAMES", "read_delimited", "sniff_delimiter"]

#: first-column names that mean "time" (case-insensitive; units in brackets are ignored)
TIME_NAMES = frozenset(
    {"time", "t", "tempo", "tiempo", "temps", "zeit", "czas", "x_value", "x", "timestamp", "seconds", "s"}
)
_THOUSANDS = re.compile(r"^[+-]?[1-9]\d{0,2}(\.\d{3})+(,\d*)?([eE][+-]?\d+)?$")
_COMMA_NUMBER = re.compile(r"^\s*[+-]?\d+,\d+(?:[eE][+-]?\d+)?\s*$")
_NAME_UNIT = re.compile(r"^(.*?)\s*[(\[]\s*([^()\[\]]+?)\s*[)\]]\s*$")


def sniff_delimiter(lines: list[str]) -> str | None:
    """The delimiter that splits the sample lines into the same number (> 1) of cells, else None.

    Examples
    --------
    >>> sniff_delimiter(["1,5;2,5", "3,0;4,0"]), sniff_delimiter(["1\\t2", "3\\t4"]), sniff_delimiter(["x"])
    (';', '\\t', None)
    """
    sample = [line for line in lines[:50] if line.strip()]
    for delimiter in ("\t", ";", ","):
        counts = {line.count(delimiter) for line in sample}
        if sample and min(counts) > 0 and len(counts) <= 2:
            return delimiter
    return None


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


def read_delimited(tf: TextFile, *, delimiter: str | None = None) -> Export:
    """Read a delimited text export (see the module docstring for what is accepted).

    Parameters
    ----------
    tf : TextFile
        The decoded file, from :func:`~bench.replay.text.read_text`.
    delimiter : str or None, optional
        The cell separator; None to take it from an Excel ``sep=`` line or sniff tab, ``;`` or ``,``.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        Naming file, line and cause: no delimiter found, ragged rows, text in a numeric cell, a time
        column that goes backwards, no data rows.
    """
    path, lines = tf.path, tf.lines
    notes = list(tf.notes)
    offset = 0
    if lines and lines[0].lower().startswith("sep=") and len(lines[0].strip()) == 5:
        delimiter = lines[0].strip()[4]
        notes.append(f"Excel 'sep={delimiter}' line")
        offset = 1
    head = list(lines[offset : offset + 200])
    delimiter = delimiter or sniff_delimiter(head)
    if delimiter is None:
        raise InputFormatError(
            f"{path}: line {offset + 1}: unknown layout: no tab, ';' or ',' splits the lines into columns "
            "(give --format)"
        )
    quoted = any('"' in line for line in head[:50])

    def split(line: str) -> list[str]:
        if not quoted:
            return line.split(delimiter)
        try:
            return next(csv.reader([line], delimiter=delimiter))
        except csv.Error as err:  # a lone carriage return inside a line (issue 16, found by fuzzing)
            raise InputFormatError(
                f"{path}: a lone carriage return or a broken quote in a line: {err}"
            ) from err

    first = [offset + k for k, line in enumerate(head) if line.strip()][:60]
    body_cells = [c for i in first for c in split(lines[i])]
    comma = delimiter != "," and any(_COMMA_NUMBER.match(c) for c in body_cells)
    decimal = "," if comma else "."
    names: list[str] | None = None
    units: list[str] | None = None
    n_lines = len(lines)
    start = first[0] if first else n_lines
    for _ in range(2):
        if start >= n_lines:
            break
        cells = split(lines[start])
        if _is_numeric_row(cells, decimal):
            break
        if names is None:
            names = [c.strip() for c in cells]
        else:
            units = [c.strip() for c in cells]
        start += 1
        while start < n_lines and not lines[start].strip():
            start += 1
    texts: list[str] = []
    width = None if names is None else len(names)
    if width is None and start < n_lines:
        width = len(split(lines[start]))

    def slow(base: int, chunk: list[str]) -> tuple[np.ndarray, np.ndarray, int | None]:
        assert width is not None
        rows: list[list[float]] = []
        row_lines: list[int] = []
        for k, line in enumerate(chunk):
            if not line.strip():
                continue
            number = base + k + 1  # 1-based line in the file
            cells = split(line)
            while len(cells) > width and not cells[-1].strip():
                cells.pop()
            if len(cells) != width:
                raise InputFormatError(
                    f"{path}: line {number}: ragged row: {len(cells)} cells, expected {width}"
                )
            try:
                rows.append([_number(c, decimal) for c in cells])
            except ValueError:
                bad = next(c for c in cells if not _is_numeric_row([c], decimal) and c.strip())
                col = cells.index(bad)
                label = names[col] if names and col < len(names) else f"#{col}"
                raise InputFormatError(
                    f"{path}: line {number}: column {col + 1} ({label!r}): text {bad!r} in a numeric cell"
                ) from None
            row_lines.append(number)
        return np.asarray(rows, dtype=float).reshape(-1, width), np.asarray(row_lines, dtype=np.int64), None

    rows = None
    if width is not None:
        rows = scan_rows(lines, start, sep=delimiter, width=width, decimal=decimal, slow=slow)
    if rows is None or not rows.values.shape[0] or width is None:
        raise InputFormatError(f"{path}: line {n_lines}: no data rows")
    for i in rows.lines[:100]:
        texts.append(split(lines[int(i) - 1])[0].strip())
    row_lines = rows.lines
    table = rows.values
    lines_arr = row_lines
    had_names = names is not None
    units = units or [""] * width
    labels = [u or _unit_in_name(n) for u, n in zip(units, names or [""] * width, strict=False)]
    time_col = _time_column(names, labels, table)
    if names is None:  # "#N" counts channels, the time column excluded, as in the channel map
        names = ["time"] * time_col + [f"#{k}" for k in range(width - time_col)]
    else:  # "bottom-x (V)" is channel "bottom-x" in V
        names = [_NAME_UNIT.sub(r"\1", n) if _unit_in_name(n) else n for n in names]
    seg_notes = [f"delimiter {delimiter!r}, decimal {decimal!r}, data from line {int(row_lines[0])}"]
    time = None
    if time_col:
        time = table[:, 0]
        check_forward(time, lines_arr, path, what=f"{names[0]!r}")
        why = f"named {names[0]!r}" if had_names else "it rises on every row"
        seg_notes.append(f"the first column is the time axis ({why})")
    channels = []
    for c in range(1 if time_col else 0, width):
        channels.append(
            Channel(
                name=names[c] or f"#{c}",
                values=table[:, c],
                unit_label=labels[c] if c < len(labels) else "",
                index=c - (1 if time_col else 0),
                line=first[0] + 1 if had_names else 0,
            )
        )
    if not channels:
        raise InputFormatError(f"{path}: line {int(row_lines[0])}: only a time column, no channel")
    seg = Segment(
        channels=tuple(channels),
        time=time,
        time_resolution=print_resolution(texts) if time_col else 0.0,
        lines=lines_arr,
        notes=tuple(seg_notes),
    )
    notes.append(f"line ends {tf.newline}")
    return Export(path=path, format="delimited", segments=(seg,), notes=tuple(notes))


def _unit_in_name(name: str) -> str:
    """``"bottom-x (V)"`` -> ``"V"``: a known unit in brackets at the end of a name, else ""."""
    m = _NAME_UNIT.match(name)
    return m[2] if m and canonical_unit(m[2]) in (*COLUMN_UNITS, "s") else ""


def _time_column(names: list[str] | None, labels: list[str], table: np.ndarray) -> bool:
    """Whether the first column is time: by its name, its unit, or (no names) rising on every row."""
    if table.shape[1] < 2:
        return False
    if names is not None:
        m = _NAME_UNIT.match(names[0])
        base = (m[1] if m else names[0]).strip().lower()
        return base in TIME_NAMES or canonical_unit(labels[0]) == "s" or labels[0].lower() in TIME_LABELS
    col = table[:, 0]
    return bool(col.size >= 3 and np.all(np.diff(col) > 0))
