"""The record: the one currency between acquisition (simulate, replay) and analysis (signal, compare).

A :class:`Record` holds equally spaced samples of several channels, shape ``(n_samples, n_channels)``,
with what is known about each channel (sensor, position, axis, sensitivity, range, raw ADC codes) and
about the run (case parameters, solver, DAQ chain, seed). Simulated records also carry the ground truth.
Records are stored as HDF5 files in the layout of ``docs/record-format.md`` (format version 1): plain
groups, 1-D datasets and scalar attributes that h5py, pandas (through h5py), MATLAB ``h5read`` and
HDFView read without bench. Writing is atomic; reading validates the layout and raises
:class:`~bench.errors.InputFormatError` naming the file and what is wrong.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from bench import __version__
from bench.errors import InputFormatError
from bench.outputs import write_atomic

FORMAT_NAME = "bench-record"
FORMAT_VERSION = 1

#: channel names of the paper's four accelerometers (point A = bottom plane, point B = top plane)
SENSOR_NAMES = ("bottom-x", "bottom-y", "top-x", "top-y")

Source = Literal["simulation", "import"]


@dataclass(frozen=True)
class ChannelInfo:
    """What is known about one channel. Unknown items are None."""

    #: channel name (``bottom-x`` ... for mapped sensors, else the name in the file)
    name: str
    #: unit of the channel's samples in :attr:`Record.data` (``m/s^2`` for accelerometers)
    unit: str = "m/s^2"
    #: sensor position relative to point A in tank (B2) axes [m], shape (3,)
    position: tuple[float, float, float] | None = None
    #: sensing axis, unit vector in tank (B2) axes, shape (3,)
    axis: tuple[float, float, float] | None = None
    #: sensor sensitivity [V/(m/s^2)]
    sensitivity: float | None = None
    #: DAQ input range, +- [V]
    range_v: float | None = None
    #: volts per ADC code [V]; the voltage is ``codes * code_scale + code_offset``
    code_scale: float | None = None
    #: voltage at code 0 [V]
    code_offset: float = 0.0
    #: delay of this channel's samples after the nominal scan instant [s] (multiplexer)
    delay: float = 0.0
    #: number of samples at the ends of the ADC range (clipped)
    clipped: int = 0
    #: anything else (original name, sign, transverse sensitivity, ...), JSON-safe scalars
    extra: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict of the fields."""
        return {
            "name": self.name,
            "unit": self.unit,
            "position_m": None if self.position is None else list(self.position),
            "axis": None if self.axis is None else list(self.axis),
            "sensitivity_v_per_m_s2": self.sensitivity,
            "range_v": self.range_v,
            "code_scale_v": self.code_scale,
            "code_offset_v": self.code_offset,
            "delay_s": self.delay,
            "clipped_samples": self.clipped,
            **dict(self.extra.items()),
        }


@dataclass(frozen=True)
class Truth:
    """Ground truth of a simulated record, at the sample instants (absent for imports)."""

    #: displacement of each sensor point in inertial axes [m], shape (n_samples, n_channels, 3),
    #: at the channel's own sampling instants (nominal instant + channel delay)
    sensor_displacement: NDArray
    #: noise-free, unfiltered specific force along each sensor axis [m/s^2], shape (n_samples, n_channels)
    sensor_acceleration: NDArray
    #: displacement of the plane centres A (bottom) and B (top) [m], shape (n_samples, 2, 3),
    #: at the nominal instants
    plane_displacement: NDArray
    #: absorber's displacement relative to the basket (x_a, y_a) [m], shape (n_samples, 2); NaN if locked
    absorber_displacement: NDArray


@dataclass(frozen=True)
class Record:
    """Equally spaced samples of several channels, with their metadata.

    Arrays follow the house convention ``(n_samples, n_channels)``.
    """

    #: samples in each channel's unit (m/s^2 for accelerometers), shape (n_samples, n_channels)
    data: NDArray
    #: one entry per column of ``data``
    channels: tuple[ChannelInfo, ...]
    #: sample rate [Hz]
    sample_rate: float
    #: ``"simulation"`` or ``"import"``
    source: Source
    #: time of the first sample [s] (simulations: from the unbalance angle origin; imports: file's X0)
    start_time: float = 0.0
    #: wall-clock start of the recording if known (ISO 8601 string), else ""
    start_datetime: str = ""
    #: raw ADC codes, shape (n_samples, n_channels), integers; None if the source had none
    codes: NDArray | None = None
    #: run metadata: nested mappings of JSON-safe scalars (case, solver, daq, seed, import, ...)
    metadata: Mapping[str, Any] = field(default_factory=dict)
    #: ground truth (simulations only)
    truth: Truth | None = None

    def __post_init__(self) -> None:
        if self.data.ndim != 2:
            raise ValueError("data must have shape (n_samples, n_channels)")
        n, c = self.data.shape
        if len(self.channels) != c:
            raise ValueError(f"{c} data columns but {len(self.channels)} channels")
        names = [ch.name for ch in self.channels]
        if len(set(names)) != len(names):
            raise ValueError(f"channel names must be unique, got {names}")
        if not (np.isfinite(self.sample_rate) and self.sample_rate > 0):
            raise ValueError(f"sample_rate must be > 0 Hz, got {self.sample_rate}")
        if self.codes is not None and self.codes.shape != self.data.shape:
            raise ValueError(f"codes must have shape {self.data.shape}")
        if self.source not in ("simulation", "import"):
            raise ValueError(f"source must be 'simulation' or 'import', got {self.source!r}")
        if self.truth is not None:
            t = self.truth
            shapes = {
                "sensor_displacement": (t.sensor_displacement.shape, (n, c, 3)),
                "sensor_acceleration": (t.sensor_acceleration.shape, (n, c)),
                "plane_displacement": (t.plane_displacement.shape, (n, 2, 3)),
                "absorber_displacement": (t.absorber_displacement.shape, (n, 2)),
            }
            for key, (got, want) in shapes.items():
                if got != want:
                    raise ValueError(f"truth.{key} must have shape {want}, got {got}")

    @property
    def n_samples(self) -> int:
        """Number of samples per channel."""
        return int(self.data.shape[0])

    @property
    def duration(self) -> float:
        """``n_samples / sample_rate`` [s]."""
        return self.n_samples / self.sample_rate

    @property
    def time(self) -> NDArray:
        """Nominal sample instants [s], shape (n_samples,)."""
        return self.start_time + np.arange(self.n_samples) / self.sample_rate

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Names of the channels, in column order."""
        return tuple(ch.name for ch in self.channels)

    def channel(self, name: str) -> NDArray:
        """Samples of one channel by name, shape (n_samples,)."""
        try:
            return self.data[:, self.channel_names.index(name)]
        except ValueError:
            raise KeyError(f"no channel {name!r}; channels: {', '.join(self.channel_names)}") from None

    def to_dataframe(self) -> Any:
        """The samples as a pandas DataFrame indexed by time [s], one column per channel."""
        import pandas as pd

        return pd.DataFrame(self.data, index=pd.Index(self.time, name="time_s"), columns=self.channel_names)

    def info(self) -> dict[str, Any]:
        """JSON-safe summary (what ``bench info`` prints)."""
        return {
            "source": self.source,
            "sample_rate_hz": self.sample_rate,
            "n_samples": self.n_samples,
            "duration_s": self.duration,
            "start_time_s": self.start_time,
            "start_datetime": self.start_datetime,
            "channels": [{**ch.to_dict(), "n_samples": self.n_samples} for ch in self.channels],
            "has_codes": self.codes is not None,
            "has_truth": self.truth is not None,
            "metadata": _plain(self.metadata),
        }


# --------------------------------------------------------------------------------------------- HDF5


def _plain(value: Any) -> Any:
    """Convert numpy scalars and tuples to JSON-safe Python values, recursively."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _write_attrs(obj: Any, values: Mapping[str, Any]) -> None:
    """Scalars become attributes; nested mappings become subgroups. None is omitted; bools are 0/1;
    lists of strings are string arrays, other lists float arrays."""
    import h5py

    for key, value in values.items():
        if isinstance(value, Mapping):
            _write_attrs(obj.require_group(key), value)
        elif value is None:
            continue
        elif isinstance(value, bool | np.bool_):
            obj.attrs[key] = np.uint8(value)
        elif isinstance(value, list | tuple):
            if value and all(isinstance(v, str) for v in value):
                obj.attrs.create(key, list(value), dtype=h5py.string_dtype())
            else:
                obj.attrs[key] = np.asarray(value, dtype=float)
        else:
            obj.attrs[key] = value


def _read_attrs(obj: Any) -> dict[str, Any]:
    import h5py

    out: dict[str, Any] = {}
    for key, value in obj.attrs.items():
        if isinstance(value, bytes):
            value = value.decode()
        elif isinstance(value, np.ndarray) and value.dtype.kind in "OSU":
            value = [v.decode() if isinstance(v, bytes) else str(v) for v in value.tolist()]
        out[key] = _plain(value)
    for key, child in obj.items():
        if isinstance(child, h5py.Group):
            out[key] = _read_attrs(child)
    return out


def _channel_attrs(ch: ChannelInfo, index: int) -> dict[str, Any]:
    d = ch.to_dict()
    d.pop("name")
    return {"index": index, **d}


def write_record(record: Record, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``record`` to an HDF5 file atomically (layout: ``docs/record-format.md``).

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.
    """
    import h5py

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            root = {
                "format": FORMAT_NAME,
                "format_version": FORMAT_VERSION,
                "bench_version": __version__,
                "source": record.source,
                "sample_rate_hz": float(record.sample_rate),
                "start_time_s": float(record.start_time),
                "start_datetime": record.start_datetime,
                "duration_s": float(record.duration),
                "n_samples": record.n_samples,
                "channel_names": list(record.channel_names),
            }
            _write_attrs(f, root)
            t = f.create_dataset("time", data=record.time)
            t.attrs["unit"] = "s"
            chans = f.create_group("channels")
            for i, ch in enumerate(record.channels):
                g = chans.create_group(ch.name)
                _write_attrs(g, _channel_attrs(ch, i))
                d = g.create_dataset("data", data=np.ascontiguousarray(record.data[:, i]))
                d.attrs["unit"] = ch.unit
                if record.codes is not None:
                    c = g.create_dataset("codes", data=np.ascontiguousarray(record.codes[:, i]))
                    c.attrs["unit"] = "ADC code"
                    c.attrs["volts"] = "codes * code_scale_v + code_offset_v"
            _write_attrs(f.create_group("metadata"), _plain(record.metadata))
            if record.truth is not None:
                tg = f.create_group("truth")
                tr = record.truth
                items = {
                    "sensor_displacement": (tr.sensor_displacement, "m"),
                    "sensor_acceleration": (tr.sensor_acceleration, "m/s^2"),
                    "plane_displacement": (tr.plane_displacement, "m"),
                    "absorber_displacement": (tr.absorber_displacement, "m"),
                }
                for key, (arr, unit) in items.items():
                    ds = tg.create_dataset(key, data=arr)
                    ds.attrs["unit"] = unit
                tg.attrs.create("planes", ["bottom", "top"], dtype=h5py.string_dtype())

    return write_atomic(path, write, overwrite=overwrite)


def _require(cond: bool, path: Path, what: str) -> None:
    if not cond:
        raise InputFormatError(f"{path}: not a bench record: {what}")


def read_record(path: str | os.PathLike[str]) -> Record:
    """Read a record written by :func:`write_record`.

    Raises
    ------
    InputFormatError
        If the file is missing, not HDF5, truncated, not a bench record, of an unknown format version,
        or inconsistent (naming the file and the item).
    """
    import h5py

    path = Path(path)
    if not path.is_file():
        raise InputFormatError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise InputFormatError(
            f"{path}: not a readable HDF5 file (truncated or another format): {err}"
        ) from err
    try:
        with f:
            return _read_open(f, path)
    except (KeyError, ValueError, TypeError, OSError) as err:
        raise InputFormatError(f"{path}: damaged bench record: {err}") from err


def _read_open(f: Any, path: Path) -> Record:
    attrs = _read_attrs(f)
    _require(attrs.get("format") == FORMAT_NAME, path, f"attribute format is {attrs.get('format')!r}")
    version = attrs.get("format_version")
    _require(
        version == FORMAT_VERSION,
        path,
        f"format_version {version!r} (this bench reads version {FORMAT_VERSION})",
    )
    names = attrs["channel_names"]
    names = [names] if isinstance(names, str) else names
    _require("channels" in f, path, "no /channels group")
    n = int(attrs["n_samples"])
    columns, code_columns, infos = [], [], []
    for name in names:
        _require(name in f["channels"], path, f"channel {name!r} listed but missing")
        g = f["channels"][name]
        a = _read_attrs(g)
        data = g["data"][...]
        _require(data.shape == (n,), path, f"channel {name!r} has {data.shape[0]} samples, expected {n}")
        columns.append(data.astype(float))
        code_columns.append(g["codes"][...] if "codes" in g else None)
        known = {
            "index", "unit", "position_m", "axis", "sensitivity_v_per_m_s2", "range_v", "code_scale_v",
            "code_offset_v", "delay_s", "clipped_samples",
        }  # fmt: skip
        infos.append(
            ChannelInfo(
                name=name,
                unit=a.get("unit", ""),
                position=None if "position_m" not in a else tuple(a["position_m"]),
                axis=None if "axis" not in a else tuple(a["axis"]),
                sensitivity=a.get("sensitivity_v_per_m_s2"),
                range_v=a.get("range_v"),
                code_scale=a.get("code_scale_v"),
                code_offset=float(a.get("code_offset_v", 0.0)),
                delay=float(a.get("delay_s", 0.0)),
                clipped=int(a.get("clipped_samples", 0)),
                extra={k: v for k, v in a.items() if k not in known and not isinstance(v, dict)},
            )
        )
    codes = None
    present = [c for c in code_columns if c is not None]
    if present and len(present) == len(code_columns):
        codes = np.stack(present, axis=1)
    truth = None
    if "truth" in f:
        tg = f["truth"]
        truth = Truth(
            sensor_displacement=tg["sensor_displacement"][...],
            sensor_acceleration=tg["sensor_acceleration"][...],
            plane_displacement=tg["plane_displacement"][...],
            absorber_displacement=tg["absorber_displacement"][...],
        )
    metadata = _read_attrs(f["metadata"]) if "metadata" in f else {}
    data = np.stack(columns, axis=1) if columns else np.zeros((n, 0))
    return Record(
        data=data,
        channels=tuple(infos),
        sample_rate=float(attrs["sample_rate_hz"]),
        source=attrs["source"],
        start_time=float(attrs.get("start_time_s", 0.0)),
        start_datetime=str(attrs.get("start_datetime", "")),
        codes=codes,
        metadata=metadata,
        truth=truth,
    )
