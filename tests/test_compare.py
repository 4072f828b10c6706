"""Comparison layer: reductions against the linear model, refusal and warnings, model vs measurement."""

import dataclasses

import pytest

from bench.cases import load_case, with_unbalance
from bench.compare import compare_runs
from bench.errors import ParameterError
from bench.model.response import unbalance_response
from bench.signal.pipeline import record_orbits
from bench.simulate import DaqConfig, simulate_record


def _run(case, m_D, *, seed=0, label=None, **changes):
    p = with_unbalance(load_case(case), m_D)
    if changes.get("params"):
        p = p.with_overrides(**changes.pop("params"))
    rec = simulate_record(p, seed=seed, **changes)
    return record_orbits(rec), rec, label or f"{case}-{m_D}"


@pytest.fixture(scope="module")
def runs():
    return {
        (c, m): _run(c, m, seed=i)
        for i, (c, m) in enumerate((c, m) for c in ("mistuned", "tuned") for m in (0.25, 0.5))
    }


def _linear(plane):
    point = {"bottom": "A", "top": "B"}[plane]
    m = unbalance_response(load_case("mistuned"), [13.0]).amplitude(point)[0]
    t = unbalance_response(load_case("tuned"), [13.0]).amplitude(point)[0]
    return 100 * (1 - t / m)


@pytest.mark.parametrize("m_D", [0.25, 0.5])
def test_reductions_agree_with_the_linear_model(runs, m_D):
    comp = compare_runs(runs[("mistuned", m_D)], runs[("tuned", m_D)])
    for plane in ("bottom", "top"):
        assert comp.planes[plane].reduction_pct == pytest.approx(_linear(plane), abs=1.0)
        assert comp.planes[plane].reduction_smax_pct == pytest.approx(_linear(plane), abs=1.0)
    assert comp.warnings == ()
    assert comp.baseline.whirl_mode == "inverse-cone"


def test_reduction_does_not_depend_on_the_unbalance(runs):
    a = compare_runs(runs[("mistuned", 0.25)], runs[("tuned", 0.25)])
    b = compare_runs(runs[("mistuned", 0.5)], runs[("tuned", 0.5)])
    for plane in ("bottom", "top"):
        assert a.planes[plane].reduction_pct == pytest.approx(b.planes[plane].reduction_pct, abs=1.0)


def test_speeds_more_than_2_percent_apart_are_refused(runs):
    fast = _run("tuned", 0.25, params={"spin_hz": 13.5})
    with pytest.raises(ParameterError, match=r"speeds differ by 3\.8 %.*--force"):
        compare_runs(runs[("mistuned", 0.25)], fast)
    comp = compare_runs(runs[("mistuned", 0.25)], fast, force=True)
    assert comp.forced
    assert "speeds differ" in comp.warnings[0]


def test_differences_are_warned(runs):
    comp = compare_runs(runs[("mistuned", 0.25)], runs[("tuned", 0.5)])
    assert any("unbalances differ: 250 g vs 500 g" in w for w in comp.warnings)
    other_rate = _run("tuned", 0.25, config=DaqConfig(sample_rate=2000.0, duration=1.5))
    comp = compare_runs(runs[("mistuned", 0.25)], other_rate)
    assert any("sample rates differ" in w for w in comp.warnings)
    moved = _run("tuned", 0.25, config=DaqConfig(sensor_radius=0.3))
    comp = compare_runs(runs[("mistuned", 0.25)], moved)
    assert any("sensor layouts differ" in w and "bottom-x" in w for w in comp.warnings)


def test_model_against_measurement(runs):
    orbits, rec, _ = runs[("tuned", 0.25)]
    measured = dataclasses.replace(rec, source="import")
    comp = compare_runs((orbits, measured, "lab"), runs[("tuned", 0.25)])
    assert comp.model_error == pytest.approx({"bottom": 0.0, "top": 0.0}, abs=1e-12)
    assert any("assumes both runs are the same machine" in w for w in comp.warnings)
    assert compare_runs(runs[("mistuned", 0.25)], runs[("tuned", 0.25)]).model_error is None


def test_json_contract(runs):
    doc = compare_runs(runs[("mistuned", 0.25)], runs[("tuned", 0.25)]).to_dict()
    for plane in ("bottom", "top"):
        assert set(doc["planes"][plane]) >= {"baseline_mm", "candidate_mm", "reduction_pct"}
    assert set(doc["whirl_mode"]) == {"baseline", "candidate"}
    assert doc["planes"]["top"]["reduction_pct"] == pytest.approx(
        100 * (1 - doc["planes"]["top"]["candidate_mm"] / doc["planes"]["top"]["baseline_mm"])
    )
