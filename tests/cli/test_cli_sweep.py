"""``bench sweep``: the JSON contract, files and resume through the CLI, the in-process note, bad input."""

from pathlib import Path

import pytest

from bench.cases import load_case
from bench.sweep import SweepSpec, default_spec, read_sweep, run_sweep
from bench.sweep import run as sweep_run

GRID = ("--case", "tuned", "--vary", "k_a=35000:50000:4", "--vary", "d_a=5,10,20")


def test_json_rows_without_output(bench) -> None:
    doc = bench.json("sweep", *GRID, "--workers", "0")
    assert doc["n_points"] == 12
    assert doc["computed"] == 12
    assert doc["backend"] == "in-process"
    assert len(doc["rows"]) == 12
    first = doc["rows"][0]
    assert (first["k_a_n_per_m"], first["d_a_ns_per_m"]) == (35000.0, 5.0)
    for key in (
        "radius_A_m",
        "radius_B_m",
        "radius_absorber_m",
        "rod_stress_pa",
        "reduction_A_pct",
        "reduction_B_pct",
    ):
        assert isinstance(first[key], float)
    assert 0 < first["reduction_B_pct"] < 100  # percent, as compare and reproduce write them
    # the best points sit on the grid's corner (k_a = 35000, d_a = 5): widen the range
    assert any("edge of the grid" in w and "widen the range of k_a, d_a" in w for w in doc["warnings"])
    assert doc["spec"]["method"] == "linear"


def test_text_output_and_file(bench, tmp_path: Path) -> None:
    out = tmp_path / "grid.parquet"
    result = bench("sweep", *GRID, "--unbalance", "500g", "-o", str(out), "--workers", "0")
    assert result.exit_code == 0, result.stderr
    for text in ("12 points", "in-process", "best for the top plane", "best for both planes", "wrote"):
        assert text in result.stdout
    table = read_sweep(out)
    assert len(table) == 12
    again = bench("sweep", *GRID, "-o", str(out))
    bench.assert_error(again, str(out), "--overwrite")


def test_resume_through_the_cli(bench, tmp_path: Path) -> None:
    out = tmp_path / "grid.h5"
    base = default_spec(k_a=[35000.0, 40000.0, 45000.0, 50000.0], d_a=[5.0, 10.0, 20.0])
    spec = SweepSpec(params=base.params, axes=base.axes, reference=load_case("mistuned"))  # as the CLI builds

    def interrupt(done: int, total: int) -> None:
        if done >= 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, output=out, chunk_size=4, progress=interrupt)
    doc = bench.json("sweep", *GRID, "-o", str(out), "--chunk-size", "4", "--resume", "--workers", "0")
    assert (doc["resumed"], doc["computed"]) == (4, 8)
    assert read_sweep(out)["point"].tolist() == list(range(12))


def test_in_process_note_without_dask(bench, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sweep_run, "dask_available", lambda: False)
    result = bench("sweep", *GRID, "--chunk-size", "4")
    assert result.exit_code == 0, result.stderr
    assert "dask is not installed" in result.stdout
    bench.assert_error(bench("sweep", *GRID, "--workers", "2"), "pip install")


def test_nonlinear_sweep(bench) -> None:
    doc = bench.json("sweep", "--case", "tuned", "--vary", "rod_length=90mm:100mm:3", "--nonlinear")
    assert doc["spec"]["method"] == "nonlinear"
    assert [row["status"] for row in doc["rows"]] == ["ok"] * 3
    assert doc["rows"][1]["rod_length_m"] == pytest.approx(0.095)


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (("--case", "tuned", "--vary", "spring=1:2:3"), ("unknown key 'spring'",)),
        (("--case", "tuned", "--vary", "k_a=1:2:3", "--vary", "rod_length=0.1,0.2"), ("not both",)),
        (("--case", "tuned", "--vary", "d_a=5:10:3", "--resume"), ("--resume needs the output file",)),
        (
            ("--case", "tuned", "--vary", "d_a=5:10:3", "--workers", "1", "--scheduler", "tcp://x:1"),
            ("not both",),
        ),
        (("--case", "tuned", "--vary", "d_a=5:10:3", "-o", "grid.xlsx"), ("unknown output format",)),
    ],
)
def test_bad_input_is_one_line(bench, args, needles) -> None:
    bench.assert_error(bench("sweep", *args), *needles)


def test_unreachable_scheduler_is_one_line(bench, tmp_path) -> None:
    result = bench(
        "sweep", "--case", "tuned", "--vary", "k_a=30000:60000:4", "--scheduler", "tcp://127.0.0.1:1",
        "-o", str(tmp_path / "s.parquet"),
    )  # fmt: skip
    bench.assert_error(result, "cannot reach the Dask scheduler at tcp://127.0.0.1:1")


def test_absorber_keys_of_a_locked_case_are_refused(bench, tmp_path) -> None:
    result = bench(
        "sweep", "--case", "mistuned", "--vary", "k_a=30000:60000:4", "-o", str(tmp_path / "s.csv")
    )
    bench.assert_error(result, "locked absorber", "k_a")


def test_an_interrupted_sweep_says_how_to_resume(bench, tmp_path, monkeypatch) -> None:
    import bench.cli.sweep as sweep_cli

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_cli, "run_sweep", interrupted)
    out = tmp_path / "s.parquet"
    result = bench("sweep", "--case", "tuned", "--vary", "k_a=30000:60000:4", "-o", str(out))
    assert result.exit_code == 130
    assert f"Interrupted: finished chunks are kept in {out}.parts; rerun with --resume" in result.stderr


YIELDING = ("--case", "tuned", "--vary", "rod_length=90mm:110mm:11", "--unbalance", "500g", "--workers", "0")


def test_points_above_yield_are_marked_and_not_best(bench) -> None:
    doc = bench.json("sweep", *YIELDING)
    rows = doc["rows"]
    above = [r for r in rows if r["rod_stress_pa"] > 1.5e9]
    assert above  # 104-110 mm rods yield at 500 g (2,367 MPa at 110 mm)
    assert all(not r["feasible"] for r in above)
    assert all(r["feasible"] for r in rows if r["rod_stress_pa"] <= 1.5e9)
    for ranking in doc["best"].values():
        assert ranking
        assert all(r["rod_stress_pa"] <= 1.5e9 for r in ranking)
    assert doc["best"]["top"][0]["rod_length_m"] == pytest.approx(0.098)
    assert doc["warnings"] == []  # 98 mm is inside the grid: no "widen the range"
    text = bench("sweep", *YIELDING)
    assert text.exit_code == 0, text.stderr
    assert "YIELDS" not in text.stdout
    assert "6 point(s) with the rod stress above the 1500 MPa yield (excluded" in text.stdout
    assert "red. B [%]" in text.stdout
    assert "rod_length [m]" in text.stdout
    forced = bench("sweep", *YIELDING, "--include-infeasible")
    assert "YIELDS" in forced.stdout
    assert "2367" in forced.stdout  # the 110 mm rods, the best of both planes when yield is ignored
    assert "edge of the grid (rod_length = 0.11)" in forced.stderr


def test_csv_header_carries_units(bench, tmp_path: Path) -> None:
    out = tmp_path / "grid.csv"
    assert bench("sweep", *GRID, "-o", str(out), "--workers", "0").exit_code == 0
    header = out.read_text(encoding="utf-8").splitlines()[0].split(",")
    assert header[:3] == ["point", "k_a_n_per_m", "d_a_ns_per_m"]
    unitless = {"point", "safety_factor", "feasible", "status"}
    suffixes = ("_m", "_hz", "_pa", "_pct", "_n_per_m", "_ns_per_m")
    assert all(name in unitless or name.endswith(suffixes) for name in header), header
