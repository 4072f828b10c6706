"""Parameter sweeps: every combination of a few varied keys, in-process or on dask.distributed, resumable.

A sweep (:class:`SweepSpec`) is a case, one or more axes ``KEY = values`` over any
:data:`bench.cases.PARAMETER_KEYS` and the evaluation settings. Point ``i`` is the ``i``-th combination in
C order (the last axis varies fastest); ``k_a`` and the rods stay tied by Eq. (26) as in
:func:`bench.design.apply_design`. Each point gives one row (:data:`COLUMNS`): the varied parameters,
``k_a`` and ``rod_length``, the orbit radii at A and B [m], the ring's radius, the rod stress, the reductions
against the mistuned machine at the same unbalance and spin, and a status.

The grid is cut into chunks of contiguous points; a chunk is one task (in-process, or on Dask workers via
:func:`evaluate_chunk`), so that the per-task overhead stays small. With an output file every finished chunk
is written at once, atomically, to ``<output>.parts/chunk-NNNNNN.npz`` beside a ``manifest.json`` of the
sweep; when all are done they are combined into the output (Parquet, HDF5 or CSV, by suffix) atomically and
the parts removed. An interrupted sweep run again with ``resume=True`` evaluates only the missing chunks.

Dask is optional (the ``cluster`` extra) and imported only when a cluster is used.

References
----------
Campos & Nicoletti (2014), sections 7-9, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import re
import shutil
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import numpy as np
from numpy.typing import NDArray

from bench.cases import PARAMETER_KEYS, UNITS, Params, load_case
from bench.design import STATUS_OK, apply_design, evaluate, parse_values
from bench.errors import BenchError, ParameterError
from bench.model.absorber import DEFAULT_YIELD
from bench.model.eom import Formulation, check_formulation
from bench.outputs import check_output, write_atomic, write_text_atomic
from bench.units import SI_UNITS, Kind

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "COLUMNS",
    "DEFAULT_CHUNK",
    "OUTPUT_SUFFIXES",
    "SweepResult",
    "SweepSpec",
    "best_rows",
    "dask_available",
    "default_spec",
    "evaluate_chunk",
    "parse_vary",
    "read_sweep",
    "run_sweep",
]

#: result columns after the varied keys, in order
COLUMNS: Final = (
    "k_a",
    "rod_length",
    "omega_a_hz",
    "radius_A_m",
    "radius_B_m",
    "radius_absorber_m",
    "rod_stress_pa",
    "safety_factor",
    "reduction_A",
    "reduction_B",
    "status",
)
#: output formats by file suffix
OUTPUT_SUFFIXES: Final = {".parquet": "parquet", ".h5": "hdf5", ".hdf5": "hdf5", ".csv": "csv"}
#: default points per chunk: linear points are cheap (~50 us), nonlinear ones ~3 ms
DEFAULT_CHUNK = {"linear": 2000, "nonlinear": 50}
_PART = re.compile(r"chunk-(\d{6})\.npz")
_MANIFEST = "manifest.json"
_META_KEY = "bench.sweep"
_KIND_OF_UNIT: Final[dict[str, Kind]] = {
    unit: kind  # type: ignore[misc]
    for kind, unit in SI_UNITS.items()
    if kind in ("mass", "length", "frequency", "stress", "stiffness", "damping")
}


def dask_available() -> bool:
    """True when ``dask.distributed`` can be imported (the ``cluster`` extra)."""
    return (
        importlib.util.find_spec("dask") is not None and importlib.util.find_spec("distributed") is not None
    )


def parse_vary(text: str, *, count: int = 11) -> tuple[str, tuple[float, ...]]:
    """Parse one ``--vary KEY=START:STOP:COUNT`` (or ``KEY=V1,V2,...``) axis.

    Values take the unit of the key's kind (``rod_length=90mm:110mm:21``, ``m_D=250g,500g``); keys
    without one (``I_P``, ``k_t``, ...) take plain SI numbers.

    Raises
    ------
    ParameterError
        If there is no ``=``, the key is unknown, or the values do not parse.

    Examples
    --------
    >>> parse_vary("k_a=30000:60000:3")
    ('k_a', (30000.0, 45000.0, 60000.0))
    >>> parse_vary("rod_length=95mm,105mm")
    ('rod_length', (0.095, 0.105))
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or not raw.strip():
        raise ParameterError(
            f"bad --vary {text!r}: expected KEY=START:STOP:COUNT, e.g. 'k_a=30000:60000:200'"
        )
    if key not in PARAMETER_KEYS:
        raise ParameterError(
            f"bad --vary {text!r}: unknown key {key!r}; allowed keys: {', '.join(PARAMETER_KEYS)}"
        )
    kind: Kind = _KIND_OF_UNIT.get(UNITS[key], "dimensionless")
    try:
        values = parse_values(raw, kind, count=count, integer=key == "n_rods")
    except BenchError as err:
        raise ParameterError(f"bad --vary {text!r}: {err}") from err
    return key, values


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep evaluates: a case, the axes and the evaluation settings (SI)."""

    #: the case every point starts from
    params: Params
    #: ``(key, values)`` per varied parameter, in grid order (the last varies fastest)
    axes: tuple[tuple[str, tuple[float, ...]], ...]
    #: nonlinear periodic steady state instead of the linear response
    nonlinear: bool = False
    formulation: Formulation = "paper"
    #: yield strength of the rods [Pa], for the safety factor column
    yield_strength: float = DEFAULT_YIELD
    #: reference machine of the reductions (default the mistuned case)
    reference: Params | None = None

    def __post_init__(self) -> None:
        check_formulation(self.formulation)
        if not self.axes:
            raise ParameterError("a sweep needs at least one axis (--vary KEY=START:STOP:COUNT)")
        keys = [key for key, _ in self.axes]
        for key, values in self.axes:
            if key not in PARAMETER_KEYS:
                raise ParameterError(f"unknown sweep key {key!r}; allowed keys: {', '.join(PARAMETER_KEYS)}")
            if not values:
                raise ParameterError(f"sweep axis {key!r} has no values")
        if len(set(keys)) != len(keys):
            raise ParameterError(f"sweep keys repeat: {', '.join(keys)}")
        if "k_a" in keys and "rod_length" in keys:
            raise ParameterError("vary k_a or rod_length, not both: Eq. 26 ties them")
        apply_design(self.params, {key: values[0] for key, values in self.axes})  # validates early

    @property
    def keys(self) -> tuple[str, ...]:
        """The varied keys."""
        return tuple(key for key, _ in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape, one entry per axis."""
        return tuple(len(values) for _, values in self.axes)

    @property
    def n_points(self) -> int:
        """Number of grid points."""
        return math.prod(self.shape)

    @property
    def method(self) -> str:
        """``"nonlinear"`` or ``"linear"``."""
        return "nonlinear" if self.nonlinear else "linear"

    def point(self, index: int) -> Params:
        """Parameters of grid point ``index`` (k_a and the rods tied by Eq. 26)."""
        where = np.unravel_index(index, self.shape)
        return apply_design(self.params, {k: v[i] for (k, v), i in zip(self.axes, where, strict=True)})

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict; equal dicts mean equal sweeps (the resume check)."""
        return {
            "params": self.params.to_dict(),
            "axes": [[key, list(values)] for key, values in self.axes],
            "method": self.method,
            "formulation": self.formulation,
            "yield_strength_pa": self.yield_strength,
            "reference": None if self.reference is None else self.reference.to_dict(),
        }


def evaluate_chunk(spec: SweepSpec, start: int, stop: int) -> dict[str, NDArray]:
    """Evaluate grid points ``start <= i < stop`` into columns (the unit of work of a task).

    Returns
    -------
    dict of str to numpy.ndarray
        ``point`` (grid index), the varied keys, then :data:`COLUMNS`; arrays of shape (stop - start,).
    """
    index = np.arange(start, stop)
    points = [spec.point(int(i)) for i in index]
    e = evaluate(points, nonlinear=spec.nonlinear, reference=spec.reference, formulation=spec.formulation)
    metrics = e.columns()
    columns: dict[str, NDArray] = {"point": index}
    for key in spec.keys:
        columns[key] = np.array([float(getattr(p, key)) for p in points])
    k_a = np.array([np.nan if p.k_a is None else p.k_a for p in points])
    m_a = np.array([np.nan if p.m_a is None else p.m_a for p in points])
    columns["k_a"] = k_a
    columns["rod_length"] = np.array([p.rod_length for p in points])
    with np.errstate(divide="ignore", invalid="ignore"):
        columns["omega_a_hz"] = np.sqrt(k_a / m_a) / (2.0 * np.pi)  # absorber_frequency_hz, NaN if locked
        columns["safety_factor"] = spec.yield_strength / metrics["rod_stress_pa"]
    for name in COLUMNS:
        if name not in columns:
            columns[name] = metrics[name]
    return columns


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: its rows and how they were obtained."""

    spec: SweepSpec
    #: one row per grid point, ordered by ``point``
    table: pd.DataFrame
    #: e.g. "in-process" or "dask LocalCluster, 2 workers"
    backend: str
    #: points evaluated in this run, and taken from the parts of an earlier run
    computed: int
    resumed: int
    #: output file, if one was written
    output: Path | None
    #: a note for the user (why in-process, ...) or ""
    note: str = ""

    def to_dict(self, *, rows: bool = False) -> dict[str, Any]:
        """JSON-safe summary; ``rows=True`` adds every row."""
        out: dict[str, Any] = {
            "backend": self.backend,
            "note": self.note,
            "n_points": self.spec.n_points,
            "computed": self.computed,
            "resumed": self.resumed,
            "output": None if self.output is None else str(self.output),
            "columns": list(self.table.columns),
            "spec": self.spec.to_dict(),
        }
        if rows:
            out["rows"] = self.table.to_dict(orient="records")
        return out


Progress = Callable[[int, int], None]


def _chunks(n_points: int, chunk_size: int) -> list[tuple[int, int, int]]:
    return [
        (i, start, min(start + chunk_size, n_points))
        for i, start in enumerate(range(0, n_points, chunk_size))
    ]


def _parts_dir(output: Path) -> Path:
    return output.with_name(output.name + ".parts")


def _write_part(parts: Path, index: int, columns: Mapping[str, NDArray]) -> None:
    def write(tmp: Path) -> None:
        with tmp.open("wb") as fh:
            np.savez(fh, **dict(columns))  # type: ignore[arg-type]

    write_atomic(parts / f"chunk-{index:06d}.npz", write, overwrite=True)


def _read_part(path: Path) -> dict[str, NDArray]:
    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


def _prepare_parts(
    output: Path, manifest: dict[str, Any], *, resume: bool, overwrite: bool
) -> dict[int, Path]:
    """Create or check ``<output>.parts``; return the finished chunks found there (resume)."""
    parts = _parts_dir(output)
    if parts.exists() and not resume:
        if not overwrite:
            raise ParameterError(
                f"{parts} holds the parts of an unfinished sweep; pass --resume to continue it "
                "or --overwrite to start again"
            )
        shutil.rmtree(parts)
    if not parts.exists():
        parts.mkdir(parents=True)
        write_text_atomic(parts / _MANIFEST, json.dumps(manifest, indent=1), overwrite=True)
        return {}
    try:
        found = json.loads((parts / _MANIFEST).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as err:
        raise ParameterError(f"{parts}: cannot read {_MANIFEST} ({err}); remove the directory") from err
    if found != manifest:
        differ = sorted(k for k in set(found) | set(manifest) if found.get(k) != manifest.get(k))
        raise ParameterError(
            f"{parts} belongs to a different sweep (differs in {', '.join(differ)}); "
            "rerun with the same options, or pass --overwrite without --resume to start again"
        )
    return {int(m.group(1)): p for p in parts.iterdir() if (m := _PART.fullmatch(p.name))}


def _table(spec: SweepSpec, columns: Sequence[Mapping[str, NDArray]]) -> pd.DataFrame:
    import pandas as pd

    names = ["point", *spec.keys, *COLUMNS]
    data = {name: np.concatenate([c[name] for c in columns]) for name in names}
    data["status"] = data["status"].astype(str)
    table = pd.DataFrame(data).sort_values("point", kind="stable").reset_index(drop=True)
    table.attrs[_META_KEY] = json.dumps(spec.to_dict())
    return table


def _write_table(table: pd.DataFrame, path: Path, *, overwrite: bool) -> None:
    fmt = OUTPUT_SUFFIXES[path.suffix.lower()]
    meta = table.attrs[_META_KEY]
    if fmt == "parquet":
        if importlib.util.find_spec("pyarrow") is None:
            raise BenchError(
                f"{path}: writing Parquet needs pyarrow (pip install '.[cluster]'); or use .h5 or .csv"
            )
        write_atomic(
            path, lambda tmp: table.to_parquet(tmp, engine="pyarrow", index=False), overwrite=overwrite
        )
    elif fmt == "hdf5":
        import h5py

        def write(tmp: Path) -> None:
            with h5py.File(tmp, "w") as f:
                group = f.create_group("sweep")
                group.attrs["spec"] = meta
                group.attrs["columns"] = json.dumps(list(table.columns))
                for name in table.columns:
                    values = table[name].to_numpy()
                    group.create_dataset(name, data=values.astype("S") if name == "status" else values)

        write_atomic(path, write, overwrite=overwrite)
    else:
        write_atomic(path, lambda tmp: table.to_csv(tmp, index=False), overwrite=overwrite)


def read_sweep(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read a sweep written by :func:`run_sweep` (Parquet, HDF5 or CSV); the spec is in ``attrs``.

    Raises
    ------
    InputFormatError
        If the suffix is not a sweep format, or an HDF5 file has no ``sweep`` group.
    """
    import pandas as pd

    from bench.errors import InputFormatError

    path = Path(path)
    fmt = OUTPUT_SUFFIXES.get(path.suffix.lower())
    if fmt is None:
        raise InputFormatError(f"{path}: not a sweep file; expected one of {', '.join(OUTPUT_SUFFIXES)}")
    if fmt == "parquet":
        return pd.read_parquet(path, engine="pyarrow")
    if fmt == "csv":
        return pd.read_csv(path)
    import h5py

    with h5py.File(path, "r") as f:
        if "sweep" not in f:
            raise InputFormatError(f"{path}: no 'sweep' group; not written by bench sweep")
        group = f["sweep"]
        names = json.loads(group.attrs["columns"])
        data = {name: group[name][()] for name in names}
        data["status"] = data["status"].astype(str)
        table = pd.DataFrame(data)
        table.attrs[_META_KEY] = group.attrs["spec"]
    return table


def _backend_for(workers: int | None, scheduler: str | None, n_tasks: int) -> tuple[str, int, str]:
    """``("in-process" | "local" | "remote", n_workers, note)``."""
    if scheduler is not None or (workers is not None and workers > 0):
        if not dask_available():
            raise BenchError("--workers/--scheduler need dask.distributed: pip install '.[cluster]'")
        return ("remote", 0, "") if scheduler is not None else ("local", int(workers or 0), "")
    if workers == 0:
        return "in-process", 0, ""
    if not dask_available():
        return "in-process", 0, "dask is not installed, running in-process (pip install '.[cluster]')"
    if n_tasks <= 1:
        return "in-process", 0, "the grid fits one chunk, running in-process"
    return "local", min(os.cpu_count() or 1, n_tasks), ""


def run_sweep(
    spec: SweepSpec,
    *,
    output: str | os.PathLike[str] | None = None,
    chunk_size: int | None = None,
    workers: int | None = 0,
    scheduler: str | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: Progress | None = None,
) -> SweepResult:
    """Evaluate every point of a sweep, chunk by chunk, in-process or on Dask; write and return the rows.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    output : path, optional
        Result file (``.parquet``, ``.h5``/``.hdf5`` or ``.csv``); finished chunks go to
        ``<output>.parts`` as they arrive. Without it nothing is written and ``resume`` is refused.
    chunk_size : int, optional
        Points per task; default :data:`DEFAULT_CHUNK` of the method.
    workers : int or None
        0: in-process (the default). N >= 1: a ``dask.distributed.LocalCluster`` of N single-threaded
        worker processes. None: a local cluster of one worker per core when Dask is installed and the grid
        has more than one chunk, else in-process (the result's ``note`` says why).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``); its workers need bench installed.
    resume : bool
        Continue from the parts an interrupted run with the same spec and chunk size left.
    overwrite : bool
        Replace an existing output (and discard parts of another run).
    progress : callable, optional
        ``progress(done, total)`` in points, called once at the start and after every chunk.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        On a bad chunk size or output suffix, parts of a different sweep, or ``resume`` without output.
    OutputExistsError
        If the output exists and ``overwrite`` is false.
    BenchError
        If Dask is requested but not installed.
    """
    method = spec.method
    size = DEFAULT_CHUNK[method] if chunk_size is None else int(chunk_size)
    if size < 1:
        raise ParameterError(f"chunk size must be >= 1 point, got {chunk_size!r}")
    out_path: Path | None = None
    done: dict[int, dict[str, NDArray]] = {}
    chunks = _chunks(spec.n_points, size)
    if output is not None:
        out_path = Path(output)
        if out_path.suffix.lower() not in OUTPUT_SUFFIXES:
            raise ParameterError(
                f"{out_path}: unknown output format {out_path.suffix!r}; "
                f"use one of {', '.join(OUTPUT_SUFFIXES)}"
            )
        check_output(out_path, overwrite=overwrite)
        manifest = {"spec": spec.to_dict(), "chunk_size": size, "n_points": spec.n_points}
        found = _prepare_parts(out_path, manifest, resume=resume, overwrite=overwrite)
        done = {i: _read_part(p) for i, p in sorted(found.items()) if i < len(chunks)}
    elif resume:
        raise ParameterError("--resume needs the output file (-o) of the interrupted sweep")
    todo = [c for c in chunks if c[0] not in done]
    resumed = sum(len(c["point"]) for c in done.values())
    kind, n_workers, note = _backend_for(workers, scheduler, len(todo))
    total = spec.n_points
    count = resumed
    if progress is not None:
        progress(count, total)

    def finish(index: int, columns: dict[str, NDArray]) -> None:
        nonlocal count
        if out_path is not None:
            _write_part(_parts_dir(out_path), index, columns)
        done[index] = columns
        count += len(columns["point"])
        if progress is not None:
            progress(count, total)

    if kind == "in-process" or not todo:
        backend = "in-process"
        for index, start, stop in todo:
            finish(index, evaluate_chunk(spec, start, stop))
    else:
        backend = _run_dask(spec, todo, finish, n_workers=n_workers, scheduler=scheduler)
    table = _table(spec, [done[i] for i in sorted(done)])
    if out_path is not None:
        _write_table(table, out_path, overwrite=overwrite)
        shutil.rmtree(_parts_dir(out_path), ignore_errors=True)
    return SweepResult(
        spec=spec,
        table=table,
        backend=backend,
        computed=total - resumed,
        resumed=resumed,
        output=out_path,
        note=note,
    )


def _run_dask(
    spec: SweepSpec,
    todo: Sequence[tuple[int, int, int]],
    finish: Callable[[int, dict[str, NDArray]], None],
    *,
    n_workers: int,
    scheduler: str | None,
) -> str:
    """Submit the chunks to a Dask cluster and hand each result to ``finish`` as it completes."""
    import dask
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # the workers' statistical profiler interrupts these Python-heavy tasks every 10 ms: off
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
        client = Client(cluster)
        backend = f"dask LocalCluster, {n_workers} worker(s)"
    else:
        client = Client(scheduler)
        backend = f"dask scheduler {scheduler}, {len(client.scheduler_info()['workers'])} worker(s)"
    try:
        shared = client.scatter(spec, broadcast=True)
        futures = {
            client.submit(evaluate_chunk, shared, start, stop, pure=False): index
            for index, start, stop in todo
        }
        for future in as_completed(futures):
            finish(futures[future], future.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return backend


def default_spec(case: str = "tuned", **axes: Sequence[float]) -> SweepSpec:
    """A sweep of a built-in case over ``axes`` (a convenience for scripts and benchmarks).

    Examples
    --------
    >>> default_spec(k_a=[40000.0, 45000.0], d_a=[10.0, 20.0, 30.0]).n_points
    6
    """
    return SweepSpec(
        params=load_case(case), axes=tuple((k, tuple(float(x) for x in v)) for k, v in axes.items())
    )


def best_rows(table: pd.DataFrame, n: int = 5) -> dict[str, pd.DataFrame]:
    """The ``n`` best rows for the top plane and for both planes (status ok)."""
    ok = table[table["status"] == STATUS_OK]
    both = np.minimum(ok["reduction_A"], ok["reduction_B"])
    return {
        "top": ok.sort_values("reduction_B", ascending=False).head(n),
        "both": ok.loc[both.sort_values(ascending=False).index].head(n),
    }
