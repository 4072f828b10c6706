"""``bench import``: default output, summary, JSON contract, overwrite refusal, one-line errors."""

import json
import os
from pathlib import Path

import pytest

from bench.records import read_record

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "datasets" / "examples" / "washer-4ch.lvm"
EXAMPLE_CSV = ROOT / "datasets" / "examples" / "washer-4ch-ptbr.csv"
EXAMPLE_MAP = ROOT / "datasets" / "channel-maps" / "example.toml"
#: the real NI exports: $BENCH_REALDATA, else ../shared/realdata beside the checkout (tests skip without)
REALDATA = Path(os.environ.get("BENCH_REALDATA") or ROOT.parent / "shared" / "realdata")


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_default_output_in_current_directory(bench, workdir: Path) -> None:
    result = bench("import", str(EXAMPLE))
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    for text in (
        "format    lvm",
        "1000 Hz",
        "X column",
        "2000 per channel",
        "Dev1/ai3",
        "wrote washer-4ch.h5",
    ):
        assert text in out, out
    record = read_record(workdir / "washer-4ch.h5")
    assert record.source == "import"
    assert record.data.shape == (2000, 4)
    assert sorted(p.name for p in EXAMPLE.parent.iterdir()) == ["washer-4ch-ptbr.csv", "washer-4ch.lvm"]


def test_json_contract_with_map(bench, workdir: Path) -> None:
    doc = bench.json("import", str(EXAMPLE_CSV), "-o", "sub/r.h5", "--channels", str(EXAMPLE_MAP))
    assert doc["format"] == "delimited"
    assert doc["output"] == "sub/r.h5"
    assert doc["sample_rate_hz"] == 1000.0
    assert doc["rate"]["derived_from"] == "X column"
    assert doc["n_samples"] == 1000
    assert [c["name"] for c in doc["channels"]] == ["bottom-x", "bottom-y", "top-x", "top-y"]
    assert doc["channels"][3]["sign"] == -1
    assert doc["channels"][0]["column"] == "Dev1/ai0"
    assert doc["channels"][0]["sensitivity_v_per_m_s2"] == pytest.approx(0.1 / 9.80665)
    assert doc["geometry"] == {"bottom_z_m": 0.0, "top_z_m": 0.46}
    assert isinstance(doc["notes"], list)
    assert isinstance(doc["warnings"], list)
    assert (workdir / "sub" / "r.h5").is_file()


def test_refuses_to_overwrite(bench, workdir: Path) -> None:
    assert bench("import", str(EXAMPLE), "-o", "r.h5").exit_code == 0
    before = (workdir / "r.h5").read_bytes()
    bench.assert_error(bench("import", str(EXAMPLE), "-o", "r.h5"), "r.h5", "exists", "--overwrite")
    assert (workdir / "r.h5").read_bytes() == before
    assert bench("import", str(EXAMPLE), "-o", "r.h5", "--overwrite", "--rate", "500Hz").exit_code == 0
    assert read_record(workdir / "r.h5").sample_rate == 500.0


def test_rate_and_format_options(bench, workdir: Path) -> None:
    (workdir / "plain.txt").write_text("0.5\t1.0\n0.4\t1.1\n")
    bench.assert_error(bench("import", "plain.txt"), "plain.txt", "line 1", "no time axis", "--rate")
    doc = bench.json("import", "plain.txt", "--rate", "2kHz", "--format", "delimited")
    assert doc["sample_rate_hz"] == 2000.0
    assert doc["rate"]["derived_from"] == "--rate"
    bench.assert_error(bench("import", "plain.txt", "--rate", "-5Hz"), "must be > 0")


@pytest.mark.parametrize(
    ("content", "needles"),
    [
        ("X_Value\ta\n0\t1\n1\tbad\n", ["bad.lvm", "line 3", "text 'bad'"]),
        ("X_Value\ta\tb\n0\t1\t2\n1\t2\n", ["bad.lvm", "line 3", "ragged row"]),
        ("X_Value\ta\n1\t1\n0\t2\n", ["bad.lvm", "line 3", "backwards"]),
        ("hello world\n", ["bad.lvm", "line 1", "unknown layout"]),
    ],
)
def test_bad_inputs_one_line(bench, workdir: Path, content: str, needles: list[str]) -> None:
    (workdir / "bad.lvm").write_text(content)
    bench.assert_error(bench("import", "bad.lvm"), *needles)
    assert not (workdir / "bad.h5").exists()


def test_map_errors_one_line(bench, workdir: Path) -> None:
    (workdir / "m.toml").write_text('[channels."Dev1/ai0"]\nsensor = "bottom-x"\n')
    bench.assert_error(
        bench("import", str(EXAMPLE), "--channels", "m.toml"), "m.toml", "line 1", "in volts", "sensitivity"
    )
    (workdir / "m.toml").write_text('[channels."Dev9/ai0"]\nsensor = "bottom-x"\n')
    bench.assert_error(bench("import", str(EXAMPLE), "--channels", "m.toml"), "no column 'Dev9/ai0'")


def test_missing_input_and_segment(bench, workdir: Path) -> None:
    bench.assert_error(bench("import", "nope.lvm"), "nope.lvm", "no such file")
    bench.assert_error(bench("import", str(EXAMPLE), "--segment", "2"), "--segment 2", "1 segment(s)")


def test_real_file_warnings_are_printed(bench, workdir: Path) -> None:
    if not REALDATA.is_dir():
        pytest.skip(f"real NI exports not available: {REALDATA} is absent")
    result = bench("import", str(REALDATA / "szczepanwikar_data.lvm"))
    assert result.exit_code == 0
    assert "warning: time axis not uniform" in result.stdout
    doc = json.loads(bench("import", str(REALDATA / "nptdms_raw1.tdms"), "--json").stdout)
    assert doc["format"] == "tdms"
    assert doc["sample_rate_hz"] == 50000.0


def test_import_of_an_hdf5_file_says_what_it_is(bench, tmp_path) -> None:
    """`bench import run.h5` said 'unknown layout: binary content that is not TDMS'."""
    import numpy as np

    from bench.records import ChannelInfo, Record, write_record

    rec = Record(
        data=np.zeros((4, 1)), sample_rate=1000.0, channels=(ChannelInfo("a", "V"),), source="import"
    )
    src = write_record(rec, tmp_path / "run.h5")
    bench.assert_error(
        bench("import", str(src), "-o", str(tmp_path / "b.h5")), "an HDF5 file", "needs no import"
    )
