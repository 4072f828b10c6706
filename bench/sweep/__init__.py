"""Parameter sweeps: every combination of a few varied keys, in-process or on dask.distributed, resumable.

A sweep (:class:`SweepSpec`) is a case, one or more axes ``KEY = values`` over any
:data:`bench.cases.PARAMETER_KEYS` and the evaluation settings. Point ``i`` is the ``i``-th combination in
C order (the last axis varies fastest); ``k_a`` and the rods stay tied by Eq. (26), as in every override
(:meth:`bench.cases.Params.with_overrides`). Each point gives one row (:data:`COLUMNS`): the varied
parameters, ``k_a`` and ``rod_length``, the orbit radii at A and B [m], the ring's radius, the rod stress,
the reductions against the mistuned machine at the same unbalance and spin, and a status.

The grid is cut into chunks of contiguous points; a chunk is one task (in-process, or on Dask workers via
:func:`evaluate_chunk`), so that the per-task overhead stays small. With an output file every finished chunk
is written at once, atomically, to ``<output>.parts/chunk-NNNNNN.npz`` beside a ``manifest.json`` of the
sweep; when all are done they are combined into the output (Parquet, HDF5 or CSV, by suffix) atomically and
the parts removed. An interrupted sweep run again with ``resume=True`` evaluates only the missing chunks.

Dask is optional (the ``cluster`` extra) and imported only when a cluster is used.

The package holds :mod:`~bench.sweep.grid` (the spec, ``--vary`` axes, chunks and their evaluation),
:mod:`~bench.sweep.store` (parts, manifest, the result table, its writers and :func:`read_sweep`) and
:mod:`~bench.sweep.run` (in-process and Dask execution, :func:`run_sweep`); every public name is importable
from ``bench.sweep``.

References
----------
Campos & Nicoletti (2014), sections 7-9, DOI 10.1007/s40430-014-0161-1.
"""

from bench.sweep.grid import COLUMNS, SweepSpec, axis_column, default_spec, evaluate_chunk, parse_vary
from bench.sweep.run import DASK_MIN_POINTS, DEFAULT_CHUNK, SweepResult, dask_available, run_sweep
from bench.sweep.run import Progress as Progress
from bench.sweep.store import OUTPUT_SUFFIXES, best_rows, edge_axes, read_sweep

__all__ = [
    "COLUMNS",
    "DASK_MIN_POINTS",
    "DEFAULT_CHUNK",
    "OUTPUT_SUFFIXES",
    "SweepResult",
    "SweepSpec",
    "axis_column",
    "best_rows",
    "dask_available",
    "default_spec",
    "edge_axes",
    "evaluate_chunk",
    "parse_vary",
    "read_sweep",
    "run_sweep",
]
