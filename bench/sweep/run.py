"""Running a sweep: chunk by chunk in-process or on dask.distributed, resumable, into a :class:`SweepResult`.

:func:`run_sweep` cuts the grid into chunks (one task each, so that the per-task overhead stays small),
skips the chunks an interrupted run left in ``<output>.parts`` (``resume=True``), evaluates the rest with
:func:`bench.sweep.grid.evaluate_chunk` in this process or on Dask workers (a ``LocalCluster`` or a
running scheduler), writes each finished chunk as it arrives and finally the whole table.

Dask is optional (the ``cluster`` extra) and imported only when a cluster is used.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bench.cluster import dask_client
from bench.errors import BenchError, ParameterError
from bench.outputs import check_output
from bench.sweep.grid import SweepSpec, evaluate_chunk
from bench.sweep.store import (
    OUTPUT_SUFFIXES,
    build_table,
    parts_dir,
    prepare_parts,
    read_part,
    write_part,
    write_table,
)

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["DASK_MIN_POINTS", "DEFAULT_CHUNK", "SweepResult", "dask_available", "run_sweep"]

#: default points per chunk: linear points are cheap (~50 us), nonlinear ones ~3 ms
DEFAULT_CHUNK = {"linear": 2000, "nonlinear": 50}
#: points from which a local Dask cluster pays for its start (~3 s) when the backend is not chosen
#: (``workers=None``); measured on two shared cores (docs/design.md): linear 40,000 points 3.9 s
#: in-process against 7.1 s on a two-worker LocalCluster, 60,000 points 6.9 s against 5.5 s; nonlinear
#: 800 points 2.2 s against 4.1 s, 4,000 points 17 s against 24 s (no crossover yet on loaded cores)
DASK_MIN_POINTS = {"linear": 50_000, "nonlinear": 10_000}


def dask_available() -> bool:
    """True when ``dask.distributed`` can be imported (the ``cluster`` extra)."""
    return (
        importlib.util.find_spec("dask") is not None and importlib.util.find_spec("distributed") is not None
    )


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
    """``(index, start, stop)`` of every chunk of ``chunk_size`` points (the last may be shorter)."""
    return [
        (i, start, min(start + chunk_size, n_points))
        for i, start in enumerate(range(0, n_points, chunk_size))
    ]


def _backend_for(
    workers: int | None, scheduler: str | None, n_tasks: int, n_points: int = 0, method: str = "linear"
) -> tuple[str, int, str]:
    """``("in-process" | "local" | "remote", n_workers, note)``; ``n_points`` still to evaluate."""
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
    if n_points < DASK_MIN_POINTS[method]:
        return (
            "in-process",
            0,
            f"{n_points:,} points run faster in-process than on a Dask cluster, which pays from "
            f"{DASK_MIN_POINTS[method]:,} {method} points; --workers N to use one",
        )
    return "local", min(os.cpu_count() or 1, n_tasks), ""


#: key of the grid hash stored in each part (the part belongs to this sweep's grid)
_GRID_KEY = "_grid_sha256"


def _own(part: dict[str, NDArray], chunk: tuple[int, int, int], grid_hash: str) -> dict[str, NDArray] | None:
    """The part's columns if it is chunk ``chunk``'s of this grid (point indices and grid hash), else None."""
    _, start, stop = chunk
    stamp = part.pop(_GRID_KEY, None)
    points = part.get("point")
    if stamp is None or str(stamp) != grid_hash or points is None:
        return None
    if not np.array_equal(points, np.arange(start, stop)):
        return None
    return part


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
        worker processes. None: a local cluster of one worker per core when Dask is installed, the grid
        has more than one chunk and at least :data:`DASK_MIN_POINTS` points to evaluate (where the
        cluster pays for its start), else in-process (the result's ``note`` says why).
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
    grid_hash, fresh = "", False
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
        if (
            OUTPUT_SUFFIXES[out_path.suffix.lower()] == "parquet"
            and importlib.util.find_spec("pyarrow") is None
        ):
            raise BenchError(  # before computing, and before a .parts folder is made (issue 16)
                f"{out_path}: writing Parquet needs pyarrow (pip install '.[cluster]'); or use .h5 or .csv"
            )
        manifest = {"spec": spec.to_dict(), "chunk_size": size, "n_points": spec.n_points}
        grid_hash = hashlib.sha256(json.dumps(manifest, sort_keys=True, default=str).encode()).hexdigest()
        fresh = not parts_dir(out_path).exists()
        try:
            found = prepare_parts(out_path, manifest, resume=resume, overwrite=overwrite)
        except BaseException:
            if fresh:  # e.g. the manifest could not be written (a full disk): leave no .parts folder
                shutil.rmtree(parts_dir(out_path), ignore_errors=True)
            raise
        parts = {i: read_part(p) for i, p in sorted(found.items()) if i < len(chunks)}
        # damaged parts, and parts that are not their chunk's (copied from another chunk or sweep), are redone
        owned = {i: _own(part, chunks[i], grid_hash) for i, part in parts.items() if part is not None}
        done = {i: part for i, part in owned.items() if part is not None}
    elif resume:
        raise ParameterError("--resume needs the output file (-o) of the interrupted sweep")
    todo = [c for c in chunks if c[0] not in done]
    resumed = sum(len(c["point"]) for c in done.values())
    kind, n_workers, note = _backend_for(
        workers, scheduler, len(todo), sum(stop - start for _, start, stop in todo), method
    )
    total = spec.n_points
    count = resumed
    if progress is not None:
        progress(count, total)

    def finish(index: int, columns: dict[str, NDArray]) -> None:
        nonlocal count
        if out_path is not None:
            write_part(parts_dir(out_path), index, {**columns, _GRID_KEY: np.array(grid_hash)})
        done[index] = columns
        count += len(columns["point"])
        if progress is not None:
            progress(count, total)

    try:
        if kind == "in-process" or not todo:
            backend = "in-process"
            for index, start, stop in todo:
                finish(index, evaluate_chunk(spec, start, stop))
        else:
            backend = _run_dask(spec, todo, finish, n_workers=n_workers, scheduler=scheduler)
    except BaseException:
        if out_path is not None and fresh and count == 0:  # nothing to resume: leave no .parts folder
            shutil.rmtree(parts_dir(out_path), ignore_errors=True)
        raise
    table = build_table(spec, [done[i] for i in sorted(done)])
    if out_path is not None:
        write_table(table, out_path, overwrite=overwrite)
        shutil.rmtree(parts_dir(out_path), ignore_errors=True)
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
    from dask.distributed import as_completed

    with dask_client(n_workers=n_workers, scheduler=scheduler) as (client, backend):
        shared = client.scatter(spec, broadcast=True)
        futures = {
            client.submit(evaluate_chunk, shared, start, stop, pure=False): index
            for index, start, stop in todo
        }
        for future in as_completed(futures):
            finish(futures[future], future.result())
    return backend
