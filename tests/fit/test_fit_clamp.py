"""Fitting the rod clamp compliance ``k_clamp`` (Eq. 26', docs/model.md) on known truth.

With the rods known, ``k_clamp`` sets ``k_a`` and so omega_a: it is identifiable alone (or with ``d_a``);
with ``rod_length`` also free the two only act through ``k_a`` and cannot be told apart; with ``k_a`` it is
refused (Eq. 26 ties them).
"""

import math

import pytest
from fit_synthetic import synthetic_runs

from bench.cases import load_case
from bench.errors import ParameterError
from bench.fit import fit, write_fitted_case
from bench.fit.estimate import CLAMP_START
from bench.model.absorber import absorber_frequency_hz

#: held-out clamp [N m/rad]: 95 mm rods at omega_a 13.6 Hz instead of Eq. 26's 15.1 Hz
K_CLAMP = 50.0
SPINS = [12.0, 13.0, 14.0]


@pytest.fixture(scope="module")
def clamped(tuned):
    return tuned.with_overrides(k_clamp=K_CLAMP, d_a=25.0)


def test_k_clamp_is_recovered_from_a_perfectly_clamped_start(tuned, clamped):
    assert absorber_frequency_hz(clamped.k_a, clamped.m_a) == pytest.approx(13.6, abs=0.05)
    start = tuned.with_overrides(d_a=25.0)
    res = fit(start, synthetic_runs(clamped, SPINS, seed=21), ["k_clamp"], confirm=False)
    est = res.parameters["k_clamp"]
    assert res.converged
    assert est.identifiable
    ei_over_l = tuned.E_rod * math.pi * tuned.rod_diameter**4 / 64.0 / tuned.rod_length
    assert est.start == pytest.approx(CLAMP_START * ei_over_l, rel=1e-12)
    assert est.estimate == pytest.approx(K_CLAMP, rel=0.02)
    lo, hi = est.ci95
    assert lo < K_CLAMP < hi
    assert res.params.rod_length == tuned.rod_length  # the rods stay, k_a follows the clamp
    assert res.params.k_a == pytest.approx(clamped.k_a, rel=2e-3)
    assert res.omega_a_hz["estimate"] == pytest.approx(13.6, rel=5e-3)
    o_lo, o_hi = res.omega_a_hz["ci95"]
    assert o_lo < absorber_frequency_hz(clamped.k_a, clamped.m_a) < o_hi


def test_k_clamp_and_d_a_together(tuned, clamped):
    res = fit(tuned, synthetic_runs(clamped, SPINS, seed=22), ["k_clamp", "d_a"], confirm=False)
    assert all(est.identifiable for est in res.parameters.values())
    assert res.parameters["k_clamp"].estimate == pytest.approx(K_CLAMP, rel=0.03)
    assert res.parameters["d_a"].estimate == pytest.approx(25.0, rel=0.1)


def test_k_clamp_with_the_rod_length_is_reported_unidentifiable(tuned, clamped):
    """Both act only through k_a (Eq. 26'): one direction of the pair is invisible to the data."""
    start = tuned.with_overrides(d_a=25.0)
    res = fit(start, synthetic_runs(clamped, SPINS, seed=23), ["k_clamp", "rod_length"], confirm=False)
    for key in ("k_clamp", "rod_length"):
        est = res.parameters[key]
        assert not est.identifiable, key
        assert est.stderr is None
        assert est.ci95 is None
    assert res.params.k_a == pytest.approx(clamped.k_a, rel=5e-3)  # their combination, k_a, is fitted


def test_k_clamp_with_k_a_is_refused(tuned, clamped):
    with pytest.raises(ParameterError, match=r"tied by Eq\. 26 .* not k_a with k_clamp$"):
        fit(tuned, synthetic_runs(clamped, SPINS, seed=24), ["k_a", "k_clamp"], confirm=False)
    with pytest.raises(ParameterError, match=r"locked absorber: k_clamp cannot be fitted"):
        fit(load_case("mistuned"), synthetic_runs(clamped, SPINS, seed=24), ["k_clamp"], confirm=False)


def test_fitted_clamp_round_trips_through_the_case_file(tmp_path, tuned, clamped):
    res = fit(tuned, synthetic_runs(clamped, SPINS, seed=25), ["k_clamp"], confirm=False, profiles=False)
    loaded = load_case(write_fitted_case(res, tmp_path / "fit.toml"))
    assert loaded.k_clamp == res.params.k_clamp
    assert loaded.k_a == res.params.k_a
    assert loaded.rod_length == tuned.rod_length
    text = (tmp_path / "fit.toml").read_text()
    assert "k_clamp = " in text
    assert "k_a = " in text
    assert "derived by Eq. 26" in text
    perfect = fit(tuned, synthetic_runs(clamped, SPINS, seed=25), ["d_a"], confirm=False, profiles=False)
    path = write_fitted_case(perfect, tmp_path / "perfect.toml")
    assert "# k_clamp omitted: perfect clamp" in path.read_text()
    assert load_case(path).k_clamp is None


def test_a_perfect_clamp_in_the_data_is_reported_unidentifiable(tuned):
    """Truth k_clamp = inf: the profile is flat towards stiffer clamps, so no number is reported."""
    truth = tuned.with_overrides(d_a=25.0)
    res = fit(truth, synthetic_runs(truth, SPINS, seed=26), ["k_clamp"], confirm=False)
    est = res.parameters["k_clamp"]
    assert not est.identifiable
    assert (est.stderr, est.ci95) == (None, None)
    assert "flat profile" in est.reason
    assert res.omega_a_hz["ci95"] is None
