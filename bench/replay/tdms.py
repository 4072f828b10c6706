"""Reader of NI TDMS files (binary) through npTDMS, including DAQmx raw data with its scaling.

Each TDMS group is a segment, split further when its channels differ in ``wf_increment`` or length.
Values are npTDMS's scaled float64 (volts for DAQmx voltage channels). For DAQmx raw data scaled by
a single linear scale (``NI_Scale[n]_Scale_Type = Linear``), the raw integer codes are kept too,
with ``code_scale`` = slope and ``code_offset`` = intercept, and the scaled values are checked to
equal ``codes * slope + intercept`` exactly. ``wf_start_time`` is UTC; 1904-01-01 means unset.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Mapping
from dataclasses import replace
from logging.handlers import BufferingHandler
from pathlib import Path
from typing import Any

import numpy as np

from bench.errors import InputFormatError
from bench.replay.export import Channel, Export, Segment, split_by_time_base

__all__ = ["TDMS_SIGNATURES", "read_tdms"]

#: first four bytes of a TDMS file and of its index file
TDMS_SIGNATURES = (b"TDSm", b"TDSh")


def _text(value: Any) -> str:
    if isinstance(value, np.datetime64):
        return str(value.astype("datetime64[us]"))
    if isinstance(value, float | np.floating):
        return repr(float(value))
    return str(value)


def _linear_scale(props: Mapping[str, Any]) -> tuple[float, float] | None:
    """(slope, intercept) of a DAQmx channel scaled by one linear scale, else None."""
    types = {k: v for k, v in props.items() if k.startswith("NI_Scale[") and k.endswith("_Scale_Type")}
    linear = [k for k, v in types.items() if v == "Linear"]
    if len(types) != 1 or len(linear) != 1:
        return None
    prefix = linear[0][: -len("_Scale_Type")]
    try:
        return float(props[f"{prefix}_Linear_Slope"]), float(props.get(f"{prefix}_Linear_Y_Intercept", 0.0))
    except (KeyError, TypeError, ValueError):
        return None


def _stamp(value: Any) -> str:
    """A TDMS time stamp as ISO 8601 (UTC), rounded to the microsecond; "" for LabVIEW's 1904 epoch."""
    if hasattr(value, "second_fractions"):  # npTDMS's raw time stamp: s since 1904 + 2^-64 fractions
        us = (int(value.second_fractions) * 1_000_000 + 2**63) // 2**64  # rounded, not truncated
        stamp = np.datetime64("1904-01-01T00:00:00", "us") + np.timedelta64(
            int(value.seconds) * 10**6 + us, "us"
        )
    elif isinstance(value, np.datetime64):
        ns = value.astype("datetime64[ns]").astype(np.int64)
        stamp = np.datetime64((int(ns) + 500) // 1000, "us")
    else:
        return ""
    return "" if stamp.astype("datetime64[Y]").astype(int) + 1970 <= 1904 else str(stamp)


def _values(ch: Any) -> tuple[np.ndarray | None, str]:
    """The channel's samples as float64 and a note, or None and the reason it is skipped."""
    data = ch[:]
    kind = getattr(data, "dtype", np.dtype(float)).kind
    if kind in "MV":
        return None, f"channel {ch.name!r} holds time stamps, not samples: skipped"
    if kind == "c":  # a spectrum, an IQ signal: no acceleration, and never its real part alone
        return None, f"channel {ch.name!r} holds complex numbers, not samples: skipped"
    if kind in "OUS":  # numbers written as text (an empty entry is a missing sample, NaN), or text
        try:
            numbers = np.array([_text_number(v) for v in data], dtype=float)
        except (TypeError, ValueError):
            return None, f"channel {ch.name!r} holds text, not numbers: skipped"
        return numbers, f"channel {ch.name!r}: numbers stored as text, read as numbers"
    try:
        return np.asarray(data, dtype=float), ""
    except (TypeError, ValueError) as err:
        return None, f"channel {ch.name!r} does not hold numbers ({err}): skipped"


def _text_number(value: Any) -> float:
    """A number stored as text (``str`` or ``bytes``): :func:`float` of it, NaN for an empty entry."""
    text = value.decode("latin-1") if isinstance(value, bytes) else value
    return float(text) if not isinstance(text, str) or text.strip() else np.nan


def _channel(ch: Any, index: int, group: str, start_default: str) -> tuple[Channel | None, list[str]]:
    props = dict(ch.properties)
    values, said = _values(ch)
    notes = [said] if said else []
    if values is None:
        return None, notes
    codes = scale = None
    offset = 0.0
    linear = _linear_scale(props) if props.get("NI_Scaling_Status") == "unscaled" else None
    if linear is not None:
        raw = ch.read_data(scaled=False)
        if isinstance(raw, dict) and len(raw) == 1:
            raw = next(iter(raw.values()))
        if isinstance(raw, np.ndarray) and np.issubdtype(raw.dtype, np.integer):
            slope, intercept = linear
            if np.array_equal(raw.astype(float) * slope + intercept, values, equal_nan=True):
                codes, scale, offset = raw, slope, intercept
            else:
                notes.append(
                    f"{ch.name!r}: scaled values differ from codes * slope + intercept; codes dropped"
                )
    inc = props.get("wf_increment")
    channel = Channel(
        name=str(ch.name),
        values=values,
        unit_label=str(props.get("unit_string", props.get("NI_UnitDescription", ""))),
        x0=float(props.get("wf_start_offset", 0.0)),
        delta_x=float(inc) if inc is not None else None,
        start_datetime=_stamp(props.get("wf_start_time")) or start_default,
        index=index,
        codes=codes,
        code_scale=scale,
        code_offset=offset,
        header={k: _text(v) for k, v in props.items()},
        group=group,
    )
    return channel, notes


def read_tdms(path: Path) -> Export:
    """Read a TDMS file into an :class:`Export`, one segment per group (and time base).

    Parameters
    ----------
    path : pathlib.Path
        The TDMS file; npTDMS's own log messages go into the error or the export's warnings.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        If npTDMS cannot read the file (truncated, not TDMS, unsupported data) or it holds no channel
        data, naming the file.
    """
    from nptdms import TdmsFile  # type: ignore[import-untyped]

    try:
        with path.open("rb") as f:
            signature = f.read(4)
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    if signature not in TDMS_SIGNATURES:  # --format tdms on another file
        raise InputFormatError(f"{path}: byte 0: not a TDMS file (it does not begin with 'TDSm')")

    # npTDMS's modules print warnings to stderr through handlers of their own: set aside while reading,
    # the messages kept for the error or the record instead
    logged = BufferingHandler(sys.maxsize)
    logged.setLevel(logging.WARNING)
    muted = [
        lg
        for name, lg in logging.Logger.manager.loggerDict.items()
        if isinstance(lg, logging.Logger) and name.startswith("nptdms.")
    ]
    handlers = [lg.handlers for lg in muted]
    for lg in muted:
        lg.handlers = []
    logging.getLogger("nptdms").addHandler(logged)
    try:
        tdms = TdmsFile.read(path, raw_timestamps=True)
    except Exception as err:  # npTDMS raises ValueError, KeyError, struct.error... on damaged files
        raise InputFormatError(
            f"{path}: byte 0: not a readable TDMS file: {type(err).__name__}: {err}"
        ) from err
    finally:
        logging.getLogger("nptdms").removeHandler(logged)
        for lg, kept in zip(muted, handlers, strict=True):
            lg.handlers = kept
    messages = [r.getMessage() for r in logged.buffer]
    said = f" (npTDMS: {'; '.join(messages)})" if messages else ""
    header = {k: _text(v) for k, v in tdms.properties.items()}
    notes: list[str] = []
    warnings: list[str] = []
    segments = _parallel(_groups(tdms, header, path, notes, warnings), notes)
    if not segments:
        skipped = f" ({'; '.join(warnings)})" if warnings else ""
        raise InputFormatError(f"{path}: byte 0: TDMS file without any channel data{skipped}{said}")
    warnings += [f"npTDMS: {m}" for m in messages]
    return Export(
        path=path,
        format="tdms",
        segments=tuple(segments),
        header=header,
        notes=tuple(notes),
        warnings=tuple(warnings),
    )


def _groups(
    tdms: Any, header: dict[str, str], path: Path, notes: list[str], warnings: list[str]
) -> list[Segment]:
    """One segment per group (and time base), ``header`` the file's; skipped channels are warned about."""
    # an experiment's start (big-endian and other files with wf_start_time at the 1904 epoch)
    file_start = _stamp(tdms.properties.get("NI_ExpStartTimeStamp"))
    segments: list[Segment] = []
    index = 0
    for group in tdms.groups():
        chans = []
        start = _stamp(group.properties.get("NI_ExpStartTimeStamp")) or file_start
        for ch in group.channels():
            try:
                channel, ch_notes = _channel(ch, index, str(group.name), start)
            except Exception as err:
                raise InputFormatError(
                    f"{path}: group {group.name!r}, channel {ch.name!r}: cannot read: {err}"
                ) from err
            (notes if channel is not None else warnings).extend(
                f"group {group.name!r}: {n}" for n in ch_notes
            )
            if channel is None:
                continue
            chans.append(channel)
            index += 1
        if not chans:
            continue
        seg = Segment(
            channels=tuple(chans),
            label=f"group {group.name!r}",
            header={k: _text(v) for k, v in group.properties.items()},
            file_header=header,
        )
        segments.extend(split_by_time_base(seg))
    return segments


def _parallel(segments: list[Segment], notes: list[str]) -> list[Segment]:
    """Groups recorded at the same time (equal, set start times; same length and interval) become the
    parallel channels of one segment, named ``group/channel``."""
    out: list[Segment] = []
    found: dict[tuple[str, float | None, int], int] = {}  # (start, interval, rows) -> index in out
    for seg in segments:
        first = seg.channels[0]
        key = (first.start_datetime, first.delta_x, seg.n_rows)
        match = found.get(key) if first.start_datetime else None
        if match is None:
            found.setdefault(key, len(out))
            out.append(seg)
            continue
        base = out[match]
        both = (*base.channels, *seg.channels)
        joined = [
            c if c.name.startswith(f"{c.group}/") else replace(c, name=f"{c.group}/{c.name}") for c in both
        ]
        out[match] = replace(base, channels=tuple(joined), label=f"{base.label} + {seg.label} (parallel)")
        notes.append(f"{base.label} and {seg.label} start at the same time: read as parallel channels")
    return out
