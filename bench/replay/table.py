"""The numeric block of a text export: pandas' C parser first, the reader's own line reading if it refuses.

A reader hands :func:`scan_rows` the line where its table starts (and, when it knows it, where it
ends) and its own reading of a line (:class:`LineReader`). ``docs/replay.md`` ("The numeric block")
states the rules: what pandas is told, the cells and rows it would read otherwise than :func:`float`
(refused here, so that the reader reads those lines itself and names the offending line), and the
block sizes below.
"""

from __future__ import annotations

import csv
import re
import warnings
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError
from bench.replay.text import Lines

__all__ = ["PARSE_BYTES", "LineReader", "Rows", "parse_numbers", "scan_rows"]

#: smaller blocks are read by the reader's own code (as fast there, and no pandas import)
PARSE_BYTES = 256 << 10
#: a large block the parser refused is parsed again in pieces of about this size
PIECE_BYTES = 1 << 20
#: blocks of more bytes are parsed in two halves at once (pandas' parser releases the GIL)
SPLIT_BYTES = 8 << 20
#: what pandas is told is NaN: the empty cell, the spellings whose float() is the positive quiet NaN
#: (``-nan`` has the sign bit: left to the reader), and true/false in every case, which it would read as
#: 1/0 (a NaN sends the block to the search for their letters)
_NA_WORDS = (
    *("", "nan", "NaN", "NAN", "+nan", "+NaN", "+NAN"),
    *(
        "".join(c.upper() if m >> k & 1 else c for k, c in enumerate(w))
        for w in ("true", "false")
        for m in range(1 << len(w))
    ),
)


def parse_numbers(raw: bytes | memoryview, *, sep: str, width: int, decimal: str = ".") -> NDArray | None:
    """The values of the lines ``raw`` (each ending in LF, CRLF or CR), shape (n_rows, width), or None.

    Each value is :func:`float` of its cell (a ``decimal`` comma read as a point), NaN for an empty
    cell; the result is column-major. None leaves the block to the reader: a row of another number of
    cells than ``width`` (split by ``sep``), a cell pandas does not read as a number, a ``true``/``false``,
    or a row of empty cells only.

    Examples
    --------
    >>> parse_numbers(b"0,5;1e-3\\n-2;\\n", sep=";", width=2, decimal=",").tolist()
    [[0.5, 0.001], [-2.0, nan]]
    >>> parse_numbers(b"1;2;3\\n", sep=";", width=2) is None
    True
    """
    if width < 1 or not len(raw):
        return None
    import pandas as pd

    parts = _halves(memoryview(raw))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", pd.errors.ParserWarning)  # a cut row: see _first_row_fits
            with ThreadPoolExecutor(1) as pool:
                later = [pool.submit(_columns, part, sep, width, decimal) for part in parts[1:]]
                pieces = [_columns(parts[0], sep, width, decimal), *(f.result() for f in later)]
    except (ValueError, pd.errors.ParserWarning):
        return None
    out = np.empty((sum(p[0].size for p in pieces), width), order="F")
    for k in range(width):
        np.concatenate([p[k] for p in pieces], out=out[:, k])
    if np.isnan(out.min(initial=0.0)) and (_booleans(raw) or _padded(raw, out, sep)):
        return None
    return out


def _halves(raw: memoryview) -> list[memoryview]:
    """A block of :data:`SPLIT_BYTES` or more cut in two at a line end near its middle, else itself."""
    mid = len(raw) // 2
    if len(raw) < SPLIT_BYTES:
        return [raw]
    lf = np.flatnonzero(np.frombuffer(raw, dtype=np.uint8, count=min(1 << 20, mid), offset=mid) == 10)
    cut = mid + int(lf[0]) + 1 if lf.size else len(raw)
    return [raw[:cut], raw[cut:]] if cut < len(raw) else [raw]


def _columns(raw: memoryview, sep: str, width: int, decimal: str) -> list[NDArray]:
    """The float64 columns pandas reads from ``raw``; ValueError when it refuses them."""
    import pandas as pd

    if not _first_row_fits(raw, sep, width):
        raise ValueError("a first row of more cells")  # pandas would cut it, with a mere warning
    frame = pd.read_csv(
        _Reader(raw),
        sep=sep,
        decimal=decimal,
        header=None,
        names=range(width),
        index_col=False,
        dtype=np.float64,
        engine="c",
        na_values=_NA_WORDS,
        keep_default_na=False,
        quoting=csv.QUOTE_NONE,
        skip_blank_lines=False,
    )
    if frame.shape[1] != width:
        raise ValueError("columns")
    return [frame[k].to_numpy() for k in range(width)]


def _first_row_fits(raw: memoryview, sep: str, width: int) -> bool:
    """Whether the first line has at most ``width`` cells (or one more, empty: a trailing separator)."""
    head = raw[: 1 << 16].tobytes()
    line = re.split(rb"[\r\n]", head, maxsplit=1)[0]
    if len(line) == len(head) < len(raw):
        return False  # a first line longer than 64 KiB: not a row of numbers to parse here
    cells = line.split(sep.encode())
    return len(cells) <= width or (len(cells) == width + 1 and not cells[-1].strip())


class _Reader:
    """A block of bytes as a file that pandas reads piece by piece (no copy of the whole block)."""

    def __init__(self, raw: bytes | memoryview) -> None:
        self._raw, self._at = memoryview(raw), 0

    def read(self, size: int = -1) -> bytes:
        """The next ``size`` bytes (all that is left when ``size`` < 0)."""
        a = self._at
        self._at = len(self._raw) if size is None or size < 0 else min(len(self._raw), a + size)
        return self._raw[a : self._at].tobytes()

    def __iter__(self) -> Iterator[bytes]:
        return iter(self.read, b"")


def _booleans(raw: bytes | memoryview) -> bool:
    """Whether the block may hold ``true``/``false``: any of their letters u, l (never in a number)."""
    data = bytes(raw)  # a copy, only for a block with NaN (a memoryview is searched byte by byte)
    return any(letter in data for letter in (b"u", b"U", b"l", b"L"))


def _padded(raw: bytes | memoryview, out: NDArray, sep: str) -> bool:
    """Whether a row is empty in every cell (a blank line), or had fewer cells than ``out`` has
    columns (pandas pads it with NaN): found from the separators of the rows ending in NaN."""
    empty = np.isnan(out)
    if empty.all(axis=1).any():
        return True
    suspect = np.flatnonzero(empty[:, -1])
    if out.shape[1] < 2 or not suspect.size:
        return False
    v = np.frombuffer(raw, dtype=np.uint8)
    ends = np.flatnonzero((v == 10) | ((v == 13) & np.append(v[1:] != 10, True)))
    bounds = np.concatenate([[0], ends + 1, [v.size]])  # line k is bounds[k]:bounds[k + 1]
    seps = np.flatnonzero(v == ord(sep))
    cells = np.searchsorted(seps, bounds[suspect + 1]) - np.searchsorted(seps, bounds[suspect])
    return bool(np.any(cells < out.shape[1] - 1))


@dataclass(frozen=True)
class Rows:
    """What :func:`scan_rows` read: values (n_rows, width), the file line of each row, where it stopped."""

    values: NDArray
    lines: NDArray
    #: index of the line after the block (len(lines) at the end of the file)
    stop: int


@dataclass(frozen=True)
class LineReader:
    """A reader's own line-by-line reading of a block, when the parser refused it.

    ``reader(first_index, lines) -> (values (k, width), line numbers (k,), stop index or None)``: a
    line that ``stop`` accepts ends the block there; blank lines are skipped; each other line is
    ``split`` into cells, shown to ``inspect`` (which may take a comment cell out), stripped of empty
    cells beyond ``width``, and read with ``number`` (ValueError for text). A row of another width, or
    a cell that ``number`` refuses, is one error naming the ``path``, the line and the column
    (``label(column)``; ``expected`` says what the width is).
    """

    path: Path
    width: int
    split: Callable[[str], list[str]]
    number: Callable[[str], float]
    label: Callable[[int], str]
    expected: str = ""
    stop: Callable[[str], bool] | None = None
    inspect: Callable[[int, list[str]], list[str]] | None = None

    def __call__(self, base: int, chunk: list[str]) -> tuple[NDArray, NDArray, int | None]:
        rows: list[list[float]] = []
        numbers: list[int] = []
        end = None
        for k, line in enumerate(chunk):
            if self.stop is not None and self.stop(line):
                end = base + k
                break
            if line.strip():
                rows.append(self._row(base + k + 1, line))
                numbers.append(base + k + 1)
        return np.asarray(rows, dtype=float).reshape(-1, self.width), np.asarray(numbers, dtype=np.int64), end

    def _row(self, number: int, line: str) -> list[float]:
        cells = self.split(line)
        if self.inspect is not None:
            cells = self.inspect(number, cells)
        while len(cells) > self.width and not cells[-1].strip():
            cells.pop()
        where = f"{self.path}: line {number}"
        if len(cells) != self.width:
            raise InputFormatError(
                f"{where}: ragged row: {len(cells)} cells, expected {self.width}{self.expected}"
            )
        values = []
        for col, cell in enumerate(cells):
            try:
                values.append(self.number(cell))
            except ValueError:
                name = self.label(col)
                raise InputFormatError(
                    f"{where}: column {col + 1} ({name!r}): text {cell.strip()!r} in a numeric cell"
                ) from None
        return values


def scan_rows(
    lines: Lines,
    start: int,
    *,
    sep: str,
    width: int,
    decimal: str,
    slow: LineReader,
    stop: int | None = None,
) -> Rows:
    """The table of ``lines`` from line index ``start`` to ``stop``: :func:`parse_numbers`, else ``slow``.

    ``sep``, ``width`` and ``decimal`` are the block's separator, cells per line and decimal mark;
    ``stop`` is the index of the line after the block when the reader knows it (None: the end of the
    file, or where ``slow`` ends it). A block of fewer than :data:`PARSE_BYTES` goes to ``slow``
    directly: a few thousand lines take milliseconds, less than importing pandas.
    """
    if not lines.has(start) or (stop is not None and start >= stop):
        return Rows(np.zeros((0, width)), np.zeros(0, dtype=np.int64), start)
    raw = lines.raw(start, stop)
    values = parse_numbers(raw, sep=sep, width=width, decimal=decimal) if len(raw) >= PARSE_BYTES else None
    # the parser splits lines as Lines does and refuses blank and ragged ones: a row is a line
    if values is not None and (stop is None or values.shape[0] == min(stop, len(lines)) - start):
        end = start + values.shape[0]
        return Rows(values, np.arange(start + 1, end + 1, dtype=np.int64), end)
    end = len(lines) if stop is None else min(stop, len(lines))
    return _pieces(lines, start, end, len(raw), sep=sep, width=width, decimal=decimal, slow=slow)


def _pieces(
    lines: Lines, start: int, end: int, size: int, *, sep: str, width: int, decimal: str, slow: LineReader
) -> Rows:
    """A block the parser refused (or did not try: ``size`` bytes): a large one parsed again in pieces
    of about :data:`PIECE_BYTES`, only the refused pieces read by ``slow``."""
    step = end - start if size < PARSE_BYTES else max(1000, (end - start) * PIECE_BYTES // size)
    parts: list[tuple[NDArray, NDArray]] = []
    for a in range(start, end, step):
        b = min(a + step, end)
        got = (
            None
            if b - a == end - start
            else parse_numbers(lines.raw(a, b), sep=sep, width=width, decimal=decimal)
        )
        if got is not None and got.shape[0] == b - a:
            parts.append((got, np.arange(a + 1, b + 1, dtype=np.int64)))
            continue
        got, numbers, stop_at = slow(a, lines[a:b])
        parts.append((got.reshape(-1, width), numbers.astype(np.int64)))
        if stop_at is not None:
            end = stop_at
            break
    table = np.asfortranarray(np.concatenate([p[0] for p in parts]))
    return Rows(table, np.concatenate([p[1] for p in parts]), end)
