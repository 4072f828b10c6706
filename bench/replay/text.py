"""Text of lab exports: decoding, lines, number cells, time stamps and unit labels.

The rules every text reader shares, written once: a file is decoded as UTF-8 (a BOM is dropped and
noted), else as cp1252 (LabVIEW writes the Windows code page), else Latin-1; lines end in LF or CRLF
and are numbered from 1 in every message. A number cell is read with Python's :func:`float` of its
text (after turning a decimal comma into a point), so a sample equals its decimal text bit for bit;
an empty cell is a missing sample (NaN). Time stamps in NI's several spellings become ISO 8601
strings in the local time they were written in.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from bench.errors import InputFormatError

__all__ = [
    "NAN",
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


@dataclass
class TextFile:
    """A decoded text export: its lines (no end-of-line characters) and how it was read."""

    #: the file
    path: Path
    #: lines without their LF/CRLF, in file order (line number = index + 1)
    lines: list[str]
    #: codec used: "utf-8", "cp1252" or "latin-1"
    encoding: str
    #: "LF", "CRLF" or "none" (a single line without end)
    newline: str
    #: a UTF-8 byte-order mark was present (and dropped)
    bom: bool = False
    #: observations for the record's metadata
    notes: list[str] = field(default_factory=list)


def decode(raw: bytes) -> tuple[str, str, bool]:
    """Decode bytes of a text export: (text, encoding, had_bom)."""
    bom = raw.startswith(BOM)
    if bom:
        raw = raw[len(BOM) :]
    for encoding in ("utf-8", "cp1252"):
        try:
            return raw.decode(encoding), encoding, bom
        except UnicodeDecodeError:
            continue
    return raw.decode("latin-1"), "latin-1", bom


def read_text(path: Path) -> TextFile:
    """Read and decode a text export, keeping line numbers (the file is only read)."""
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    if b"\x00" in raw[:65536]:
        raise InputFormatError(f"{path}: line 1: binary content (NUL bytes), not a text export")
    text, encoding, bom = decode(raw)
    crlf = text.count("\r\n")
    lf = text.count("\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final end-of-line
    lines = [line[:-1] if line.endswith("\r") else line for line in lines]
    newline = "none" if lf == 0 else ("CRLF" if crlf == lf else ("LF" if crlf == 0 else "mixed LF/CRLF"))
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
_UNIT_ALIASES = {
    "v": "V",
    "volt": "V",
    "volts": "V",
    "voltage": "V",
    "g": "g",
    "gs": "g",
    "g's": "g",
    "gn": "g",
    "acceleration": "",
    "m/s^2": "m/s^2",
    "m/s2": "m/s^2",
    "m/s\u00b2": "m/s^2",
    "m/s/s": "m/s^2",
    "m s^-2": "m/s^2",
    "m/(s^2)": "m/s^2",
    "m/sec^2": "m/s^2",
}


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
    if m and m[1].strip().lower() in _UNIT_ALIASES:
        text = m[1].strip()
    alias = _UNIT_ALIASES.get(text.lower())
    if alias is None:
        return text
    return alias
