"""NI TDMS files of records (``bench export --format tdms``), through npTDMS's writer.

One group, ``bench``, holds one float64 channel per record channel, each with NI's waveform
properties so that DIAdem, SignalExpress and LabVIEW show a time axis: ``wf_increment`` = 1/rate [s],
``wf_start_offset`` = the record's start time [s], ``wf_start_time`` (the record's wall-clock start,
else LabVIEW's 1904 epoch, "unset"), ``wf_samples``, ``unit_string`` and ``NI_UnitDescription`` (the
channel's unit) and ``NI_ChannelName``. The root has ``name``, ``title`` and ``author``. The group's
``Notes`` property holds the JSON of :func:`bench.export.notes.notes_text` (channel facts, typed
fields, provenance), which the import keeps in ``metadata/import/segment_header/Notes`` and
:func:`bench.export.notes.restore` applies, as for an LVM. The values are the record's, bit for bit.

A record with raw ADC codes gets a second group, ``bench codes``: one integer channel per record
channel (the codes as stored, ``int16`` for the simulated 14-bit converter) with NI's scaling
properties (``NI_Scaling_Status = "unscaled"``, ``NI_Number_Of_Scales = 1``, ``NI_Scale[0]`` linear:
``_Linear_Slope`` = ``code_scale_v``, ``_Linear_Y_Intercept`` = ``code_offset_v``, input source raw),
so that a reader applying NI's scaling (npTDMS, and NI's own tools) shows volts; its channels carry
``wf_increment`` and ``wf_start_offset`` but no ``wf_start_time``, so that no reader takes them for
channels recorded beside the values. The ``bench`` group names it in ``bench_codes_group``;
:func:`read_codes` reads the codes back exactly. The codes are a group of their own, not the values'
channels scaled, because a record's values (m/s^2) are not bit for bit the scaled codes (volts).
The reading direction is :mod:`bench.replay.tdms`.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bench import __version__
from bench.errors import InputFormatError
from bench.export.notes import notes_text
from bench.outputs import write_atomic
from bench.records import Record

__all__ = ["CODES_GROUP", "GROUP", "read_codes", "write_tdms"]

#: the group that holds the channels
GROUP = "bench"
#: the group that holds the raw ADC codes, when the record has them
CODES_GROUP = "bench codes"
#: NI's input source of a scale applied to the stored (raw) data
RAW_INPUT_SOURCE = np.uint32(0xFFFFFFFF)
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

    facts = record.metadata.get("import")
    name = str(facts.get("file", "bench record")) if isinstance(facts, dict) else "bench record"
    root = RootObject(
        properties={
            # a file name's bytes that are not UTF-8 (surrogate escapes) as \xff: TDMS text is UTF-8
            "name": name.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace"),
            "title": f"bench record ({record.source})",
            "author": f"bench {__version__}",
        }
    )
    props = {"Notes": notes_text(record)}
    if record.codes is not None:
        props["bench_codes_group"] = CODES_GROUP
    group = GroupObject(GROUP, properties=props)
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

    objects = [root, group, *channels, *_code_objects(record)]

    def write(tmp: Path) -> None:
        with tmp.open("wb") as f, TdmsWriter(f) as writer:
            writer.write_segment(objects)

    return write_atomic(path, write, overwrite=overwrite)


def _code_objects(record: Record) -> list[Any]:
    """The ``bench codes`` group and its integer channels with NI's linear scaling (none without codes)."""
    from nptdms import ChannelObject, GroupObject

    if record.codes is None:
        return []
    out: list[Any] = [GroupObject(CODES_GROUP, properties={"description": "raw ADC codes, scaled to volts"})]
    for k, ch in enumerate(record.channels):
        props: dict[str, Any] = {
            "wf_increment": 1.0 / record.sample_rate,
            "wf_start_offset": float(record.start_time),
            "wf_samples": record.n_samples,
            "NI_ChannelName": ch.name,
        }
        if ch.code_scale is not None:
            props |= {
                "unit_string": "V",
                "NI_UnitDescription": "V",
                "NI_Scaling_Status": "unscaled",
                "NI_Number_Of_Scales": np.uint32(1),
                "NI_Scale[0]_Scale_Type": "Linear",
                "NI_Scale[0]_Linear_Slope": float(ch.code_scale),
                "NI_Scale[0]_Linear_Y_Intercept": float(ch.code_offset),
                "NI_Scale[0]_Linear_Input_Source": RAW_INPUT_SOURCE,
            }
        out.append(
            ChannelObject(CODES_GROUP, ch.name, np.ascontiguousarray(record.codes[:, k]), properties=props)
        )
    return out


def read_codes(path: str | os.PathLike[str], group: str, names: Sequence[str]) -> np.ndarray:
    """The raw codes of a TDMS file bench wrote, as stored (not scaled), n_samples x len(names).

    Parameters
    ----------
    path : path-like
        The TDMS file.
    group : str
        The codes' group (the values' group names it in ``bench_codes_group``).
    names : sequence of str
        The record's channel names, in order.

    Returns
    -------
    numpy.ndarray
        The integer codes, one column per channel.

    Raises
    ------
    InputFormatError
        If the file or the group cannot be read, a channel is missing, or the codes are not integers
        of one length.
    """
    from nptdms import TdmsFile

    # npTDMS's loggers print warnings about damaged files to stderr: the error below says it instead
    loggers = [lg for n, lg in logging.Logger.manager.loggerDict.items() if n.startswith("nptdms")]
    quiet = [lg for lg in loggers if isinstance(lg, logging.Logger) and not lg.disabled]
    for lg in quiet:
        lg.disabled = True
    try:
        codes = TdmsFile.read(path)[group]
        columns = [np.asarray(codes[name].read_data(scaled=False)) for name in names]
    except Exception as err:  # npTDMS: KeyError for a missing group or channel, ValueError when damaged
        raise InputFormatError(f"{path}: group {group!r}: cannot read the raw codes: {err!r}") from err
    finally:
        for lg in quiet:
            lg.disabled = False
    if len({c.shape for c in columns}) != 1 or not all(np.issubdtype(c.dtype, np.integer) for c in columns):
        raise InputFormatError(
            f"{path}: group {group!r}: the raw codes are not integers of one length (cut short?)"
        )
    return np.column_stack(columns)
