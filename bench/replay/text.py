"""Text of lab exports: decoding, lines, number cells, time stamps and unit labels.

The rules every text reader shares, written once: a file is decoded as UTF-8 (a BOM is dropped and
noted), else as cp1252 (LabVIEW writes the Windows code page), else Latin-1, and line by line when
UTF-8 text sits beside lines that are not; a line ends at LF, CRLF or a lone CR, and lines are
numbered from 1 in every message. A number cell is :func:`float` of its text (a decimal comma read as
a point), so a sample equals its decimal text bit for bit; an empty cell is a missing sample (NaN).
NI's time stamps become ISO 8601 in the local time they were written in.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from decimal import ROUND_HALF_EVEN, Decimal
from functools import cached_property
from pathlib import Path
from typing import overload

import numpy as np

from bench.errors import InputFormatError
from bench.units import UNIT_LABELS

__all__ = [
    "NAN",
    "Lines",
    "TextFile",
    "canonical_unit",
    "cell_number",
    "decode",
    "parse_stamp",
    "read_text",
    "sniff_decimal",
    "split_quoted",
]

NAN = math.nan

#: bytes of a UTF-8 byte-order mark
BOM = b"\xef\xbb\xbf"
_INDEX_BLOCK = 1 << 16  # bytes indexed first; then as many as are already indexed (doubling)


class Lines(Sequence[str]):
    """The lines of a text export held as bytes, decoded on access (without their line ends).

    A line ends at LF, CRLF or a lone CR, as pandas' parser sees it, so a block of lines handed to it
    as bytes (:meth:`raw`) parses into one row per line. Line starts are indexed when first asked for,
    a block of bytes at a time, and the lines are counted only when :func:`len` is asked: a reader that
    reads the head and hands the rest to the parser indexes only the head.
    """

    def __init__(self, data: bytes, encoding: str) -> None:
        #: the text's bytes (a byte-order mark removed)
        self.data = data
        #: codec of :attr:`data`
        self.encoding = encoding
        self._view = np.frombuffer(data, dtype=np.uint8)
        self._starts = np.zeros(1 if data else 0, dtype=np.int64)  # starts of lines 0 .. k-1 known
        self._scanned = 0  # bytes scanned for line ends

    @cached_property
    def has_cr(self) -> bool:
        """Whether any line ends in CR (CRLF or alone)."""
        return b"\r" in self.data

    @cached_property
    def ends(self) -> tuple[int, int, int]:
        """How many lines end in LF alone, in CR LF, in CR alone."""
        lf = self.data.count(b"\n")
        if not self.has_cr:
            return lf, 0, 0
        crlf = self.data.count(b"\r\n")
        return lf - crlf, crlf, self.data.count(b"\r") - crlf

    @cached_property
    def _count(self) -> int:
        return sum(self.ends) + (1 if self.data[-1:] not in (b"", b"\n", b"\r") else 0)

    def __len__(self) -> int:
        return self._count

    def __bool__(self) -> bool:
        return bool(self.data)

    def _index(self, i: int) -> None:
        """Extend the index of line starts until line ``i`` (or the end) is known."""
        size = len(self.data)
        while self._starts.size <= i and self._scanned < size:
            a = self._scanned
            b = min(size, a + max(_INDEX_BLOCK, a))
            block = self._view[a : b + 1]  # one more byte: a CR ending the block may start a CRLF
            lf = np.flatnonzero(block[: b - a] == 10)
            cr = np.flatnonzero(block[: b - a] == 13)
            lone = cr[np.append(block, 0)[cr + 1] != 10]  # CRs not followed by LF (0 past the end)
            new = np.union1d(lf, lone) + (a + 1)
            self._starts = np.concatenate([self._starts, new[new < size]])
            self._scanned = b

    def has(self, i: int) -> bool:
        """Whether line ``i`` (0-based) exists; the file is indexed up to it, not counted."""
        self._index(i)
        return 0 <= i < self._starts.size

    def offset(self, i: int) -> int:
        """Byte offset where line ``i`` (0-based) starts; the end of the text past the last line."""
        return int(self._starts[i]) if self.has(i) else len(self.data)

    def raw(self, i: int, j: int | None = None) -> memoryview:
        """The bytes of lines ``i`` to ``j - 1`` (to the end when ``j`` is None), with their ends."""
        end = len(self.data) if j is None else self.offset(j)
        return memoryview(self.data)[self.offset(i) : end]

    def last(self, n: int) -> list[str]:
        """The last ``n`` lines (fewer in a shorter text), found from the end of the bytes: no index of
        the lines before them is built."""
        end = len(self.data)
        if self.data.endswith(b"\n") or self.data.endswith(b"\r"):
            end -= 2 if self.data.endswith(b"\r\n") else 1
        start = pos = end
        for _ in range(n):
            lf = self.data.rfind(b"\n", 0, pos)  # (a CR is looked for only in a text that has one)
            start = max(lf, self.data.rfind(b"\r", max(lf, 0), pos)) if self.has_cr else lf
            if start < 0:
                break
            pos = start - 1 if self.data[start - 1 : start + 1] == b"\r\n" else start  # CRLF: one end
        text = self.data[start + 1 : end]
        decoded = _per_line(text) if self.encoding == BY_LINE else text.decode(self.encoding, "replace")
        return re.split(r"\r\n|\r|\n", decoded)[-n:] if self.data else []

    def _line(self, i: int) -> str:
        raw = self.data[self.offset(i) : self.offset(i + 1)]
        line = _per_line(raw) if self.encoding == BY_LINE else raw.decode(self.encoding)
        line = line.removesuffix("\n")
        return line.removesuffix("\r")

    @overload
    def __getitem__(self, index: int) -> str: ...
    @overload
    def __getitem__(self, index: slice) -> list[str]: ...
    def __getitem__(self, index: int | slice) -> str | list[str]:
        if isinstance(index, slice):
            start, stop = index.start or 0, index.stop
            if index.step in (None, 1) and start >= 0 and stop is not None and stop >= 0:
                self._index(stop - 1)  # a head of the file: no need to count all its lines
                return [self._line(k) for k in range(start, min(stop, self._starts.size))]
            return [self._line(k) for k in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not self.has(index):
            raise IndexError("line index out of range")
        return self._line(index)


@dataclass
class TextFile:
    """A decoded text export: its lines and how it was read."""

    #: the file
    path: Path
    #: lines in file order (line number = index + 1)
    lines: Lines
    #: codec used: "utf-8", "cp1252", "latin-1", or :data:`BY_LINE` (UTF-8 but for some lines)
    encoding: str
    #: "LF", "CRLF", "CR", "mixed ..." or "none" (a single line without end)
    newline: str
    #: observations for the record's metadata
    notes: list[str] = field(default_factory=list)


def decode(raw: bytes) -> tuple[str, str, bool]:
    """The text of the bytes ``raw`` of a text export, its encoding and whether a BOM was dropped.

    UTF-8 (after dropping a byte-order mark), else cp1252, else latin-1 (which never fails).
    """
    bom = raw.startswith(BOM)
    raw = raw.removeprefix(BOM)
    encoding = _encoding(raw)
    if encoding == BY_LINE:
        return "".join(_per_line(line) for line in raw.splitlines(keepends=True)), encoding, bom
    return raw.decode(encoding), encoding, bom


#: the encoding of a file that is UTF-8 but for some lines (a script's UTF-8 header on a LabVIEW
#: cp1252 file): each line is decoded as UTF-8, else as cp1252, else as latin-1
BY_LINE = "utf-8, cp1252 by line"
_UTF8_SEQUENCE = re.compile(rb"[\xc2-\xf4][\x80-\xbf]+")


def _encoding(raw: bytes) -> str:
    if raw.isascii():
        return "utf-8"
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError:
        pass
    else:
        return "utf-8"
    if _UTF8_SEQUENCE.search(raw):  # UTF-8 text beside bytes that are not: decided line by line
        return BY_LINE
    try:
        raw.decode("cp1252")
    except UnicodeDecodeError:
        return "latin-1"
    return "cp1252"


def _per_line(raw: bytes) -> str:
    for encoding in ("utf-8", "cp1252"):
        try:
            return raw.decode(encoding)
        except UnicodeDecodeError:
            continue
    return raw.decode("latin-1")


def read_text(path: Path, seen: Callable[[bytes], None] | None = None) -> TextFile:
    """Read the text export ``path``, keeping line numbers (lines are decoded on access).

    ``seen(content)`` is called with the file's bytes as soon as they are read (the import hashes them
    meanwhile). Raises InputFormatError if the file cannot be read or has NUL bytes in its first 64 KiB.
    """
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    if seen is not None:
        seen(raw)
    if b"\x00" in raw[:65536]:
        raise InputFormatError(f"{path}: line 1: binary content (NUL bytes), not a text export")
    bom = raw.startswith(BOM)
    raw = raw.removeprefix(BOM)
    lines = Lines(raw, _encoding(raw))
    lf, crlf, lone_cr = lines.ends if lines.has_cr else (int(b"\n" in raw), 0, 0)  # LF only: not counted
    kinds = [k for k, n in (("LF", lf), ("CRLF", crlf), ("CR", lone_cr)) if n]
    newline = "none" if not kinds else (kinds[0] if len(kinds) == 1 else "mixed " + "/".join(kinds))
    out = TextFile(path=path, lines=lines, encoding=lines.encoding, newline=newline)
    if bom:
        out.notes.append("UTF-8 byte-order mark dropped")
    if lines.encoding != "utf-8":
        out.notes.append(f"text decoded as {lines.encoding} (not valid UTF-8)")
    if lone_cr and (lf or crlf):
        first = raw.find(b"\r")
        while raw[first + 1 : first + 2] == b"\n":
            first = raw.find(b"\r", first + 1)
        where = raw.count(b"\n", 0, first) + raw.count(b"\r", 0, first) - raw.count(b"\r\n", 0, first) + 1
        out.notes.append(
            f"line {where} ends in a lone CR (old Mac line end) in a file of {kinds[0]} line ends: "
            "read as a line end"
        )
    return out


_COMMA_DECIMAL = re.compile(r"^[+-]?\d+,\d+(?:[eE][+-]?\d+)?$")
_POINT_DECIMAL = re.compile(r"^[+-]?\d*\.\d+(?:[eE][+-]?\d+)?$")


def sniff_decimal(cells: list[str], declared: str | None = None) -> str:
    """The decimal mark of number ``cells``: ``","`` if any is ``d,d`` (and none ``d.d``), and vice versa.

    Cells that show neither (integers, ``NaN``), or both, leave the ``declared`` mark (default ``"."``).

    Examples
    --------
    >>> sniff_decimal(["1,5", "2"]), sniff_decimal(["0.25"], ","), sniff_decimal(["3"], ",")
    (',', '.', ',')
    """
    comma = any(_COMMA_DECIMAL.match(c) for c in cells)
    point = any(_POINT_DECIMAL.match(c) for c in cells)
    if comma != point:
        return "," if comma else "."
    return declared or "."


def cell_number(cell: str, decimal: str = ".") -> float:
    """The value of one number ``cell``: :func:`float` of its text, ``decimal`` comma allowed; empty is NaN.

    Raises ValueError if the text is not a number (the caller names the file, line and column).

    Examples
    --------
    >>> cell_number("3,906250E-5", ","), cell_number("-Inf"), cell_number("")
    (3.90625e-05, -inf, nan)
    """
    cell = cell.strip()
    if not cell:
        return NAN
    return float(cell.replace(",", ".") if decimal == "," else cell)


def split_quoted(line: str, delimiter: str, where: str = "") -> list[str]:
    """The cells of a CSV ``line`` split by ``delimiter``, cells possibly quoted (``"a;b"`` is one cell).

    A lone carriage return or a broken quote is an InputFormatError, its message begun by ``where``
    (``"file: line N"``).
    """
    try:
        return next(csv.reader([line], delimiter=delimiter))
    except csv.Error as err:
        prefix = f"{where}: " if where else ""
        raise InputFormatError(f"{prefix}a lone carriage return or a broken quote in a line: {err}") from err


_DATE_YMD = re.compile(r"(\d{4})[/-](\d{1,2})[/-](\d{1,2})")
_DATE_MDY = re.compile(r"(\d{1,2})/(\d{1,2})/(\d{2,4})")
_DATE_DMY = re.compile(r"(\d{1,2})\.(\d{1,2})\.(\d{4}|\d{2}(?!\d))")  # 07.02.2024: Windows, de/pt-BR
_TIME = re.compile(r"(\d{1,2}):(\d{2})(?::(\d{2})(?:[.,](\d+))?)?(?:\s*([AaPp][Mm]))?")


def parse_stamp(date: str, time: str = "") -> tuple[str, bool]:
    """An NI ``date`` and ``time`` of day as ISO 8601 (local time, no offset): ``(iso, unset)``.

    Accepts ``YYYY/MM/DD``, ``M/D/YYYY``, ``MM/DD/YY`` and ``DD.MM.YYYY`` (a German or Brazilian
    Windows) dates and ``HH:MM:SS[.,fraction]`` times
    with an optional ``AM``/``PM``, in either order and in one string or two. ``unset`` is true for
    a stamp within a day of LabVIEW's epoch (1904-01-01 UTC shown in a local zone, e.g.
    ``1903/12/31 19:00:00`` or ``12/31/03 16:00:00``): a t0 nobody set. ``("", False)`` when no date
    is found. Fractions are rounded (not truncated) to the microsecond.

    Examples
    --------
    >>> parse_stamp("2013/02/19", "09:51:40,7271890640258789063")
    ('2013-02-19T09:51:40.727189', False)
    >>> parse_stamp("5:10:50.318083868749 PM 12/10/2014")
    ('2014-12-10T17:10:50.318084', False)
    >>> parse_stamp("07.02.2024 15:58:30,500000")
    ('2024-02-07T15:58:30.500000', False)
    >>> parse_stamp("12/31/03", "16:00:00")
    ('1903-12-31T16:00:00', True)
    """
    text = f"{date} {time}".strip()
    if m := _DATE_YMD.search(text):
        year, month, day = int(m[1]), int(m[2]), int(m[3])
    elif m := _DATE_MDY.search(text):
        month, day, year = int(m[1]), int(m[2]), int(m[3])
        if len(m[3]) == 2:  # two-digit years: 12/31/03 is LabVIEW's 1904 epoch seen from the Americas
            year += 1900 if (year == 3 and (month, day) == (12, 31)) else 2000
    elif m := _DATE_DMY.search(text):
        day, month, year = int(m[1]), int(m[2]), int(m[3])
        year += 2000 if len(m[3]) == 2 else 0
    else:
        return "", False
    hour = minute = second = micro = 0
    if t := _TIME.search(text[: m.start()] + " " + text[m.end() :]):
        hour, minute, second = int(t[1]), int(t[2]), int(t[3] or 0)
        micro = int((Decimal("0." + (t[4] or "0")) * 1_000_000).to_integral_value(ROUND_HALF_EVEN))
        if t[5]:
            hour = hour % 12 + (12 if t[5].lower() == "pm" else 0)
    if not (1 <= month <= 12 and 1 <= day <= 31 and hour < 24 and minute < 60 and second < 61):
        return "", False
    try:
        stamp = datetime(year, month, day, hour, minute, min(second, 59)) + timedelta(microseconds=micro)
    except ValueError:
        return "", False
    return stamp.isoformat(), (year, month, day) in ((1903, 12, 31), (1904, 1, 1))


_UNIT_IN_LABEL = re.compile(r"[(\[]\s*([^()\[\]]+?)\s*[)\]]\s*$")


def canonical_unit(label: str) -> str:
    """The unit bench uses for a file's unit ``label``: ``"V"``, ``"g"``, ``"m/s^2"``, else the label.

    A unit in parentheses or brackets at the end is taken (``"Acceleration (g)"`` -> ``"g"``);
    an empty label stays empty (unknown).

    Examples
    --------
    >>> canonical_unit("Acceleration (g)"), canonical_unit("Volts"), canonical_unit("Newtons")
    ('g', 'V', 'Newtons')
    """
    text = label.strip()
    m = _UNIT_IN_LABEL.search(text)
    if m and m[1].strip().lower() in UNIT_LABELS:
        text = m[1].strip()
    return UNIT_LABELS.get(text.lower(), text)
