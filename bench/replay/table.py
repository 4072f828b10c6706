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
the text of a few chunks is held at a time (:data:`CHUNK_LINES` lines of a file held in memory; for
a mapped file, :data:`THREADS` + 1 chunks of about :data:`CHUNK_BYTES`).
"""

from __future__ import annotations

import csv
import io
import itertools
import os
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from bench.replay.text import MappedLines, block_lines, raw_lines

__all__ = ["CHUNK_BYTES", "CHUNK_LINES", "THREADS", "Rows", "fast_table", "scan_rows"]

#: lines parsed per chunk of a file held in memory
CHUNK_LINES = 131072
#: bytes parsed per chunk of a mapped file (cut at the next line end)
CHUNK_BYTES = 8 * 1024 * 1024


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


#: threads parsing the chunks of a mapped file (chunks in flight: one more than this)
THREADS = min(4, _cpus())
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

    A table is returned only when every line has exactly ``width`` cells and every value is
    :func:`float` of its cell (NaN for an empty one), bit for bit. None (the caller then reads line
    by line) when a line has another number of cells, a row is all empty (a blank line of
    separators), a cell is not a number, or a cell is a number the fast parser leaves to
    :func:`float` (NaN/Inf spellings, underscores, non-ASCII digits); with a decimal comma, also when
    the chunk holds a point.

    Large chunks go first to pandas with no NA handling (:func:`_pandas_plain`): it refuses empty
    and non-numeric cells, so what it returns with every value finite, as many rows as lines and
    ``n_rows * (width - 1)`` separators is the table. Anything else gets the careful check: only
    digits, ``.+-eE``, the separator and line ends may be present, then empty cells are NaN.

    Parameters
    ----------
    raw : bytes
        The chunk's lines, each ending in LF or CRLF (from :func:`~bench.replay.text.raw_lines`).
    n_rows : int
        Number of lines in ``raw``.
    sep : str
        The cell separator.
    width : int
        Cells per line.
    decimal : {".", ","}, optional
        The decimal mark.
    """
    if n_rows <= 0 or not raw:
        return None
    if decimal == "," and sep != ",":
        if b"." in raw:
            return None  # thousands grouping, or a file mixing both: the exact path decides
        raw = raw.replace(b",", b".")
    sep_b = sep.encode()
    # every line has width cells: the total rules out shorter and longer ones
    # (the chunk holds exactly n_rows line ends; a stray CR makes pandas see another row)
    if _count(raw, sep) != n_rows * (width - 1):
        return None
    plain = _plain_table(raw, sep=sep, width=width, n_rows=n_rows)
    if plain is not None:
        return plain
    if raw.translate(None, _PLAIN + sep_b):
        return None
    try:
        values = _pandas(raw, sep, width) if _use_pandas(raw) else _floats(raw, sep_b, n_rows, width)
    except ValueError:
        return None
    if values is None or values.shape != (n_rows, width):
        return None
    empty = np.isnan(values)
    if empty.any() and empty.all(axis=1).any():
        return None
    return values


def _count(raw: bytes, char: str) -> int:
    """Occurrences of a one-byte character (numpy: the GIL is released)."""
    return int(np.count_nonzero(np.frombuffer(raw, dtype=np.uint8) == ord(char)))


def _plain_table(raw: bytes, *, sep: str, width: int, n_rows: int | None = None) -> NDArray | None:
    """The quick path of :func:`fast_table` (point decimals): pandas with no NA handling, or None.

    pandas then refuses empty and non-numeric cells (ValueError), and what it reads as a finite
    number is :func:`float` of the cell (the tests hold it to that); a line of fewer cells is
    padded with NaN and so refused too. The rows are the lines when the chunk holds no CR (pandas
    also ends a line at a lone CR): with ``n_rows=None`` a chunk with a CR is refused, else the
    rows must be ``n_rows``. A NUL byte would end a cell early in C: refused.
    """
    if not _use_pandas(raw) or b"\x00" in raw or (n_rows is None and b"\r" in raw):
        return None
    try:
        values = _pandas_plain(raw, sep, width)
    except ValueError:
        return None
    if values is None or not np.isfinite(values).all():
        return None
    rows = values.shape[0]
    if (n_rows is not None and rows != n_rows) or _count(raw, sep) != rows * (width - 1):
        return None
    return values


def _floats(raw: bytes, sep_b: bytes, n_rows: int, width: int) -> NDArray | None:
    tokens = raw.replace(b"\r\n", b"\n").replace(b"\n", sep_b).decode("ascii").split(sep_b.decode())
    if tokens and tokens[-1] == "" and len(tokens) == n_rows * width + 1:
        tokens.pop()
    if len(tokens) != n_rows * width:
        return None
    return np.array([float(t) if t else np.nan for t in tokens], dtype=float).reshape(n_rows, width)


_PANDAS_OPTIONS: dict[str, Any] = {
    "header": None,
    "dtype": np.float64,
    "engine": "c",
    "quoting": csv.QUOTE_NONE,
    "skip_blank_lines": False,
    "index_col": False,
    "low_memory": False,
}


def _pandas_plain(raw: bytes, sep: str, width: int) -> NDArray | None:
    """pandas' C parser with no NA handling: an empty or non-numeric cell raises ValueError."""
    import pandas as pd

    frame = pd.read_csv(io.BytesIO(raw), sep=sep, na_filter=False, **_PANDAS_OPTIONS)
    if frame.shape[1] != width:
        return None
    values: NDArray = frame.to_numpy(dtype=np.float64)
    return values


def _pandas(raw: bytes, sep: str, width: int) -> NDArray | None:
    import pandas as pd

    frame = pd.read_csv(
        io.BytesIO(raw),
        sep=sep,
        keep_default_na=False,
        na_values=[""],
        **_PANDAS_OPTIONS,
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

    The block ends where ``slow`` says (a blank line, a tag, ...) or at the end of the file. A
    mapped file (:class:`~bench.replay.text.MappedLines`) is cut into chunks of about
    :data:`CHUNK_BYTES` at line ends and its chunks are parsed by :data:`THREADS` threads (pandas'
    parser and numpy release the GIL), taken in file order.

    Parameters
    ----------
    lines : sequence of str
        The file's lines (a :class:`~bench.replay.text.MappedLines` for a large file).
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
    chunk_lines : int or None, optional
        Lines per chunk of an in-memory file [lines]; None for :data:`CHUNK_LINES` (mapped files are cut
        by bytes instead).

    Returns
    -------
    Rows
    """
    if isinstance(lines, MappedLines):
        return _scan_mapped(lines, start, sep=sep, width=width, decimal=decimal, slow=slow)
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
    return _rows(parts, line_parts, stop, width)


def _rows(parts: list[NDArray], line_parts: list[NDArray], stop: int, width: int) -> Rows:
    """Join the chunks' tables column by column: each column of the result is contiguous."""
    if not parts:
        return Rows(np.zeros((0, width)), np.zeros(0, dtype=np.int64), stop)
    table = np.concatenate([p.T for p in parts], axis=1).T
    numbers_all = line_parts[0] if len(line_parts) == 1 else np.concatenate(line_parts)
    return Rows(table, numbers_all.astype(np.int64, copy=False), stop)


class _Table:
    """Rows gathered chunk by chunk into one array of at most ``capacity`` rows, column-major."""

    def __init__(self, capacity: int, width: int) -> None:
        self.columns = np.empty((width, capacity))
        self.numbers = np.empty(capacity, dtype=np.int64)
        self.n = 0

    def add(self, values: NDArray, numbers: NDArray | None, first_line: int) -> None:
        """Append rows (k, width); ``numbers`` their file lines, None for lines from ``first_line`` on."""
        k = values.shape[0]
        self.columns[:, self.n : self.n + k] = values.T
        if numbers is None:
            numbers = np.arange(first_line, first_line + k)
        self.numbers[self.n : self.n + k] = numbers
        self.n += k

    def rows(self, stop: int) -> Rows:
        columns, numbers = self.columns[:, : self.n], self.numbers[: self.n]
        if 2 * self.n < self.numbers.size:  # the block ended early: keep only what it holds
            columns, numbers = columns.copy(), numbers.copy()
        return Rows(columns.T, numbers, stop)


def _reader(mm_lines: MappedLines, f: BinaryIO) -> Callable[[int, int], bytes]:
    """``read(a, b)``: bytes ``a`` to ``b`` of the file, by ``os.pread`` (GIL released) where it exists."""
    pread = getattr(os, "pread", None)
    if pread is None:  # pragma: no cover - Windows
        return lambda a, b: mm_lines.bytes_at(a, b)
    fd = f.fileno()

    def read(a: int, b: int) -> bytes:
        raw = pread(fd, b - a, a)
        while len(raw) < b - a:  # pragma: no cover - short reads of a regular file are rare
            more = pread(fd, b - a - len(raw), a + len(raw))
            if not more:
                raise OSError(f"{mm_lines.path}: file shrank while being read")
            raw += more
        return raw

    return read


def _scan_mapped(
    lines: MappedLines, start: int, *, sep: str, width: int, decimal: str, slow: SlowReader
) -> Rows:
    """:func:`scan_rows` over a mapped file, in byte chunks cut at line ends, parsed in threads."""
    n = len(lines)
    if start >= n:
        return _rows([], [], n, width)
    end = lines.end
    step = max(1, CHUNK_BYTES)

    def cuts() -> Iterator[tuple[int, int]]:
        a = lines.offset(start)
        while a < end:
            b = lines.find_newline(min(a + step - 1, end - 1))
            b = end if b < 0 else b + 1
            yield a, b
            a = b

    def job(a: int, b: int) -> tuple[int, bytes | None, NDArray | None]:
        raw = read(a, b)
        values = _plain_table(raw, sep=sep, width=width) if decimal == "." or sep == "," else None
        if values is not None:  # no CR: the rows are the lines
            return values.shape[0], None, values
        k = _count(raw, "\n")
        if b == end and raw[-1:] != b"\n":
            k += 1  # the last line has no end
        values = fast_table(raw, k, sep=sep, width=width, decimal=decimal)
        return k, (raw if values is None else None), values

    out = _Table(n - start, width)
    i = start
    stop = n
    threads = max(1, THREADS)
    with lines.path.open("rb") as f, ThreadPoolExecutor(threads) as pool:
        read = _reader(lines, f)
        pending: deque[tuple[int, int, Future[tuple[int, bytes | None, NDArray | None]]]] = deque()
        try:
            ranges = cuts()
            for a, b in itertools.islice(ranges, threads + 1):
                pending.append((a, b, pool.submit(job, a, b)))
            while pending:
                a, b, future = pending.popleft()
                k, raw, values = future.result()
                lines.mark(i, a)
                if values is not None:
                    out.add(values, None, i + 1)
                else:
                    assert raw is not None
                    got, numbers, stop_at = slow(i, lines.decode_block(raw))
                    out.add(got.reshape(-1, width), numbers, 0)
                    if stop_at is not None:
                        stop = stop_at
                        break
                i += k
                lines.mark(i, b)
                lines.report(b)
                for a2, b2 in itertools.islice(ranges, 1):
                    pending.append((a2, b2, pool.submit(job, a2, b2)))
        finally:  # an error, or the block's end: the chunks read ahead are not wanted
            for *_, later in pending:
                later.cancel()
    return out.rows(stop)
