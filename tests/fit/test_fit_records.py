"""The measurement side of bench fit: observations from simulated records, on known truth.

Records are simulated at held-out values (omega_a = 13.6 Hz, d_a = 25 N s/m) through the whole virtual
experiment (sensors on tilted axes, IEPE coupling, the 300 Hz filter, multiplexer delays, noise, 14-bit
quantization) and go through the orbit pipeline's stages; the fit must recover the truth, and its 95 %
intervals must cover it at the stated rate.
"""

import dataclasses
import math

import numpy as np
import pytest
from fit_synthetic import D_A, OMEGA_A_HZ

from bench.cases import load_case, with_unbalance
from bench.daq.config import DaqConfig
from bench.errors import InputFormatError, ParameterError
from bench.fit import fit
from bench.fit.overlay import orbit_overlays
from bench.fit.records import SPIN_AGREEMENT_CYCLES, check_same_machine, measure_record
from bench.model.steady import periodic_steady_state
from bench.records import Record
from bench.simulate import simulate_record

SPINS = (12.0, 13.0, 14.0)
#: loud sensors (2 mg/rtHz, as tests/signal/test_simulated.py) so that the intervals are wide enough for
#: the model's own approximations (nonlinear truth, linear fit: 3.5e-5) not to matter
LOUD = 2e-3 * 9.80665
#: record length of the coverage trials [s]
COVERAGE_DURATION = 2.0


@pytest.fixture(scope="module")
def machine(truth):
    """Per spin: the truth at 250 g and its steady state (solved once)."""
    cases = [with_unbalance(truth, 0.25).with_overrides(spin_hz=spin) for spin in SPINS]
    return [(case, periodic_steady_state(case)) for case in cases]


def _runs(machine, seed, config=None, *, known=True):
    out = []
    for case, steady in machine:
        rec = simulate_record(case, config=config, seed=seed, steady=steady)
        run = measure_record(rec, source=f"sim-{case.spin_hz:g}Hz-seed{seed}")
        obs = run.observation if known else dataclasses.replace(run.observation, m_D=None)
        out.append(obs)
    return out


@pytest.mark.parametrize("known", [True, False])
def test_recovers_omega_a_and_d_a_from_simulated_records(tuned, machine, known):
    # the paper's acquisition (3 s at 1 kHz, 10 ug/rtHz sensors), nothing relaxed
    res = fit(tuned, _runs(machine, seed=7, known=known), ["k_a", "d_a"])
    assert res.converged, res.message
    assert res.identifiable
    assert res.omega_a_hz is not None
    assert abs(res.omega_a_hz["estimate"] / OMEGA_A_HZ - 1) < 0.005
    assert abs(res.parameters["d_a"].estimate / D_A - 1) < 0.10
    assert ("amplitude_rms" in res.observables) is known


def test_95_percent_intervals_cover_the_truth_90_to_99_percent(tuned, machine):
    config = DaqConfig(duration=COVERAGE_DURATION, noise_density=LOUD)
    hits = {"omega_a": 0, "d_a": 0}
    trials = 100
    for seed in range(trials):
        res = fit(tuned, _runs(machine, seed, config), ["k_a", "d_a"], confirm=False)
        assert res.omega_a_hz is not None
        lo, hi = res.omega_a_hz["ci95"]
        hits["omega_a"] += lo < OMEGA_A_HZ < hi
        lo, hi = res.parameters["d_a"].ci95
        hits["d_a"] += lo < D_A < hi
    for key, n in hits.items():
        assert 90 <= 100 * n / trials <= 99, (key, n)


def test_spin_from_the_record_when_it_agrees_with_the_estimate(machine):
    case, steady = machine[1]
    rec = simulate_record(case, seed=1, steady=steady)
    run = measure_record(rec, source="a.h5")
    assert run.spin_source == "record"
    assert run.observation.spin_hz == 13.0
    assert abs(run.estimated_spin_hz - 13.0) < 1e-3
    assert run.unbalance_source == "record"
    assert run.observation.m_D == 0.25
    assert run.observation.x is not None
    assert run.observation.x_se is not None
    assert set(run.observation.x) == {"bottom", "top"}
    assert run.warnings == ()
    # no spin or unbalance in the record: the options, else the estimate and unknown
    bare = dataclasses.replace(rec, spin_hz=None, unbalance=None)
    run = measure_record(bare, source="b.h5", spin_hz=13.0, unbalance=0.3)
    assert (run.spin_source, run.unbalance_source, run.observation.m_D) == ("option", "option", 0.3)
    run = measure_record(bare, source="c.h5")
    assert (run.spin_source, run.unbalance_source, run.observation.m_D) == ("estimated", "unknown", None)
    assert run.observation.spin_hz == pytest.approx(13.0, abs=1e-3)


def test_a_stated_spin_that_disagrees_with_the_data_is_not_used(machine):
    case, steady = machine[1]
    rec = simulate_record(case, seed=1, steady=steady)
    off = 3 * SPIN_AGREEMENT_CYCLES / rec.duration
    run = measure_record(dataclasses.replace(rec, spin_hz=13.0 + off), source="a.h5")
    assert run.spin_source == "estimated"
    assert run.observation.spin_hz == pytest.approx(13.0, abs=1e-3)
    assert run.stated_spin_hz == pytest.approx(13.0 + off)
    assert len(run.warnings) == 1
    assert "disagrees" in run.warnings[0]


@pytest.fixture(scope="module")
def short_record(machine):
    case, steady = machine[1]
    return simulate_record(case, config=DaqConfig(duration=1.0), seed=2, steady=steady)


def test_refuses_a_run_without_both_planes(short_record):
    rec = short_record
    bottom = Record(
        data=rec.data[:, :2], channels=rec.channels[:2], sample_rate=rec.sample_rate, source="import"
    )
    with pytest.raises(InputFormatError, match=r"one\.h5: the fit needs both planes; no top plane"):
        measure_record(bottom, source="one.h5")


def test_refuses_a_clipped_channel(short_record):
    rec = short_record
    channels = (*rec.channels[:3], dataclasses.replace(rec.channels[3], clipped=4))
    with pytest.raises(InputFormatError, match=r"clip\.h5: clipped samples in top-y \(4\)"):
        measure_record(dataclasses.replace(rec, channels=channels), source="clip.h5")


def test_refuses_a_spin_outside_the_models_validity(truth):
    case = with_unbalance(truth, 0.25).with_overrides(spin_hz=32.0)
    rec = simulate_record(case, config=DaqConfig(duration=1.0), seed=0)
    with pytest.raises(ParameterError, match=r"fast\.h5: spin 32 Hz is outside the model's validity"):
        measure_record(rec, source="fast.h5")


def test_refuses_runs_of_different_machines(machine, short_record):
    case, steady = machine[0]
    other_spin = measure_record(simulate_record(case, config=DaqConfig(duration=1.0), seed=3, steady=steady))
    same = measure_record(short_record, source="a.h5")
    check_same_machine([same, other_spin])  # other spin and seed, same machine: accepted
    moved = tuple(
        dataclasses.replace(ch, position=(0.3, 0.0, 0.4)) if ch.name == "top-x" else ch
        for ch in short_record.channels
    )
    other = measure_record(dataclasses.replace(short_record, channels=moved), source="b.h5")
    with pytest.raises(InputFormatError, match=r"different machines: a\.h5 and b\.h5 differ in the position"):
        check_same_machine([same, other])
    mistuned = simulate_record(
        with_unbalance(load_case("mistuned"), 0.25), config=DaqConfig(duration=1.0), seed=0
    )
    with pytest.raises(InputFormatError, match=r"different machines: a\.h5 and m\.h5 differ in the case's"):
        check_same_machine([same, measure_record(mistuned, source="m.h5")])


def test_overlay_puts_the_fitted_orbit_in_the_measured_phase(tuned, machine):
    runs = _runs(machine, seed=4)
    res = fit(tuned, runs, ["k_a", "d_a"], confirm=False)
    for ov in orbit_overlays(res, runs):
        assert ov.known_unbalance
        for plane in ("bottom", "top"):
            measured, fitted = np.array(ov.measured[plane]), np.array(ov.fitted[plane])
            assert np.max(np.abs(fitted - measured)) < 0.01 * np.max(np.abs(measured))
    # with the unbalance unknown the scale is fitted as well
    unknown = [dataclasses.replace(obs, m_D=None) for obs in runs]
    res = fit(tuned, unknown, ["k_a", "d_a"], confirm=False)
    ov = orbit_overlays(res, unknown)[0]
    assert not ov.known_unbalance
    assert abs(ov.fitted["top"][0]) == pytest.approx(abs(ov.measured["top"][0]), rel=0.01)


def test_fit_figure_is_inside_its_canvas_with_labelled_axes(tuned, machine):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from bench.plots.fit import plot_fit

    runs = _runs(machine, seed=5)
    res = fit(tuned, runs, ["k_a", "d_a"], confirm=False)
    fig = plot_fit(res, orbit_overlays(res, runs))
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    box = fig.get_tightbbox(canvas.get_renderer())
    width, height = fig.get_size_inches()
    assert box.x0 >= 0
    assert box.y0 >= 0
    assert box.x1 <= width + 1e-6
    assert box.y1 <= height + 1e-6
    axes = fig.get_axes()
    assert len(axes) == 2 * len(SPINS) + 2  # two planes per run, one profile per free parameter
    for ax in axes:
        assert ax.get_xlabel()
        assert ax.get_ylabel()
        assert "[" in ax.get_xlabel()  # with units
        assert ax.get_legend() is None  # legends live outside the panels
    orbit_axes = [ax for ax in axes if ax.get_xlabel() == "x [mm]"]
    assert len(orbit_axes) == 2 * len(SPINS)
    assert all(ax.get_aspect() == 1.0 for ax in orbit_axes)
    assert {ax.get_xlabel() for ax in axes} >= {"k_a [N/m]", "d_a [N s/m]"}
    # each profile panel shows the threshold line at 3.84
    for ax in axes[-2:]:
        ys = [line.get_ydata()[0] for line in ax.get_lines() if len(set(line.get_ydata())) == 1]
        assert any(math.isclose(y, 3.841458820694124) for y in ys)
    assert len(fig.legends) == 0
    assert sum(len(sf.legends) for sf in fig.subfigs) == 2
