"""``bench design``: the JSON contract, the paper's rod sets, the printed report, the figure, bad input."""

from pathlib import Path

import pytest

SHORT = ("--length", "80mm:130mm:51")


def test_json_contract_and_eq25_26(bench) -> None:
    doc = bench.json("design", "--case", "tuned", *SHORT)
    tuning = doc["tuning"]
    assert tuning["tuned_k_a_n_per_m"] == pytest.approx(33359.3, abs=0.05)  # Eq. 25
    assert tuning["tuned_rod_stiffness_n_per_m"] == pytest.approx(4169.9, abs=0.05)
    assert 1e3 * tuning["tuned_rod_length_m"] == pytest.approx(105.0, abs=0.05)  # Eq. 26
    assert tuning["case_omega_a_hz"] == pytest.approx(15.1, abs=0.05)
    assert doc["target"] == "top"
    assert doc["unbalance_kg"] == pytest.approx(0.5)
    assert doc["n_candidates"] == 51
    limit = doc["stress_limit"]
    assert limit["allowable_stress_pa"] == pytest.approx(1.5e9 / 1.25)
    assert doc["linear"]["rod_stress_pa"] <= limit["allowable_stress_pa"]
    assert max(abs(v) for v in doc["nonlinear_difference"].values()) < 0.01
    assert doc["nonlinear"]["method"] == "nonlinear"
    assert doc["second_resonance_hz"] > doc["spin_hz"]
    assert doc["design"]["k_a_n_per_m"] == pytest.approx(8 * doc["design"]["rod_stiffness_n_per_m"])
    assert doc["plot"] is None


def test_the_paper_rod_sets_at_yield(bench) -> None:
    """At 1.5 GPa without margin the 105 mm rods are refused at 500 g and the 95 mm ones chosen."""
    doc = bench.json("design", "--case", "tuned", "--length", "95mm,105mm", "--safety-factor", "1")
    assert doc["design"]["rod_length_m"] == pytest.approx(0.095)
    assert (doc["n_candidates"], doc["n_feasible"]) == (2, 1)


def test_more_variables_multiply_the_candidates(bench) -> None:
    doc = bench.json(
        "design",
        "--case",
        "tuned",
        "--target-both",
        *SHORT,
        "--diameter",
        "2.5mm,3mm",
        "--rods",
        "8:10",
        "--damping",
        "10,40",
        "--no-confirm",
    )
    assert doc["n_candidates"] == 51 * 2 * 3 * 2
    assert doc["target"] == "both"
    assert doc["nonlinear"] is None


def test_text_report(bench) -> None:
    result = bench("design", "--case", "tuned", *SHORT)
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    for text in (
        "Eq. 25",
        "Eq. 26",
        "105.0 mm rods",
        "candidates",
        "linear",
        "nonlinear",
        "second resonance",
    ):
        assert text in out


def test_plot_written_then_refused(bench, tmp_path: Path) -> None:
    target = tmp_path / "design.png"
    assert bench("design", "--case", "tuned", *SHORT, "--no-confirm", "--plot", str(target)).exit_code == 0
    assert target.read_bytes().startswith(b"\x89PNG")
    result = bench("design", "--case", "tuned", *SHORT, "--plot", str(target))
    bench.assert_error(result, str(target), "--overwrite")


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (("--case", "mistuned"), ("locked absorber",)),
        (("--case", "tuned", "--yield", "100MPa"), ("no candidate keeps the rod stress below 80 MPa",)),
        (("--case", "tuned", "--rods", "8.5"), ("whole numbers",)),
        (("--case", "tuned", "--length", "130mm:80mm"), ("START must be less than STOP",)),
        (("--case", "tuned", "--diameter", "3 inch"), ("unknown unit",)),
        (("--case", "tuned", "--reference", "nope"), ("unknown case 'nope'",)),
    ],
)
def test_bad_input_is_one_line(bench, args, needles) -> None:
    bench.assert_error(bench("design", *args), *needles)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--diameter", "0mm"], "--diameter"),
        (["--damping=-1"], "--damping"),
        (["--length", "-1mm:90mm"], "--length"),
    ],
)
def test_design_values_out_of_range_name_their_option(bench, args, needle) -> None:
    bench.assert_error(bench("design", *args), needle, "every value must be")
