"""Universal File Format dataset 58 of records (``bench export --format uff``), and its reader.

Written by the published layout (the SDRC/I-DEAS *Universal File Datasets Summary*, dataset 58 and its
binary variant 58b): one dataset 58b (function at a nodal degree of freedom) per channel, its ten
ASCII records followed by the ordinates as little-endian IEEE doubles, so the samples come back bit
for bit (ASCII 58 keeps 12 digits). Record 1 is ``    58b     1     2          11  <bytes> 0 0 0 0``
(little endian, IEEE 754, 11 ASCII lines). Each dataset is a time response (function type 1) with an
even abscissa: ``abscissa_min`` = the record's start time [s], ``abscissa_inc`` = 1/rate [s] (data type
17, time, unit ``s``); the ordinate's data type is 12 (acceleration) for ``m/s^2`` and ``g`` channels,
else 0, its unit label the channel's unit. The response node is the sensor's plane (1 bottom, 2 top,
else the channel's number + 10) and the direction its sensing axis (1/2/3 for +X/+Y/+Z tank axes,
negative when reversed, 0 when oblique or unknown). The reference node and direction are 0.

``id1`` is the channel name; ``id2`` ``bench <version> <source>``; ``id3`` to ``id5`` hold
``key=value`` tokens, separated by spaces, of what UFF has no field for, packed in their 80 characters
each (a token that does not fit is left out): ``rate_hz`` and ``t0_s`` exactly (the header keeps 6
digits), ``start`` (ISO wall-clock start), ``sens`` [V/(m/s^2)], ``delay_s``, ``pos`` (x/y/z [m]),
``chain`` (kind/order/cutoff [Hz]/IEPE tau [s]), ``geo`` (bottom/top [m]), ``spin_hz``, ``m_D_kg``.

:func:`read_uff` reads the datasets 58 and 58b (real, even abscissa) of any UFF file, e.g. pyuff's or
a modal package's; other datasets are skipped. Without bench's tokens the rate is ``1/abscissa_inc``
(snapped to a round rate, :func:`bench.replay.timeaxis.snap_rate`) and the start ``abscissa_min``.
pyuff is not used: its ASCII writer keeps 12 digits, it turns NaN into numbers, and the 58b files of
pyuff 2.5.8 are not read back by its own reader (``docs/interop.md``); it reads ours exactly (tested).
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from bench import __version__
from bench.errors import InputFormatError, ParameterError
from bench.outputs import write_atomic
from bench.records import AnalogChain, ChannelInfo, PlaneGeometry, Record

__all__ = ["is_uff", "read_uff", "uff_bytes", "uff_datasets", "uff_losses", "uff_tokens", "write_uff"]

#: the width of a UFF text record
LINE = 80
_ACCELERATION = ("m/s^2", "g")
#: window of the rate snapped from a 6-digit ``abscissa_inc`` (1.5 x its relative rounding bound)
HEADER_REL_TOL = 1.5 * 0.5e-5


def _node(ch: ChannelInfo, k: int) -> int:
    plane = ch.name.split("-", 1)[0]
    return {"bottom": 1, "top": 2}.get(plane, k + 11)


def _direction(axis: tuple[float, float, float] | None) -> int:
    if axis is None:
        return 0
    for k, value in enumerate(axis):
        if abs(abs(value) - 1.0) < 1e-12 and all(abs(v) < 1e-12 for j, v in enumerate(axis) if j != k):
            return (k + 1) * (1 if value > 0 else -1)
    return 0


def uff_tokens(record: Record, ch: ChannelInfo) -> list[str]:
    """The ``key=value`` tokens of one channel's ``id3``-``id5`` lines (module docstring).

    Parameters
    ----------
    record : Record
        The record (rate, start, typed fields).
    ch : ChannelInfo
        The channel (sensitivity, delay, position).

    Returns
    -------
    list of str
        In the order they are packed; unknown facts are left out.
    """
    out = [f"rate_hz={record.sample_rate!r}", f"t0_s={record.start_time!r}"]
    if record.start_datetime:
        out.append(f"start={record.start_datetime}")
    if ch.sensitivity is not None:
        out.append(f"sens={ch.sensitivity!r}")
    if ch.delay:
        out.append(f"delay_s={ch.delay!r}")
    if ch.position is not None:
        out.append("pos=" + "/".join(repr(float(v)) for v in ch.position))
    if record.chain is not None:
        c = record.chain
        out.append(f"chain={c.kind}/{c.order}/{c.cutoff!r}/{c.iepe_tau!r}")
    if record.geometry is not None:
        g = record.geometry
        out.append(f"geo={g.bottom_z!r}/{g.top_z!r}")
    if record.spin_hz is not None:
        out.append(f"spin_hz={record.spin_hz!r}")
    if record.unbalance is not None:
        out.append(f"m_D_kg={record.unbalance!r}")
    return out


def _pack(tokens: list[str], lines: int) -> list[str]:
    out = [""] * lines
    for token in tokens:
        for k in range(lines):
            joined = f"{out[k]} {token}" if out[k] else token
            if len(joined) <= LINE:
                out[k] = joined
                break
    return [line or "NONE" for line in out]


def _ascii_records(record: Record, k: int) -> list[str]:
    """Records 2 to 12 of channel ``k``'s dataset (each padded to 80 characters where text)."""
    ch = record.channels[k]
    id3, id4, id5 = _pack(uff_tokens(record, ch), 3)
    acc = ch.unit in _ACCELERATION

    def text(value: str) -> str:
        return f"{value[:LINE]:<{LINE}}"

    def axis(kind: int, label: str, unit: str) -> str:
        return f"{kind:10d}{0:5d}{0:5d}{0:5d} {label[:20]:<20} {unit[:20]:<20}"

    name = ch.name.encode("ascii", "replace").decode()
    return [
        text(name),
        text(f"bench {__version__} {record.source}"),
        text(id3),
        text(id4),
        text(id5),
        f"{1:5d}{0:10d}{0:5d}{0:10d} {'bench':>10}{_node(ch, k):10d}{_direction(ch.axis):4d} "
        f"{'NONE':>10}{0:10d}{0:4d}",
        f"{4:10d}{record.n_samples:10d}{1:10d}{record.start_time:13.5e}{1 / record.sample_rate:13.5e}"
        f"{0.0:13.5e}",
        axis(17, "Time", "s"),
        axis(12 if acc else 0, "acceleration" if acc else "response", ch.unit or "NONE"),
        axis(0, "NONE", "NONE"),
        axis(0, "NONE", "NONE"),
    ]


def uff_losses(record: Record) -> list[str]:
    """What a UFF file cannot carry of the channels' names and units (ASCII, 80 and 20 characters).

    Parameters
    ----------
    record : Record
        The record to be written.

    Returns
    -------
    list of str
        One warning per channel name or unit that would come back otherwise (empty when none).
    """
    out = []
    for ch in record.channels:
        for what, text, room in (("name", ch.name, LINE), ("unit", ch.unit, 20)):
            kept = text.encode("ascii", "replace").decode()[:room]
            if kept != text:
                out.append(
                    f"channel {ch.name!r}: its {what} is written to UFF as {kept!r} "
                    f"(ASCII, {room} characters at most)"
                )
    return out


def uff_bytes(record: Record, k: int) -> bytes:
    """The dataset 58b of channel ``k``: ``-1``, record 1, eleven ASCII records, the doubles, ``-1``.

    Parameters
    ----------
    record : Record
        The record.
    k : int
        Channel index [-].

    Returns
    -------
    bytes
    """
    values = np.ascontiguousarray(record.data[:, k], dtype="<f8").tobytes()
    head = f"{-1:6d}\n{58:6d}b{1:6d}{2:6d}{11:12d}{len(values):12d}{0:6d}{0:6d}{0:12d}{0:12d}\n"
    ascii_part = "".join(f"{line}\n" for line in _ascii_records(record, k))
    return (head + ascii_part).encode("ascii") + values + f"{-1:6d}\n".encode("ascii")


def write_uff(record: Record, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``record`` as a UFF file, one binary dataset 58 per channel (module docstring), atomically.

    Parameters
    ----------
    record : Record
        Any record.
    path : path-like
        Output file (``.uff`` or ``.unv``); missing directories are created.
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ParameterError
        If a channel name or unit holds a control character (a line end would cut its record).
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.
    """

    for ch in record.channels:  # a line end would end the ASCII record: the file would not read back
        if any(ord(c) < 32 or ord(c) == 127 for c in ch.name + ch.unit):
            raise ParameterError(
                f"channel {ch.name!r}: its name or unit holds a control character; UFF cannot carry it"
            )

    def write(tmp: Path) -> None:
        with tmp.open("wb") as f:
            for k in range(len(record.channels)):
                f.write(uff_bytes(record, k))

    return write_atomic(path, write, overwrite=overwrite)


def is_uff(path: str | os.PathLike[str]) -> bool:
    """True when the file starts as a UFF file: a line ``-1``, then a dataset number.

    Parameters
    ----------
    path : path-like
        The file; one that cannot be read gives False.
    """
    try:
        with Path(path).open("rb") as f:
            head = [line.strip() for line in f.read(256).split(b"\n")[:-1]]
    except OSError:
        return False
    if len(head) < 2 or head[0] != b"-1":
        return False
    number = next((line for line in head if line != b"-1"), b"")  # some writers put "-1" twice
    return number.split(b" ")[0].rstrip(b"b").isdigit()


def _facts(ds: Mapping[str, Any]) -> dict[str, str]:
    out: dict[str, str] = {}
    for key in ("id3", "id4", "id5"):
        for token in str(ds.get(key, "")).split():
            name, sep, value = token.partition("=")
            if sep:
                out[name] = value
    return out


def _floats(text: str) -> list[float]:
    return [float(v) for v in text.split("/")]


def _axis(direction: int) -> tuple[float, float, float] | None:
    if direction == 0 or abs(direction) > 3:
        return None
    axis = [0.0, 0.0, 0.0]
    axis[abs(direction) - 1] = 1.0 if direction > 0 else -1.0
    return (axis[0], axis[1], axis[2])


def _names(sets: list[dict[str, Any]]) -> list[str]:
    """Channel names: ``id1``, else the node and direction (``3:+Y``); a repeated ``id1`` gets them added."""
    from bench.export.mapping import uff_alias

    ids = [str(s.get("id1", "")).strip() for s in sets]
    ids = ["" if i.upper() == "NONE" else i for i in ids]
    where = [uff_alias(int(s.get("rsp_node", 0)), int(s.get("rsp_dir", 0))) for s in sets]
    names = [i if i and ids.count(i) == 1 else f"{i} {w}".strip() for i, w in zip(ids, where, strict=True)]
    return [n if names.count(n) == 1 else f"{n} #{k}" for k, n in enumerate(names)]


def _channel(ds: Mapping[str, Any], facts: Mapping[str, str], name: str) -> ChannelInfo:
    unit = str(ds.get("ordinate_axis_units_lab", "")).strip()
    pos = _floats(facts["pos"]) if "pos" in facts else None
    return ChannelInfo(
        name=name,
        unit="" if unit == "NONE" else unit,
        position=None if pos is None else (pos[0], pos[1], pos[2]),
        axis=_axis(int(ds.get("rsp_dir", 0))),
        sensitivity=float(facts["sens"]) if "sens" in facts else None,
        delay=float(facts.get("delay_s", 0.0)),
        extra={"uff_node": int(ds.get("rsp_node", 0)), "uff_direction": int(ds.get("rsp_dir", 0))},
    )


def _typed(facts: Mapping[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if "chain" in facts:
        kind, order, cutoff, tau = facts["chain"].split("/")
        out["chain"] = AnalogChain(kind=kind, order=int(order), cutoff=float(cutoff), iepe_tau=float(tau))  # type: ignore[arg-type]
    if "geo" in facts:
        bottom, top = facts["geo"].split("/")
        out["geometry"] = PlaneGeometry(
            bottom_z=None if bottom == "None" else float(bottom), top_z=None if top == "None" else float(top)
        )
    if "spin_hz" in facts:
        out["spin_hz"] = float(facts["spin_hz"])
    if "m_D_kg" in facts:
        out["unbalance"] = float(facts["m_D_kg"])
    return out


def _line(raw: bytes, pos: int) -> tuple[str, int]:
    end = raw.find(b"\n", pos)
    end = len(raw) if end < 0 else end
    return raw[pos:end].decode("latin-1").rstrip("\r"), end + 1


def _number(text: str) -> float:
    return float(text.replace("D", "E").replace("d", "e"))


def _parse58(lines: list[str], where: str) -> dict[str, Any]:
    """The fields of records 2-12 of a dataset 58 that a record needs."""
    if len(lines) < 11:
        raise InputFormatError(f"{where}: dataset 58 with {len(lines)} of its 11 header records")
    dof, form, _, ordinate = lines[5], lines[6], lines[7], lines[8]
    try:
        out = {
            **{f"id{k + 1}": lines[k].strip() for k in range(5)},
            "func_type": int(dof[0:5]),
            "rsp_node": int(dof[41:51]),
            "rsp_dir": int(dof[51:55]),
            "ord_data_type": int(form[0:10]),
            "num_pts": int(form[10:20]),
            "even": int(form[20:30]),
            "abscissa_min": _number(form[30:43]),
            "abscissa_inc": _number(form[43:56]),
            "ordinate_axis_units_lab": ordinate[42:62].strip(),
        }
    except ValueError as err:
        raise InputFormatError(f"{where}: dataset 58 header records are malformed: {err}") from err
    if out["ord_data_type"] not in (2, 4):
        raise InputFormatError(
            f"{where}: dataset 58 of complex data (type {out['ord_data_type']}); not a time record"
        )
    if out["even"] != 1:
        raise InputFormatError(f"{where}: dataset 58 with an uneven abscissa; not a sampled time record")
    return out


def uff_datasets(raw: bytes, path: Path) -> list[dict[str, Any]]:
    """The datasets 58 and 58b of a UFF file, with their ordinates as float64 ``data``.

    Parameters
    ----------
    raw : bytes
        The file's content.
    path : pathlib.Path
        The file, for messages.

    Returns
    -------
    list of dict
        ``id1``-``id5``, ``rsp_node``, ``rsp_dir``, ``abscissa_min`` [s], ``abscissa_inc`` [s],
        ``ordinate_axis_units_lab``, ``data``; datasets of other numbers are skipped.

    Raises
    ------
    InputFormatError
        If a dataset is cut short or malformed.
    """
    out: list[dict[str, Any]] = []
    pos = 0
    while pos < len(raw):
        line, pos = _line(raw, pos)
        if line.strip() != "-1":
            if line.strip():
                raise InputFormatError(f"{path}: byte {pos}: expected the '-1' that opens a dataset")
            continue
        head, pos = _line(raw, pos)
        if head.strip() == "-1":  # an empty delimiter pair
            head, pos = _line(raw, pos)
        number = head[:6].strip()
        binary = head[6:7] in ("b", "B")
        where = f"{path}: dataset {len(out) + 1} ({number}{'b' if binary else ''})"
        if binary:
            try:
                order, n_ascii, n_bytes = int(head[7:13]), int(head[19:31]), int(head[31:43])
            except ValueError as err:
                raise InputFormatError(f"{where}: malformed binary header {head!r}") from err
            lines = []
            for _ in range(n_ascii):
                text, pos = _line(raw, pos)
                lines.append(text)
            block = raw[pos : pos + n_bytes]
            if len(block) < n_bytes:
                raise InputFormatError(f"{where}: cut short: {len(block)} of {n_bytes} bytes of data")
            pos += n_bytes
            end, pos = _line(raw, pos)
            if end.strip() != "-1":
                raise InputFormatError(f"{where}: no '-1' after its {n_bytes} bytes of data")
            if number != "58":
                continue
            ds = _parse58(lines, where)
            dtype = ("<" if order == 1 else ">") + ("f8" if ds["ord_data_type"] == 4 else "f4")
            ds["data"] = np.frombuffer(block, dtype=dtype).astype(float)
        else:
            lines = []
            while True:
                if pos >= len(raw):
                    raise InputFormatError(f"{where}: cut short: no closing '-1'")
                text, pos = _line(raw, pos)
                if text.strip() == "-1":
                    break
                lines.append(text)
            if number != "58":
                continue
            ds = _parse58(lines, where)
            try:
                ds["data"] = np.array([_number(v) for line in lines[11:] for v in line.split()], dtype=float)
            except ValueError as err:
                raise InputFormatError(f"{where}: a data value is not a number: {err}") from err
        if ds["data"].shape[0] != ds["num_pts"]:
            raise InputFormatError(f"{where}: {ds['data'].shape[0]} values, its header says {ds['num_pts']}")
        out.append(ds)
    return out


def read_uff(path: str | os.PathLike[str]) -> Record:
    """Read the datasets 58 of a UFF file into a record (``source = "import"``), one channel each.

    Parameters
    ----------
    path : path-like
        The UFF file (ASCII or binary datasets 58 of real values on an even abscissa).

    Returns
    -------
    Record
        Samples as stored (binary 58: bit for bit); rate, start, sensitivities, positions and typed
        fields from bench's tokens when present; axes from the response directions.

    Raises
    ------
    InputFormatError
        If the file is malformed or cut short, holds no dataset 58, or its datasets differ in length
        or spacing.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    sets = uff_datasets(raw, path)
    if not sets:
        raise InputFormatError(f"{path}: UFF file without a dataset 58 (function at a nodal DOF)")
    lengths = {len(s["data"]) for s in sets}
    incs = {float(s.get("abscissa_inc", 0.0)) for s in sets}
    if len(lengths) > 1 or len(incs) > 1:
        what = f"length ({sorted(lengths)} samples)" if len(lengths) > 1 else f"spacing ({sorted(incs)} s)"
        raise InputFormatError(
            f"{path}: its {len(sets)} datasets 58 differ in {what}; one record needs one time base"
        )
    if not next(iter(incs)) > 0:
        raise InputFormatError(f"{path}: abscissa increment {next(iter(incs))!r} s: not a time record")
    first = _facts(sets[0])
    if "rate_hz" in first:
        rate = float(first["rate_hz"])
    else:  # the header's 6 digits: snapped like a printed LabVIEW interval (docs/replay.md)
        from bench.replay.timeaxis import snap_rate

        estimate = 1.0 / next(iter(incs))
        rate = snap_rate(estimate, HEADER_REL_TOL) or estimate
    start = float(first["t0_s"]) if "t0_s" in first else float(sets[0].get("abscissa_min", 0.0))
    try:
        channels = tuple(_channel(s, _facts(s), n) for s, n in zip(sets, _names(sets), strict=True))
        typed = _typed(first)
    except (ValueError, TypeError) as err:
        raise InputFormatError(f"{path}: bench's tokens in id3-id5 are malformed: {err}") from err
    data = np.column_stack([np.asarray(s["data"], dtype=float) for s in sets])
    meta = {
        "file": path.name,
        "path": str(path),
        "sha256": hashlib.sha256(raw).hexdigest(),
        "size_bytes": len(raw),
        "format": "uff",
        "format_description": "Universal File Format, datasets 58/58b",
        "segment": "the file",
        "segment_index": 1,
        "segments_in_file": 1,
        "rows": data.shape[0],
        "rate": {
            "rate_hz": rate,
            "derived_from": "bench tokens" if "rate_hz" in first else "abscissa_inc",
            "rule": "as written" if "rate_hz" in first else "1/abscissa_inc, snapped to a round rate",
        },
        "notes": [f"{len(sets)} datasets 58, one channel each"],
        "warnings": [],
    }
    return Record(
        data=data,
        channels=channels,
        sample_rate=rate,
        source="import",
        start_time=start,
        start_datetime=first.get("start", ""),
        metadata={"import": meta},
        **typed,
    )
