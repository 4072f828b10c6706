"""NI TDMS files of records (``bench export --format tdms``), through npTDMS's writer.

One group, ``bench``, holds one float64 channel per record channel, each with NI's waveform
properties so that DIAdem, SignalExpress and LabVIEW show a time axis: ``wf_increment`` = 1/rate [s],
``wf_start_offset`` = the record's start time [s], ``wf_start_time`` (the record's wall-clock start,
else LabVIEW's 1904 epoch, "unset"), ``wf_samples``, ``unit_string`` and ``NI_UnitDescription`` (the
channel's unit) and ``NI_ChannelName``. The root has ``name``, ``title`` and ``author``. The group's
``Notes`` property holds the JSON of :func:`bench.export.notes.notes_text` (channel facts, typed
fields, provenance), which the import keeps in ``metadata/import/segment_header/Notes`` and
:func:`bench.export.notes.restore` applies, as for an LVM. Raw ADC codes are not written (the values
are the record's, bit for bit). The reading direction is :mod:`bench.replay.tdms`.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from bench import __version__
from bench.export.notes import notes_text
from bench.outputs import write_atomic
from bench.records import Record

__all__ = ["GROUP", "write_tdms"]

#: the group that holds the channels
GROUP = "bench"
#: LabVIEW's time-stamp origin, written when the record's wall-clock start is unknown
EPOCH_1904 = np.datetime64("1904-01-01T00:00:00", "us")


def _start(record: Record) -> np.datetime64:
    if not record.start_datetime:
        return EPOCH_1904
    try:
        return np.datetime64(record.start_datetime, "us")
    except ValueError:
        return EPOCH_1904


def write_tdms(record: Record, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``record`` as a TDMS file (layout in the module docstring), atomically.

    Parameters
    ----------
    record : Record
        Any record (simulated or imported).
    path : path-like
        Output file; missing directories are created.
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.
    """
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter  # type: ignore[import-untyped]

    root = RootObject(
        properties={
            "name": record.metadata.get("import", {}).get("file", "bench record")
            if isinstance(record.metadata.get("import"), dict)
            else "bench record",
            "title": f"bench record ({record.source})",
            "author": f"bench {__version__}",
        }
    )
    group = GroupObject(GROUP, properties={"Notes": notes_text(record)})
    start = _start(record)
    channels = [
        ChannelObject(
            GROUP,
            ch.name,
            np.ascontiguousarray(record.data[:, k], dtype=np.float64),
            properties={
                "wf_increment": 1.0 / record.sample_rate,
                "wf_start_offset": float(record.start_time),
                "wf_start_time": start,
                "wf_samples": record.n_samples,
                "unit_string": ch.unit,
                "NI_UnitDescription": ch.unit,
                "NI_ChannelName": ch.name,
            },
        )
        for k, ch in enumerate(record.channels)
    ]

    def write(tmp: Path) -> None:
        with tmp.open("wb") as f, TdmsWriter(f) as writer:
            writer.write_segment([root, group, *channels])

    return write_atomic(path, write, overwrite=overwrite)
