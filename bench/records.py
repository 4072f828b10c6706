"""The record: the one currency between acquisition (simulate, replay) and analysis (signal, compare).

A :class:`Record` holds equally spaced samples of several channels, shape ``(n_samples, n_channels)``,
with what is known about each channel (sensor, position, axis, sensitivity, range, raw ADC codes), typed
fields for what the analysis needs of the run (analog chain, plane geometry, spin, unbalance) and the
run's provenance (case, solver, DAQ settings, seed). Simulated records also carry the ground truth.
Records are stored as HDF5 files in the layout of ``docs/record-format.md`` (format version 2; version 1
files still open): plain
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
from bench.analog import AnalogChain
from bench.errors import BenchError, InputFormatError, ParameterError
from bench.fields import field_rows, from_attrs, stored, stored_fields, to_attrs
from bench.hdf5io import create_checked, read_attrs, read_dataset, write_attrs
from bench.outputs import check_output, jsonable, write_atomic

FORMAT_NAME = "bench-record"
FORMAT_VERSION = 2
#: versions :func:`read_record` opens (version 1: the chain, geometry, spin and unbalance in metadata)
READABLE_VERSIONS = (1, 2)

#: channel names of the paper's four accelerometers (point A = bottom plane, point B = top plane)
SENSOR_NAMES = ("bottom-x", "bottom-y", "top-x", "top-y")

Source = Literal["simulation", "import"]

#: plausible sample rates [Hz]: a time column spaced 1e-300 s (or 1e300 s) is damage, not a rate
MIN_RATE_HZ = 1e-3
MAX_RATE_HZ = 1e9


@dataclass(frozen=True)
class ChannelInfo:
    """What is known about one channel. Unknown items are None.

    Each stored field declares its HDF5 attribute (in ``/channels/<name>``), JSON key and unit once
    (:func:`bench.fields.stored`).
    """

    #: channel name (``bottom-x`` ... for mapped sensors, else the name in the file); the HDF5 group name
    name: str
    unit: str = stored(
        "unit", "", "unit of the samples in data (m/s^2 for accelerometers)", kind="str", default="m/s^2"
    )
    position: tuple[float, float, float] | None = stored(
        "position_m",
        "m",
        "sensor position relative to point A in tank (B2) axes, (3,)",
        kind="vector3",
        default=None,
    )
    axis: tuple[float, float, float] | None = stored(
        "axis", "1", "sensing axis, unit vector in tank (B2) axes, (3,)", kind="vector3", default=None
    )
    sensitivity: float | None = stored(
        "sensitivity_v_per_m_s2", "V/(m/s^2)", "sensor sensitivity", default=None
    )
    range_v: float | None = stored("range_v", "V", "DAQ input range, +-", default=None)
    code_scale: float | None = stored(
        "code_scale_v", "V", "volts per ADC code: volts = codes * code_scale_v + code_offset_v", default=None
    )
    code_offset: float = stored("code_offset_v", "V", "voltage at code 0", default=0.0)
    delay: float = stored(
        "delay_s",
        "s",
        "delay of the channel's samples after the nominal scan instant (multiplexer)",
        default=0.0,
    )
    clipped: int = stored(
        "clipped_samples", "1", "samples at the ends of the ADC range", kind="int", default=0
    )
    #: anything else (original name, sign, transverse sensitivity, ...), JSON-safe scalars; stored as
    #: further attributes of the channel group
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("position", "axis"):
            value = getattr(self, key)
            if value is not None and (len(value) != 3 or not np.all(np.isfinite(value))):
                raise ValueError(f"channel {self.name!r}: {key} must be 3 finite numbers, got {value!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict: the name, every declared field by its stored key (None when unknown), extras."""
        known = {spec.key: None for spec in stored_fields(self)}
        return {"name": self.name, **known, **to_attrs(self), **dict(self.extra.items())}


@dataclass(frozen=True)
class PlaneGeometry:
    """Heights of the measurement planes above point A [m] (where their sensors are, when unknown)."""

    bottom_z: float | None = stored(
        "bottom_z_m", "m", "height of the bottom plane (A) above point A", default=None
    )
    top_z: float | None = stored("top_z_m", "m", "height of the top plane (B) above point A", default=None)

    def __post_init__(self) -> None:
        for key in ("bottom_z", "top_z"):
            value = getattr(self, key)
            if value is not None and not np.isfinite(value):
                raise ValueError(f"plane geometry: {key} must be finite, got {value!r}")
        if self.bottom_z is not None and self.top_z is not None and not self.top_z > self.bottom_z:
            raise ValueError(
                f"plane geometry: top_z {self.top_z} m must lie above bottom_z {self.bottom_z} m"
            )

    def height(self, plane: str) -> float | None:
        """Height of ``"bottom"`` or ``"top"`` [m], None if unknown.

        Parameters
        ----------
        plane : {"bottom", "top"}
            The measurement plane.
        """
        return {"bottom": self.bottom_z, "top": self.top_z}[plane]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict keyed as stored."""
        return to_attrs(self)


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
    #: time series of a run whose speed changes (``/truth/series/<name>``, unit in the name's suffix:
    #: ``speed_hz``, ``angle_rad``, ``rod_stress_pa``), each shape (n_samples,), at the nominal instants;
    #: empty for constant-speed records
    series: Mapping[str, NDArray] = field(default_factory=dict)


@dataclass(frozen=True)
class Record:
    """Equally spaced samples of several channels, with what analysis needs to know about them.

    Arrays follow the house convention ``(n_samples, n_channels)``. What the analysis reads is a typed
    field (the analog chain, the plane geometry, the spin and the unbalance, each None when unknown);
    :attr:`metadata` holds provenance only (case, solver, DAQ settings, seed, import facts, warnings).
    Each stored field declares its HDF5 key and unit once (:func:`bench.fields.stored`).
    """

    #: samples in each channel's unit (m/s^2 for accelerometers), shape (n_samples, n_channels)
    data: NDArray
    #: one entry per column of ``data``
    channels: tuple[ChannelInfo, ...]
    sample_rate: float = stored("sample_rate_hz", "Hz", "sample (scan) rate")
    source: Source = stored("source", "", '"simulation" or "import"', kind="str")
    start_time: float = stored(
        "start_time_s",
        "s",
        "time of the first sample (simulations: from the unbalance angle origin; imports: the file's X0)",
        default=0.0,
    )
    start_datetime: str = stored(
        "start_datetime", "", "wall-clock start (ISO 8601) if known, else empty", kind="str", default=""
    )
    #: raw ADC codes, shape (n_samples, n_channels), integers; None if the source had none
    codes: NDArray | None = None
    #: the analog chain common to every channel (``/chain``); None: unknown, nothing is undone
    chain: AnalogChain | None = None
    #: heights of the measurement planes (``/geometry``); None: unknown (channel positions may tell)
    geometry: PlaneGeometry | None = None
    spin_hz: float | None = stored(
        "spin_hz",
        "Hz",
        "nominal spin of the basket, if known (the orbit pipeline estimates its own)",
        default=None,
    )
    unbalance: float | None = stored("unbalance_kg", "kg", "test unbalance mass m_D, if known", default=None)
    #: provenance: nested mappings of JSON-safe scalars (case, solver, daq settings, seed, import, ...)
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
        if not (np.isfinite(self.sample_rate) and MIN_RATE_HZ <= self.sample_rate <= MAX_RATE_HZ):
            raise ValueError(
                f"sample_rate must lie between {MIN_RATE_HZ:g} and {MAX_RATE_HZ:g} Hz, got {self.sample_rate}"
            )
        if not np.isfinite(self.start_time):
            raise ValueError(f"start_time must be finite, got {self.start_time}")
        if self.codes is not None and self.codes.shape != self.data.shape:
            raise ValueError(f"codes must have shape {self.data.shape}")
        if self.source not in ("simulation", "import"):
            raise ValueError(f"source must be 'simulation' or 'import', got {self.source!r}")
        for key, value in (("spin_hz", self.spin_hz), ("unbalance", self.unbalance)):
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ValueError(f"{key} must be > 0 when known, got {value!r}")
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

    @property
    def warnings(self) -> list[str]:
        """Warnings the acquisition or the import left in the metadata."""
        out = list(self.metadata.get("warnings", []) or [])
        imported = self.metadata.get("import")
        if isinstance(imported, Mapping):
            out += list(imported.get("warnings", []) or [])
        return [str(w) for w in out]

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

    def describe(self) -> dict[str, Any]:
        """JSON-safe description of the record (what ``bench info --json`` prints), keyed as stored."""
        return jsonable(
            {
                **{spec.key: None for spec in stored_fields(self)},
                **to_attrs(self),
                "n_samples": self.n_samples,
                "duration_s": self.duration,
                "chain": None if self.chain is None else self.chain.to_dict(),
                "geometry": None if self.geometry is None else self.geometry.to_dict(),
                "channels": [{**ch.to_dict(), "n_samples": self.n_samples} for ch in self.channels],
                "has_codes": self.codes is not None,
                "has_truth": self.truth is not None,
                "metadata": self.metadata,
            }
        )


# --------------------------------------------------------------------------------------------- HDF5

#: root attributes that are facts of the file, not fields of the record
FILE_ATTRS: tuple[tuple[str, str, str], ...] = (
    ("format", "text", f'"{FORMAT_NAME}"'),
    ("format_version", "1", f"{FORMAT_VERSION} (readers refuse versions they do not know; 1 is still read)"),
    ("bench_version", "text", "version of bench that wrote the file"),
    ("duration_s", "s", "n_samples / sample_rate_hz"),
    ("n_samples", "1", "samples per channel"),
    ("channel_names", "text array", "channel names in column order"),
)


def format_tables() -> str:
    """The attribute tables of ``docs/record-format.md``, generated from the field declarations.

    ``tools/record_format.py`` writes them into the document; a test checks it is current.
    """
    sections = [
        ("Root attributes (`/`)", [*FILE_ATTRS, *field_rows(Record)]),
        ("Analog chain (`/chain`, absent when unknown)", field_rows(AnalogChain)),
        ("Plane geometry (`/geometry`, absent when unknown)", field_rows(PlaneGeometry)),
        ("Channel attributes (`/channels/<name>`)", [("index", "1", "column of the channel"),
                                                      *field_rows(ChannelInfo)]),
    ]  # fmt: skip
    lines: list[str] = []
    for title, rows in sections:
        lines += [f"### {title}", "", "| key | unit | meaning |", "|---|---|---|"]
        lines += [f"| `{key}` | {unit} | {doc} |" for key, unit, doc in rows]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


#: the suffixes of a record file
RECORD_SUFFIXES = (".h5", ".hdf5")


def check_record_output(path: str | os.PathLike[str], *, overwrite: bool) -> Path:
    """Refuse a record's output ``path`` early (see :func:`bench.outputs.check_output` for ``overwrite``),
    and one without an HDF5 suffix: ``-o other.csv --overwrite`` would put a record over an export."""
    target = check_output(path, overwrite=overwrite)
    if target.suffix.lower() not in RECORD_SUFFIXES:
        raise ParameterError(f"-o {target}: a record is an HDF5 file; use the suffix .h5")
    return target


def write_record(record: Record, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``record`` to an HDF5 file atomically (layout: ``docs/record-format.md``).

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.
    """
    import h5py

    def build(f: Any) -> None:
        root = {
            "format": FORMAT_NAME,
            "format_version": FORMAT_VERSION,
            "bench_version": __version__,
            **to_attrs(record),
            "duration_s": float(record.duration),
            "n_samples": record.n_samples,
            "channel_names": list(record.channel_names),
        }
        write_attrs(f, jsonable(root))
        if record.chain is not None:
            write_attrs(f.create_group("chain"), to_attrs(record.chain))
        if record.geometry is not None:
            write_attrs(f.create_group("geometry"), to_attrs(record.geometry))
        t = create_checked(f, "time", record.time)
        t.attrs["unit"] = "s"
        chans = f.create_group("channels")
        for i, ch in enumerate(record.channels):
            g = chans.create_group(ch.name)
            write_attrs(g, jsonable({"index": i, **to_attrs(ch), **dict(ch.extra.items())}))
            d = create_checked(g, "data", np.ascontiguousarray(record.data[:, i]))
            d.attrs["unit"] = ch.unit
            if record.codes is not None:
                c = create_checked(g, "codes", np.ascontiguousarray(record.codes[:, i]))
                c.attrs["unit"] = "ADC code"
                c.attrs["volts"] = "codes * code_scale_v + code_offset_v"
        write_attrs(f.create_group("metadata"), jsonable(record.metadata))
        if record.truth is not None:
            _write_truth(f.create_group("truth"), record.truth)

    def write(tmp: Path) -> None:
        # the file is built in memory and written by Python: a full disk or ``ulimit -f`` is then an
        # OSError of our own write, never an HDF5 write failure (which h5py reports at exit, then
        # crashes in)
        # HDF5 1.8's object headers (libver v108, readable since 2008): attributes over 64 KiB (the names
        # of thousands of channels, a speed profile of many points) are stored densely instead of failing
        with h5py.File(tmp.name, "w", driver="core", backing_store=False, libver=("v108", "v108")) as f:
            build(f)
            f.flush()
            image = f.id.get_file_image()
        with tmp.open("wb") as out:
            out.write(image)

    return write_atomic(path, write, overwrite=overwrite)


def _write_truth(tg: Any, tr: Truth) -> None:
    import h5py

    items = {
        "sensor_displacement": (tr.sensor_displacement, "m"),
        "sensor_acceleration": (tr.sensor_acceleration, "m/s^2"),
        "plane_displacement": (tr.plane_displacement, "m"),
        "absorber_displacement": (tr.absorber_displacement, "m"),
    }
    for key, (arr, unit) in items.items():
        ds = create_checked(tg, key, arr)
        ds.attrs["unit"] = unit
    tg.attrs.create("planes", ["bottom", "top"], dtype=h5py.string_dtype())
    if tr.series:
        sg = tg.create_group("series")
        for key, arr in tr.series.items():
            create_checked(sg, key, np.asarray(arr, dtype=float)).attrs["unit"] = key.rsplit("_", 1)[-1]


def _require(cond: bool, path: Path, what: str) -> None:
    if not cond:
        raise InputFormatError(f"{path}: not a bench record: {what}")


def read_record(path: str | os.PathLike[str]) -> Record:
    """Read a record written by :func:`write_record` (format version 2, or 1 of earlier bench).

    Parameters
    ----------
    path : str or os.PathLike
        The HDF5 record.

    Returns
    -------
    Record

    Raises
    ------
    InputFormatError
        If the file is missing or not a regular file, not HDF5, truncated, not a bench record, of an
        unknown format version, or damaged: a missing, retyped or reshaped dataset, a sample checksum
        (Fletcher-32) that fails, a missing or wrong-typed attribute, a non-finite position, delay,
        start time, spin, unbalance or chain parameter, a link loop, zero samples (one line
        ``<file>: damaged record: <what>``).
    """
    import h5py

    from bench.inputs import regular_file

    path = regular_file(path, "record")
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise InputFormatError(
            f"{path}: damaged record: not a readable HDF5 file (truncated or another format): {err}"
        ) from err
    try:
        with f:
            return _read_open(f, path)
    except InputFormatError:
        raise
    except (KeyError, ValueError, TypeError, OSError, RuntimeError, OverflowError, UnicodeError) as err:
        raise InputFormatError(f"{path}: damaged record: {err}") from err


def _read_channel(g: Any, name: str, n: int, path: Path) -> tuple[NDArray, NDArray | None, ChannelInfo]:
    import h5py

    if not isinstance(g, h5py.Group):
        raise ValueError(f"channel {name!r} is not a group")
    a = read_attrs(g)
    data = read_dataset(g, "data", (n,))
    known = {"index", *(spec.key for spec in stored_fields(ChannelInfo))}
    info = ChannelInfo(
        name=name,
        **{"unit": "", **from_attrs(ChannelInfo, a, where=f"channel {name!r}")},
        extra={k: v for k, v in a.items() if k not in known and not isinstance(v, dict)},
    )
    codes = read_dataset(g, "codes", (n,), kinds="iu") if "codes" in g else None
    return data.astype(float), codes, info


def _channel_names(value: Any) -> list[str]:
    names = [value] if isinstance(value, str) else value
    if not isinstance(names, list) or not names or not all(isinstance(v, str) and v for v in names):
        raise ValueError(f"channel_names must be a non-empty list of names, got {value!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"channel_names lists a name twice: {names}")
    return names


def _n_samples(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | float) or not float(value).is_integer():
        raise ValueError(f"n_samples must be a whole number, got {value!r}")
    if not value >= 1:
        raise ValueError(f"n_samples is {value!r}: the record holds no samples")
    return int(value)


def _read_open(f: Any, path: Path) -> Record:
    import h5py

    attrs = read_attrs(f)
    _require(attrs.get("format") == FORMAT_NAME, path, f"attribute format is {attrs.get('format')!r}")
    version = attrs.get("format_version")
    _require(
        version in READABLE_VERSIONS,
        path,
        f"format_version {version!r} (this bench reads versions {', '.join(map(str, READABLE_VERSIONS))})",
    )
    if "channel_names" not in attrs or "n_samples" not in attrs:
        raise ValueError("root attributes channel_names and n_samples are required")
    names = _channel_names(attrs["channel_names"])
    if not ("channels" in f and isinstance(f["channels"], h5py.Group)):
        raise ValueError("no /channels group")
    n = _n_samples(attrs["n_samples"])
    for group in ("chain", "geometry", "truth", "metadata"):
        if group in f and not isinstance(f[group], h5py.Group):
            raise ValueError(f"/{group} is a {type(f[group]).__name__}, not a group")
    columns, code_columns, infos = [], [], []
    for name in names:
        if name not in f["channels"]:
            raise ValueError(f"channel {name!r} listed in channel_names but missing")
        data, codes, info = _read_channel(f["channels"][name], name, n, path)
        columns.append(data)
        code_columns.append(codes)
        infos.append(info)
    codes = None
    present = [c for c in code_columns if c is not None]
    if present and len(present) == len(code_columns):
        codes = np.stack(present, axis=1)
    truth = None
    if "truth" in f:
        tg, c = f["truth"], len(names)
        truth = Truth(
            sensor_displacement=read_dataset(tg, "sensor_displacement", (n, c, 3), "f"),
            sensor_acceleration=read_dataset(tg, "sensor_acceleration", (n, c), "f"),
            plane_displacement=read_dataset(tg, "plane_displacement", (n, 2, 3), "f"),
            absorber_displacement=read_dataset(tg, "absorber_displacement", (n, 2), "f"),
            series={k: read_dataset(tg["series"], k, (n,), "f") for k in tg["series"]}
            if "series" in tg
            else {},
        )
    metadata = attrs.get("metadata", {})
    typed = from_attrs(Record, attrs, where="root")
    if version == 1:
        legacy, metadata = legacy_fields(metadata)
        typed.update(legacy)
    else:
        typed.update(typed_from_facts({k: attrs.get(k) for k in ("chain", "geometry")}, where="/"))
    data = np.stack(columns, axis=1)
    return Record(data=data, channels=tuple(infos), codes=codes, metadata=metadata, truth=truth, **typed)


def typed_facts(record: Record) -> dict[str, Any]:
    """The record's typed run fields as JSON-safe values keyed as stored (for an export's notes).

    :func:`typed_from_facts` turns them back into :class:`Record` arguments.
    """
    return {
        "chain": None if record.chain is None else record.chain.to_dict(),
        "geometry": None if record.geometry is None else record.geometry.to_dict(),
        "spin_hz": record.spin_hz,
        "unbalance_kg": record.unbalance,
    }


def typed_from_facts(facts: Mapping[str, Any], *, where: str) -> dict[str, Any]:
    """:class:`Record` arguments from :func:`typed_facts` (keys absent or null are left out).

    Parameters
    ----------
    facts : Mapping
        The typed facts: optional ``chain`` and ``geometry`` mappings, ``spin_hz`` [Hz] and
        ``unbalance_kg`` [kg].
    where : str
        Where the facts come from, for error messages.

    Returns
    -------
    dict
        Keyword arguments of :class:`Record` (``chain`` as :class:`AnalogChain`, ``geometry`` as
        :class:`PlaneGeometry`, and the root fields present).

    Raises
    ------
    ValueError
        If a value is malformed (naming ``where`` and the key).
    """
    out: dict[str, Any] = {}
    if isinstance(facts.get("chain"), Mapping):
        out["chain"] = AnalogChain(**from_attrs(AnalogChain, facts["chain"], where=f"{where} chain"))
    if isinstance(facts.get("geometry"), Mapping):
        out["geometry"] = PlaneGeometry(
            **from_attrs(PlaneGeometry, facts["geometry"], where=f"{where} geometry")
        )
    root = {k: facts[k] for k in ("spin_hz", "unbalance_kg") if facts.get(k) is not None}
    out.update(from_attrs(Record, root, where=where))
    return out


def legacy_fields(metadata: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Typed fields from the metadata of a format-1 record (or an export of one), and the rest.

    Format 1 kept the analog chain in ``metadata["daq"]`` (``filter: {kind, order, cutoff_hz}``,
    ``iepe_tau_s``), the plane heights in ``metadata["geometry"]`` and the spin and unbalance as
    ``metadata["spin_hz"]``/``["unbalance_kg"]``; they become :attr:`Record.chain`, :attr:`Record.geometry`,
    :attr:`Record.spin_hz` and :attr:`Record.unbalance`, and leave the metadata.

    Raises
    ------
    ValueError
        If a stated value is malformed (naming the key).
    """
    rest = {k: v for k, v in metadata.items() if k not in ("geometry", "spin_hz", "unbalance_kg")}
    typed: dict[str, Any] = {}
    daq = metadata.get("daq")
    if isinstance(daq, Mapping) and ("filter" in daq or "iepe_tau_s" in daq):
        filt = daq.get("filter")
        if filt is not None and not isinstance(filt, Mapping):
            raise ValueError(f"metadata daq.filter must be a group with kind/order/cutoff_hz, got {filt!r}")
        try:
            tau = float(daq.get("iepe_tau_s") or 0.0)
            if filt is None:
                typed["chain"] = AnalogChain(kind="none", iepe_tau=tau)
            else:
                typed["chain"] = AnalogChain(
                    kind=str(filt["kind"]),  # type: ignore[arg-type]
                    order=int(filt.get("order", 0)),
                    cutoff=float(filt.get("cutoff_hz", 1.0)),
                    iepe_tau=tau,
                )
        except (KeyError, TypeError, ValueError, BenchError) as err:
            raise ValueError(f"metadata daq.filter is malformed: {err}") from err
        rest["daq"] = {k: v for k, v in daq.items() if k not in ("filter", "iepe_tau_s")}
    geometry = metadata.get("geometry")
    if isinstance(geometry, Mapping):
        typed["geometry"] = PlaneGeometry(**from_attrs(PlaneGeometry, geometry, where="metadata geometry"))
    imported = metadata.get("import")
    unbalance = metadata.get("unbalance_kg")
    if unbalance is None and isinstance(imported, Mapping):
        unbalance = imported.get("unbalance_kg")
    for key, value in (("spin_hz", metadata.get("spin_hz")), ("unbalance", unbalance)):
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"metadata {key} must be a number, got {value!r}")
            typed[key] = float(value)
    return typed, rest
