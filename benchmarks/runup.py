"""Run-up records and the transient integrator against their baselines, in one run. Not a test.

Run: ``.venv/bin/python benchmarks/runup.py [--segment SECONDS]``.

* **integrator**: :func:`bench.model.transient.simulate_transient` (trapezoid over the whole grid,
  quasi-Newton with the linearized machine, Richardson; 2 ms) against ``solve_ivp`` RK45 on the same
  EOM, at equal accuracy: both errors are measured against a tight DOP853 reference (rtol 1e-11, per
  segment between breakpoints), the maximum over time of the state error per component relative to its
  peak; RK45's rtol is lowered from 1e-3 until its error is at most the bench's (the loosest RK45 that
  is as accurate). Timed on the first ``--segment`` seconds (default 4 s) of a 0 -> 13 Hz in 10 s
  run-up of the tuned case at 500 g (the reference and RK45 on 60 s would take minutes; the cost of both
  is linear in the simulated time); bench best of 3. Target >= 10x.
* **record**: the whole ``bench record --profile`` process for 60 s at 1 kHz, a 60 s ramp
  (``ramp:0Hz:13Hz:60s``) and a ramp and hold (``ramp:0Hz:13Hz:10s,hold:50s``), against a steady 3 s
  ``bench record``, best of 3, run in turn. Target <= 5x.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.cases import load_case, with_unbalance
from bench.model.profile import parse_profile
from bench.model.transient import integrate_reference, simulate_transient

BENCH = str(Path(sys.executable).with_name("bench"))


def wall(cmd: list[str], repeat: int = 3) -> float:
    """Best wall time of ``cmd`` [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t0)
    return float(best)


def main() -> None:
    """Print the two ratios."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--segment", type=float, default=4.0)
    args = ap.parse_args()
    p = with_unbalance(load_case("tuned"), 0.5)
    prof = parse_profile("ramp:0Hz:13Hz:10s")
    t_bench = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        tr = simulate_transient(p, prof, t_end=args.segment)
        t_bench = min(t_bench, time.perf_counter() - t0)
    ref = integrate_reference(p, prof, tr.t, method="DOP853", rtol=1e-11, atol=1e-15)
    scale = np.max(np.abs(ref), axis=0)

    def error(x: np.ndarray) -> float:
        return float(np.max(np.abs(x[1:-1] - ref[1:-1]) / scale))  # the end node: a breakpoint

    e_bench = error(np.hstack([tr.q, tr.qd]))
    print(f"bench transient: {t_bench:.2f} s for {args.segment:g} s simulated, state error {e_bench:.2e}")
    for rtol in (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9):
        t0 = time.perf_counter()
        x = integrate_reference(p, prof, tr.t, method="RK45", rtol=rtol, atol=rtol * 1e-3)
        t_rk = time.perf_counter() - t0
        e_rk = error(x)
        print(f"  RK45 rtol {rtol:g}: {t_rk:.2f} s, state error {e_rk:.2e}")
        if e_rk <= e_bench:
            print(f"integrator ratio RK45 / bench at equal accuracy: {t_rk / t_bench:.1f}x (target >= 10x)")
            break
    with tempfile.TemporaryDirectory() as tmp:
        steady_cmd = [BENCH, "record", "--case", "tuned", "-o", f"{tmp}/s.h5", "--overwrite", "-q"]
        for profile in ("ramp:0Hz:13Hz:60s", "ramp:0Hz:13Hz:10s,hold:50s"):
            runup_cmd = [*steady_cmd[:4], "--profile", profile, "-o", f"{tmp}/r.h5", "--overwrite", "-q"]
            steady, runup = np.inf, np.inf
            for _ in range(3):  # in turn, so that a change of load hits both
                steady = min(steady, wall(steady_cmd, repeat=1))
                runup = min(runup, wall(runup_cmd, repeat=1))
            print(
                f"bench record: steady 3 s {steady:.2f} s, run-up {profile} {runup:.2f} s, "
                f"ratio {runup / steady:.1f}x (target <= 5x)"
            )


if __name__ == "__main__":
    main()
