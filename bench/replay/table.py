"""The numeric block of a text export, parsed in chunks of lines: fast when regular, exact always.

A reader hands :func:`scan_rows` the line where its table starts and two ways to read a chunk of
lines: the *fast* one here, for chunks where every line has exactly ``width`` cells of plain
numbers (digits, sign, point, exponent) or empty cells, and the reader's own line-by-line one for
everything else (comments, ragged rows, text, blank lines, the end of the block), which also makes
every error message. Both give each sample as Python's :func:`float` of its text and NaN for an
empty cell, so the choice changes the speed, never a bit of the result.

The fast parser is pandas' C tokenizer when pandas is 3.1 or newer (its float conversion is
fast_float, correctly rounded: pandas-dev/pandas#64432, #64666; bit-exactness against ``float()``
is tested in ``tests/replay/test_streaming.py``), else ``float()`` over the chunk's tokens. Only
the text of one chunk (:data:`CHUNK_LINES` lines) is held at a time.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.replay.text import block_lines, raw_lines

__all__ = ["CHUNK_LINES", "Rows", "fast_table", "scan_rows"]

#: lines parsed per chunk
CHUNK_LINES = 131072
#: chunks of at least this many bytes go to pandas (when it qualifies); smaller ones to float()
PANDAS_BYTES = 256 * 1024
_PLAIN = b"0123456789.+-eE\r\n"


def _pandas_ok() -> bool:
    """True when pandas' C parser converts floats with fast_float (pandas >= 3.1)."""
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is a dependency
        return False
    major, minor = (int(p) for p in pd.__version__.split(".")[:2])
    return (major, minor) >= (3, 1)


_PANDAS: bool | None = None


def _use_pandas(raw: bytes) -> bool:
    global _PANDAS
    if len(raw) < PANDAS_BYTES:
        return False
    if _PANDAS is None:
        _PANDAS = _pandas_ok()
    return _PANDAS


def fast_table(raw: bytes, n_rows: int, *, sep: str, width: int, decimal: str = ".") -> NDArray | None:
    """Values of ``n_rows`` lines of plain numbers, shape (n_rows, width), or None when irregular.

    None (the caller then reads line by line) when: a byte other than digits, ``.+-eE``, the
    separator and line ends is present (text, NaN/Inf spellings, quotes, spaces, comments, non-ASCII),
    a decimal comma chunk holds a point, a line has another number of cells, a row is all empty
    (a blank line of separators), or a cell is not a number.
    """
    if n_rows <= 0 or not raw:
        return None
    sep_b = sep.encode()
    if decimal == "," and sep != ",":
        if b"." in raw:
            return None  # thousands grouping, or a file mixing both: the exact path decides
        raw = raw.replace(b",", b".")
    if raw.translate(None, _PLAIN + sep_b):
        return None
    # every line has width cells: pandas refuses longer lines and the total rules out shorter ones
    # (the chunk holds exactly n_rows line ends; a stray CR makes pandas see another row)
    if np.count_nonzero(np.frombuffer(raw, dtype=np.uint8) == ord(sep)) != n_rows * (width - 1):
        return None
    try:
        values = _pandas(raw, sep, width) if _use_pandas(raw) else _floats(raw, sep_b, n_rows, width)
    except ValueError:
        return None
    if values is None or values.shape != (n_rows, width):
        return None
    empty_rows = np.isnan(values).all(axis=1)
    if empty_rows.any():
        return None
    return values


def _floats(raw: bytes, sep_b: bytes, n_rows: int, width: int) -> NDArray | None:
    tokens = raw.replace(b"\r\n", b"\n").replace(b"\n", sep_b).decode("ascii").split(sep_b.decode())
    if tokens and tokens[-1] == "" and len(tokens) == n_rows * width + 1:
        tokens.pop()
    if len(tokens) != n_rows * width:
        return None
    return np.array([float(t) if t else np.nan for t in tokens], dtype=float).reshape(n_rows, width)


def _pandas(raw: bytes, sep: str, width: int) -> NDArray | None:
    import pandas as pd

    frame = pd.read_csv(
        io.BytesIO(raw),
        sep=sep,
        header=None,
        dtype=np.float64,
        engine="c",
        quoting=csv.QUOTE_NONE,
        keep_default_na=False,
        na_values=[""],
        skip_blank_lines=False,
        index_col=False,
        low_memory=False,
    )
    if frame.shape[1] != width:
        return None
    values: NDArray = frame.to_numpy(dtype=np.float64)
    return values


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
#: reader's exact line-by-line reading of a chunk; a stop index ends the block there
SlowReader = Callable[[int, list[str]], tuple[NDArray, NDArray, int | None]]


def scan_rows(
    lines: Sequence[str],
    start: int,
    *,
    sep: str,
    width: int,
    decimal: str,
    slow: SlowReader,
    chunk_lines: int | None = None,
) -> Rows:
    """Read the table from line index ``start`` in chunks: :func:`fast_table`, else ``slow``.

    The block ends where ``slow`` says (a blank line, a tag, ...) or at the end of the file.
    """
    step = chunk_lines or CHUNK_LINES
    n = len(lines)
    parts: list[NDArray] = []
    line_parts: list[NDArray] = []
    i = start
    stop = n
    while i < n:
        j = min(i + step, n)
        raw = raw_lines(lines, i, j)
        values = fast_table(raw, j - i, sep=sep, width=width, decimal=decimal)
        if values is not None:
            parts.append(values)
            line_parts.append(np.arange(i + 1, j + 1, dtype=np.int64))
            i = j
            continue
        values, numbers, end = slow(i, block_lines(lines, i, j, raw))
        parts.append(values.reshape(-1, width))
        line_parts.append(numbers)
        if end is not None:
            stop = end
            break
        i = j
    if not parts:
        return Rows(np.zeros((0, width)), np.zeros(0, dtype=np.int64), stop)
    table = parts[0] if len(parts) == 1 else np.concatenate(parts)
    numbers_all = line_parts[0] if len(line_parts) == 1 else np.concatenate(line_parts)
    return Rows(table, numbers_all.astype(np.int64), stop)
