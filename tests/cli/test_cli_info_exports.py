"""``bench info`` on lab exports: format, segments, units, rate, start, warnings; JSON unchanged."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "datasets" / "examples" / "washer-4ch.lvm"
EXAMPLE_CSV = ROOT / "datasets" / "examples" / "washer-4ch-ptbr.csv"


def test_text_shows_the_import_facts(bench) -> None:
    result = bench("info", str(EXAMPLE))
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    for text in (
        "import record, 2000 samples at 1000 Hz",
        "format    lvm: LabVIEW Measurement File",
        "segment   segment 1 (1 in the file, 2000 rows from line 25)",
        "rate      1000 Hz from X column: 1000 Hz: the X column gives 1000 Hz",
        "start     t = 0 s, 2026-03-14T10:20:31.250000 (local time as written)",
        "units     Dev1/ai0 [V], Dev1/ai1 [V], Dev1/ai2 [V], Dev1/ai3 [V]",
        "Dev1/ai3",
    ):
        assert text in out, out


def test_text_shows_warnings_and_notes(bench, tmp_path: Path) -> None:
    path = tmp_path / "gappy.csv"
    path.write_text("time,a\n0,1\n0.001,\n0.002,3\n0.005,4\n0.006,5\n")
    out = bench("info", str(path), "-v").stdout
    assert "format    delimited" in out
    assert "warning: channel 'a': 1 of 5 samples are empty or NaN" in out
    assert "warning: time axis not uniform" in out
    assert "note: delimiter ','" in out


@pytest.mark.parametrize("path", [EXAMPLE, EXAMPLE_CSV])
def test_json_contract_is_unchanged(bench, path: Path) -> None:
    doc = bench.json("info", str(path))
    assert {"source", "sample_rate_hz", "n_samples", "channels"} <= set(doc)
    assert doc["source"] == "import"
    assert doc["sample_rate_hz"] == 1000.0
    for ch in doc["channels"]:
        assert {"name", "unit", "n_samples"} <= set(ch)
        assert ch["unit"] == "V"
        assert ch["n_samples"] == doc["n_samples"]
    assert doc["metadata"]["import"]["format"] in ("lvm", "delimited")


def test_imported_record_shows_its_import_facts(bench, tmp_path: Path) -> None:
    from bench.records import read_record

    assert bench("import", str(EXAMPLE), "-o", str(tmp_path / "r.h5")).exit_code == 0
    out = bench("info", str(tmp_path / "r.h5")).stdout
    assert "format    lvm" in out  # an imported record keeps its import facts
    assert read_record(tmp_path / "r.h5").metadata["import"]["format"] == "lvm"


def test_info_describes_a_foreign_mat_without_a_time_base(bench, tmp_path) -> None:
    """As for a text export without a time axis: described, exit 0 (it was an error, exit 2)."""
    import numpy as np
    from scipy.io import savemat

    savemat(tmp_path / "lab.mat", {"ax": np.arange(100.0), "ay": np.ones(100)})
    doc = bench.json("info", str(tmp_path / "lab.mat"))
    assert doc["format"] == "mat"
    assert [c["name"] for c in doc["segments"][0]["channels"]] == ["ax", "ay"]
    assert "no time base" in doc["missing"]
    bench.assert_error(
        bench("import", str(tmp_path / "lab.mat"), "-o", str(tmp_path / "o.h5")), "no time base"
    )
