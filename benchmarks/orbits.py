"""Throughput and memory of the orbit pipeline on one hour of four channels at 1 kHz (14.4 M samples).

Run: ``.venv/bin/python benchmarks/orbits.py``. Not a test: nothing here asserts.

Targets (issue 4): under 2 s and within 3x the memory of the samples themselves. The pipeline is the whole
of :func:`bench.signal.pipeline.record_orbits` (speed estimate, response and delay correction, double
integration with the gravity-tilt correction, harmonic fit, Smax, whirl mode). Baseline, measured in the
same run: one ``scipy.fft.rfft`` + ``irfft`` round trip of every channel at the pipeline's padded length,
the floor of any frequency-domain integration. Memory is the peak traced by ``tracemalloc`` during the
call (numpy reports its buffers to it) over ``data.nbytes``.
"""

from __future__ import annotations

import time
import tracemalloc
from collections.abc import Callable

import numpy as np
import scipy.fft

from bench.records import ChannelInfo, Record
from bench.signal import integrate
from bench.signal.pipeline import record_orbits
from bench.units import G_N

FS = 1000.0
HOURS = 1.0


def best_of(fun: Callable[[], object], repeat: int = 3) -> tuple[float, float]:
    """(first, shortest) wall time of ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return times[0], min(times)


def hour_record() -> Record:
    """Four channels of a 13.02 Hz elliptical whirl with 2X, noise, the tilt's gravity term and the chain's
    metadata (the samples themselves are not filtered: only the work matters here)."""
    n = round(HOURS * 3600 * FS)
    rng = np.random.default_rng(0)
    w = 2 * np.pi * 13.02
    data = np.empty((n, 4))
    t = np.arange(n) / FS
    for c, (amp, phase) in enumerate([(1.0, 0.0), (0.6, -np.pi / 2), (1.8, 0.2), (1.0, 0.2 - np.pi / 2)]):
        data[:, c] = 1e-3 * amp * np.cos(w * t + phase)  # 1X displacement [m]
    for axis in (0, 1):  # sensors tilt with the tank: they read a - g (d_top - d_bottom) / L
        tilt = G_N / 0.46 * (data[:, 2 + axis] - data[:, axis])
        for c in (axis, 2 + axis):
            data[:, c] *= -(w**2)
            data[:, c] -= tilt
        del tilt
    for c in range(4):  # 5 % of 2X displacement
        data[:, c] -= 4 * w**2 * 5e-5 * np.cos(2 * w * t + c)
    del t
    data += 2e-3 * rng.standard_normal((n, 4))
    names = ("bottom-x", "bottom-y", "top-x", "top-y")
    positions = [(0.25, 0.0, 0.0), (0.0, 0.25, 0.0), (0.25, 0.0, 0.46), (0.0, 0.25, 0.46)]
    channels = tuple(
        ChannelInfo(
            name=name, position=pos, axis=(1.0, 0.0, 0.0) if c % 2 == 0 else (0.0, 1.0, 0.0), delay=c / 48e3
        )
        for c, (name, pos) in enumerate(zip(names, positions, strict=True))
    )
    metadata = {"daq": {"filter": {"kind": "butterworth", "order": 8, "cutoff_hz": 300.0}, "iepe_tau_s": 1.0}}
    return Record(data=data, channels=channels, sample_rate=FS, source="import", metadata=metadata)


def fft_round_trips(record: Record, highpass: float) -> None:
    """Baseline: rfft + irfft of each channel at the padded length the pipeline uses."""
    n = record.n_samples
    m = scipy.fft.next_fast_len(n + 2 * integrate.pad_samples(highpass, FS), real=True)
    for c in range(record.data.shape[1]):
        scipy.fft.irfft(scipy.fft.rfft(record.data[:, c], m), m)


def main() -> None:
    record = hour_record()
    samples = record.data.size
    orbits = record_orbits(record)
    first, best = best_of(lambda: record_orbits(record))
    _, base = best_of(lambda: fft_round_trips(record, orbits.settings["highpass_hz"]))
    tracemalloc.start()
    record_orbits(record)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    ratio = peak / record.data.nbytes
    print(
        f"orbits, {HOURS:g} h x {record.data.shape[1]} channels at {FS:g} Hz ({samples / 1e6:.1f} M samples, "
        f"{record.data.nbytes / 1e6:.0f} MB):"
    )
    print(
        f"  pipeline (frequency route)      {best:.3f} s best of 3 (first {first:.3f} s), "
        f"{samples / best / 1e6:.1f} M samples/s   [target < 2 s]"
    )
    print(
        f"  baseline: FFT round trips only  {base:.3f} s, {samples / base / 1e6:.1f} M samples/s; "
        f"pipeline / baseline = {best / base:.2f}x"
    )
    print(f"  peak memory (tracemalloc)       {peak / 1e6:.0f} MB = {ratio:.2f}x the samples   [target < 3x]")
    p = orbits.planes
    print(
        f"  result: speed {orbits.speed_hz:.5f} Hz, bottom {1e3 * p['bottom'].semi_major:.4f} x "
        f"{1e3 * p['bottom'].semi_minor:.4f} mm, top {1e3 * p['top'].semi_major:.4f} x "
        f"{1e3 * p['top'].semi_minor:.4f} mm, {orbits.whirl_mode}"
    )


if __name__ == "__main__":
    main()
