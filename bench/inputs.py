"""One entry point for every file the analysis commands accept: a bench record or a lab export.

``open_input`` returns a :class:`~bench.records.Record` for a bench HDF5 record; other files are lab
exports, read by :mod:`bench.replay` (imported only then), with an optional channel map naming which
column is which sensor.
"""

from __future__ import annotations

import os
from pathlib import Path

from bench.errors import InputFormatError
from bench.records import Record, read_record

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def is_hdf5(path: str | os.PathLike[str]) -> bool:
    """True when the file starts with the HDF5 signature.

    Parameters
    ----------
    path : str or os.PathLike
        The file; one that cannot be read gives False.
    """
    try:
        with Path(path).open("rb") as f:
            return f.read(8) == HDF5_SIGNATURE
    except OSError:
        return False


def open_input(
    path: str | os.PathLike[str],
    *,
    channels: str | os.PathLike[str] | None = None,
    fmt: str | None = None,
    rate: float | None = None,
) -> Record:
    """Read a bench record, or import a lab export (CSV, LVM, TDMS, UFF 58, bench's .mat, ...) into a record.

    Parameters
    ----------
    path : path-like
        The input file.
    channels : path-like, optional
        Channel map (TOML) for exports: which column is which sensor, sensitivities, geometry.
    fmt : str, optional
        Force an export format instead of detecting it.
    rate : float, optional
        Sample rate [Hz] for exports that do not state it.

    Raises
    ------
    InputFormatError
        If the file is missing, damaged, or of a layout no reader accepts.
    """
    path = Path(path)
    if not path.is_file():
        raise InputFormatError(f"{path}: no such file")
    if fmt is None and is_hdf5(path):
        return read_record(path)
    from bench.export import read_bench_file
    from bench.export.notes import restore

    # bench's .mat and UFF 58 are read by bench.export
    own = read_bench_file(path, channels=channels) if fmt is None else None
    if own is not None:
        return own
    from bench.replay import import_file

    return restore(import_file(path, channel_map=channels, fmt=fmt, rate=rate))
