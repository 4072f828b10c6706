"""MATLAB ``.mat`` files of records (``bench export --format mat``), and their reader.

Written by :func:`scipy.io.savemat` (MAT version 5, zlib-compressed, columns as column vectors), one
top-level variable per item so that ``load('run.mat')`` puts them in the workspace:

* ``data``: the samples, n_samples x n_channels double, in each channel's unit (``units``);
* ``time``: the nominal time axis ``start_time_s + (0:n-1)'/sample_rate_hz`` [s], n_samples x 1;
* ``sample_rate_hz``, ``start_time_s`` (scalars), ``start_datetime``, ``source`` (char);
* ``channel_names``, ``units`` (1 x n_channels cell arrays of char), ``sensitivity_v_per_m_s2``
  (1 x n_channels, NaN when unknown);
* ``channels``: a 1 x n_channels struct array with the record's channel facts under their stored keys
  (``name``, ``unit``, ``position_m`` 1x3 [m], ``axis`` 1x3, ``sensitivity_v_per_m_s2``, ``range_v``,
  ``code_scale_v``, ``code_offset_v``, ``delay_s``, ``clipped_samples``; ``[]`` when unknown);
* the typed fields, when known: ``chain`` (struct: ``filter_kind``, ``filter_order``, ``filter_cutoff_hz``
  [Hz], ``iepe_tau_s`` [s]),
  ``geometry`` (struct: ``bottom_z_m``, ``top_z_m``), ``spin_hz``, ``unbalance_kg``;
* ``case``: the case the record was simulated with (struct of the paper's symbols, SI), when present;
* ``truth``: the ground truth of a simulation (struct: ``sensor_displacement`` n x c x 3 [m],
  ``sensor_acceleration`` n x c [m/s^2], ``plane_displacement`` n x 2 x 3 [m],
  ``absorber_displacement`` n x 2 [m], ``series``: struct of time series), when present;
* ``codes``: the raw ADC codes (n_samples x n_channels integers), when present;
* ``bench_notes``: the JSON object an exported LVM carries in ``Notes``
  (:func:`bench.export.notes.notes_text`), from which :func:`read_mat` restores the record's facts.

:func:`read_mat` reads the files bench writes (the samples bit for bit); a ``.mat`` without
``bench_notes`` is refused. ``docs/interop.md`` shows the layout and a MATLAB snippet that plots an orbit.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bench import __version__
from bench.errors import InputFormatError
from bench.export.notes import RESTORED_METADATA, notes_text
from bench.fields import from_attrs, stored_fields
from bench.outputs import write_atomic
from bench.records import ChannelInfo, Record, Truth, typed_from_facts

if TYPE_CHECKING:
    from bench.replay.channelmap import ChannelMap

__all__ = ["MAT_SIGNATURE", "is_mat", "read_any_mat", "read_mat", "write_mat"]

#: the first bytes of a MAT version 5 file (its 116-byte text header)
MAT_SIGNATURE = b"MATLAB 5.0 MAT-file"
_FIELD = re.compile(r"[^A-Za-z0-9_]")


def _name(key: str) -> str:
    """A valid MATLAB field name for ``key`` (letters, digits, ``_``; starting with a letter)."""
    name = _FIELD.sub("_", str(key))
    return (name if name[:1].isalpha() else f"x{name}")[:63]


def _matlab(value: Any) -> Any:
    """A value as :func:`scipy.io.savemat` writes it: dicts become structs, None ``[]``, text char."""
    if value is None:
        return np.zeros((0, 0))
    if isinstance(value, Mapping):
        return {_name(k): _matlab(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            return np.asarray(value, dtype=float).reshape(1, -1)
        cell = np.empty((1, len(value)), dtype=object)
        for k, v in enumerate(value):
            cell[0, k] = _matlab(v)
        return cell
    return value


def _channels(record: Record) -> np.ndarray:
    keys = ["name", *(spec.key for spec in stored_fields(ChannelInfo))]
    out = np.empty((1, len(record.channels)), dtype=[(k, object) for k in keys])
    for k, ch in enumerate(record.channels):
        facts = ch.to_dict()
        out[0, k] = tuple(_matlab(facts.get(key)) for key in keys)
    return out


def mat_variables(record: Record) -> dict[str, Any]:
    """The variables :func:`write_mat` saves (module docstring), by name.

    Parameters
    ----------
    record : Record
        The record exported.

    Returns
    -------
    dict
        Variable name -> value as :func:`scipy.io.savemat` takes it.
    """
    n = record.n_samples
    cell = np.empty((1, len(record.channels)), dtype=object)
    units = np.empty((1, len(record.channels)), dtype=object)
    for k, ch in enumerate(record.channels):
        cell[0, k], units[0, k] = ch.name, ch.unit
    sens = [np.nan if ch.sensitivity is None else ch.sensitivity for ch in record.channels]
    out: dict[str, Any] = {
        "data": np.ascontiguousarray(record.data, dtype=float),
        "time": (record.start_time + np.arange(n) / record.sample_rate).reshape(-1, 1),
        "sample_rate_hz": float(record.sample_rate),
        "start_time_s": float(record.start_time),
        "start_datetime": record.start_datetime,
        "source": record.source,
        "channel_names": cell,
        "units": units,
        "sensitivity_v_per_m_s2": np.asarray(sens, dtype=float).reshape(1, -1),
        "channels": _channels(record),
        "bench_export": f"bench {__version__}",
        "bench_notes": notes_text(record),
    }
    if record.chain is not None:
        out["chain"] = _matlab(record.chain.to_dict())
    if record.geometry is not None:
        out["geometry"] = _matlab(record.geometry.to_dict())
    if record.spin_hz is not None:
        out["spin_hz"] = float(record.spin_hz)
    if record.unbalance is not None:
        out["unbalance_kg"] = float(record.unbalance)
    case = record.metadata.get("case")
    if isinstance(case, Mapping):
        out["case"] = _matlab(dict(case))
    if record.codes is not None:
        out["codes"] = np.ascontiguousarray(record.codes)
    if record.truth is not None:
        t = record.truth
        out["truth"] = {
            "sensor_displacement": t.sensor_displacement,
            "sensor_acceleration": t.sensor_acceleration,
            "plane_displacement": t.plane_displacement,
            "absorber_displacement": t.absorber_displacement,
            "series": {_name(k): np.asarray(v).reshape(-1, 1) for k, v in t.series.items()},
        }
    return out


def write_mat(record: Record, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``record`` as a MATLAB ``.mat`` file (layout in the module docstring), atomically.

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
    from scipy.io import savemat

    variables = mat_variables(record)

    def write(tmp: Path) -> None:
        with tmp.open("wb") as f:  # a stream: savemat would append ".mat" to a temporary name
            savemat(f, variables, do_compression=True, oned_as="column", long_field_names=True)

    return write_atomic(path, write, overwrite=overwrite)


def is_mat(path: str | os.PathLike[str]) -> bool:
    """True when the file starts with the text header of a MAT version 5 file.

    Parameters
    ----------
    path : path-like
        The file; one that cannot be read gives False.
    """
    try:
        with Path(path).open("rb") as f:
            return f.read(len(MAT_SIGNATURE)) == MAT_SIGNATURE
    except OSError:
        return False


def _truth(value: Any, n: int) -> Truth | None:
    if value is None:
        return None
    t = value[0, 0]
    series: dict[str, np.ndarray] = {}
    raw = t["series"]
    if raw.dtype.names:
        series = {k: np.asarray(raw[0, 0][k], dtype=float).reshape(n) for k in raw.dtype.names}
    return Truth(
        sensor_displacement=np.asarray(t["sensor_displacement"], dtype=float),
        sensor_acceleration=np.asarray(t["sensor_acceleration"], dtype=float),
        plane_displacement=np.asarray(t["plane_displacement"], dtype=float),
        absorber_displacement=np.asarray(t["absorber_displacement"], dtype=float),
        series=series,
    )


def read_mat(path: str | os.PathLike[str]) -> Record:
    """Read a ``.mat`` file that ``bench export`` wrote back into a record (``source = "import"``).

    The samples are the file's ``data`` bit for bit; channel facts, the typed fields and the
    provenance of :data:`~bench.export.notes.RESTORED_METADATA` come from ``bench_notes``; codes and
    truth from their variables. ``metadata["import"]`` says where the record came from, as for any import.

    Parameters
    ----------
    path : path-like
        The ``.mat`` file.

    Returns
    -------
    Record

    Raises
    ------
    InputFormatError
        If the file is not a readable MAT file, or not one that bench wrote (no ``bench_notes``), or its
        notes disagree with its data.
    """
    path = Path(path)
    raw, mat = _load(path)
    if "bench_notes" not in mat or "data" not in mat:
        raise InputFormatError(
            f"{path}: a MATLAB file that bench export did not write (no bench_notes); bench reads only its "
            "own .mat files: save the data as CSV or TDMS"
        )
    return _bench_record(path, raw, mat)


def read_any_mat(
    path: str | os.PathLike[str], *, channel_map: ChannelMap | None = None, rate: float | None = None
) -> Record:
    """Read a ``.mat`` file: bench's own (:func:`read_mat`) or another tool's, one channel a variable.

    Parameters
    ----------
    path : path-like
        The ``.mat`` file (MAT version 5).
    channel_map : ChannelMap, optional
        Applied to the channels (:func:`bench.export.mapping.map_record` for bench's files; as for a
        text export for the others, :func:`bench.export.matvars.read_foreign_mat`).
    rate : float, optional
        Sample rate [Hz] for a file of another tool without a time base (bench's files state theirs).

    Returns
    -------
    Record

    Raises
    ------
    InputFormatError
        If the file is not a readable MAT file, is bench's but damaged, or another tool's without
        numeric vectors or a time base, or the map does not fit it.
    """
    from bench.export.mapping import map_record
    from bench.export.matvars import read_foreign_mat

    path = Path(path)
    raw, mat = _load(path)
    if "bench_notes" not in mat or "data" not in mat:
        return read_foreign_mat(path, mat, channel_map=channel_map, rate=rate)
    record = _bench_record(path, raw, mat)
    return record if channel_map is None else map_record(record, channel_map, source=path)


def _load(path: Path) -> tuple[bytes, dict[str, Any]]:
    """The file's bytes and its variables (:func:`scipy.io.loadmat`)."""
    from scipy.io import loadmat

    try:
        raw = path.read_bytes()
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read: {err.strerror or err}") from err
    try:
        mat = loadmat(path, squeeze_me=False, appendmat=False)
    except Exception as err:  # scipy raises MatReadError, ValueError, IndexError... on damaged files
        raise InputFormatError(f"{path}: byte 0: not a readable MAT file: {err}") from err
    return raw, mat


def _known(facts: Mapping[str, Any]) -> dict[str, Any]:
    """A channel's saved facts without the unknown ones (``null`` in the notes: not written)."""
    return {k: v for k, v in facts.items() if v is not None}


def _bench_record(path: Path, raw: bytes, mat: dict[str, Any]) -> Record:
    """The record in a ``.mat`` file bench wrote."""
    try:
        facts = json.loads(str(np.asarray(mat["bench_notes"]).ravel()[0]))
        data = np.asarray(mat["data"], dtype=float)
        saved = facts["channels"]
        known = {"name", *(spec.key for spec in stored_fields(ChannelInfo))}
        channels = tuple(
            ChannelInfo(
                name=str(c["name"]),
                **{"unit": "", **from_attrs(ChannelInfo, _known(c), where=f"channel {c['name']!r}")},
                extra={k: v for k, v in c.items() if k not in known and not isinstance(v, dict | list)},
            )
            for c in saved
        )
        meta = facts.get("metadata") if isinstance(facts.get("metadata"), Mapping) else {}
        metadata: dict[str, Any] = {k: meta[k] for k in RESTORED_METADATA if k in meta}
        metadata["import"] = _import_facts(path, raw, facts, data.shape[0])
        return Record(
            data=data,
            channels=channels,
            sample_rate=float(facts["sample_rate_hz"]),
            source="import",
            start_time=float(facts.get("start_time_s") or 0.0),
            start_datetime=str(facts.get("start_datetime") or ""),
            codes=np.asarray(mat["codes"]) if "codes" in mat else None,
            metadata=metadata,
            truth=_truth(mat.get("truth"), data.shape[0]),
            **typed_from_facts(facts, where=f"{path}: bench_notes"),
        )
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise InputFormatError(f"{path}: bench_notes do not describe the data: {err}") from err


def _import_facts(path: Path, raw: bytes, facts: Mapping[str, Any], n: int) -> dict[str, Any]:
    """``metadata["import"]`` of a record read from bench's own file (the keys every import has)."""
    rate = float(facts["sample_rate_hz"])
    return {
        "file": path.name,
        "path": str(path),
        "sha256": hashlib.sha256(raw).hexdigest(),
        "size_bytes": len(raw),
        "format": "mat",
        "format_description": "MATLAB .mat written by bench export (scipy.io.savemat)",
        "segment": "the file",
        "segment_index": 1,
        "segments_in_file": 1,
        "rows": n,
        "rate": {"rate_hz": rate, "derived_from": "bench_notes", "rule": "as written by bench export"},
        "notes": [f"bench export notes ({facts.get('bench_export')}): every channel fact restored"],
        "warnings": [],
    }
