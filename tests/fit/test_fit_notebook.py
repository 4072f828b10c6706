"""The lab-notebook TOML of runs, its errors, the semi-major and reduction forms, and the fitted case file."""

import datetime

import numpy as np
import pytest
from fit_synthetic import synthetic_runs

from bench.cases import load_case
from bench.errors import InputFormatError, OutputExistsError, ParameterError
from bench.fit import fit, fitted_case_text, read_observations, write_fitted_case
from bench.fit.residuals import _complex_terms, _ratio_rows
from bench.model.response import unbalance_response

PAPER = """
description = "Campos & Nicoletti (2014), Sect. 8: measured reductions with the 95 mm absorber"
[[run]]
label = "250g"
spin_hz = 13.0
m_D = 0.25
baseline = "mistuned"
reduction_pct = {bottom = 22.0, top = 69.0}
reduction_pct_se = {bottom = 3.0, top = 3.0}
"""


def _write(tmp_path, text, name="runs.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_reductions_as_fractions(tmp_path):
    (obs,) = read_observations(_write(tmp_path, PAPER))
    assert obs.kind == "reduction"
    assert obs.reduction == {"bottom": pytest.approx(0.22), "top": pytest.approx(0.69)}
    assert obs.baseline == "mistuned"
    assert obs.source.endswith("runs.toml:250g")


def test_fit_of_the_paper_reductions_against_the_mistuned_model(tmp_path, tuned):
    """One run, two reductions, one free parameter: omega_a from the paper's numbers at 250 g."""
    runs = read_observations(_write(tmp_path, PAPER))
    res = fit(tuned, runs, ["k_a"])
    assert res.observables == ("reduction_bottom", "reduction_top")
    assert res.omega_a_hz is not None
    assert 12.0 < res.omega_a_hz["estimate"] < 16.0
    assert res.dof == 1


def test_semi_major_axes_recover_k_a(tmp_path, tuned, truth):
    r = unbalance_response(truth, [12.0, 13.0, 14.0])
    text = ""
    for i, spin in enumerate((12.0, 13.0, 14.0)):
        a, b = (float(0.25 * truth.e_D * r.amplitude(p)[i]) for p in ("A", "B"))
        text += (
            f"[[run]]\nspin_hz = {spin}\nm_D = 0.25\nsemi_major = {{bottom = {a!r}, top = {b!r}}}\n"
            f"semi_major_se = {{bottom = 1e-6, top = 1e-6}}\n"
        )
    runs = read_observations(_write(tmp_path, text))
    res = fit(tuned, runs, ["k_a", "d_a"], confirm=False)
    assert res.parameters["k_a"].estimate == pytest.approx(truth.k_a, rel=1e-6)
    assert res.observables == ("semi_major_bottom", "semi_major_top")


@pytest.mark.parametrize(
    ("text", "error", "match"),
    [
        ("[[run]\n", InputFormatError, r"runs.toml: not a valid TOML lab notebook"),
        ("title = 1\n", ParameterError, r"runs.toml: unknown top-level key\(s\) title"),
        ("description = 'x'\n", ParameterError, r"runs.toml: no runs"),
        ("[[run]]\nsemi_major = {top = 1e-3}\n", ParameterError, r"run\[0\]: missing required key spin_hz"),
        ("[[run]]\nspin_hz = 13\nspeed = 1\n", ParameterError, r"run\[0\]: unknown key\(s\) speed; allowed"),
        (
            "[[run]]\nspin_hz = 13\nsemi_major = {top = 'big'}\nsemi_major_se = {top = 1e-5}\n",
            ParameterError,
            r"run\[0\]: semi_major.top must be a finite number",
        ),
        (
            "[[run]]\nspin_hz = 13\nreduction_pct = {top = 60.0}\nreduction_pct_se = {top = 3.0}\n",
            ParameterError,
            r"run\[0\]: reduction_pct needs a baseline",
        ),
        (
            "[[run]]\nspin_hz = 13\nsemi_major = {top = 1e-3}\nsemi_major_se = {top = -1.0}\n",
            ParameterError,
            r"run\[0\]: semi_major_se.top must be a number > 0",
        ),
        ("[[run]]\nspin_hz = 'fast'\n", ParameterError, r"run\[0\]: spin_hz must be a finite number"),
    ],
)
def test_notebook_errors_name_file_and_key(tmp_path, text, error, match):
    with pytest.raises(error, match=match) as err:
        read_observations(_write(tmp_path, text))
    assert "\n" not in str(err.value)
    assert "runs.toml" in str(err.value)


def test_missing_and_non_utf8_files(tmp_path):
    with pytest.raises(ParameterError, match="no such file"):
        read_observations(tmp_path / "absent.toml")
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b"description = '\xe9'\n")
    with pytest.raises(InputFormatError, match="not valid UTF-8"):
        read_observations(bad)


def test_fitted_case_round_trips_through_load_case(tmp_path, tuned, truth):
    res = fit(tuned, synthetic_runs(truth, [12.0, 13.0, 14.0], seed=4), ["k_a", "d_a"], confirm=False)
    out = write_fitted_case(res, tmp_path / "sub" / "fit.toml")
    loaded = load_case(out)
    for key in ("k_a", "d_a", "rod_length", "m", "L_D", "E_rod"):
        assert getattr(loaded, key) == getattr(res.params, key)
    assert loaded.n_rods == tuned.n_rods
    text = out.read_text()
    assert "# Free parameters: k_a, d_a" in text
    assert "chi2_reduced" in text
    assert "synthetic-12Hz-seed4" in text
    assert "k_a = " in text
    assert "FITTED: stderr" in text
    assert "derived by Eq. 26" in text
    with pytest.raises(OutputExistsError, match="exists"):
        write_fitted_case(res, out)
    stamp = datetime.datetime(2024, 5, 2, 12, 0, tzinfo=datetime.UTC)
    assert "2024-05-02T12:00:00+00:00" in fitted_case_text(res, when=stamp)


def test_eq26_tie_both_ways(tuned):
    p = tuned.with_overrides(rod_length=0.105)
    assert p.k_a == pytest.approx(33392.8, abs=0.1)
    q = tuned.with_overrides(k_a=p.k_a)
    assert q.rod_length == pytest.approx(0.105, rel=1e-12)


def test_free_rod_length_reports_omega_a(tuned, truth):
    res = fit(tuned, synthetic_runs(truth, [12.0, 13.0, 14.0], seed=6), ["rod_length"], confirm=False)
    assert res.omega_a_hz is not None
    lo, hi = res.omega_a_hz["ci95"]
    assert lo < res.omega_a_hz["estimate"] < hi
    assert res.params.k_a == pytest.approx(truth.k_a, rel=0.01)


def test_propagation_jacobian_matches_finite_differences():
    rng = np.random.default_rng(0)
    z = rng.standard_normal(4) + 1j * rng.standard_normal(4)
    jac = _complex_terms(z, True)[2]
    h = 1e-7
    for k in range(8):
        dz = np.zeros(4, dtype=complex)
        dz[k % 4] = h if k < 4 else 1j * h
        numeric = (_complex_terms(z + dz, True)[1] - _complex_terms(z - dz, True)[1]) / (2 * h)
        np.testing.assert_allclose(jac[:, k], numeric, rtol=1e-6, atol=1e-8)
    ratios, _ = _ratio_rows(z, [(2, 0)])
    np.testing.assert_allclose(ratios, [(z[2] / z[0]).real, (z[2] / z[0]).imag])
