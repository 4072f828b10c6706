"""A lab export becomes a :class:`~bench.records.Record`: segment choice, rate, units, channel map.

The import never scales: ``Record.data`` holds the file's values bit for bit, in the unit the file
(or the channel map) states; a mapped sensor gets its name, ``sensitivity`` [V/(m/s^2)] and its
sensing ``axis`` (``(-1, 0, 0)`` for an x sensor with ``sign = -1``; the sign is also kept in
``extra["sign"]``, for information) so that the analysis calibrates. Everything the file says that
a record has no field for (header fields, per-channel X0/Delta_X, comments, how the rate was
derived, reader notes and warnings) goes to ``Record.metadata["import"]``; plane heights from the
map become :attr:`Record.geometry`. See ``docs/replay.md``.
"""

from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.errors import BenchError, InputFormatError
from bench.inputs import regular_file
from bench.records import ChannelInfo, PlaneGeometry, Record
from bench.replay.channelmap import ChannelMap, load_channel_map
from bench.replay.channels import channels_of
from bench.replay.detect import FORMATS, detect_format
from bench.replay.export import Export, Segment
from bench.replay.segments import choose_segment
from bench.replay.text import parse_stamp
from bench.replay.timeaxis import RateEstimate, TimeAxisReport, analyse_time, rate_from_step

__all__ = ["NoTimeAxisError", "Progress", "describe_export", "import_file", "read_export", "to_record"]

#: ``progress(done_bytes, total_bytes)``, told when the file has been read
Progress = Callable[[int, int], None]

#: what each format calls its stated sample interval
INTERVAL_NAMES = {"signalexpress-text": "dt", "nicsv": "Interval", "tdms": "wf_increment"}
#: comment cells kept in the metadata (the count is always kept)
MAX_COMMENTS = 200


class NoTimeAxisError(InputFormatError):
    """The export has no usable time axis: ``--rate`` is needed (``bench info`` still describes it)."""


def read_export(
    path: str | os.PathLike[str],
    *,
    fmt: str | None = None,
    progress: Progress | None = None,
    seen: Callable[[bytes], None] | None = None,
) -> Export:
    """Read a lab export with the reader of its (detected or given) format.

    Parameters
    ----------
    path : str or os.PathLike
        The export; it is only read.
    fmt : str or None, optional
        Force a format (:data:`bench.replay.detect.FORMATS`) instead of detecting it.
    progress : callable or None, optional
        ``progress(done_bytes, total_bytes)`` [bytes]; not called for TDMS.
    seen : callable or None, optional
        ``seen(content)``, called with a text file's bytes once read; not called for TDMS.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        If the file is missing, ``fmt`` is unknown, or the reader refuses the content.
    """
    from bench.replay.delimited import read_delimited
    from bench.replay.lvm import read_lvm
    from bench.replay.nicsv import read_nicsv
    from bench.replay.signalexpress import read_signalexpress_csv, read_signalexpress_text
    from bench.replay.tdms import read_tdms
    from bench.replay.text import read_text

    path = Path(path)
    if not path.is_file():
        raise InputFormatError(f"{path}: no such file")
    if fmt is not None and fmt not in FORMATS:
        raise InputFormatError(f"{path}: unknown format {fmt!r}; expected one of {', '.join(FORMATS)}")
    name = fmt or detect_format(path)
    if name == "tdms":
        return read_tdms(path)
    tf = read_text(path, seen)
    if progress is not None:
        progress(len(tf.lines.data), len(tf.lines.data))
    if not tf.lines:
        raise InputFormatError(f"{path}: line 1: empty file")
    if name in ("lvm", "lvm-noheader"):
        return read_lvm(tf, fmt=name)
    readers = {
        "signalexpress-csv": read_signalexpress_csv,
        "signalexpress-text": read_signalexpress_text,
        "nicsv": read_nicsv,
    }
    return readers.get(name, read_delimited)(tf)


def describe_export(path: str | os.PathLike[str], *, missing: str = "") -> dict[str, Any]:
    """The layout, segments, channels and rows of an export, and what it lacks to be imported.

    Parameters
    ----------
    path : path-like
        The export; it is only read.
    missing : str, optional
        Why it cannot be imported as it is (the import's message), kept as ``missing``.

    Returns
    -------
    dict
        ``{"file", "format", "segments": [{"label", "rows", "channels": [{"name", "unit", "samples"}]}],
        "notes", "warnings", "missing"}``, JSON-safe.

    Raises
    ------
    InputFormatError
        If the file cannot be read at all.
    """
    from bench.export.mat import is_mat

    if is_mat(path):  # another tool's .mat (bench's own always has a time base)
        from bench.export.matvars import foreign_mat_export

        export = foreign_mat_export(Path(path))
    else:
        export = read_export(path)
    return {
        "file": str(export.path),
        "format": export.format,
        "segments": [
            {
                "label": seg.label,
                "rows": seg.n_rows,
                "channels": [
                    {"name": c.name, "unit": c.unit_label, "samples": c.n_finite} for c in seg.channels
                ],
            }
            for seg in export.segments
        ],
        "notes": [*export.notes, *(n for seg in export.segments for n in seg.notes)],
        "warnings": [*export.warnings, *(w for seg in export.segments for w in seg.warnings)],
        "missing": missing,
    }


def import_file(
    path: str | os.PathLike[str],
    *,
    channel_map: str | os.PathLike[str] | ChannelMap | None = None,
    fmt: str | None = None,
    rate: float | None = None,
    segment: int | None = None,
    progress: Progress | None = None,
) -> Record:
    """Read a LabVIEW/SignalExpress/NI CSV/TDMS/delimited export into a record (``source="import"``).

    Parameters
    ----------
    path : path-like
        The export; it is only read.
    channel_map : path-like or ChannelMap, optional
        TOML map naming the sensors, sensitivities and plane heights (``docs/channel-map.md``).
    fmt : str, optional
        Force a format (:data:`bench.replay.detect.FORMATS`) instead of detecting it.
    rate : float, optional
        Sample rate [Hz]; overrides the file's time axis (required when the file has none).
    segment : int, optional
        1-based segment to import; by default the first segment (with the compatible segments that
        follow it joined), or the one holding the mapped columns.
    progress : callable, optional
        ``progress(done_bytes, total_bytes)``, called once the file has been read (the CLI's progress bar).

    Returns
    -------
    Record
        Samples as in the file, shape (n_samples, n_channels), in each channel's unit.

    Raises
    ------
    InputFormatError
        One line naming the file, the line and the cause (see ``docs/replay.md``).
    """
    path = regular_file(path)  # a FIFO would block the reader
    try:
        with ThreadPoolExecutor(1) as pool:
            export, facts = _read_hashed(path, fmt, progress, pool)
            cmap = (
                load_channel_map(channel_map) if isinstance(channel_map, str | os.PathLike) else channel_map
            )
            return to_record(export, channel_map=cmap, rate=rate, segment=segment, file_facts=facts)
    except BenchError:
        raise
    except OverflowError as err:  # a time column reaching 1e999 (issue 16): the file's fault, one line
        raise InputFormatError(f"{path}: numbers too large for a time axis or a rate: {err}") from err
    except ValueError as err:  # the record refuses what the file states (a rate of 1e-300 Hz, ...)
        raise InputFormatError(f"{path}: {err}") from err


def _read_hashed(
    path: Path, fmt: str | None, progress: Progress | None, pool: ThreadPoolExecutor
) -> tuple[Export, Callable[[], dict[str, Any]]]:
    """The export, and its file facts when ready: a text file's bytes (read once) are hashed in ``pool``
    while they are parsed (hashlib releases the GIL), so that a file growing meanwhile is described as
    read; a TDMS file is hashed from the disk. The digest is waited for when the facts are asked for."""
    digest: list[tuple[Future[str], int]] = []
    export = read_export(
        path,
        fmt=fmt,
        progress=progress,
        seen=lambda raw: digest.append((pool.submit(lambda: hashlib.sha256(raw).hexdigest()), len(raw))),
    )
    return export, lambda: _file_facts(export.path, (digest[0][0].result(), digest[0][1]) if digest else None)


def _file_facts(path: Path, read: tuple[str, int] | None = None) -> dict[str, Any]:
    """The file's name, path, and SHA-256 and size: of the bytes read when given, else of the disk
    (read in blocks, not mapped, so that a file that shrinks meanwhile cannot raise SIGBUS)."""
    if read is None:
        with path.open("rb") as f:
            read = (hashlib.file_digest(f, "sha256").hexdigest(), path.stat().st_size)
    return {"file": path.name, "path": str(path.resolve()), "sha256": read[0], "size_bytes": read[1]}


def to_record(
    export: Export,
    *,
    channel_map: ChannelMap | None = None,
    rate: float | None = None,
    segment: int | None = None,
    file_facts: Callable[[], dict[str, Any]] | None = None,
) -> Record:
    """Turn a read export into a record (see :func:`import_file` for the parameters and errors).

    Parameters
    ----------
    export : Export
        The export, from :func:`read_export`.
    channel_map : ChannelMap or None, optional
        The sensors, sensitivities and plane heights, from
        :func:`~bench.replay.channelmap.load_channel_map`.
    rate : float or None, optional
        Sample rate [Hz]; overrides the file's time axis (required when the file has none).
    segment : int or None, optional
        1-based segment to import; by default as in :func:`import_file`.
    file_facts : callable or None, optional
        ``file_facts()``: the metadata's ``file``, ``path``, ``sha256`` and ``size_bytes``, called once
        the record's checks are done; by default those of the file on disk.

    Returns
    -------
    Record
        Samples as in the file, in each channel's unit.
    """
    k, seg, chosen_warnings = choose_segment(export, channel_map, segment)
    warnings = [*export.warnings, *seg.warnings, *chosen_warnings, *_cut_short(export)]
    time, report, chosen, time_warnings = _time_base(export, seg, rate)
    chans = channels_of(export, seg, channel_map)
    start_time, start_dt, start_notes = _start(seg, time, chosen.rate_hz)
    infos, x0_notes, x0_warnings = _x0_delays(chans.infos, *_channel_starts(seg), chosen.rate_hz)
    meta: dict[str, Any] = {
        **(file_facts() if file_facts is not None else _file_facts(export.path)),
        "format": export.format,
        "format_description": FORMATS.get(export.format, ""),
        "segment": seg.label,
        "segment_index": k + 1,
        "segments_in_file": len(export.segments),
        "rows": seg.n_rows,
        "first_line": seg.first_line,
        "rate": chosen.to_dict(),
        "time_axis": _axis_facts(time, report, chosen),
        "header": dict(seg.file_header or export.header),
        "segment_header": dict(seg.header),
        "comments": list(seg.comments[:MAX_COMMENTS]),
        "n_comments": len(seg.comments),
        "channel_map": "" if channel_map is None else str(channel_map.path),
        "notes": [*export.notes, *seg.notes, *chans.notes, *start_notes, *x0_notes],
        "warnings": [*warnings, *time_warnings, *chans.warnings, *x0_warnings],
    }
    g = {} if channel_map is None else channel_map.geometry
    return Record(
        data=chans.data,
        channels=tuple(infos),
        sample_rate=chosen.rate_hz,
        source="import",
        start_time=start_time,
        start_datetime=start_dt,
        codes=chans.codes,
        metadata={"import": meta},
        geometry=PlaneGeometry(bottom_z=g.get("bottom_z_m"), top_z=g.get("top_z_m")) if g else None,
    )


def _cut_short(export: Export) -> list[str]:
    """A warning when a text export's last byte is not a line break (LF or CR)."""
    if export.format in ("tdms", "mat"):  # mat: bench.export.matvars
        return []
    with export.path.open("rb") as f:
        f.seek(max(f.seek(0, os.SEEK_END) - 1, 0))
        if f.read(1) in (b"", b"\n", b"\r"):  # b"": an empty file
            return []
    return [
        "the file does not end with a line break: it may have been cut short, and the last row "
        "may be incomplete (check its last values)"
    ]


def _time_base(
    export: Export, seg: Segment, rate: float | None
) -> tuple[NDArray | None, TimeAxisReport | None, RateEstimate, list[str]]:
    """The segment's X values (its own, or the first channel's), how they run, the rate (``--rate``,
    else the X column, else the stated interval) and the warnings about them."""
    warnings: list[str] = []
    time = seg.time
    if time is None:
        times = [ch.time for ch in seg.channels if ch.time is not None and ch.n_finite]
        if times:
            time = times[0]
            if any(not _agree(t, time, seg.time_resolution) for t in times[1:]):
                warnings.append("the channels' X columns differ; the first one sets the rate")
    report = analyse_time(time, seg.lines, seg.time_resolution) if time is not None else None
    from_x = report.rate if report is not None else None
    stated = [ch for ch in seg.channels if ch.delta_x and math.isfinite(ch.delta_x) and ch.delta_x > 0]
    name = INTERVAL_NAMES.get(export.format, "Delta_X")
    unusable = next(  # a stated interval that is no sample interval: named when nothing else times the file
        (
            f"{name} {ch.delta_x_text or repr(ch.delta_x)} is not a positive sample interval"
            for ch in seg.channels
            if ch.delta_x is not None and not (math.isfinite(ch.delta_x) and ch.delta_x > 0)
        ),
        "no stated interval",
    )
    live = [ch for ch in stated if ch.n_finite] or stated
    step = None
    if live and live[0].delta_x is not None:  # (always: stated intervals are positive numbers)
        step = rate_from_step(live[0].delta_x, live[0].delta_x_text, name)
    if time is not None and from_x is None and rate is None:
        warnings.append("the X column never advances: it gives no rate")
    # an interval of exactly 1 s with nothing else timing the samples (an X column that never
    # advances, or no start time) is LabVIEW's unset default
    untimed = time is not None or not any(ch.start_datetime for ch in seg.channels)
    untimed = untimed and not export.header.get("author", "").startswith("bench ")  # bench's own TDMS
    if rate is None and from_x is None and step is not None and step.estimate_hz == 1.0 and untimed:
        where = seg.label if export.format == "tdms" else f"line {seg.first_line or 1}"
        raise NoTimeAxisError(
            f"{export.path}: {where}: {step.derived_from} 1 with no other timing is LabVIEW's 'no timing' "
            "default, not a real 1 Hz; give the sample rate with --rate"
        )
    if rate is not None:
        chosen = RateEstimate(rate, "--rate", rate, 0.0, False, f"{rate:.10g} Hz given by --rate")
        for other in (from_x, step):
            if (
                other is not None
                and abs(other.estimate_hz - rate) > max(other.relative_uncertainty, 1e-6) * rate
            ):
                warnings.append(f"--rate {rate:.10g} Hz overrides the file: {other.rule}")
    elif from_x is not None:
        chosen = from_x
        if (
            step is not None
            and abs(step.estimate_hz - chosen.rate_hz) > step.relative_uncertainty * chosen.rate_hz
        ):
            warnings.append(
                f"{step.derived_from} disagrees with the X column: {step.rule}; the X column is used"
            )
    elif step is not None:
        chosen = step
    else:
        where = seg.label if export.format in ("tdms", "mat") else f"line {seg.first_line or 1}"
        damaged = [w for w in export.warnings if "less data than expected" in w or "not a multiple" in w]
        cause = f" (the file looks truncated: {damaged[0]})" if damaged else ""
        x = "no X column" if time is None else "an X column that never advances"
        raise NoTimeAxisError(
            f"{export.path}: {where}: no time axis ({x}, {unusable}){cause}; give the sample rate with --rate"
        )
    if rate is None and chosen.rate_hz == 1.0:  # class 9: the default's look, with timing that agrees
        warnings.append(
            f"a sample rate of exactly 1 Hz ({chosen.rule}): LabVIEW's interval for data written without "
            "timing, or an X column of sample numbers; if the acquisition ran faster, give --rate"
        )
    if report is not None:
        warnings += report.warnings()
    return time, report, chosen, warnings


def _agree(a: NDArray, b: NDArray, resolution: float) -> bool:
    """Whether two X columns agree where both have a value (a shorter channel ends in empty cells), or
    are the same axis a fraction of a sample apart (the multiplexer: the channels' X0 tell the delay),
    within the print ``resolution`` [s] of the X values."""
    both = ~(np.isnan(a) | np.isnan(b))
    if np.array_equal(a[both], b[both]):
        return True
    gap = a[both] - b[both]
    step = float(np.median(np.diff(a[both]))) if np.count_nonzero(both) > 1 else 0.0
    return bool(step > 0 and np.ptp(gap) <= 2 * resolution + 1e-6 * step and abs(float(gap[0])) < step)


def _finite_time(time: NDArray | None) -> tuple[NDArray, NDArray | None] | None:
    """The time values without NaN cells and the sample index of each (None: all are there); None
    without a time column or a finite time."""
    if time is None:
        return None
    if not np.isnan(time.max(initial=0.0)):
        return (time, None) if time.size else None
    at = np.flatnonzero(~np.isnan(time))
    return (time[at], at) if at.size else None


def _start(seg: Segment, time: NDArray | None, rate_hz: float) -> tuple[float, str, list[str]]:
    """Time of the first sample [s] (of its time cell, or back from the first time given at the
    ``rate_hz``), the wall-clock start (ISO 8601 or ""), and notes."""
    finite = _finite_time(time)
    if finite is None:
        start_time = seg.channels[0].x0 or 0.0
    else:
        t, at = finite
        start_time = float(t[0]) - (0.0 if at is None else int(at[0]) / rate_hz)
    start_dt = next((ch.start_datetime for ch in seg.channels if ch.start_datetime), "")
    notes = []
    if not start_dt and any(
        parse_stamp(ch.header.get("Date", ""), ch.header.get("Time", ""))[1] for ch in seg.channels
    ):
        notes.append(
            "the file's start date/time is LabVIEW's 1904 epoch in local time (t0 not set); "
            "start_datetime left empty"
        )
    return start_time, start_dt, notes


def _axis_facts(time: NDArray | None, report: TimeAxisReport | None, rate: RateEstimate) -> dict[str, Any]:
    """How the time axis was read, and how far its values are from the nominal instants."""
    axis: dict[str, Any] = {"source": rate.derived_from}  # the source actually used
    finite = _finite_time(time)
    if report is not None:
        axis.update(report.to_dict())
        if report.uniform and finite is not None:
            # |t - (t0 + i / rate)| at the samples with a time, worked in one array
            t, at = finite
            deviation = np.arange(t.size, dtype=np.float64) if at is None else (at - at[0]).astype(np.float64)
            deviation /= rate.rate_hz
            deviation += t[0]
            np.subtract(t, deviation, out=deviation)
            axis["max_deviation_from_nominal_s"] = float(np.max(np.abs(deviation, out=deviation)))
    return axis


def _channel_starts(seg: Segment) -> tuple[list[float | None], str]:
    """Each channel's start [s] and what states it: its numeric ``X0`` when those differ, else its
    absolute start stamp (SignalExpress ``X0`` strings, LVM per-channel ``Time``, TDMS
    ``wf_start_time``, NI CSV ``Timestamp``) when those differ, as seconds after the earliest."""
    x0 = [ch.x0 for ch in seg.channels]
    stamps = [ch.start_datetime for ch in seg.channels]
    if len({v for v in x0 if v is not None}) > 1 or not all(stamps) or len(set(stamps)) == 1:
        return x0, "per-channel X0"
    t = np.array(stamps, dtype="datetime64[us]")
    return [float(v) * 1e-6 for v in (t - t.min()) / np.timedelta64(1, "us")], "per-channel start times"


def _x0_delays(
    infos: Sequence[ChannelInfo], x0: Sequence[float | None], what: str, sample_rate: float
) -> tuple[list[ChannelInfo], list[str], list[str]]:
    """Channels of one scan whose starts ``x0`` [s] (``what`` states them) differ by less than a
    sample period (``sample_rate`` [Hz]) were sampled one after another by a multiplexed converter:
    ``x0 - min(x0)`` becomes each one's ``delay``; larger skews are only warned about. The channels,
    notes and warnings."""
    values = [v for v in x0 if v is not None and np.isfinite(v)]
    if len(values) < 2 or len(set(values)) == 1 or len(values) != len(infos):
        return list(infos), [], []
    base = min(values)
    skew = [float(v) - base for v in x0 if v is not None]
    if max(skew) >= 1.0 / sample_rate:
        return (
            list(infos),
            [],
            [
                f"the channels start at different times ({what} up to {max(skew):.6g} s apart, a "
                "sample or more): not corrected; the orbit phases between channels carry this offset"
            ],
        )
    out = [replace(ch, delay=d) for ch, d in zip(infos, skew, strict=True)]
    note = f"{what} differ by up to {max(skew) * 1e6:.3g} us: taken as each channel's sampling delay"
    return out, [note], []
