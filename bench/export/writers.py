"""Writers of records as lab exports: a plain CSV and a LabVIEW Measurement File (``.lvm``).

What ``bench export`` calls. Both write the record's nominal time axis (``start_time + i/rate``)
and one column per channel, every value as the shortest text that reads back to the same double
(``repr``), so that :func:`bench.replay.import_file` gives the samples back bit for bit. The time
column is written with 17 significant digits: the import takes a short time text for a rounded
print (LabVIEW's 6 digits) and would widen the window of its rate estimate.

* **CSV**: a header row of names (``time`` then the channels), a row of units (``s``, then each
  channel's unit), then the rows; comma separated, LF line ends, UTF-8, cells quoted only when they
  hold a comma or a quote. NaN is ``nan``, infinities ``inf``/``-inf`` (what pandas and
  ``float()`` read). Readable by ``bench import`` (``delimited``), pandas and spreadsheets.
* **LVM**: after NI's *Specification for the LabVIEW Measurement File* (ni.com/tutorial/4139):
  file header (``Writer_Version 2``, ``Separator Tab``, ``Decimal_Separator .``, ``Multi_Headings
  No``, ``X_Columns One``, ``Time_Pref Relative``), one segment whose header gives per channel
  ``Samples``, ``Date``/``Time`` (the record's start date and time, else LabVIEW's unset 1904
  epoch), ``Y_Unit_Label``, ``X0`` and ``Delta_X`` at full precision, then the column line
  ``X_Value<TAB>names...<TAB>Comment`` and the rows; CRLF line ends, as LabVIEW writes. NaN and
  infinities are ``NaN``/``Inf``/``-Inf``. The record's facts that LVM has no tag for (source,
  rate, each channel's sensitivity, axis, range, codes scale; the record's metadata) are one JSON
  object in the segment's ``Notes`` field (:mod:`bench.export.notes`), which the import keeps in
  ``metadata/import/segment_header/Notes`` and :func:`bench.export.notes.restore` applies.

Writing is atomic (:func:`bench.outputs.write_atomic`) and streams the rows in chunks, reporting
``progress(done_rows, total_rows)``.
"""

from __future__ import annotations

import csv
import io
import os
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Final, Literal

import numpy as np

from bench import __version__
from bench.errors import ParameterError
from bench.export.notes import notes_text
from bench.outputs import write_atomic
from bench.records import Record

__all__ = ["EXPORT_FORMATS", "ExportFormat", "export_record", "lvm_text_rows", "write_csv", "write_lvm"]

ExportFormat = Literal["csv", "lvm", "mat", "tdms", "uff"]
#: format name -> what ``bench export`` writes
EXPORT_FORMATS: Final[dict[str, str]] = {
    "csv": "plain CSV: time + one column per channel, a names row and a units row, full precision",
    "lvm": "LabVIEW Measurement File (Writer_Version 2, Tab, X_Columns One), full precision",
    "mat": "MATLAB .mat (scipy.io.savemat, v5): data, time, channel facts, chain, geometry, case, truth",
    "tdms": "NI TDMS (npTDMS) with NI's waveform properties, for DIAdem, SignalExpress and LabVIEW",
    "uff": "Universal File Format, one binary dataset 58 per channel (pyuff), for modal and NVH software",
}
#: the binary formats, written whole by a writer of their own (no rows to stream)
BINARY_FORMATS: Final = ("mat", "tdms", "uff")
#: rows formatted per chunk
CHUNK_ROWS = 65536

RowProgress = Callable[[int, int], None]
_ISO = re.compile(r"^(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2})(?:\.(\d+))?")


def _time_text(t: float) -> str:
    return repr(t) if not np.isfinite(t) else f"{t:#.17g}"


def _chunks(record: Record, progress: RowProgress | None) -> Iterator[tuple[list[float], list[list[float]]]]:
    n = record.n_samples
    for a in range(0, n, CHUNK_ROWS):
        b = min(a + CHUNK_ROWS, n)
        time = (record.start_time + np.arange(a, b) / record.sample_rate).tolist()
        yield time, record.data[a:b].tolist()
        if progress is not None:
            progress(b, n)


def _check_names(record: Record, sep: str) -> None:
    for ch in record.channels:
        if "\n" in ch.name or "\r" in ch.name or (sep == "\t" and "\t" in ch.name):
            raise ParameterError(f"channel name {ch.name!r} holds a line end or tab; it cannot be exported")


def write_csv(record: Record, out: IO[str], *, progress: RowProgress | None = None) -> None:
    """Write ``record`` as a plain CSV to the text stream ``out`` (see the module docstring).

    Parameters
    ----------
    record : Record
        The record; its channel names must not hold a line end.
    out : IO[str]
        The text stream.
    progress : callable or None, optional
        ``progress(done_rows, total_rows)``, called after each chunk of rows.

    Raises
    ------
    ParameterError
        If a channel name holds a line end.
    """
    _check_names(record, ",")
    head = io.StringIO()
    w = csv.writer(head, lineterminator="\n")
    w.writerow(["time", *record.channel_names])
    w.writerow(["s", *(ch.unit for ch in record.channels)])
    out.write(head.getvalue())
    for time, rows in _chunks(record, progress):
        out.write(
            "".join(
                f"{_time_text(t)},{','.join(map(repr, row))}\n" for t, row in zip(time, rows, strict=True)
            )
        )


def _lvm_number(x: float) -> str:
    if np.isnan(x):
        return "NaN"
    if np.isinf(x):
        return "Inf" if x > 0 else "-Inf"
    return repr(x)


def lvm_text_rows(time: list[float], rows: list[list[float]]) -> str:
    """Data rows of an LVM: X value then the channels, tab separated, CRLF ends.

    Parameters
    ----------
    time : list of float
        X value of each row [s].
    rows : list of list of float
        Channel values of each row, in the channels' units; non-finite values are written as LabVIEW
        spells them.

    Returns
    -------
    str
    """
    if all(np.isfinite(v) for row in rows for v in row):
        return "".join(
            f"{t:#.17g}\t{chr(9).join(map(repr, row))}\r\n" for t, row in zip(time, rows, strict=True)
        )
    return "".join(
        f"{t:#.17g}\t{chr(9).join(map(_lvm_number, row))}\r\n" for t, row in zip(time, rows, strict=True)
    )


def _stamp(iso: str) -> tuple[str, str]:
    """LVM Date and Time of an ISO 8601 start (``2026/03/14``, ``10:20:31.250000``); 1904 if unknown."""
    m = _ISO.match(iso)
    if not m:
        return "1904/01/01", "00:00:00"
    frac = f".{m[7]}" if m[7] else ""
    return f"{m[1]}/{m[2]}/{m[3]}", f"{m[4]}:{m[5]}:{m[6]}{frac}"


def write_lvm(record: Record, out: IO[str], *, progress: RowProgress | None = None) -> None:
    """Write ``record`` as a LabVIEW Measurement File to the text stream ``out`` (module docstring).

    Parameters
    ----------
    record : Record
        The record; its channel names must not hold a line end or a tab.
    out : IO[str]
        The text stream (written with CRLF line ends).
    progress : callable or None, optional
        ``progress(done_rows, total_rows)``, called after each chunk of rows.

    Raises
    ------
    ParameterError
        If a channel name holds a line end or a tab.
    """
    _check_names(record, "\t")
    n_ch = len(record.channels)
    date, clock = _stamp(record.start_datetime)
    dx = 1.0 / record.sample_rate

    def row(tag: str, values: list[str]) -> str:
        return "\t".join([tag, *values, ""]) + "\r\n"

    description = f"bench export of a {record.source} record ({n_ch} channels, {record.sample_rate:.10g} Hz)"
    header = [
        "LabVIEW Measurement\t\r\n",
        "Writer_Version\t2\r\n",
        "Reader_Version\t2\r\n",
        "Separator\tTab\r\n",
        "Decimal_Separator\t.\r\n",
        "Multi_Headings\tNo\r\n",
        "X_Columns\tOne\r\n",
        "Time_Pref\tRelative\r\n",
        f"Operator\tbench {__version__}\r\n",
        f"Description\t{description}\r\n",
        f"Date\t{date}\r\n",
        f"Time\t{clock}\r\n",
        "***End_of_Header***\t\r\n",
        "\t\r\n",
        f"Notes\t{notes_text(record)}\t\r\n",
        row("Channels", [str(n_ch)] + [""] * (n_ch - 1)),
        row("Samples", [str(record.n_samples)] * n_ch),
        row("Date", [date] * n_ch),
        row("Time", [clock] * n_ch),
        row("Y_Unit_Label", [ch.unit for ch in record.channels]),
        row("X_Dimension", ["Time"] * n_ch),
        row("X0", [f"{record.start_time:.16E}"] * n_ch),
        row("Delta_X", [repr(dx)] * n_ch),
        "***End_of_Header***" + "\t" * (n_ch + 1) + "\r\n",
        "\t".join(["X_Value", *record.channel_names, "Comment"]) + "\r\n",
    ]
    out.write("".join(header))
    for time, rows in _chunks(record, progress):
        out.write(lvm_text_rows(time, rows))


def export_record(
    record: Record,
    path: str | os.PathLike[str],
    *,
    fmt: ExportFormat,
    overwrite: bool = False,
    progress: RowProgress | None = None,
) -> Path:
    """Write ``record`` as a plain CSV, an LVM, a MATLAB ``.mat``, a TDMS or a UFF 58 file, atomically.

    Parameters
    ----------
    record : Record
        Any record (simulated or imported).
    path : path-like
        Output file; missing directories are created.
    fmt : {"csv", "lvm", "mat", "tdms", "uff"}
        What to write (:data:`EXPORT_FORMATS`).
    overwrite : bool
        Replace an existing file.
    progress : callable, optional
        ``progress(done_rows, total_rows)`` after every chunk of rows (text formats; the binary
        ones report once, at the end).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ParameterError
        If ``fmt`` is unknown or a channel name holds a line end (or a tab, for LVM).
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.
    """
    if fmt not in EXPORT_FORMATS:
        raise ParameterError(f"unknown export format {fmt!r}; expected one of {', '.join(EXPORT_FORMATS)}")
    if fmt in BINARY_FORMATS:
        return _export_binary(record, path, fmt=fmt, overwrite=overwrite, progress=progress)
    writer = write_csv if fmt == "csv" else write_lvm
    _check_names(record, "\t" if fmt == "lvm" else ",")

    def write(tmp: Path) -> None:
        # newline="" keeps the CRLF that the LVM writer puts itself and the LF of the CSV
        with tmp.open("w", encoding="utf-8", newline="") as f:
            writer(record, f, progress=progress)

    return write_atomic(path, write, overwrite=overwrite)


def _export_binary(
    record: Record,
    path: str | os.PathLike[str],
    *,
    fmt: ExportFormat,
    overwrite: bool,
    progress: RowProgress | None,
) -> Path:
    """A ``.mat`` (:mod:`bench.export.mat`), TDMS (:mod:`bench.export.tdms`) or UFF 58 file of ``record``."""
    if fmt == "mat":
        from bench.export.mat import write_mat

        out = write_mat(record, path, overwrite=overwrite)
    elif fmt == "uff":
        from bench.export.uff import write_uff

        out = write_uff(record, path, overwrite=overwrite)
    else:
        from bench.export.tdms import write_tdms

        out = write_tdms(record, path, overwrite=overwrite)
    if progress is not None:
        progress(record.n_samples, record.n_samples)
    return out
