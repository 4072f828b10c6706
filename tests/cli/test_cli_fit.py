"""`bench fit`: records (and lab notebooks) to a fitted case, through the command line."""

import dataclasses
import json
import math

import pytest

from bench.cases import load_case, with_unbalance
from bench.daq.config import DaqConfig
from bench.model.steady import periodic_steady_state
from bench.records import Record, write_record
from bench.simulate import simulate_record

OMEGA_A_HZ, D_A = 13.6, 25.0
LOUD = DaqConfig(duration=1.0, noise_density=2e-3 * 9.80665)


def _truth():
    tuned = load_case("tuned")
    return tuned.with_overrides(k_a=tuned.m_a * (2 * math.pi * OMEGA_A_HZ) ** 2, d_a=D_A)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Four 1 s records of the held-out truth (12, 13, 14 Hz at 250 g, 13 Hz at 500 g) and bad ones."""
    folder = tmp_path_factory.mktemp("fit-runs")
    truth, paths = _truth(), {}
    for spin, m_D in ((12.0, 0.25), (13.0, 0.25), (14.0, 0.25), (13.0, 0.5)):
        p = with_unbalance(truth, m_D).with_overrides(spin_hz=spin)
        rec = simulate_record(p, config=LOUD, seed=int(spin), steady=periodic_steady_state(p))
        paths[f"{spin:g}Hz-{1e3 * m_D:g}g"] = write_record(rec, folder / f"run-{spin:g}Hz-{1e3 * m_D:g}g.h5")
    rec = simulate_record(with_unbalance(truth, 0.25), config=LOUD, seed=1)
    paths["no-unbalance"] = write_record(dataclasses.replace(rec, unbalance=None), folder / "bare.h5")
    clipped = (*rec.channels[:3], dataclasses.replace(rec.channels[3], clipped=7))
    paths["clipped"] = write_record(dataclasses.replace(rec, channels=clipped), folder / "clipped.h5")
    one = Record(
        data=rec.data[:, :2], channels=rec.channels[:2], sample_rate=rec.sample_rate, source="import"
    )
    paths["one-plane"] = write_record(one, folder / "one-plane.h5")
    mistuned = simulate_record(with_unbalance(load_case("mistuned"), 0.25), config=LOUD, seed=1)
    paths["mistuned"] = write_record(mistuned, folder / "mistuned.h5")
    fast = simulate_record(with_unbalance(truth, 0.25).with_overrides(spin_hz=32.0), config=LOUD, seed=1)
    paths["fast"] = write_record(fast, folder / "fast.h5")
    paths["notebook"] = folder / "notebook.toml"
    paths["notebook"].write_text(
        "[[run]]\nlabel = 'tuned-250g'\nspin_hz = 13.0\nm_D = 0.25\n"
        "semi_major = {bottom = 1.0e-3, top = 0.68e-3}\nsemi_major_se = {bottom = 1e-5, top = 1e-5}\n"
    )
    return {key: str(path) for key, path in paths.items()}


def _four(runs):
    return [runs[key] for key in ("12Hz-250g", "13Hz-250g", "14Hz-250g", "13Hz-500g")]


def test_fit_of_four_records_recovers_the_truth(bench, runs):
    doc = bench.json("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a")
    assert doc["converged"] is True
    assert abs(doc["omega_a_hz"]["estimate"] / OMEGA_A_HZ - 1) < 0.005
    lo, hi = doc["omega_a_hz"]["ci95"]
    assert lo < OMEGA_A_HZ < hi
    assert abs(doc["parameters"]["d_a"]["estimate"] / D_A - 1) < 0.10
    # the JSON contract of issue 11, plus the files
    assert {"converged", "chi2_reduced", "parameters", "omega_a_hz", "runs", "files"} <= set(doc)
    for key in ("k_a", "d_a"):
        assert {"estimate", "stderr", "ci95", "identifiable"} <= set(doc["parameters"][key])
        assert doc["parameters"][key]["identifiable"] is True
    assert [run["file"] for run in doc["runs"]] == _four(runs)
    assert [run["spin_hz"] for run in doc["runs"]] == [12.0, 13.0, 14.0, 13.0]
    assert "amplitude_rms" in doc["runs"][0]["residuals"]
    assert doc["observables"] == ["ratio_top_bottom_x", "ratio_y_x_bottom", "ratio_y_x_top", "amplitude_rms"]
    files = doc["files"]["runs"]
    assert [f["spin_source"] for f in files] == ["record"] * 4
    assert [f["unbalance_source"] for f in files] == ["record"] * 4
    assert [f["unbalance_kg"] for f in files] == [0.25, 0.25, 0.25, 0.5]


def test_two_free_options_are_merged(bench, runs):
    doc = bench.json("fit", *_four(runs), "--case", "tuned", "--free", "k_a", "--free", "d_a, L_D")
    assert doc["free"] == ["k_a", "d_a", "L_D"]


def test_human_output_is_a_table_in_display_units(bench, runs):
    result = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a,L_D")
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    lines = out.splitlines()
    header = next(line for line in lines if line.startswith("parameter"))
    assert "estimate" in header
    assert "stderr" in header
    assert "95 % CI" in header
    assert "identifiable" in header
    rows = {
        line.split()[0]: line
        for line in lines
        if line.split() and line.split()[0] in ("k_a", "omega_a", "L_D")
    }
    assert " N/m " in rows["k_a"]
    assert " Hz " in rows["omega_a"]
    assert " mm " in rows["L_D"]
    # L_D in mm: the estimate is of the order of the case's hundreds of millimetres, not tenths of metres
    assert float(rows["L_D"].split()[2]) > 10
    assert "chi2_reduced" in out
    assert "converged    yes" in out
    assert "ratio_top_bottom_x, ratio_y_x_bottom, ratio_y_x_top, amplitude_rms" in out
    assert "(record)" in out
    assert "residuals" not in out
    verbose = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a", "-v")
    assert "residuals" in verbose.stdout
    assert "ratio_y_x_top.im" in verbose.stdout


def test_unknown_unbalance_uses_ratios_only_and_says_so(bench, runs):
    doc = bench.json("fit", runs["no-unbalance"], runs["12Hz-250g"], "--case", "tuned", "--free", "k_a,d_a")
    assert doc["files"]["runs"][0]["unbalance_source"] == "unknown"
    assert "amplitude_rms" not in doc["runs"][0]["residuals"]
    assert "amplitude_rms" in doc["runs"][1]["residuals"]
    doc = bench.json("fit", runs["no-unbalance"], "--case", "tuned", "--free", "k_a", "--unbalance", "250g")
    assert doc["files"]["runs"][0]["unbalance_source"] == "option"
    assert doc["files"]["runs"][0]["unbalance_kg"] == 0.25


def test_unidentifiable_set_is_reported_as_such(bench, runs):
    args = ("fit", runs["13Hz-250g"], "--case", "tuned", "--free", "k,L_D")
    doc = bench.json(*args)
    k = doc["parameters"]["k"]
    assert k["identifiable"] is False
    assert k["stderr"] is None
    assert k["ci95"] is None
    result = bench(*args)
    assert result.exit_code == 0
    row = next(line for line in result.stdout.splitlines() if line.startswith("k "))
    assert "not identifiable" in row
    assert row.rstrip().endswith("no")
    assert "k: not identifiable:" in result.stdout


def test_lab_notebook_alone_and_with_records(bench, runs):
    doc = bench.json("fit", "--runs", runs["notebook"], "--case", "tuned", "--free", "k_a")
    assert doc["runs"][0]["file"].endswith("notebook.toml:tuned-250g")
    assert doc["files"]["notebooks"] == [runs["notebook"]]
    doc = bench.json("fit", *_four(runs), "--runs", runs["notebook"], "--case", "tuned", "--free", "k_a,d_a")
    assert len(doc["runs"]) == 5
    assert "semi_major_top" in doc["runs"][4]["residuals"]


def test_fitted_case_loads_in_other_commands(bench, runs, tmp_path):
    out = tmp_path / "fit.toml"
    result = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a", "-o", str(out))
    assert result.exit_code == 0, result.stderr
    assert f"wrote {out} (fitted case)" in result.stdout
    fitted = load_case(out)
    doc = bench.json("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a")
    assert fitted.k_a == pytest.approx(doc["parameters"]["k_a"]["estimate"], rel=1e-9)
    assert fitted.d_a == pytest.approx(doc["parameters"]["d_a"]["estimate"], rel=1e-9)
    response = bench.json("response", "--case", str(out))
    assert response["omega_a_hz"] == pytest.approx(doc["omega_a_hz"]["estimate"], rel=1e-6)
    design = bench("design", "--case", str(out), "--length", "80mm:130mm:51", "--no-confirm")
    assert design.exit_code == 0, design.stderr
    # never clobbered without --overwrite; with it, replaced
    again = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a", "-o", str(out))
    bench.assert_error(again, str(out))
    again = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a", "-o", str(out), "--overwrite")
    assert again.exit_code == 0, again.stderr


def test_plot_is_written(bench, runs, tmp_path):
    plot = tmp_path / "fit.png"
    doc = bench.json("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a", "--plot", str(plot))
    assert plot.stat().st_size > 10_000
    assert doc["files"]["plot"] == str(plot)


def test_json_output_has_no_progress_bar_or_warning_noise(bench, runs):
    result = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a", "--json")
    assert result.exit_code == 0
    json.loads(result.stdout)
    assert "processing runs" not in result.stderr


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (("mistuned", "12Hz-250g"), ("different machines", "differ in the case's")),
        (("one-plane",), ("the fit needs both planes", "no top plane")),
        (("clipped",), ("clipped samples in top-y (7)",)),
        (("fast",), ("spin 32 Hz is outside the model's validity",)),
    ],
)
def test_bad_runs_are_refused_in_one_line(bench, runs, args, needles):
    files = [runs[key] for key in args]
    result = bench("fit", *files, "--case", "tuned", "--free", "k_a,d_a")
    bench.assert_error(result, *needles)


@pytest.mark.parametrize(
    ("extra", "needles"),
    [
        (("--free", "k_a,bogus"), ("'bogus'", "are not parameters", "allowed:")),
        (("--free", "k_a,d_a,m_a,L_C,k,d,k_t"), ("too few observations",)),
        (("--free", "k_a", "--unbalance", "250"), ("250g",)),
        (("--free", "k_a", "--runs", "missing.toml"), ("missing.toml",)),
    ],
)
def test_bad_options_are_refused_in_one_line(bench, runs, extra, needles):
    result = bench("fit", runs["no-unbalance"], "--case", "tuned", *extra)
    bench.assert_error(result, *needles)


def test_no_runs_and_a_toml_run_are_refused(bench, runs):
    bench.assert_error(bench("fit", "--case", "tuned", "--free", "k_a"), "no runs")
    result = bench("fit", runs["notebook"], "--case", "tuned", "--free", "k_a")
    bench.assert_error(result, "not a record", "--runs")


def test_too_few_observations_from_a_notebook(bench, tmp_path):
    notebook = tmp_path / "one.toml"
    notebook.write_text("[[run]]\nspin_hz = 13\nsemi_major = {bottom = 1e-3, top = 7e-4}\n"
                        "semi_major_se = {bottom = 1e-5, top = 1e-5}\n")  # fmt: skip
    result = bench("fit", "--runs", str(notebook), "--case", "tuned", "--free", "k_a")
    bench.assert_error(result, "too few observations: 1 real observable(s) for 1 free parameter(s)")


def test_help_lists_fit_without_importing_it(bench):
    result = bench("--help")
    assert "fit" in result.stdout
    result = bench("fit", "--help")
    assert "--free" in result.stdout
    assert "--runs" in result.stdout


def test_progress_bar_over_the_runs_only_when_asked(capsys):
    from bench.cli.fit import _progress

    with _progress(["a.h5", "b.h5"], show=False) as items:
        assert list(items) == ["a.h5", "b.h5"]
    with _progress(["a.h5", "b.h5"], show=True) as items:
        assert list(items) == ["a.h5", "b.h5"]
    captured = capsys.readouterr()
    assert captured.out == ""


def test_a_fit_that_does_not_converge_says_so(bench, runs, monkeypatch):
    from bench import fit as fit_package

    real = fit_package.fit

    def stalled(*args, **kwargs):
        res = real(*args, **kwargs)
        return dataclasses.replace(
            res, converged=False, message="the maximum number of evaluations is exceeded"
        )

    monkeypatch.setattr(fit_package, "fit", stalled)
    result = bench("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a")
    assert result.exit_code == 0
    assert "converged    NO: the maximum number of evaluations is exceeded" in result.stdout
    assert "the table shows the best point found, not an estimate" in result.stdout
    doc = bench.json("fit", *_four(runs), "--case", "tuned", "--free", "k_a,d_a")
    assert doc["converged"] is False
