"""Performance of ``bench fit``, printed as ratios against baselines measured in the same run.

Run: ``.venv/bin/python benchmarks/fit.py``. Not a test: nothing here asserts on time.

* a fit of 4 runs with 3 free parameters (``k_a, d_a, L_D``), as a whole process, against one
  ``bench orbits`` of one of its records (baseline); target <= 3x;
* the profile likelihoods of the 3 parameters against the fit itself (without profiles, baseline);
  target <= 2x;
* the residual (what the Jacobian's finite differences evaluate) with the vectorized linear response
  over all runs' spins in one call, against a per-run loop of responses (baseline); target > 1x.

The records are the tuned machine at a held-out truth (omega_a 13.6 Hz, d_a 25 N s/m) at 12, 13 and
14 Hz with 250 g and 13 Hz with 500 g, 3 s at 1 kHz through the virtual DAQ.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from bench.cases import load_case, with_unbalance
from bench.fit import build_problem, fit
from bench.fit.records import measure_record
from bench.model.response import unbalance_response
from bench.records import write_record
from bench.simulate import DaqConfig, simulate_record

FREE = ["k_a", "d_a", "L_D"]
RUNS = ((12.0, 0.25), (13.0, 0.25), (14.0, 0.25), (13.0, 0.5))


def best_of(fun: Callable[[], object], repeat: int = 5) -> float:
    """Shortest wall time of ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_cli(*args: str) -> None:
    """One whole ``bench`` process (the console script of this environment)."""
    exe = Path(sys.executable).with_name("bench")
    subprocess.run([str(exe), *args], check=True, capture_output=True)


def main() -> None:
    """Write the records, then print the three ratios."""
    tuned = load_case("tuned")
    truth = tuned.with_overrides(k_a=tuned.m_a * (2 * math.pi * 13.6) ** 2, d_a=25.0)
    cfg = DaqConfig(noise_density=2e-3 * 9.80665)
    with tempfile.TemporaryDirectory() as tmp:
        paths, recs = [], []
        for i, (spin, m_D) in enumerate(RUNS):
            rec = simulate_record(with_unbalance(truth, m_D).with_overrides(spin_hz=spin), config=cfg, seed=i)
            paths.append(str(write_record(rec, Path(tmp) / f"run{i}.h5")))
            recs.append(rec)
        t_orbits = best_of(lambda: bench_cli("orbits", paths[1], "--json"), 3)
        t_fit_cli = best_of(
            lambda: bench_cli("fit", *paths, "--case", "tuned", "--free", ",".join(FREE), "--json"), 3
        )
        print(f"bench orbits, one record (whole process): {t_orbits:.2f} s")
        print(f"bench fit, 4 records, 3 free (whole process): {t_fit_cli:.2f} s")
        print(f"ratio fit / orbits: {t_fit_cli / t_orbits:.2f}x (target <= 3x)")

    runs = [measure_record(rec).observation for rec in recs]
    t_plain = best_of(lambda: fit(tuned, runs, FREE, profiles=False, confirm=False), 3)
    t_prof = best_of(lambda: fit(tuned, runs, FREE, profiles=True, confirm=False), 3)
    print(f"fit without profiles: {t_plain * 1e3:.1f} ms; with the 3 profiles: {t_prof * 1e3:.1f} ms")
    print(f"ratio profiles / fit: {(t_prof - t_plain) / t_plain:.2f}x (target <= 2x)")

    problem = build_problem(tuned, runs, FREE)
    values = {k: float(getattr(tuned, k)) for k in FREE}
    spins = np.array([obs.spin_hz for obs in runs])

    def looped() -> None:
        p = tuned.with_overrides(**values)
        for f in spins:
            unbalance_response(p, [f])

    def vectorized() -> None:
        problem.residual(values)

    t_vec, t_loop = best_of(vectorized, 50), best_of(looped, 50)
    print(f"residual, vectorized response over the runs' spins: {t_vec * 1e3:.2f} ms")
    print(f"baseline, one response per run: {t_loop * 1e3:.2f} ms (responses only, no observables)")
    print(f"ratio loop / vectorized: {t_loop / t_vec:.1f}x (target > 1x)")


if __name__ == "__main__":
    main()
