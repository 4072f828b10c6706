"""The numeric block of a text export, parsed by pyarrow's CSV reader; line by line only when it fails.

A reader hands :func:`scan_rows` the line where its table starts (and, when it knows it, where it
ends) and its own line-by-line reading of a block. The block's bytes go first to
:func:`parse_numbers`: pyarrow's multi-threaded CSV reader, asked for float64 columns with no quoting
and the empty cell as the only null. Its float conversion is correctly rounded (fast_float), so each
sample is Python's :func:`float` of its cell bit for bit, and it refuses every cell :func:`float`
refuses (``tests/replay/test_numbers.py``); it also refuses some that :func:`float` reads
(underscores, non-ASCII digits, a point in a decimal-comma file, quoted cells) and rows of another
width. Then, and only then, the reader's own code reads the block line by line: it reads those cells
as :func:`float` does, skips what its layout allows, and names the offending line in every error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.replay.text import Lines

__all__ = ["Rows", "parse_numbers", "scan_rows"]


def parse_numbers(raw: bytes | memoryview, *, sep: str, width: int, decimal: str = ".") -> NDArray | None:
    """The values of a block of lines of plain numbers, shape (n_rows, width), or None.

    Each value is :func:`float` of its cell (a decimal comma read as a point), NaN for an empty
    cell. None when pyarrow refuses the block: a row of another number of cells, a cell that is not
    a number to it, or a row of empty cells only (a blank line: the reader decides what it means).
    The result is column-major (each channel's samples are contiguous).

    Parameters
    ----------
    raw : bytes or memoryview
        The block's lines, each ending in LF, CRLF or CR.
    sep : str
        The cell separator (one character).
    width : int
        Cells per line.
    decimal : {".", ","}, optional
        The decimal mark.

    Returns
    -------
    numpy.ndarray or None

    Examples
    --------
    >>> parse_numbers(b"0,5;1e-3\\n-2;\\n", sep=";", width=2, decimal=",").tolist()
    [[0.5, 0.001], [-2.0, nan]]
    >>> parse_numbers(b"1;2;3\\n", sep=";", width=2) is None
    True
    """
    import pyarrow as pa  # type: ignore[import-untyped]
    from pyarrow import csv

    if width < 1 or not len(raw):
        return None
    names = [f"c{k}" for k in range(width)]
    try:
        table = csv.read_csv(
            pa.py_buffer(raw),
            read_options=csv.ReadOptions(column_names=names, use_threads=True),
            parse_options=csv.ParseOptions(
                delimiter=sep, quote_char=False, escape_char=False, ignore_empty_lines=False
            ),
            convert_options=csv.ConvertOptions(
                column_types=dict.fromkeys(names, pa.float64()),
                null_values=[""],
                strings_can_be_null=False,
                decimal_point=decimal,
                check_utf8=False,
            ),
        )
    except pa.ArrowException:  # refused (or not supported): the reader reads the lines itself
        return None
    out = np.empty((table.num_rows, width), order="F")
    blank: NDArray | None = None
    for k, column in enumerate(table.columns):
        out[:, k] = column.to_numpy()
        if column.null_count:
            empty = column.is_null().to_numpy(zero_copy_only=False)
            blank = empty if blank is None else blank & empty
        else:
            blank = np.zeros(table.num_rows, dtype=bool)
    if blank is not None and blank.any():
        return None
    return out


@dataclass(frozen=True)
class Rows:
    """What :func:`scan_rows` read: values, the file line of each row, where it stopped."""

    #: shape (n_rows, width)
    values: NDArray
    #: 1-based file line of each row, shape (n_rows,)
    lines: NDArray
    #: index of the line after the block (len(lines) at the end of the file)
    stop: int


#: ``slow(first_index, lines) -> (values (k, width), line numbers (k,), stop index or None)``: the
#: reader's exact line-by-line reading of a block; a stop index ends the block there
SlowReader = Callable[[int, list[str]], tuple[NDArray, NDArray, int | None]]


def scan_rows(
    lines: Lines,
    start: int,
    *,
    sep: str,
    width: int,
    decimal: str,
    slow: SlowReader,
    stop: int | None = None,
) -> Rows:
    """Read the table from line index ``start`` to ``stop``: :func:`parse_numbers`, else ``slow``.

    Parameters
    ----------
    lines : Lines
        The file's lines.
    start : int
        0-based index of the first data line.
    sep : str
        The cell separator.
    width : int
        Cells per line.
    decimal : {".", ","}
        The decimal mark.
    slow : callable
        ``slow(i, block) -> (values, line_numbers, end)``: the careful reader of the lines ``block``
        starting at index ``i``; ``end`` is the index where the table stops, or None if it goes on.
    stop : int or None, optional
        0-based index of the line after the block, when the reader knows it; None for the end of
        the file (``slow`` may still end the block earlier).

    Returns
    -------
    Rows
    """
    n = len(lines)
    end = n if stop is None else min(stop, n)
    if start >= end:
        return Rows(np.zeros((0, width)), np.zeros(0, dtype=np.int64), end)
    values = parse_numbers(lines.raw(start, None if end == n else end), sep=sep, width=width, decimal=decimal)
    if values is not None and values.shape[0] == end - start:
        return Rows(values, np.arange(start + 1, end + 1, dtype=np.int64), end)
    got, numbers, stop_at = slow(start, lines[start:end])
    table = np.asfortranarray(got.reshape(-1, width))
    return Rows(table, numbers.astype(np.int64), end if stop_at is None else stop_at)
