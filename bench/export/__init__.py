"""The writing direction: records become lab exports (``bench export``), apart from the import.

:mod:`~bench.export.writers` writes a plain CSV or a LabVIEW Measurement File and dispatches the
binary formats: :mod:`~bench.export.mat` (MATLAB, with its reader :func:`~bench.export.mat.read_mat`),
:mod:`~bench.export.uff` (UFF dataset 58 by its published layout, with :func:`~bench.export.uff.read_uff`)
and :mod:`~bench.export.tdms` (NI TDMS, read back by :mod:`bench.replay.tdms`, raw codes by
:func:`~bench.export.tdms.read_codes`); :mod:`~bench.export.mapping` applies a channel map to UFF and
``.mat`` inputs and :mod:`~bench.export.matvars` imports another tool's ``.mat``;
:mod:`~bench.export.notes` owns the JSON that an exported LVM (and TDMS, and ``.mat``) carries in
``Notes`` (written, and applied again on import by :func:`~bench.export.notes.restore`). The reading
direction of lab exports is :mod:`bench.replay`; :func:`read_bench_file` reads the formats only bench
writes, which :mod:`bench.replay` does not know.
"""

from __future__ import annotations

import os
from pathlib import Path

from bench.export.notes import restore
from bench.export.writers import EXPORT_FORMATS, ExportFormat, export_record
from bench.records import Record

__all__ = ["EXPORT_FORMATS", "ExportFormat", "export_record", "read_bench_file", "restore"]


def read_bench_file(
    path: str | os.PathLike[str], *, channels: str | os.PathLike[str] | None = None, rate: float | None = None
) -> Record | None:
    """The record in a file of a format :mod:`bench.replay` does not read (MATLAB ``.mat``, UFF), else None.

    Detected by content, not by the extension.

    Parameters
    ----------
    path : path-like
        The file.
    channels : path-like, optional
        A channel map (``docs/channel-map.md``), applied as to a text export: its keys name channels
        by name, ``#N``, a UFF channel's node and direction (``"3:+Y"``) or a ``.mat`` variable.
    rate : float, optional
        Sample rate [Hz] for a ``.mat`` file of another tool without a time base.

    Returns
    -------
    Record or None
        The record (:func:`bench.export.mat.read_any_mat`, :func:`bench.export.uff.read_uff`), or None
        when the file is of another format.

    Raises
    ------
    InputFormatError
        If the file is of such a format but damaged, or the map does not fit it.
    """
    from bench.export.mapping import map_record, uff_alias
    from bench.export.mat import is_mat, read_any_mat
    from bench.export.uff import is_uff, read_uff

    if not (is_mat(path) or is_uff(path)):
        return None
    from bench.replay import load_channel_map

    cmap = None if channels is None else load_channel_map(channels)
    if is_mat(path):
        return _sample_warnings(read_any_mat(path, channel_map=cmap, rate=rate))
    record = read_uff(path)
    if cmap is None:
        return _sample_warnings(record)
    aliases = [
        uff_alias(ch.extra.get("uff_node", 0), ch.extra.get("uff_direction", 0)) for ch in record.channels
    ]
    return _sample_warnings(map_record(record, cmap, source=Path(path), aliases=aliases))


def _sample_warnings(record: Record) -> Record:
    """The record with the warnings every import gives about its samples (empty, infinite), once."""
    from dataclasses import replace

    from bench.replay.channels import sample_warnings

    said = [w for k, ch in enumerate(record.channels) for w in sample_warnings(ch, record.data[:, k])]
    new = [w for w in said if w not in record.warnings]
    if not new:
        return record
    return replace(
        record, metadata={**record.metadata, "warnings": [*record.metadata.get("warnings", []), *new]}
    )
