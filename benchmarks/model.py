"""Performance of the machine model, printed as ratios against baselines measured in the same run.

Run: ``.venv/bin/python benchmarks/model.py``. Not a test: nothing here asserts on time.

* unbalance response over 10,000 spin frequencies: the vectorized solve against a per-frequency loop
  (baseline), target "milliseconds" for the vectorized call;
* periodic steady state: harmonic balance against shooting (baseline), both converged to the same orbit.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from bench.cases import load_case, with_unbalance
from bench.model.linear import linear_system
from bench.model.response import unbalance_response
from bench.model.steady import periodic_steady_state


def best_of(fun: Callable[[], object], repeat: int = 5) -> float:
    """Shortest wall time of ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def loop_response(params, freqs) -> np.ndarray:
    """Baseline: one ``numpy.linalg.solve`` per frequency."""
    sys = linear_system(params)
    out = np.empty((len(freqs), params.n_dof), dtype=complex)
    for i, f in enumerate(freqs):
        w = 2 * np.pi * f
        z = sys.K - w**2 * sys.M + 1j * w * (sys.C + w * sys.G1)
        out[i] = np.linalg.solve(z, w**2 * sys.f1)
    return out


def main() -> None:
    params = load_case("tuned")
    freqs = np.linspace(0.1, 30.0, 10_000)
    t_vec = best_of(lambda: unbalance_response(params, freqs))
    t_loop = best_of(lambda: loop_response(params, freqs), repeat=2)
    print(
        f"unbalance response, 10,000 frequencies: vectorized {t_vec * 1e3:.1f} ms, "
        f"per-frequency loop (baseline) {t_loop * 1e3:.1f} ms, ratio {t_loop / t_vec:.1f}x"
    )

    p = with_unbalance(params, 0.5)
    t_hb = best_of(lambda: periodic_steady_state(p), repeat=5)
    t_sh = best_of(lambda: periodic_steady_state(p, method="shooting"), repeat=1)
    print(
        f"periodic steady state (tuned, 500 g): harmonic balance {t_hb * 1e3:.1f} ms "
        f"({1 / t_hb:.0f} points/s), shooting (baseline) {t_sh * 1e3:.0f} ms, ratio {t_sh / t_hb:.0f}x"
    )


if __name__ == "__main__":
    main()
