"""Which layout a lab export has, from its content (the extension is only a hint; ``--format`` overrides it).

Rules, in order (``docs/replay.md``): the TDMS signature; a first line ``LabVIEW Measurement`` (LVM)
or ``X_Value...`` (LVM without headers); ``channel names:`` (SignalExpress text); ``Timestamp`` then
``Interval`` rows (NI CSV); an LVM segment header block without the file header (SignalExpress CSV); a
table that a tab, ``;``, ``,`` or runs of spaces split evenly (delimited). Anything else is refused.
"""

from __future__ import annotations

import re
from itertools import dropwhile
from pathlib import Path
from typing import Final

from bench.errors import InputFormatError
from bench.replay.delimited import one_column, sniff_delimiter, whitespace_columns
from bench.replay.lvm import END, MAGIC, SEGMENT_TAGS
from bench.replay.tdms import TDMS_SIGNATURES
from bench.replay.text import decode

__all__ = ["FORMATS", "detect_format"]

#: format name -> what it is (``--format`` accepts these names)
FORMATS: Final[dict[str, str]] = {
    "lvm": "LabVIEW Measurement File (full header; also SignalExpress LVM with a time-string X0)",
    "lvm-noheader": "LVM with its headers stripped (first line is the 'X_Value' column line)",
    "signalexpress-csv": "SignalExpress CSV: LVM segment header block without 'LabVIEW Measurement'",
    "signalexpress-text": "SignalExpress text: channel names:/start times:/dt:/data:",
    "nicsv": "NI CSV with Timestamp/Interval/Channel name/Unit rows and a time column per channel",
    "delimited": "plain table (tab, ';' or ','; decimal '.' or ','; optional header rows), e.g. Excel CSV",
    "tdms": "NI TDMS (binary), read by npTDMS, DAQmx raw data with its scaling",
}

#: bytes read to decide
SNIFF_BYTES = 65536


def _first_cell(line: str) -> str:
    for sep in ("\t", ",", ";"):
        line = line.split(sep, 1)[0]
    return line.strip().strip('"')


def _looks_utf16(head: bytes) -> bool:
    """UTF-16 without a byte-order mark: every other byte of ASCII text is NUL."""
    sample = head[:512]
    if len(sample) < 8:
        return False
    even, odd = sample[0::2], sample[1::2]
    return odd.count(0) > 0.9 * len(odd) or even.count(0) > 0.9 * len(even)


def detect_format(path: Path) -> str:
    """The format name of ``path`` (a key of :data:`FORMATS`).

    Raises
    ------
    InputFormatError
        If the file cannot be read or matches no layout; the message names the file, line 1 and
        lists the formats ``--format`` accepts.
    """
    try:
        with path.open("rb") as f:
            head = f.read(SNIFF_BYTES)
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    if head[:4] in TDMS_SIGNATURES:
        return "tdms"
    if not head.strip():
        raise InputFormatError(f"{path}: line 1: empty file")
    if head[:2] in (b"\xff\xfe", b"\xfe\xff") or _looks_utf16(head):
        raise InputFormatError(
            f"{path}: line 1: UTF-16 text (Excel's 'Unicode text'); save it as UTF-8 (Excel: 'CSV UTF-8') "
            "or convert it, e.g. iconv -f UTF-16 -t UTF-8"
        )
    if head.startswith(b"\x89HDF\r\n\x1a\n"):
        raise InputFormatError(
            f"{path}: an HDF5 file, not a lab export: a bench record needs no import (every command reads "
            "it as it is); HDF5 files of other tools are not read"
        )
    if head.startswith(b"MATLAB 7.3 MAT-file"):  # HDF5 behind a 512-byte text header
        raise InputFormatError(
            f"{path}: a MATLAB 7.3 MAT file (HDF5), which bench does not read; save it as version 7 "
            "in MATLAB (save(name, '-v7')) or Octave (save -v7), or as CSV"
        )
    if b"\x00" in head:
        raise InputFormatError(
            f"{path}: line 1: unknown layout: binary content that is not TDMS; formats: {', '.join(FORMATS)}"
        )
    text, _, _ = decode(head)
    lines = re.split(r"\r\n|\r|\n", text)[:200]  # line ends as the readers see them (text.Lines)
    if len(head) == SNIFF_BYTES and len(lines) > 1:
        lines = lines[:-1]  # the last line may be cut
    content = [line for line in lines if line.strip()]
    first = content[0] if content else ""
    cell = _first_cell(first)
    if cell == MAGIC:
        return "lvm"
    if cell == "X_Value":
        return "lvm-noheader"
    if first.strip().lower() == "channel names:":
        return "signalexpress-text"
    if cell == "Timestamp" and len(content) > 1 and _first_cell(content[1]) == "Interval":
        return "nicsv"
    if cell in SEGMENT_TAGS and any(_first_cell(line) == END for line in content[:40]):
        return "signalexpress-csv"
    body = content[1:] if first.lower().startswith("sep=") else content
    body = list(dropwhile(lambda line: line.lstrip().startswith("#"), body)) or body  # '#' notes first
    sample = body[2:] or body
    if body and (sniff_delimiter(sample) is not None or whitespace_columns(sample) or one_column(body)):
        return "delimited"
    # no hint to give --format: no reader would take this layout either
    raise InputFormatError(
        f"{path}: line 1: unknown layout (starts {first[:40]!r}); not LVM, SignalExpress, NI CSV, TDMS or a "
        "table split by tabs, ';', ',' or spaces; save it from the software as CSV or LVM"
    )
