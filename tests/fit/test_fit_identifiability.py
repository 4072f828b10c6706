"""Parameters the data cannot determine are reported as such, never as a number."""

import pytest
from fit_synthetic import synthetic_runs

from bench.fit import fit


@pytest.mark.parametrize("known", [True, False])
def test_k_and_L_D_from_one_run_at_one_spin_is_unidentifiable(truth, known):
    res = fit(truth, synthetic_runs(truth, [13.0], seed=1, known=known), ["k", "L_D"], confirm=False)
    assert not res.identifiable
    k = res.parameters["k"]
    assert not k.identifiable
    assert k.stderr is None
    assert k.ci95 is None
    assert k.reason  # flat profile or correlation, said in words
    assert k.estimate > 0  # the estimate is still reported
    doc = res.to_dict()["parameters"]["k"]
    assert doc["identifiable"] is False
    assert doc["stderr"] is None
    assert doc["ci95"] is None
    # the suspension stiffness does not move the response at 13 Hz, ten times its resonance: flat profile
    assert res.profiles["k"].flat
    assert "omega_a_hz" not in res.to_dict()


def test_strongly_correlated_pair_is_unidentifiable(truth):
    """Without the unbalance, k and L_D are traded off along a ridge (|correlation| > 0.95)."""
    res = fit(truth, synthetic_runs(truth, [13.0], seed=1, known=False), ["k", "L_D"], confirm=False)
    assert abs(res.correlation[0, 1]) > 0.95
    assert not res.parameters["L_D"].identifiable
    assert "correlation" in res.parameters["L_D"].reason


def test_known_unbalance_identifies_L_D_alone(truth):
    res = fit(truth, synthetic_runs(truth, [13.0], seed=1), ["L_D"], confirm=False)
    est = res.parameters["L_D"]
    assert est.identifiable
    assert est.ci95 is not None
    assert est.ci95[0] < truth.L_D < est.ci95[1]


def test_free_m_D_uses_the_amplitudes_of_runs_with_unknown_unbalance(truth):
    runs = synthetic_runs(truth, [12.0, 13.0], seed=3, m_D=0.4, known=False)
    res = fit(truth, runs, ["m_D"], confirm=False)
    assert "amplitude_rms" in res.observables
    est = res.parameters["m_D"]
    assert est.identifiable
    assert est.estimate == pytest.approx(0.4, rel=0.02)
