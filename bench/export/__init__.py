"""The writing direction: records become lab exports (``bench export``), apart from the import.

:mod:`~bench.export.writers` writes a plain CSV or a LabVIEW Measurement File and dispatches the
binary formats: :mod:`~bench.export.mat` (MATLAB, with its reader :func:`~bench.export.mat.read_mat`),
:mod:`~bench.export.uff` (UFF dataset 58 via pyuff, with :func:`~bench.export.uff.read_uff`) and
:mod:`~bench.export.tdms` (NI TDMS, read back by :mod:`bench.replay.tdms`);
:mod:`~bench.export.notes` owns the JSON that an exported LVM (and TDMS, and ``.mat``) carries in
``Notes`` (written, and applied again on import by :func:`~bench.export.notes.restore`). The reading
direction of lab exports is :mod:`bench.replay`; :func:`read_bench_file` reads the formats only bench
writes, which :mod:`bench.replay` does not know.
"""

from __future__ import annotations

import os

from bench.export.notes import restore
from bench.export.writers import EXPORT_FORMATS, ExportFormat, export_record
from bench.records import Record

__all__ = ["EXPORT_FORMATS", "ExportFormat", "export_record", "read_bench_file", "restore"]


def read_bench_file(
    path: str | os.PathLike[str], *, channels: str | os.PathLike[str] | None = None
) -> Record | None:
    """The record in a file of a format :mod:`bench.replay` does not read (MATLAB ``.mat``, UFF), else None.

    Detected by content, not by the extension.

    Parameters
    ----------
    path : path-like
        The file.
    channels : path-like, optional
        A channel map given for it: not applied to these formats (their files name their channels);
        a warning in ``metadata["import"]["warnings"]`` says so.

    Returns
    -------
    Record or None
        The record (:func:`bench.export.mat.read_mat`, :func:`bench.export.uff.read_uff`), or None
        when the file is of another format.

    Raises
    ------
    InputFormatError
        If the file is of such a format but bench did not write it, or it is damaged.
    """
    from bench.export.mat import is_mat, read_mat
    from bench.export.uff import is_uff, read_uff

    if is_mat(path):
        record = read_mat(path)
    elif is_uff(path):
        record = read_uff(path)
    else:
        return None
    if channels is not None:
        meta = record.metadata["import"]
        meta["warnings"].append(
            f"channel map {channels} not applied: {meta['format']} files name their channels"
        )
    return record
