"""Known truth: the fit recovers held-out values; its 95 % intervals cover them 90-99 % of the time."""

import json
import math

import numpy as np
import pytest
from fit_synthetic import D_A, OMEGA_A_HZ, synthetic_runs, true_k_a

from bench.fit import fit
from bench.outputs import json_dumps

SPINS = [12.0, 13.0, 14.0]


@pytest.mark.parametrize("known", [True, False])
def test_recovers_omega_a_and_d_a(tuned, truth, known):
    runs = synthetic_runs(truth, SPINS, seed=11, known=known)
    res = fit(tuned, runs, ["k_a", "d_a"])
    assert res.converged, res.message
    assert res.omega_a_hz is not None
    assert abs(res.omega_a_hz["estimate"] / OMEGA_A_HZ - 1) < 0.005
    assert abs(res.parameters["d_a"].estimate / D_A - 1) < 0.10
    assert res.identifiable
    lo, hi = res.omega_a_hz["ci95"]
    assert lo < OMEGA_A_HZ < hi
    # the unbalance is used only when known
    assert ("amplitude_rms" in res.observables) is known
    assert res.observables[:3] == ("ratio_top_bottom_x", "ratio_y_x_bottom", "ratio_y_x_top")
    # nonlinear steady state at the fitted point agrees with the linear response it was fitted on
    assert res.nonlinear is not None
    assert res.nonlinear.max_relative_difference < 1e-3


def test_json_contract_keys(tuned, truth):
    res = fit(tuned, synthetic_runs(truth, SPINS, seed=2), ["k_a", "d_a"], confirm=False)
    doc = json.loads(json_dumps(res.to_dict()))
    assert {"converged", "chi2_reduced", "parameters", "omega_a_hz", "runs"} <= set(doc)
    assert isinstance(doc["converged"], bool)
    for key in ("k_a", "d_a"):
        assert {"estimate", "stderr", "ci95", "identifiable"} <= set(doc["parameters"][key])
        lo, hi = doc["parameters"][key]["ci95"]
        assert lo < doc["parameters"][key]["estimate"] < hi
    assert set(doc["omega_a_hz"]) == {"estimate", "ci95"}
    assert [run["spin_hz"] for run in doc["runs"]] == SPINS
    assert {"file", "spin_hz", "residuals"} <= set(doc["runs"][0])
    assert "ratio_top_bottom_x.re" in doc["runs"][0]["residuals"]
    n = sum(len(run["residuals"]) for run in doc["runs"])
    assert doc["dof"] == n - 2
    normalized = [r["normalized"] for run in doc["runs"] for r in run["residuals"].values()]
    assert math.isclose(sum(v * v for v in normalized), doc["chi2"], rel_tol=0.3)


def test_stderr_matches_profile_half_width_when_nearly_linear(tuned, truth):
    res = fit(tuned, synthetic_runs(truth, SPINS, seed=5), ["k_a", "d_a"], confirm=False)
    for est in res.parameters.values():
        assert est.ci95 is not None
        assert est.stderr is not None
        half = (est.ci95[1] - est.ci95[0]) / 2
        assert half == pytest.approx(1.96 * est.stderr, rel=0.05)


def test_coverage_of_the_95_percent_intervals(tuned, truth):
    """100 seeded trials: the profile intervals hold the truth 90-99 % of the time (issue 11)."""
    n, hits = 100, {"k_a": 0, "d_a": 0}
    chi2_reduced = []
    for seed in range(n):
        res = fit(tuned, synthetic_runs(truth, SPINS, seed=1000 + seed), ["k_a", "d_a"], confirm=False)
        assert res.converged, res.message
        for key, true in (("k_a", true_k_a(tuned.m_a)), ("d_a", D_A)):
            ci = res.parameters[key].ci95
            assert ci is not None
            hits[key] += ci[0] <= true <= ci[1]
        chi2_reduced.append(res.chi2_reduced)
    for key, count in hits.items():
        assert 90 <= 100 * count / n <= 99, f"{key}: {count} of {n} intervals hold the truth"
    # the stated errors are the true ones: the reduced chi-square averages 1 (sd of the mean ~0.03)
    assert np.mean(chi2_reduced) == pytest.approx(1.0, abs=0.12)
