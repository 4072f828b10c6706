"""``bench batch`` of a folder of three-second four-channel exports: files/s, one worker and two. Not a test.

Run: ``.venv/bin/python benchmarks/batch.py [--files 1000] [--format lvm]``.

One simulated run (3 s at 1 kHz, four channels, the mistuned case at 250 g) is exported ``--files``
times into a temporary folder (``--format``: lvm, tdms, csv with a sensor map, mat or uff). Timed in
the same run: the orbit pipeline alone on the record (:func:`bench.signal.pipeline.record_orbits`, per
file); :func:`bench.batch.run_batch` in-process; on a Dask ``LocalCluster`` of one and of two workers
(cluster start-up included). Printed: files/s of each, the per-file overhead of the batch beside the
pipeline's own time, and the two-worker speed-up against one. Target: >= 1.6x on two workers (on a
machine with two free cores).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from bench.batch import run_batch
from bench.cases import load_case, with_unbalance
from bench.export import export_record
from bench.signal.pipeline import record_orbits
from bench.simulate import simulate_record


def main() -> None:
    """Build the folder, time the batch, print the ratios."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--files", type=int, default=1000)
    parser.add_argument("--format", default="lvm", choices=["lvm", "tdms", "mat", "uff"])
    args = parser.parse_args()
    record = simulate_record(with_unbalance(load_case("mistuned"), 0.25), seed=1)
    t0 = time.perf_counter()
    for _ in range(5):
        record_orbits(record)
    pipeline = (time.perf_counter() - t0) / 5
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for k in range(args.files):
            export_record(record, root / f"run-{k:04d}.{args.format}", fmt=args.format)
        times = {}
        for label, workers in (("in-process", 0), ("1 worker", 1), ("2 workers", 2)):
            t0 = time.perf_counter()
            result = run_batch(root, n_workers=workers)
            times[label] = time.perf_counter() - t0
            assert all(r.status == "ok" for r in result.runs), [r.reason for r in result.runs][:3]
    n = args.files
    print(
        f"{n} files ({args.format}, 3 s x 4 channels at 1 kHz); "
        f"orbit pipeline alone {1e3 * pipeline:.1f} ms/file"
    )
    for label, seconds in times.items():
        print(f"  {label:<10} {seconds:7.2f} s  {n / seconds:6.1f} files/s  {1e3 * seconds / n:6.1f} ms/file")
    overhead = times["in-process"] / n - pipeline
    print(f"  batch overhead beside the pipeline (in-process): {1e3 * overhead:.1f} ms/file")
    print(f"  two workers against one: {times['1 worker'] / times['2 workers']:.2f}x (target >= 1.6x)")


if __name__ == "__main__":
    main()
