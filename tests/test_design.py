"""bench.design: Eqs. 25-26 both ways, batched vs single-point evaluation, the stress-limited search."""

import math

import matplotlib
import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case, with_unbalance
from bench.design import (
    DesignSpace,
    design_absorber,
    evaluate,
    parse_values,
    rod_set_frequency_hz,
    tuning_rod_length,
)
from bench.design import evaluation as evaluation_module
from bench.errors import ParameterError, SimulationError, UnitError
from bench.model.absorber import DEFAULT_YIELD, rod_stiffness, tuning_stiffness
from bench.operating import operating_point
from bench.plots.design import plot_design

matplotlib.use("Agg")

RODS = {"n_rods": 8, "diameter": 2.5e-3, "E": 210e9}


# -- Eqs. (25)-(26) ------------------------------------------------------------------------------------


def test_eq25_and_eq26_reproduce_the_papers_numbers() -> None:
    """Section 8: 33,359.3 N/m, 4,169.9 N/m per rod -> 105 mm; 95 mm -> 5,635.8 N/m, 45,086.8 N/m, 15.1 Hz."""
    k_a = tuning_stiffness(5.0, 13.0)
    assert k_a == pytest.approx(33359.3, abs=0.05)
    assert k_a / 8 == pytest.approx(4169.9, abs=0.05)
    length = tuning_rod_length(5.0, 13.0, **RODS)
    assert 1e3 * length == pytest.approx(105.0, abs=0.05)
    assert rod_stiffness(210e9, 2.5e-3, length) == pytest.approx(4169.9, abs=0.05)  # Eq. 26 at that length
    assert rod_stiffness(210e9, 2.5e-3, 0.095) == pytest.approx(5635.8, abs=0.15)
    assert 8 * rod_stiffness(210e9, 2.5e-3, 0.095) == pytest.approx(45086.8, abs=1.0)
    assert rod_set_frequency_hz(5.0, length=0.095, **RODS) == pytest.approx(15.1, abs=0.05)


def test_eq26_both_ways_are_inverse() -> None:
    for f in (11.6, 13.0, 15.1):
        length = tuning_rod_length(5.0, f, **RODS)
        assert rod_set_frequency_hz(5.0, length=length, **RODS) == pytest.approx(f, rel=1e-12)


def test_overrides_tie_k_a_to_the_rods() -> None:
    """The design's candidates are overrides of the case; Eq. (26) ties k_a and the rods there."""
    tuned = load_case("tuned")
    p = tuned.with_overrides(rod_length=0.105)
    assert p.k_a == pytest.approx(8 * rod_stiffness(210e9, 2.5e-3, 0.105), rel=1e-12)
    p = tuned.with_overrides(n_rods=12, rod_diameter=3e-3)
    assert p.k_a == pytest.approx(12 * rod_stiffness(210e9, 3e-3, 0.095), rel=1e-12)
    p = tuned.with_overrides(k_a=33359.3)
    assert 1e3 * p.rod_length == pytest.approx(105.04, abs=0.01)
    assert p.k_a == 33359.3
    p = tuned.with_overrides(d_a=50.0)  # nothing about the rods: k_a kept as given by the case
    assert (p.k_a, p.rod_length, p.d_a) == (tuned.k_a, tuned.rod_length, 50.0)
    locked = load_case("mistuned").with_overrides(rod_length=0.105)
    assert locked.k_a is None
    with pytest.raises(ParameterError, match=r"k_a and rod_length are tied by Eq\. 26"):
        tuned.with_overrides(k_a=40000.0, rod_length=0.1)


# -- evaluation -----------------------------------------------------------------------------------------


def test_batched_linear_evaluation_equals_the_single_point_route() -> None:
    """One batched solve over points with different L_B, spin and unbalance = operating_point per point."""
    tuned = load_case("tuned")
    points = [
        tuned,
        tuned.with_overrides(L_B=0.5, m_D=0.5),
        tuned.with_overrides(rod_length=0.105, spin_hz=12.0),
        tuned.with_overrides(d_a=80.0, L_B=0.5),
    ]
    e = evaluate(points)
    for i, p in enumerate(points):
        op = operating_point(p)
        assert e.radius_A[i] == pytest.approx(op.orbits["A"].radius, rel=1e-10)
        assert e.radius_B[i] == pytest.approx(op.orbits["B"].radius, rel=1e-10)
        assert e.radius_absorber[i] == pytest.approx(op.orbits["absorber"].radius, rel=1e-10)
        assert op.rod_stress is not None
        assert e.rod_stress[i] == pytest.approx(op.rod_stress.stress, rel=1e-10)
        ref = operating_point(load_case("mistuned").with_overrides(m_D=p.m_D, spin_hz=p.spin_hz))
        assert e.reduction_B[i] == pytest.approx(
            1 - op.orbits["B"].radius / ref.orbits["B"].radius, rel=1e-10
        )
    assert list(e.status) == ["ok"] * 4


def test_reductions_of_the_95mm_absorber_do_not_depend_on_the_unbalance() -> None:
    e = evaluate([with_unbalance(load_case("tuned"), m) for m in (0.25, 0.5)])
    assert_allclose(e.reduction_A, e.reduction_A[0], rtol=1e-12)
    assert_allclose(e.radius_B[1], 2 * e.radius_B[0], rtol=1e-12)
    # the model's numbers for Fig. 11 (the paper measured 69 % / 22 % at 250 g; docs/model.md)
    assert e.reduction_B[0] == pytest.approx(0.603, abs=1e-3)
    assert e.reduction_A[0] == pytest.approx(0.336, abs=1e-3)


def test_stress_flags_the_105mm_rods_at_500g_and_passes_the_95mm_ones() -> None:
    """Assumed rod material: spring-steel wire, yield 1.5 GPa (docs/model.md); Fig. 10's collapse."""
    tuned = with_unbalance(load_case("tuned"), 0.5)
    e = evaluate([tuned.with_overrides(rod_length=length) for length in (0.095, 0.105)])
    assert e.rod_stress[0] < DEFAULT_YIELD < e.rod_stress[1]
    assert e.rod_stress[0] == pytest.approx(1.318e9, rel=5e-3)


def test_a_linearly_unstable_point_is_flagged_not_evaluated() -> None:
    e = evaluate([load_case("tuned"), load_case("tuned").with_overrides(L=0.5)])  # gravity beats k_t
    assert list(e.status) == ["ok", "unstable"]
    assert math.isnan(e.radius_B[1])
    assert math.isnan(e.reduction_A[1])


def test_a_nonlinear_failure_is_a_status(monkeypatch: pytest.MonkeyPatch) -> None:
    tuned = load_case("tuned")
    e = evaluate([tuned], nonlinear=True)  # the reference is solved before the patch
    calls = []

    def fail(params, **kwargs):
        calls.append(params)
        raise SimulationError("harmonic balance did not converge")

    monkeypatch.setattr(evaluation_module, "periodic_steady_state", fail)
    failed = evaluate([tuned.with_overrides(d_a=11.0)], nonlinear=True)
    assert list(failed.status) == ["not converged"]
    assert math.isnan(failed.radius_A[0])
    assert calls
    assert e.status[0] == "ok"


def test_nonlinear_evaluation_agrees_with_linear_at_the_papers_orbits() -> None:
    points = [with_unbalance(load_case("tuned"), 0.5), load_case("tuned").with_overrides(d_a=40.0)]
    lin, non = evaluate(points), evaluate(points, nonlinear=True)
    assert non.method == "nonlinear"
    assert_allclose(non.radius_B, lin.radius_B, rtol=1e-3)
    assert_allclose(non.reduction_A, lin.reduction_A, rtol=1e-3)


def test_evaluate_rejects_mixed_and_empty_points() -> None:
    with pytest.raises(ParameterError, match="same absorber mode"):
        evaluate([load_case("tuned"), load_case("mistuned")])
    with pytest.raises(ParameterError, match="no points"):
        evaluate([])


# -- option values --------------------------------------------------------------------------------------


def test_parse_values_forms_and_errors() -> None:
    assert parse_values("95mm", "length", count=5) == (0.095,)
    assert parse_values("80mm:130mm", "length", count=3) == pytest.approx((0.08, 0.105, 0.13))
    assert parse_values("8,10,12", "dimensionless", count=2, integer=True) == (8.0, 10.0, 12.0)
    with pytest.raises(ParameterError, match="START must be less than STOP"):
        parse_values("130mm:80mm", "length", count=3)
    with pytest.raises(ParameterError, match="COUNT must be an integer >= 2"):
        parse_values("80mm:130mm:x", "length", count=3)
    with pytest.raises(ParameterError, match="whole numbers expected"):
        parse_values("8.5", "dimensionless", count=2, integer=True)
    with pytest.raises(ParameterError, match="expected VALUE"):
        parse_values("1:2:3:4", "length", count=2)
    with pytest.raises(UnitError, match="unknown unit"):
        parse_values("95 furlongs", "length", count=2)


def test_parse_values_bare_numbers() -> None:
    """Bare numbers are SI unless a unit is required (the design options); counts and zero never need one."""
    assert parse_values("0.08:0.13:2", "length", count=2) == (0.08, 0.13)
    assert parse_values("6:8", "dimensionless", count=0, integer=True, require_unit=True) == (6.0, 7.0, 8.0)
    assert parse_values("0,5mm", "length", count=2, require_unit=True) == (0.0, 0.005)
    with pytest.raises(UnitError, match=r"'2\.5' needs a unit .*did you mean 2\.5mm\?"):
        parse_values("2.5,3mm", "length", count=2, require_unit=True)
    with pytest.raises(UnitError, match=r"'130' needs a unit .*did you mean 130mm\?"):
        parse_values("80mm:130", "length", count=2, require_unit=True)


# -- the search -----------------------------------------------------------------------------------------


def test_the_search_keeps_the_95mm_rods_and_refuses_the_105mm_ones_at_yield() -> None:
    """With the paper's two rod sets and no safety margin the search does what the authors did."""
    tuned = load_case("tuned")
    space = DesignSpace.around(tuned, rod_length=(0.095, 0.105))
    d = design_absorber(tuned, space, safety_factor=1.0, confirm=False)
    assert d.params.rod_length == 0.095
    assert (d.n_candidates, d.n_feasible) == (2, 1)
    assert list(d.curve.feasible) == [True, False]
    assert d.nonlinear is None


@pytest.mark.parametrize("target", ["top", "both"])
def test_design_is_feasible_and_confirmed_by_the_nonlinear_model(target: str) -> None:
    tuned = load_case("tuned")
    space = DesignSpace.around(
        tuned, rod_length=tuple(np.linspace(0.08, 0.16, 81)), rod_diameter=(2.5e-3, 3e-3), n_rods=(8, 12)
    )
    d = design_absorber(tuned, space, target=target)  # 500 g, 1.5 GPa / 1.25
    assert d.linear.rod_stress <= d.allowable_stress == pytest.approx(1.2e9)
    assert d.params.k_a == pytest.approx(
        d.params.n_rods * rod_stiffness(210e9, d.params.rod_diameter, d.params.rod_length)
    )
    assert d.nonlinear is not None
    diff = d.nonlinear_difference
    assert diff is not None
    assert max(abs(v) for v in diff.values()) < 0.01  # the 1 %
    assert d.nonlinear.reduction_B == pytest.approx(d.linear.reduction_B, abs=0.01)
    assert d.second_resonance_hz is not None
    assert d.second_resonance_hz > d.params.spin_hz
    # the chosen point is the best feasible one of its own curve
    feasible = d.curve.feasible
    score = d.curve.reduction_B if target == "top" else np.minimum(d.curve.reduction_A, d.curve.reduction_B)
    assert np.max(score[feasible]) == pytest.approx(
        d.linear.reduction_B if target == "top" else min(d.linear.reduction_A, d.linear.reduction_B)
    )
    # thicker and more rods lower the stress at the same tuning: the search uses them
    assert (d.params.n_rods, d.params.rod_diameter) == (12, 3e-3)
    doc = d.to_dict()
    assert doc["design"]["n_rods"] == 12
    assert doc["stress_limit"]["margin"] >= 0


def test_the_both_planes_design_sits_in_the_papers_window() -> None:
    tuned = load_case("tuned")
    space = DesignSpace.around(
        tuned, rod_length=tuple(np.linspace(0.12, 0.17, 51)), rod_diameter=(3e-3,), n_rods=(12,)
    )
    d = design_absorber(tuned, space, target="both", confirm=False)
    assert 11.6 <= d.omega_a_hz <= 13.0
    assert d.to_dict()["design"]["in_paper_window"] is True


def test_search_errors() -> None:
    tuned = load_case("tuned")
    space = DesignSpace.around(tuned, rod_length=(0.095, 0.105))
    with pytest.raises(ParameterError, match="no candidate keeps the rod stress below 80 MPa"):
        design_absorber(tuned, space, yield_strength=1e8, confirm=False)
    with pytest.raises(ParameterError, match="target must be one of top, both"):
        design_absorber(tuned, space, target="bottom")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="safety factor must be >= 1"):
        design_absorber(tuned, space, safety_factor=0.5)
    with pytest.raises(ParameterError, match="locked absorber"):
        DesignSpace.around(load_case("mistuned"))
    with pytest.raises(ParameterError, match="unknown design variable"):
        DesignSpace.around(tuned, spring=(1.0,))
    with pytest.raises(ParameterError, match="needs at least one value"):
        DesignSpace.around(tuned, d_a=())


# -- the figure -----------------------------------------------------------------------------------------


def test_plot_design_artists() -> None:
    tuned = load_case("tuned")
    space = DesignSpace.around(tuned, rod_length=tuple(np.linspace(0.08, 0.13, 51)))
    d = design_absorber(tuned, space, confirm=False)
    fig = plot_design(d)
    ax_red, ax_stress = fig.axes[:2]
    curves = [line for line in ax_red.get_lines() if len(line.get_xdata()) > 2]
    assert [line.get_linestyle() for line in curves] == ["--", "-"]
    assert_allclose(curves[0].get_ydata(), 100 * d.curve.reduction_B)
    vertical_x = sorted(
        {float(line.get_xdata()[0]) for line in ax_red.get_lines() if len(line.get_xdata()) == 2}
    )
    assert 95.0 in vertical_x
    assert 105.0 in vertical_x
    assert any(abs(x - 1e3 * d.params.rod_length) < 1e-9 for x in vertical_x)
    assert len(ax_red.patches) >= 1  # feasible region shaded
    assert "[MPa]" in ax_stress.get_ylabel()
    assert "[mm]" in ax_stress.get_xlabel()
    assert "[%]" in ax_red.get_ylabel()


def test_paper_rod_lengths_are_marked_only_for_the_papers_rods() -> None:
    tuned = load_case("tuned")
    space = DesignSpace.around(
        tuned, rod_length=tuple(np.linspace(0.08, 0.16, 41)), n_rods=(12,), rod_diameter=(0.003,)
    )
    d = design_absorber(tuned, space, confirm=False)
    ax_red = plot_design(d).axes[0]
    vertical_x = {float(line.get_xdata()[0]) for line in ax_red.get_lines() if len(line.get_xdata()) == 2}
    assert 95.0 not in vertical_x
    assert 105.0 not in vertical_x
