"""`bench record` output for the four paper cases: the pipeline against the simulator's ground truth.

The simulator (``bench.simulate``) applies the sensors on tilted axes, the IEPE coupling, the 8-pole
300 Hz filter, the multiplexer delays, noise and 14-bit quantization; the truth is the plane-centre
displacement of the model. The truth's 1X ellipse is fitted by least squares over the whole record at the
case's spin, which the pipeline does not know.
"""

from __future__ import annotations

import numpy as np
import pytest

from bench.cases import load_case, with_unbalance
from bench.signal.orbits import ellipse
from bench.signal.pipeline import record_orbits
from bench.signal.synchronous import fit_harmonics
from bench.simulate import simulate_record

PAPER_CASES = [(case, m) for case in ("mistuned", "tuned") for m in (0.25, 0.5)]


@pytest.mark.parametrize(("case", "unbalance"), PAPER_CASES, ids=lambda v: str(v))
def test_1x_semi_axes_agree_with_the_truth_within_1_percent(case: str, unbalance: float) -> None:
    record = simulate_record(with_unbalance(load_case(case), unbalance), seed=4)
    assert record.truth is not None
    spin = record.spin_hz
    orbits = record_orbits(record)
    assert orbits.speed_hz == pytest.approx(spin, abs=5e-3)
    assert orbits.settings["response_correction"]["filter_order"] == 8
    for i, plane in enumerate(("bottom", "top")):
        c = fit_harmonics(
            record.truth.plane_displacement[:, i, :2], record.sample_rate, spin, start_time=record.start_time
        )
        truth = ellipse(complex(c[0, 0]), complex(c[0, 1]))
        got = orbits.planes[plane]
        assert got.semi_major == pytest.approx(truth.semi_major, rel=0.01)
        assert got.semi_minor == pytest.approx(truth.semi_minor, rel=0.01)
        assert got.ellipse.precession == truth.precession
        # with the filter and delays undone the orbit is in time with the truth
        assert abs(np.degrees(np.angle(got.ellipse.forward / truth.forward))) < 0.5
    if case == "mistuned":
        assert orbits.whirl_mode == "inverse-cone"  # Fig. 8: the top orbit is larger


def test_stated_1x_errors_match_the_scatter_over_noise_seeds() -> None:
    # 100 one-second records of the tuned machine with loud sensors (2 mg/rtHz), the full DAQ chain.
    # The errors are conditional on the speed: a speed error turns every 1X phase by one common angle,
    # which cancels in the magnitudes and in the ratios between channels (what bench fit uses), so the
    # components are checked with the speed given, and the ratios and semi-axes with it estimated.
    from bench.daq.config import DaqConfig
    from bench.model.steady import periodic_steady_state

    p = with_unbalance(load_case("tuned"), 0.25)
    steady = periodic_steady_state(p)
    cfg = DaqConfig(duration=1.0, noise_density=2e-3 * 9.80665)
    comps, comp_se, ratios, ratio_se, axes, axes_se = [], [], [], [], [], []
    for seed in range(100):
        rec = simulate_record(p, config=cfg, seed=seed, steady=steady)
        given, free = record_orbits(rec, speed=p.spin_hz), record_orbits(rec)
        comps.append([c for o in given.planes.values() for c in (o.cx[0], o.cy[0])])
        comp_se.append([s for o in given.planes.values() for s in (o.cx_stderr[0], o.cy_stderr[0])])
        b, t = free.planes["bottom"], free.planes["top"]
        r = t.cx[0] / b.cx[0]
        ratios.append(r)
        ratio_se.append(abs(r) * np.hypot(t.cx_stderr[0] / abs(t.cx[0]), b.cx_stderr[0] / abs(b.cx[0])))
        axes.append([b.semi_major, t.semi_major])
        axes_se.append([b.semi_axes_stderr[0], t.semi_axes_stderr[0]])
    comps, ratios, axes = np.array(comps), np.array(ratios), np.array(axes)
    empirical = (comps.real.var(axis=0) + comps.imag.var(axis=0)) / 2.0
    assert np.sum(np.array(comp_se) ** 2, axis=0).sum() / 100 / empirical.sum() == pytest.approx(1.0, abs=0.2)
    ratio_var = (ratios.real.var() + ratios.imag.var()) / 2.0
    assert np.mean(np.array(ratio_se) ** 2) / ratio_var == pytest.approx(1.0, abs=0.2)
    # the machine is axisymmetric: its 1X orbit is a forward circle, and the backward component is noise
    # alone, where first-order propagation through |R_b| is conservative (Rayleigh, not Gaussian)
    axes_ratio = np.mean(np.array(axes_se) ** 2, axis=0) / axes.var(axis=0)
    assert np.all((axes_ratio > 0.8) & (axes_ratio < 1.7))


@pytest.mark.parametrize("case", ["mistuned", "tuned"])
def test_one_second_records_at_8_hz_keep_the_1x_within_1_percent(case: str) -> None:
    # the 1X is fitted on the acceleration, where double integration is an exact division: no high-pass
    # transient reaches it on short records (the high-pass route lost 4 % of the semi-minor axis here)
    from bench.daq.config import DaqConfig

    p = with_unbalance(load_case(case), 0.25).with_overrides(spin_hz=8.0)
    record = simulate_record(p, config=DaqConfig(duration=1.0), seed=2)
    orbits = record_orbits(record)
    for i, plane in enumerate(("bottom", "top")):
        c = fit_harmonics(
            record.truth.plane_displacement[:, i, :2], record.sample_rate, 8.0, start_time=record.start_time
        )
        truth = ellipse(complex(c[0, 0]), complex(c[0, 1]))
        got = orbits.planes[plane]
        assert got.semi_major == pytest.approx(truth.semi_major, rel=0.01)
        assert got.semi_minor == pytest.approx(truth.semi_minor, rel=0.01)
        assert abs(np.degrees(np.angle(got.ellipse.forward / truth.forward))) < 0.5
