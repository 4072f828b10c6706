"""``bench response``: the JSON contract, the printed summary, plots and every bad-input path."""

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case
from bench.errors import StabilityError
from bench.model.linear import check_stability

SMALL_SWEEP = "0.2Hz:30Hz:600"


@pytest.mark.parametrize(("case", "points"), [("mistuned", ["A", "B"]), ("tuned", ["A", "B", "absorber"])])
def test_json_contract(bench, case: str, points: list[str]) -> None:
    doc = bench.json("response", "--case", case, "--sweep", SMALL_SWEEP)
    n = len(doc["spin_hz"])
    assert n == 600
    assert_allclose([doc["spin_hz"][0], doc["spin_hz"][-1]], [0.2, 30.0])
    assert sorted(doc["points"]) == sorted(points)
    for point in points:
        assert len(doc["points"][point]["amplitude_mm_per_kg_m"]) == n
        assert len(doc["points"][point]["phase_deg"]) == n
    marks = doc["landmarks"]
    assert isinstance(marks["resonances_hz"], list)
    assert set(marks["antiresonances_hz"]) == {"A", "B"}
    assert doc["case"] == case
    assert doc["formulation"] == "paper"
    assert doc["unbalance_kg"] == pytest.approx(0.25)
    assert set(doc["operating_point"]["points"]) == set(points)


def test_json_first_resonance_at_1_4_hz(bench) -> None:
    """Both figures show the suspension resonance at 1.4 Hz (sections 7 and 8)."""
    for case in ("mistuned", "tuned"):
        doc = bench.json("response", "--case", case, "--sweep", SMALL_SWEEP)
        assert any(abs(f - 1.4) < 0.1 for f in doc["landmarks"]["resonances_hz"])


def test_rod_stress_only_with_absorber(bench) -> None:
    assert bench.json("response", "--case", "mistuned", "--sweep", SMALL_SWEEP)["rod_stress"] is None
    stress = bench.json("response", "--case", "tuned", "--sweep", SMALL_SWEEP, "--yield", "1GPa")[
        "rod_stress"
    ]
    assert stress["yield_strength_pa"] == pytest.approx(1e9)
    assert stress["safety_factor"] == pytest.approx(1e9 / stress["stress_pa"])


def test_spin_overrides_operating_point_and_unbalance_scales_radius(bench) -> None:
    base = bench.json("response", "--case", "mistuned", "--sweep", SMALL_SWEEP)
    other = bench.json(
        "response", "--case", "mistuned", "--sweep", SMALL_SWEEP, "--spin", "600rpm", "--unbalance", "500g"
    )
    assert other["operating_point"]["spin_hz"] == pytest.approx(10.0)
    assert other["unbalance_kg"] == pytest.approx(0.5)
    # the curves per unit unbalance do not depend on the unbalance or the operating spin
    assert_allclose(
        other["points"]["A"]["amplitude_mm_per_kg_m"], base["points"]["A"]["amplitude_mm_per_kg_m"]
    )
    op = other["operating_point"]["points"]["B"]
    assert op["radius_mm"] == pytest.approx(op["amplitude_mm_per_kg_m"] * 0.5 * 0.23)


def test_nonlinear_agrees_with_linear_at_small_orbits(bench) -> None:
    doc = bench.json("response", "--case", "tuned", "--sweep", SMALL_SWEEP, "--nonlinear")
    for point in ("A", "B", "absorber"):
        entry = doc["nonlinear"]["points"][point]
        assert abs(entry["relative_difference"]) < 1e-3
        assert entry["linear_radius_mm"] == pytest.approx(
            doc["operating_point"]["points"][point]["radius_mm"]
        )


def test_text_output_mistuned(bench) -> None:
    result = bench("response", "--case", "mistuned", "--sweep", SMALL_SWEEP)
    assert result.exit_code == 0
    out = result.stdout
    assert "inverse-cone" in out  # section 8: the mistuned machine whirls as an inverse cone
    assert "resonance" in out
    assert "rod stress" not in out


def test_text_output_tuned(bench) -> None:
    result = bench("response", "--case", "tuned", "--sweep", SMALL_SWEEP, "--nonlinear")
    assert result.exit_code == 0
    out = result.stdout
    for text in ("phi'/omega_a", "anti-resonance A", "|A| = |B|", "absorber (relative)", "PASS", "nonlinear"):
        assert text in out


def test_plot_written_refused_then_overwritten(bench, tmp_path: Path) -> None:
    target = tmp_path / "fig" / "tuned.png"
    assert bench("response", "--case", "tuned", "--sweep", SMALL_SWEEP, "--plot", str(target)).exit_code == 0
    first = target.read_bytes()
    assert first.startswith(b"\x89PNG")
    result = bench("response", "--case", "tuned", "--sweep", SMALL_SWEEP, "--plot", str(target))
    bench.assert_error(result, str(target), "exists", "--overwrite")
    assert target.read_bytes() == first
    result = bench("response", "--case", "tuned", "--plot", str(target), "--overwrite", "--set", "k_a=40000")
    assert result.exit_code == 0
    assert target.read_bytes() != first
    assert sorted(p.name for p in target.parent.iterdir()) == ["tuned.png"]  # no temp files left


def test_unknown_plot_format(bench, tmp_path: Path) -> None:
    result = bench("response", "--case", "tuned", "--plot", str(tmp_path / "fig.xyz"))
    bench.assert_error(result, "fig.xyz", ".xyz")
    assert list(tmp_path.iterdir()) == []


def test_unstable_case_is_really_unstable() -> None:
    with pytest.raises(StabilityError, match="unstable"):
        check_stability(load_case("tuned").with_overrides(L=0.5))
    with pytest.raises(StabilityError, match="consistent"):
        check_stability(load_case("tuned").with_overrides(k_t=1.0), formulation="consistent")


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["--case", "nope"], ["'nope'", "mistuned"]),
        (["--case", "tuned", "--set", "nope=1"], ["nope", "allowed keys"]),
        (["--case", "tuned", "--set", "k=-5"], ["k must be > 0"]),
        (["--case", "tuned", "--set", "k_a=abc"], ["k_a", "'abc'"]),
        (["--case", "tuned", "--set", "k_a"], ["KEY=VALUE"]),
        (["--case", "tuned", "--unbalance", "3parsecs"], ["--unbalance", "parsecs", "kg"]),
        (["--case", "tuned", "--unbalance", "-250g"], ["m_D"]),
        (["--case", "tuned", "--spin", "13furlongs"], ["--spin", "furlongs"]),
        (["--case", "tuned", "--sweep", "30Hz:1Hz:10"], ["--sweep", "START"]),
        (["--case", "tuned", "--sweep", "1Hz:30Hz"], ["--sweep", "START:STOP:COUNT"]),
        (["--case", "tuned", "--yield", "0"], ["--yield", "> 0"]),
        (["--case", "tuned", "--formulation", "lagrange"], ["--formulation", "paper", "consistent"]),
        (["--case", "tuned", "--set", "L=0.5"], ["unstable", "tuned"]),
        (["--case", "tuned", "--set", "k_t=1", "--formulation", "consistent"], ["unstable"]),
        ([], ["--case"]),
    ],
)
def test_bad_input_one_line_exit_2(bench, args: list[str], needles: list[str]) -> None:
    bench.assert_error(bench("response", *args), *needles)


def test_bad_case_file(bench, tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("m = [1,\n", encoding="utf-8")
    bench.assert_error(bench("response", "--case", str(path)), "broken.toml", "TOML")


def test_user_case_file(bench, tmp_path: Path) -> None:
    source = Path(__file__).parents[2] / "bench" / "data" / "cases" / "mistuned.toml"
    path = tmp_path / "mine.toml"
    path.write_text(source.read_text(encoding="utf-8"), encoding="utf-8")
    doc = bench.json("response", "--case", str(path), "--sweep", SMALL_SWEEP)
    assert doc["case"] == "mine"
    json.dumps(doc)
    assert np.isfinite(doc["points"]["A"]["amplitude_mm_per_kg_m"]).all()
