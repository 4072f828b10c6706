"""The numeric block of a text export, parsed by pandas' C parser; line by line only when it fails.

A reader hands :func:`scan_rows` the line where its table starts (and, when it knows it, where it
ends) and its own line-by-line reading of a block (:class:`LineReader`). A block of at least
:data:`PARSE_BYTES` bytes goes first to
:func:`parse_numbers`: ``pandas.read_csv`` with its C engine, every column float64 (no type
inference), no quoting, no header, no index, and only the empty cell and the plain NaN spellings as
NaN. Since pandas 3.1 every float conversion of that parser is correctly rounded (fast_float), so
each sample is Python's :func:`float` of its cell bit for bit. What pandas would read differently
from :func:`float` never reaches it or is refused after it: a block with ``true``/``false`` (pandas
reads them as 1/0), rows that pandas pads with NaN (fewer cells) or cuts (a first row too long), a
row of empty cells only (a blank line: the reader decides what it means); and it refuses some cells
that :func:`float` reads (``-nan``, underscores, non-ASCII digits, a point in a decimal-comma file,
quoted cells) and rows of more cells (``tests/replay/test_numbers.py``). Then, and only then, the
reader's own code reads the block line by line: it reads those cells as :func:`float` does, skips
what its layout allows, and names the offending line in every error.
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

__all__ = ["NAN_WORDS", "PARSE_BYTES", "LineReader", "Rows", "parse_numbers", "scan_rows"]

#: the cells pandas is told are NaN: the empty cell and spellings whose :func:`float` is the
#: positive quiet NaN (``-nan``, whose sign bit is set, is left to the reader's own code)
NAN_WORDS = ("", "nan", "NaN", "NAN", "+nan", "+NaN", "+NAN")
#: smaller blocks are read by the reader's own code (as fast as the parser there, and no pandas import)
PARSE_BYTES = 256 << 10
#: a large block the parser refused is parsed again in pieces of about this size
PIECE_BYTES = 1 << 20
#: blocks of more bytes are parsed in two halves at once (pandas' parser releases the GIL)
SPLIT_BYTES = 8 << 20
#: letters of ``true``/``false`` (any case), which pandas would read as 1.0/0.0: never in a number
_BOOL_LETTERS = (b"u", b"U", b"l", b"L")
#: what pandas is told is NaN: :data:`NAN_WORDS`, and ``true``/``false`` in every case, which it
#: would otherwise read as 1/0 (a NaN then sends the block to the check for those words)
_NA_WORDS = NAN_WORDS + tuple(
    "".join(c.upper() if m >> k & 1 else c for k, c in enumerate(word))
    for word in ("true", "false")
    for m in range(1 << len(word))
)


def parse_numbers(raw: bytes | memoryview, *, sep: str, width: int, decimal: str = ".") -> NDArray | None:
    """The values of a block of lines of plain numbers, shape (n_rows, width), or None.

    Each value is :func:`float` of its cell (a decimal comma read as a point), NaN for an empty
    cell. None when the block is left to the reader: a row of another number of cells, a cell that
    is not a number to pandas, a ``true``/``false``, or a row of empty cells only (a blank line).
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
    if width < 1 or not len(raw):
        return None
    import pandas as pd

    parts = _halves(memoryview(raw))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", pd.errors.ParserWarning)  # also checked: see _first_row_fits
            with ThreadPoolExecutor(1) as pool:
                later = [pool.submit(_columns, part, sep, width, decimal) for part in parts[1:]]
                pieces = [_columns(parts[0], sep, width, decimal), *(f.result() for f in later)]
    except (ValueError, pd.errors.ParserWarning):  # refused: the reader reads the lines itself
        return None
    out = np.empty((sum(p[0].size for p in pieces), width), order="F")
    for k in range(width):
        np.concatenate([p[k] for p in pieces], out=out[:, k])
    if np.isnan(out.min(initial=0.0)) and (_booleans(raw) or _padded(raw, out, sep)):
        return None
    return out


def _halves(raw: memoryview) -> list[memoryview]:
    """A large block cut in two at a line end near its middle (parsed in two threads), else itself."""
    mid = len(raw) // 2
    if len(raw) < SPLIT_BYTES:
        return [raw]
    lf = np.flatnonzero(np.frombuffer(raw, dtype=np.uint8, count=min(1 << 20, mid), offset=mid) == 10)
    cut = mid + int(lf[0]) + 1 if lf.size else len(raw)
    return [raw[:cut], raw[cut:]] if cut < len(raw) else [raw]


def _columns(raw: memoryview, sep: str, width: int, decimal: str) -> list[NDArray]:
    """The float64 columns pandas' C parser reads from the lines ``raw`` (see :func:`parse_numbers`).

    Raises
    ------
    ValueError
        If pandas refuses the block, or it has another number of columns.
    """
    import pandas as pd

    if not _first_row_fits(raw, sep, width):
        raise ValueError("a first row of more cells")  # pandas would cut it (with a mere warning)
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
        """The next ``size`` bytes (all that is left when ``size`` < 0).

        Parameters
        ----------
        size : int, optional
            Bytes asked for.
        """
        a = self._at
        self._at = len(self._raw) if size is None or size < 0 else min(len(self._raw), a + size)
        return self._raw[a : self._at].tobytes()

    def __iter__(self) -> Iterator[bytes]:
        return iter(self.read, b"")


def _booleans(raw: bytes | memoryview) -> bool:
    """Whether the block may hold ``true``/``false`` (told NaN to pandas, which reads them as 1/0)."""
    data = bytes(raw)  # a copy, only for a block with NaN (a memoryview is searched byte by byte)
    return any(letter in data for letter in _BOOL_LETTERS)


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
    """What :func:`scan_rows` read: values, the file line of each row, where it stopped."""

    #: shape (n_rows, width)
    values: NDArray
    #: 1-based file line of each row, shape (n_rows,)
    lines: NDArray
    #: index of the line after the block (len(lines) at the end of the file)
    stop: int


@dataclass(frozen=True)
class LineReader:
    """A reader's own line-by-line reading of a block, when the parser refused it.

    Called as ``reader(first_index, lines) -> (values (k, width), line numbers (k,), stop index or
    None)``: a line that ``stop`` accepts ends the block there; blank lines are skipped; each other
    line is split into cells, shown to ``inspect`` (which may take a comment cell out), stripped of
    empty cells beyond ``width``, and read with ``number``. A row of another width, or a cell that
    ``number`` refuses, is one error naming the file, the line and the column.
    """

    #: the file, for messages
    path: Path
    #: cells per row
    width: int
    #: ``split(line) -> cells``
    split: Callable[[str], list[str]]
    #: ``number(cell) -> value``, raising ValueError for text
    number: Callable[[str], float]
    #: ``label(column) -> name`` for messages
    label: Callable[[int], str]
    #: what the width is, for the ragged-row message (``" (the column line, line 22)"``)
    expected: str = ""
    #: ``stop(line)``: the line ends the block
    stop: Callable[[str], bool] | None = None
    #: ``inspect(line_number, cells) -> cells``: sees every row before it is read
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
        try:
            return [self.number(c) for c in cells]
        except ValueError:
            col = next(c for c, cell in enumerate(cells) if not _reads(self.number, cell))
            text = cells[col].strip()
            raise InputFormatError(
                f"{where}: column {col + 1} ({self.label(col)!r}): text {text!r} in a numeric cell"
            ) from None


def _reads(number: Callable[[str], float], cell: str) -> bool:
    try:
        number(cell)
    except ValueError:
        return False
    return True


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
    """Read the table from line index ``start`` to ``stop``: :func:`parse_numbers`, else ``slow``.

    A block of fewer than :data:`PARSE_BYTES` bytes goes to ``slow`` directly: for a few thousand
    lines the reader's own reading takes milliseconds, less than importing pandas.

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
    slow : LineReader
        The reader's own reading of the lines, used when the parser refuses them.
    stop : int or None, optional
        0-based index of the line after the block, when the reader knows it; None for the end of
        the file (``slow`` may still end the block earlier).

    Returns
    -------
    Rows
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
    of about :data:`PIECE_BYTES`, only the refused pieces read by ``slow`` (see :func:`scan_rows`)."""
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
