"""Why the d_a intervals from records cover less than 95 %: ``python -m tools.fit_coverage [--seeds 200]``.

A study, not a test (about 3 minutes for 200 seeds on one core). Records of the held-out truth of
``tests/fit`` (omega_a = 13.6 Hz, d_a = 25 N s/m, 250 g at 12, 13 and 14 Hz, 2 mg/sqrt(Hz) sensors) go
through the virtual experiment and ``measure_record``; then:

1. per run and channel, the stated standard error of the 1X components against their scatter over the
   seeds (the simulation's phase reference is t = 0, so the components of different seeds compare), and
   the relative scatter of the stated error itself;
2. the fit (``k_a``, ``d_a`` free, unbalance known) with the stated errors: coverage of the 95 % profile
   interval of d_a and the spread of ``z = (estimate - truth) / stderr``;
3. the same fits with every stated error replaced by the empirical one of its channel: what the
   coverage would be if the errors were exact.

``--band`` sets :data:`bench.signal.synchronous.BAND_FRACTION` (the width of the residual-density
average) for the study. The result is in docs/fit.md ("From simulated records").
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from bench.cases import load_case, with_unbalance
from bench.daq.config import DaqConfig
from bench.fit import fit
from bench.fit.observations import Observation
from bench.fit.records import measure_record
from bench.model.absorber import tuning_stiffness
from bench.model.steady import periodic_steady_state
from bench.simulate import simulate_record
from bench.units import G_N

#: the held-out truth of tests/fit (fit_synthetic.py)
OMEGA_A_HZ, D_A = 13.6, 25.0
SPINS = (12.0, 13.0, 14.0)
AXES = ("x", "y")
PLANES = ("bottom", "top")


def observations(seeds: int, duration: float) -> list[list[Observation]]:
    """The three runs' observations of every seed."""
    tuned = load_case("tuned")
    truth = tuned.with_overrides(k_a=tuning_stiffness(tuned.m_a, OMEGA_A_HZ), d_a=D_A)
    cases = [with_unbalance(truth, 0.25).with_overrides(spin_hz=s) for s in SPINS]
    machine = [(c, periodic_steady_state(c)) for c in cases]
    config = DaqConfig(duration=duration, noise_density=2e-3 * G_N)

    def run(case, steady, seed):  # type: ignore[no-untyped-def]
        record = simulate_record(case, config=config, seed=seed, steady=steady)
        return measure_record(record, source=f"seed {seed}").observation

    return [[run(c, st, seed) for c, st in machine] for seed in range(seeds)]


def empirical_errors(obs: Sequence[Sequence[Observation]]) -> dict[tuple[int, str, str], float]:
    """Per (run, plane, axis): the scatter of the 1X components over the seeds [m]."""
    out = {}
    for r in range(len(SPINS)):
        for plane in PLANES:
            for ax in AXES:
                z = np.array([getattr(o[r], ax)[plane] for o in obs])
                out[r, plane, ax] = math.sqrt(0.5 * (np.var(z.real, ddof=1) + np.var(z.imag, ddof=1)))
    return out


def coverage(obs: Sequence[Sequence[Observation]]) -> tuple[float, float, float]:
    """d_a: coverage of the 95 % interval [%], standard deviation of z, mean reduced chi-square."""
    tuned = load_case("tuned")
    hits, zs, chi = 0, [], []
    for runs in obs:
        res = fit(tuned, list(runs), ["k_a", "d_a"], confirm=False)
        p = res.parameters["d_a"]
        lo, hi = p.ci95
        hits += lo < D_A < hi
        zs.append((p.estimate - D_A) / (p.stderr or math.nan))
        chi.append(res.chi2_reduced)
    return 100.0 * hits / len(obs), float(np.std(zs)), float(np.mean(chi))


def main() -> None:
    """Print the three parts of the study."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=200)
    parser.add_argument("--duration", type=float, default=3.0, help="record length [s]")
    parser.add_argument("--band", type=float, default=None, help="BAND_FRACTION for the study")
    args = parser.parse_args()
    if args.band is not None:
        import bench.signal.synchronous as synchronous

        synchronous.BAND_FRACTION = args.band
    obs = observations(args.seeds, args.duration)
    emp = empirical_errors(obs)
    for (r, plane, ax), sigma in emp.items():
        se = np.array([getattr(o[r], f"{ax}_se")[plane] for o in obs])
        print(
            f"{SPINS[r]:g} Hz {plane}-{ax}: stated/empirical {se.mean() / sigma:.3f}, "
            f"scatter of the stated error {se.std() / se.mean():.3f}"
        )
    line = "{}: d_a coverage {:.0f} %, std of z {:.3f}, chi2_reduced {:.3f}"
    print(line.format("stated errors", *coverage(obs)))
    exact = [
        [
            dataclasses.replace(
                o,
                x_se={p: emp[r, p, "x"] for p in PLANES},
                y_se={p: emp[r, p, "y"] for p in PLANES},
            )
            for r, o in enumerate(runs)
        ]
        for runs in obs
    ]
    print(line.format("empirical errors", *coverage(exact)))


if __name__ == "__main__":
    main()
