"""``bench import`` of a large plain CSV against ``pandas.read_csv`` on the same file. Not a test.

Run: ``.venv/bin/python benchmarks/import.py [--rows 1000000] [--repeat 3]``.

The file is what ``bench export --format csv`` writes for a four-channel record (time + 4 columns
of full-precision doubles, a names row and a units row), made once in a temporary folder. Timed,
best of ``--repeat``, in the same run:

* **bench read**: :func:`bench.replay.read_export` (detection, chunked parsing of the numeric block
  in :data:`bench.replay.table.THREADS` threads);
* **bench import**: :func:`bench.replay.import_file` (the above plus SHA-256 of the file, hashed in
  a thread meanwhile, the time axis analysis, clipping and NaN counts: what ``bench import`` does
  before writing the record);
* **pandas**: ``pandas.read_csv(path, skiprows=[1])`` to a float64 array.

Both results are checked bit for bit against the doubles written. Target: bench import no slower
than pandas (ratio >= 1).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from bench.export.writers import export_record
from bench.records import ChannelInfo, Record
from bench.replay import import_file, read_export


def best(func, repeat: int) -> tuple[float, object]:
    """Best wall time [s] of ``func()`` and its last result."""
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - t0)
    return min(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    data = rng.standard_normal((args.rows, 4)) * np.array([10.0, 3.0, 20.0, 5.0])
    record = Record(
        data=data,
        channels=tuple(ChannelInfo(name, "m/s^2") for name in ("bottom-x", "bottom-y", "top-x", "top-y")),
        sample_rate=1000.0,
        source="simulation",
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.csv"
        t0 = time.perf_counter()
        export_record(record, path, fmt="csv")
        t_write = time.perf_counter() - t0
        mb = path.stat().st_size / 1e6
        print(f"file: {args.rows} rows x (time + 4 channels), {mb:.1f} MB")
        print(f"bench export  {t_write:6.2f} s  {mb / t_write:6.0f} MB/s  (writing it)")

        t_read, export = best(lambda: read_export(path), args.repeat)
        t_import, rec = best(lambda: import_file(path), args.repeat)
        t_pandas, frame = best(lambda: pd.read_csv(path, skiprows=[1]), args.repeat)

        got = rec.data  # type: ignore[attr-defined]
        exact = np.array_equal(got.view(np.uint64), data.view(np.uint64))
        values = frame.to_numpy(dtype=float)[:, 1:]  # type: ignore[attr-defined]
        exact_pd = np.array_equal(values.view(np.uint64), data.view(np.uint64))
        assert export is not None
        print(f"bench read    {t_read:6.2f} s  {mb / t_read:6.0f} MB/s")
        print(f"bench import  {t_import:6.2f} s  {mb / t_import:6.0f} MB/s  (bit-exact: {exact})")
        print(f"pandas        {t_pandas:6.2f} s  {mb / t_pandas:6.0f} MB/s  (bit-exact: {exact_pd})")
        print(f"pandas {pd.__version__}, numpy {np.__version__}")
        print(f"ratio bench import / pandas speed: {t_pandas / t_import:.2f} (target >= 1); "
              f"bench read / pandas: {t_pandas / t_read:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
