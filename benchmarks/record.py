"""``bench record`` against the naive route, measured in the same run. Not a test.

Run: ``.venv/bin/python benchmarks/record.py [--max-sim SECONDS]``.

* **bench**: the whole ``bench record --case tuned`` process (interpreter start, imports, harmonic
  balance, chain, HDF5 write), best of 5. Target: under 1.5 s on a 2-core machine.
* **baseline**: what one would do without the periodic steady state: ``solve_ivp`` RK45 from rest,
  integrated in 1 s chunks until the motion at B over the last period is within 1e-4 (of the orbit
  radius) of its final, steady value -- the slow backward rocking mode included, which shifts the orbit's
  centre -- then 3 s more with dense output at the 1 kHz instants. Tolerances (rtol 1e-8, atol 1e-11)
  keep the recorded motion as accurate as the bench's; the error of the recorded 3 s is printed.
  Target ratio: >= 20x.
* start-up: the same ``bench record`` process against the bare cost of a Python that imports what any
  record needs (``python -c "import numpy, scipy.linalg, h5py"``), the two taken in turn, best of 5.
  Target ratio: <= 1.6x (it was 2.5x when bench record imported scipy.integrate, scipy.optimize and
  bench.design; what it may not import is guarded by module set in ``tests/cli/test_cli_main.py``).
* ``bench --help`` wall time (target < 0.3 s), against ``python -c pass`` as the interpreter's floor.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.integrate

from bench.cases import load_case
from bench.model.eom import state_derivative
from bench.model.linear import output_rows, output_rows_y
from bench.model.steady import periodic_steady_state

BENCH = str(Path(sys.executable).with_name("bench"))


def wall(cmd: list[str], repeat: int = 3) -> float:
    """Best wall time of a command [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t0)
    return float(best)


def walls(cmds: dict[str, list[str]], repeat: int = 5) -> dict[str, float]:
    """Best wall time of each command [s], run in turn so that other load hits them alike."""
    best = dict.fromkeys(cmds, np.inf)
    for _ in range(repeat):
        for name, cmd in cmds.items():
            best[name] = min(best[name], wall(cmd, repeat=1))
    return best


def b_radius(params, q: np.ndarray) -> float:
    """Orbit radius at B over the given samples [m] (max distance from the mean)."""
    x = q @ output_rows(params)["B"]
    y = q @ output_rows_y(params)["B"]
    return float(np.max(np.hypot(x - x.mean(), y - y.mean())))


def baseline(params, max_sim: float) -> tuple[float, float, float]:
    """Wall time [s], simulated settling time [s] and relative error of the recorded motion at B."""
    ss = periodic_steady_state(params)
    rx, ry = output_rows(params)["B"], output_rows_y(params)["B"]
    t_ref = np.linspace(0, ss.period, 64, endpoint=False)
    radius = b_radius(params, ss.evaluate(t_ref).q)
    n = params.n_dof

    def fun(t, y):
        return state_derivative(params, t, y)

    def error(q: np.ndarray, t: np.ndarray) -> float:
        ref = ss.evaluate(t).q
        return float(np.max(np.hypot((q - ref) @ rx, (q - ref) @ ry)) / radius)

    t0 = time.perf_counter()
    y = np.zeros(2 * n)
    t = 0.0
    settled = np.nan
    while t < max_sim:
        sol = scipy.integrate.solve_ivp(
            fun, (t, t + 1.0), y, method="RK45", rtol=1e-8, atol=1e-11, dense_output=True
        )
        y, t = sol.y[:, -1], t + 1.0
        last = t - ss.period + t_ref
        if error(sol.sol(last).T[:, :n], last) < 1e-4:
            settled = t
            break
    instants = t + np.arange(3000) / 1000.0
    sol = scipy.integrate.solve_ivp(
        fun, (t, t + 3.0), y, method="RK45", rtol=1e-8, atol=1e-11, dense_output=True
    )
    q = sol.sol(instants).T[:, :n]
    elapsed = time.perf_counter() - t0
    return elapsed, settled, error(q, instants)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-sim", type=float, default=300.0, help="cap on the baseline's simulated time [s]")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "t.h5")
        t = walls(
            {
                "record": [BENCH, "record", "--case", "tuned", "-o", out, "--overwrite"],
                "floor": [sys.executable, "-c", "import numpy, scipy.linalg, h5py"],
            }
        )
    t_bench, t_floor = t["record"], t["floor"]
    t_help = wall([BENCH, "--help"], repeat=5)
    t_python = wall([sys.executable, "-c", "pass"], repeat=5)
    print(f"bench record --case tuned (whole process, best of 5): {t_bench:.2f} s (target < 1.5 s)")
    print(
        f"start-up: bench record / python importing numpy, scipy.linalg, h5py ({t_floor:.2f} s): "
        f"{t_bench / t_floor:.2f}x (target <= 1.6x)"
    )
    print(f"bench --help: {t_help:.3f} s (target < 0.3 s); bare interpreter {t_python:.3f} s")
    t_base, settled, err = baseline(load_case("tuned"), args.max_sim)
    print(
        f"baseline RK45 from rest: {t_base:.1f} s wall, B within 1e-4 of steady after {settled:g} s "
        f"simulated; recorded motion at B within {err:.1e} of the steady orbit"
    )
    print(f"ratio baseline / bench record: {t_base / t_bench:.0f}x (target >= 20x)")


if __name__ == "__main__":
    main()
