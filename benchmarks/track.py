"""``bench track`` against the steady orbit pipeline on the same hour of samples, in one run. Not a test.

Run: ``.venv/bin/python benchmarks/track.py [--hours H]``.

Target (issue 14): :func:`bench.signal.track.track_record` (speed ridge, phase refinement, order tracking
of 1X and 2X of four channels, per-plane orbits) on one hour of four channels at 1 kHz within 4x
:func:`bench.signal.pipeline.record_orbits` on the same record. The record is the one of
``benchmarks/orbits.py`` (a 13.02 Hz whirl with 2X, noise and the tilt's gravity term: 46,872
revolutions). Both are timed best of 2; the speed error against the known 13.02 Hz is printed too, and
the time with a keyphasor channel added (speed and angle from its pulses instead of the phase fit).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import orbits as orbits_benchmark

from bench.records import ChannelInfo, Record
from bench.signal.pipeline import record_orbits
from bench.signal.track import track_record


def best_of(fun: Callable[[], object], repeat: int = 2) -> float:
    """Shortest wall time of ``repeat`` calls [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def main() -> None:
    """Print both times and their ratio."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=float, default=1.0)
    args = ap.parse_args()
    orbits_benchmark.HOURS = args.hours
    record = orbits_benchmark.hour_record()
    t_orbits = best_of(lambda: record_orbits(record))
    t_track = best_of(lambda: track_record(record))
    track = track_record(record)
    err = np.abs(track.speed_hz / 13.02 - 1.0)
    print(
        f"track, {args.hours:g} h x {record.data.shape[1]} channels at {record.sample_rate:g} Hz "
        f"({record.data.size / 1e6:.1f} M samples):"
    )
    print(f"  orbit pipeline (record_orbits)  {t_orbits:.2f} s best of 2")
    print(
        f"  bench track (track_record)      {t_track:.2f} s best of 2, {track.time.size} instants "
        f"(one per revolution), speed within {100 * err.max():.4f} % (median {100 * np.median(err):.5f} %)"
    )
    print(f"  track / orbits = {t_track / t_orbits:.2f}x   [target <= 4x]")
    tacho = with_keyphasor(record)
    t_tacho = best_of(lambda: track_record(tacho))
    print(
        f"  with a keyphasor channel        {t_tacho:.2f} s best of 2: {t_tacho / t_orbits:.2f}x the orbits"
    )


def with_keyphasor(record: Record) -> Record:
    """The record with a ``tachometer`` channel: a 5 V pulse for the first 10 % of each 13.02 Hz turn."""
    phase = np.mod(13.02 * record.time, 1.0)
    pulses = np.where(phase < 0.1, 5.0, 0.0)
    return Record(
        data=np.column_stack([record.data, pulses]),
        channels=(*record.channels, ChannelInfo(name="tachometer", unit="V")),
        sample_rate=record.sample_rate,
        source=record.source,
        metadata=record.metadata,
    )


if __name__ == "__main__":
    main()
