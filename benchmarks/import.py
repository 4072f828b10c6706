"""``bench import`` of a large plain CSV against ``pandas.read_csv`` and pyarrow's reader. Not a test.

Run: ``.venv/bin/python benchmarks/import.py [--rows 1000000] [--repeat 3]``.

The file is a plain CSV of ``--rows`` rows x (time + 4 channels) of full-precision doubles (``repr``)
under one names row, 95 MB for a million rows: what every reader takes with its default options.
Timed, best of ``--repeat``, in the same run:

* **bench read**: :func:`bench.replay.read_export` (the file read once, detection, the header, the
  numeric block parsed by pandas' C parser, in two threads, every column float64, the time column
  checked);
* **bench import**: :func:`bench.replay.import_file` (the above plus the SHA-256 of the bytes read,
  hashed in a thread meanwhile, the time axis analysis, clipping and NaN counts: what ``bench import``
  does before writing the record);
* **pandas**: ``pandas.read_csv(path)`` with default options, to a float64 array (since pandas 3.1
  it reads a large local file in parallel threads from a memory map);
* **pyarrow**: ``pyarrow.csv.read_csv(path)`` with default options (multi-threaded), to a float64
  array;
* **SHA-256**: reading the file and hashing it, alone (what the import adds to the parse, for the
  record's provenance).

The last line is the bound this puts on the import: pandas spreads its parse over every core, so
(on a machine where it keeps them all busy) the import, which must parse and hash, reaches at most
pandas' CPU time / (CPU time of bench read + CPU time of SHA-256) of pandas' speed.

Each is timed (wall clock, best of ``--repeat``) and its process CPU time (all threads) is printed
beside it: on a shared machine the CPU time says what a reader costs when the wall time is noisy.
Every result is checked bit for bit (uint64 views) against the doubles written. Target: bench import
no slower than pandas (ratio >= 1).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import resource
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
from pyarrow import csv

from bench.replay import import_file, read_export


def best(func, repeat: int) -> tuple[float, float, object]:
    """Best wall time [s] of ``func()``, the CPU time [s] of that run (all threads), its result."""
    runs, result = [], None
    for _ in range(repeat):
        r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
        result = func()
        t1, r1 = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF)
        runs.append((t1 - t0, r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime))
    wall, cpu = min(runs)
    return wall, cpu, result


def exact(values: np.ndarray, data: np.ndarray) -> bool:
    """Bit for bit equal (uint64 views)."""
    got = np.ascontiguousarray(values, dtype=np.float64)
    return got.shape == data.shape and np.array_equal(got.view(np.uint64), data.view(np.uint64))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    data = rng.standard_normal((args.rows, 4)) * np.array([10.0, 3.0, 20.0, 5.0])
    time_s = np.arange(args.rows) / 1000.0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.csv"
        with path.open("w") as f:
            f.write("time,bottom-x,bottom-y,top-x,top-y\n")
            for t, row in zip(time_s.tolist(), data.tolist(), strict=True):
                f.write(f"{t!r},{row[0]!r},{row[1]!r},{row[2]!r},{row[3]!r}\n")
        mb = path.stat().st_size / 1e6
        print(f"file: {args.rows} rows x (time + 4 channels), {mb:.1f} MB, one names row")

        t_read, c_read, export = best(lambda: read_export(path), args.repeat)
        t_import, c_import, rec = best(lambda: import_file(path), args.repeat)
        t_pandas, c_pandas, frame = best(lambda: pd.read_csv(path), args.repeat)
        t_arrow, c_arrow, table = best(lambda: csv.read_csv(path), args.repeat)
        t_hash, c_hash, _ = best(lambda: hashlib.sha256(path.read_bytes()).hexdigest(), args.repeat)

        assert export is not None
        bench_ok = exact(rec.data, data)  # type: ignore[attr-defined]
        pandas_ok = exact(frame.to_numpy(dtype=float)[:, 1:], data)  # type: ignore[attr-defined]
        arrow = np.column_stack([c.to_numpy() for c in table.columns[1:]])  # type: ignore[attr-defined]
        arrow_ok = exact(arrow, data)
        rows = [
            ("bench read", t_read, c_read, ""),
            ("bench import", t_import, c_import, f"  (bit-exact: {bench_ok})"),
            ("pandas", t_pandas, c_pandas, f"  (bit-exact: {pandas_ok})"),
            ("pyarrow", t_arrow, c_arrow, f"  (bit-exact: {arrow_ok})"),
            ("SHA-256", t_hash, c_hash, "  (read and hash only)"),
        ]
        for name, wall, cpu, ok in rows:
            print(f"{name:13s} {wall:6.3f} s  {mb / wall:6.0f} MB/s  CPU {cpu:.3f} s{ok}")
        print(f"pandas {pd.__version__}, pyarrow {pa.__version__}, numpy {np.__version__}")
        print(f"ratio bench import / pandas speed: {t_pandas / t_import:.2f} (target >= 1); "
              f"bench read / pandas: {t_pandas / t_read:.2f}; "
              f"bench import / pyarrow: {t_arrow / t_import:.2f}")  # fmt: skip
        cores = len(os.sched_getaffinity(0))
        need = c_read + c_hash  # CPU the import cannot do without: the parse and the hash
        print(f"bound: pandas keeps all {cores} cores busy ({c_pandas:.3f} s CPU in {t_pandas:.3f} s); the "
              f"import needs the parse and the SHA-256, {c_read:.3f} + {c_hash:.3f} = {need:.3f} s CPU, so "
              f"it reaches at most {c_pandas / need:.2f}x pandas (CPU ratio)")  # fmt: skip


if __name__ == "__main__":
    main()
