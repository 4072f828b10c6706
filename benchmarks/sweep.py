"""Throughput of ``bench sweep``: points per second in-process and on 2 local Dask workers, same run.

Run: ``.venv/bin/python benchmarks/sweep.py``. Not a test: nothing here asserts on time.

* 10,000 linear points (k_a x d_a, 100 x 100, tuned case): target under 2 s in-process;
* 500 nonlinear points (periodic steady state, harmonic balance; 25 x 20): target >= 20 points/s per core;
* the same grids on a ``LocalCluster`` of 2 single-threaded worker processes, started once before timing
  (its start-up time is printed apart), and the scaling ratio (2-worker rate / in-process rate).
"""

from __future__ import annotations

import os
import time

import numpy as np

from bench.sweep import SweepSpec, dask_available, default_spec, run_sweep


def timed(spec: SweepSpec, **kwargs: object) -> float:
    """Wall time of one sweep [s]."""
    t0 = time.perf_counter()
    run_sweep(spec, **kwargs)  # type: ignore[arg-type]
    return time.perf_counter() - t0


def main() -> None:
    linear = default_spec(k_a=np.linspace(30000.0, 60000.0, 100), d_a=np.linspace(5.0, 100.0, 100))
    base = default_spec(k_a=np.linspace(30000.0, 60000.0, 25), d_a=np.linspace(5.0, 100.0, 20))
    nonlinear = SweepSpec(params=base.params, axes=base.axes, nonlinear=True)
    cases = [("linear", linear, 1250), ("nonlinear", nonlinear, 25)]
    run_sweep(default_spec(k_a=[40000.0]))  # imports and caches outside the timing
    print(f"cores: {os.cpu_count()}")
    local = {}
    for name, spec, chunk in cases:
        local[name] = min(timed(spec, chunk_size=chunk) for _ in range(3 if name == "linear" else 2))
        rate = spec.n_points / local[name]
        print(f"{name:9s} {spec.n_points:6d} points in-process: {local[name]:.2f} s, {rate:,.0f} points/s")
    if not dask_available():
        print("dask is not installed: no cluster numbers (pip install '.[cluster]')")
        return
    import dask
    from dask.distributed import LocalCluster

    t0 = time.perf_counter()
    with dask.config.set({"distributed.worker.profile.enabled": False}):  # as run_sweep's own cluster
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    print(f"LocalCluster of 2 workers started in {time.perf_counter() - t0:.2f} s (not in the rates below)")
    try:
        address = cluster.scheduler_address
        for name, spec, chunk in cases:
            timed(spec, chunk_size=chunk, scheduler=address)  # warm the workers (imports, reference cache)
            t = min(timed(spec, chunk_size=chunk, scheduler=address) for _ in range(3))
            print(
                f"{name:9s} {spec.n_points:6d} points on 2 workers: {t:.2f} s, "
                f"{spec.n_points / t:,.0f} points/s, scaling ratio {local[name] / t:.2f}x of in-process"
            )
    finally:
        cluster.close()


if __name__ == "__main__":
    main()
