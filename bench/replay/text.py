"""Text of lab exports: decoding, lines, number cells, time stamps and unit labels.

The rules every text reader shares, written once: a file is decoded as UTF-8 (a BOM is dropped and
noted), else as cp1252 (LabVIEW writes the Windows code page), else Latin-1; lines end in LF or CRLF
and are numbered from 1 in every message. A number cell is read with Python's :func:`float` of its
text (after turning a decimal comma into a point), so a sample equals its decimal text bit for bit;
an empty cell is a missing sample (NaN). Time stamps in NI's several spellings become ISO 8601
strings in the local time they were written in.

Files of :data:`STREAM_BYTES` or more are not decoded whole: :func:`read_text` maps them and counts
their lines (:class:`MappedLines` finds a line's start when it is asked for, from the nearest known
one), the readers take the lines they need and parse the numeric block in chunks of bytes
(:mod:`bench.replay.table`), so the text held at any time is bounded by a few chunks; a
``progress(done_bytes, total_bytes)`` callback is told as chunks are read.
"""

from __future__ import annotations

import bisect
import codecs
import math
import mmap
import os
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import overload

import numpy as np

from bench.errors import InputFormatError
from bench.units import UNIT_LABELS

__all__ = [
    "NAN",
    "STREAM_BYTES",
    "MappedLines",
    "Progress",
    "TextFile",
    "canonical_unit",
    "cell_number",
    "decode",
    "parse_stamp",
    "read_text",
    "sniff_decimal",
]

NAN = math.nan

#: bytes of a UTF-8 byte-order mark
BOM = b"\xef\xbb\xbf"
#: files this large or larger are mapped and read in chunks instead of decoded whole
STREAM_BYTES = 8 * 1024 * 1024
#: ``progress(done_bytes, total_bytes)``, called as a large file is read
Progress = Callable[[int, int], None]
_INDEX_BLOCK = 1 << 20


class MappedLines(Sequence[str]):
    """The lines of a memory-mapped text file, decoded on access (no end-of-line characters).

    Behaves like the ``list[str]`` that :func:`read_text` makes of a small file (same lines, same
    numbering), but holds only the file map, the line count and the start offsets of the lines
    looked at lately: a line's start is found from the nearest known one (a *mark*) by scanning
    forward, so reading the file's head, a chunk after a mark or the lines in order costs no index
    of the whole file. :func:`bench.replay.table.scan_rows` reads the numeric block by byte ranges
    and marks the line each range starts with.
    """

    def __init__(
        self,
        mm: mmap.mmap,
        path: Path,
        *,
        first: int,
        count: int,
        encoding: str,
        progress: Progress | None = None,
    ) -> None:
        self._mm = mm
        #: the mapped file
        self.path = path
        #: byte offset where the text ends (the file size)
        self.end = len(mm)
        self._count = count
        self.encoding = encoding
        self.progress = progress
        self._done = 0
        self._marks = [0, count]  # line indexes with a known start offset, sorted
        self._offsets = [first, self.end]
        self._block_first = 0  # starts of the lines of the last scanned block
        self._block = np.array([first], dtype=np.int64)

    def __len__(self) -> int:
        return self._count

    def mark(self, i: int, offset: int) -> None:
        """Record that line ``i`` starts at byte ``offset``."""
        k = bisect.bisect_left(self._marks, i)
        if k < len(self._marks) and self._marks[k] == i:
            return
        self._marks.insert(k, i)
        self._offsets.insert(k, offset)

    def offset(self, i: int) -> int:
        """Byte offset where line ``i`` starts (the end of the text for ``i == len(self)``)."""
        if not 0 <= i <= self._count:
            raise IndexError("line index out of range")
        k = i - self._block_first
        if 0 <= k < self._block.size:
            return int(self._block[k])
        m = bisect.bisect_right(self._marks, i) - 1
        line, pos = self._marks[m], self._offsets[m]
        if line == i:
            return pos
        view = np.frombuffer(self._mm, dtype=np.uint8)
        scan = pos
        while True:  # scan forward from the mark, a block at a time, marking where each block ends
            block = view[scan : scan + _INDEX_BLOCK]
            ends = np.flatnonzero(block == 10) + (scan + 1)
            starts = np.concatenate([[pos], ends[ends < self.end]]).astype(np.int64)
            if i < line + starts.size:
                self._block_first, self._block = line, starts
                return int(starts[i - line])
            line, pos = line + starts.size - 1, int(starts[-1])
            scan += block.size
            self.mark(line, pos)

    def find_newline(self, pos: int) -> int:
        """Offset of the first LF at or after byte ``pos``, -1 if none."""
        return self._mm.find(b"\n", pos)

    def bytes_at(self, a: int, b: int) -> bytes:
        """Bytes ``a`` to ``b`` of the file."""
        return self._mm[a:b]

    def report(self, done: int) -> None:
        """Tell :attr:`progress` that the text up to byte ``done`` has been read."""
        if self.progress is not None and done > self._done:
            self._done = done
            self.progress(done, self.end)

    def raw(self, i: int, j: int) -> bytes:
        """The bytes of lines ``i`` to ``j - 1`` with their ends (``j`` is clipped to the line count)."""
        j = min(j, len(self))
        if i >= j:
            return b""
        a, b = self.offset(i), self.offset(j)
        self.report(b)
        return self._mm[a:b]

    def decode_block(self, raw: bytes) -> list[str]:
        """Lines of a :meth:`raw` block, decoded, ends removed (as in :func:`read_text`)."""
        text = raw.decode(self.encoding)
        lines = text.split("\n")
        if lines and lines[-1] == "":
            lines.pop()
        return [line[:-1] if line.endswith("\r") else line for line in lines]

    @overload
    def __getitem__(self, index: int) -> str: ...
    @overload
    def __getitem__(self, index: slice) -> list[str]: ...
    def __getitem__(self, index: int | slice) -> str | list[str]:
        if isinstance(index, slice):
            start, stop, step = index.indices(len(self))
            if step != 1:
                return [self[k] for k in range(start, stop, step)]
            return self.decode_block(self.raw(start, stop))
        n = len(self)
        if index < 0:
            index += n
        if not 0 <= index < n:
            raise IndexError("line index out of range")
        a, b = self.offset(index), self.offset(index + 1)
        line = self._mm[a:b].decode(self.encoding)
        if line.endswith("\n"):
            line = line[:-1]
        return line[:-1] if line.endswith("\r") else line

    def __iter__(self) -> Iterator[str]:
        for i in range(0, len(self), 4096):
            yield from self[i : i + 4096]


def raw_lines(lines: Sequence[str], i: int, j: int) -> bytes:
    """Bytes of lines ``i`` to ``j - 1``, each ending in LF or CRLF; ASCII text is what the fast parser
    needs, so a small file's lines are simply re-encoded (non-ASCII bytes make it fall back)."""
    if isinstance(lines, MappedLines):
        return lines.raw(i, j)
    block = lines[i:j]
    return ("\n".join(block) + "\n").encode("utf-8") if block else b""


def block_lines(lines: Sequence[str], i: int, j: int, raw: bytes) -> list[str]:
    """Lines ``i`` to ``j - 1`` as strings, decoding ``raw`` (from :func:`raw_lines`) when mapped.

    Parameters
    ----------
    lines : sequence of str
        The file's lines (a :class:`MappedLines` for a large file).
    i, j : int
        0-based first line and the one after the last.
    raw : bytes
        Those lines' bytes, from :func:`raw_lines`; used only for a mapped file.
    """
    if isinstance(lines, MappedLines):
        return lines.decode_block(raw)
    return list(lines[i:j])


@dataclass
class TextFile:
    """A decoded text export: its lines (no end-of-line characters) and how it was read."""

    #: the file
    path: Path
    #: lines without their LF/CRLF, in file order (line number = index + 1); a
    #: :class:`MappedLines` for large files
    lines: Sequence[str]
    #: codec used: "utf-8", "cp1252" or "latin-1"
    encoding: str
    #: "LF", "CRLF" or "none" (a single line without end)
    newline: str
    #: a UTF-8 byte-order mark was present (and dropped)
    bom: bool = False
    #: observations for the record's metadata
    notes: list[str] = field(default_factory=list)


def decode(raw: bytes) -> tuple[str, str, bool]:
    """Decode bytes of a text export: (text, encoding, had_bom).

    UTF-8 (after dropping a byte-order mark), else cp1252, else latin-1 (which never fails).

    Parameters
    ----------
    raw : bytes
        The file's content.

    Returns
    -------
    text : str
    encoding : {"utf-8", "cp1252", "latin-1"}
    had_bom : bool
    """
    bom = raw.startswith(BOM)
    if bom:
        raw = raw[len(BOM) :]
    for encoding in ("utf-8", "cp1252"):
        try:
            return raw.decode(encoding), encoding, bom
        except UnicodeDecodeError:
            continue
    return raw.decode("latin-1"), "latin-1", bom


def _snapshot(path: Path) -> mmap.mmap:
    """The file's bytes in an anonymous map: a file that shrinks while it is read gives one line, not
    the SIGBUS a map of the file itself would raise (issue 16)."""
    with path.open("rb", buffering=0) as f:
        size = os.fstat(f.fileno()).st_size
        mm = mmap.mmap(-1, max(size, 1))
        view, done = memoryview(mm), 0
        while done < size and (got := f.readinto(view[done:size])):
            done += got
        view.release()
    if done < size:
        mm.close()
        raise InputFormatError(f"{path}: the file shrank from {size} to {done} bytes while it was read")
    return mm


def _map_text(path: Path, progress: Progress | None) -> TextFile:
    """Map a large text file: count its lines, find its encoding and line ends, decode nothing yet."""
    try:
        mm = _snapshot(path)
    except (OSError, ValueError) as err:
        raise InputFormatError(f"{path}: cannot read: {getattr(err, 'strerror', None) or err}") from err
    size = len(mm)
    if b"\x00" in mm[:65536]:
        raise InputFormatError(f"{path}: line 1: binary content (NUL bytes), not a text export")
    bom = mm[:3] == BOM
    view = np.frombuffer(mm, dtype=np.uint8)
    lf = crlf = 0
    has_cr = mm.find(b"\r") >= 0  # CRLF line ends are only counted when the file holds a CR at all
    utf8 = codecs.getincrementaldecoder("utf-8")()
    cp1252 = True
    ok_utf8 = True
    for a in range(0, size, _INDEX_BLOCK):
        block = view[a : a + _INDEX_BLOCK]
        lf += int(np.count_nonzero(block == 10))
        if has_cr:  # CR LF pairs ending in this block
            pair = view[max(a - 1, 0) : a + _INDEX_BLOCK]
            crlf += int(np.count_nonzero((pair[1:] == 10) & (pair[:-1] == 13)))
        if int(block.max()) < 0x80 and not (ok_utf8 and utf8.getstate()[0]):
            continue  # ASCII (and no UTF-8 sequence open): valid in every candidate encoding
        piece = mm[a : a + _INDEX_BLOCK]
        if ok_utf8:
            try:
                utf8.decode(piece, final=a + _INDEX_BLOCK >= size)
            except UnicodeDecodeError:
                ok_utf8 = False
        if not ok_utf8 and cp1252:
            try:
                piece.decode("cp1252")
            except UnicodeDecodeError:
                cp1252 = False
    del view
    if ok_utf8:
        try:
            utf8.decode(b"", final=True)
        except UnicodeDecodeError:
            ok_utf8 = False
    if not ok_utf8:  # cp1252 must hold for the whole file, so check the blocks already passed
        cp1252 = all(_decodes(mm[a : a + _INDEX_BLOCK], "cp1252") for a in range(0, size, _INDEX_BLOCK))
    encoding = "utf-8" if ok_utf8 else ("cp1252" if cp1252 else "latin-1")
    first = len(BOM) if bom else 0
    count = lf + (1 if size > first and mm[size - 1 : size] != b"\n" else 0)  # a last line without end
    newline = "none" if lf == 0 else ("CRLF" if crlf == lf else ("LF" if crlf == 0 else "mixed LF/CRLF"))
    if lf == 0 and mm.find(b"\r", first) >= 0:
        raise InputFormatError(
            f"{path}: line 1: classic Mac OS line ends (CR only) in a large file; convert them to LF first"
        )
    lines = MappedLines(mm, path, first=first, count=count, encoding=encoding, progress=progress)
    out = TextFile(path=path, lines=lines, encoding=encoding, newline=newline, bom=bom)
    if bom:
        out.notes.append("UTF-8 byte-order mark dropped")
    if encoding != "utf-8":
        out.notes.append(f"text decoded as {encoding} (not valid UTF-8)")
    out.notes.append(f"large file ({size / 1e6:.1f} MB) read in chunks")
    return out


def _decodes(raw: bytes, encoding: str) -> bool:
    try:
        raw.decode(encoding)
    except UnicodeDecodeError:
        return False
    return True


def read_text(path: Path, *, progress: Progress | None = None) -> TextFile:
    """Read and decode a text export, keeping line numbers (the file is only read).

    Files of :data:`STREAM_BYTES` or more are mapped instead (:class:`MappedLines`); ``progress``
    is then told how far the reading has come.

    Parameters
    ----------
    path : pathlib.Path
        The export.
    progress : callable or None, optional
        ``progress(done_bytes, total_bytes)`` [bytes], for mapped files.

    Returns
    -------
    TextFile

    Raises
    ------
    InputFormatError
        If the file cannot be read or holds NUL bytes in its first 64 KiB.
    """
    try:
        if path.stat().st_size >= STREAM_BYTES:
            return _map_text(path, progress)
        raw = path.read_bytes()
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    if b"\x00" in raw[:65536]:
        raise InputFormatError(f"{path}: line 1: binary content (NUL bytes), not a text export")
    text, encoding, bom = decode(raw)
    crlf = text.count("\r\n")
    lf = text.count("\n")
    cr_only = lf == 0 and text.count("\r") > 1  # classic Mac OS line ends
    if cr_only:
        text = text.replace("\r", "\n")
        lf = text.count("\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final end-of-line
    lines = [line[:-1] if line.endswith("\r") else line for line in lines]
    newline = "none" if lf == 0 else ("CRLF" if crlf == lf else ("LF" if crlf == 0 else "mixed LF/CRLF"))
    if cr_only:
        newline = "CR"
    out = TextFile(path=path, lines=lines, encoding=encoding, newline=newline, bom=bom)
    if bom:
        out.notes.append("UTF-8 byte-order mark dropped")
    if encoding != "utf-8":
        out.notes.append(f"text decoded as {encoding} (not valid UTF-8)")
    return out


_COMMA_DECIMAL = re.compile(r"^[+-]?\d+,\d+(?:[eE][+-]?\d+)?$")
_POINT_DECIMAL = re.compile(r"^[+-]?\d*\.\d+(?:[eE][+-]?\d+)?$")


def sniff_decimal(cells: list[str], declared: str | None = None) -> str:
    """The decimal separator of number cells: ``","`` if any cell is ``d,d``, ``"."`` if any is ``d.d``.

    Cells that show neither (integers, ``NaN``) leave the ``declared`` separator (default ``"."``).

    Examples
    --------
    >>> sniff_decimal(["1,5", "2"]), sniff_decimal(["0.25"], ","), sniff_decimal(["3"], ",")
    (',', '.', ',')
    """
    comma = any(_COMMA_DECIMAL.match(c) for c in cells)
    point = any(_POINT_DECIMAL.match(c) for c in cells)
    if comma and not point:
        return ","
    if point and not comma:
        return "."
    return declared or "."


def cell_number(cell: str, decimal: str = ".") -> float:
    """The value of one number cell: ``float()`` of its text, decimal comma allowed; empty is NaN.

    Raises
    ------
    ValueError
        If the text is not a number (the caller names the file, line and column).

    Examples
    --------
    >>> cell_number("3,906250E-5", ","), cell_number("-Inf"), cell_number("")
    (3.90625e-05, -inf, nan)
    """
    cell = cell.strip()
    if not cell:
        return NAN
    if decimal == ",":
        cell = cell.replace(",", ".")
    return float(cell)


_DATE_YMD = re.compile(r"(\d{4})[/-](\d{1,2})[/-](\d{1,2})")
_DATE_MDY = re.compile(r"(\d{1,2})/(\d{1,2})/(\d{2,4})")
_TIME = re.compile(r"(\d{1,2}):(\d{2})(?::(\d{2})(?:[.,](\d+))?)?(?:\s*([AaPp][Mm]))?")


def parse_stamp(date: str, time: str = "") -> tuple[str, bool]:
    """An NI date and time of day as ISO 8601 (local time, no offset): ``(iso, unset)``.

    Accepts ``YYYY/MM/DD``, ``M/D/YYYY`` and ``MM/DD/YY`` dates and ``HH:MM:SS[.,fraction]`` times
    with an optional ``AM``/``PM``, in either order and in one string or two. ``unset`` is true for
    a stamp within a day of LabVIEW's epoch (1904-01-01 UTC shown in a local zone, e.g.
    ``1903/12/31 19:00:00`` or ``12/31/03 16:00:00``): a t0 nobody set. Returns ``("", False)`` when
    no date is found. Fractions beyond microseconds are truncated (the text is kept elsewhere).

    Examples
    --------
    >>> parse_stamp("2013/02/19", "09:51:40,7271890640258789063")
    ('2013-02-19T09:51:40.727189', False)
    >>> parse_stamp("5:10:50.318083868749 PM 12/10/2014")
    ('2014-12-10T17:10:50.318083', False)
    >>> parse_stamp("12/31/03", "16:00:00")
    ('1903-12-31T16:00:00', True)
    """
    text = f"{date} {time}".strip()
    m = _DATE_YMD.search(text)
    if m:
        year, month, day = int(m[1]), int(m[2]), int(m[3])
    else:
        m = _DATE_MDY.search(text)
        if not m:
            return "", False
        month, day, year = int(m[1]), int(m[2]), int(m[3])
        if len(m[3]) == 2:
            # two-digit years: 12/31/03 is LabVIEW's 1904 epoch seen from the Americas
            year += 1900 if (year == 3 and (month, day) == (12, 31)) else 2000
    rest = text[: m.start()] + " " + text[m.end() :]
    hour = minute = second = micro = 0
    t = _TIME.search(rest)
    if t:
        hour, minute = int(t[1]), int(t[2])
        second = int(t[3] or 0)
        micro = int((t[4] or "0")[:6].ljust(6, "0"))
        if t[5]:
            hour = hour % 12 + (12 if t[5].lower() == "pm" else 0)
    if not (1 <= month <= 12 and 1 <= day <= 31 and hour < 24 and minute < 60 and second < 61):
        return "", False
    iso = f"{year:04d}-{month:02d}-{day:02d}T{hour:02d}:{minute:02d}:{second:02d}"
    if micro:
        iso += f".{micro:06d}"
    unset = (year, month, day) in ((1903, 12, 31), (1904, 1, 1))
    return iso, unset


_UNIT_IN_LABEL = re.compile(r"[(\[]\s*([^()\[\]]+?)\s*[)\]]\s*$")


def canonical_unit(label: str) -> str:
    """The unit bench uses for a file's unit label: ``"V"``, ``"g"``, ``"m/s^2"``, else the label.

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
    alias = UNIT_LABELS.get(text.lower())
    if alias is None:
        return text
    return alias
