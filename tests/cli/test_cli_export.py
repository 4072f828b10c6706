"""``bench export``: CSV and LVM of simulated and imported records, re-imported bit for bit."""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.cases import load_case
from bench.records import read_record, write_record
from bench.simulate import DaqConfig, simulate_record

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "datasets" / "examples" / "washer-4ch.lvm"
EXAMPLE_CSV = ROOT / "datasets" / "examples" / "washer-4ch-ptbr.csv"
EXAMPLE_MAP = ROOT / "datasets" / "channel-maps" / "example.toml"
#: a map for exports of `bench record`: columns already carry the sensor names, in m/s^2
SENSOR_MAP = "".join(
    f'[channels."{s}"]\nsensor = "{s}"\n\n' for s in ("bottom-x", "bottom-y", "top-x", "top-y")
)


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture(scope="module")
def washer(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A four-channel washing-machine record, as `bench record` makes it (1 s at 1 kHz)."""
    record = simulate_record(load_case("mistuned"), config=DaqConfig(duration=1.0), seed=3)
    return write_record(record, tmp_path_factory.mktemp("rec") / "washer.h5")


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint64)


@pytest.mark.parametrize("fmt", ["csv", "lvm"])
def test_bench_record_export_reimports_bit_for_bit(bench, workdir: Path, washer: Path, fmt: str) -> None:
    original = read_record(washer)
    doc = bench.json("export", str(washer), "--format", fmt)
    assert doc["output"] == f"washer.{fmt}"
    # the LVM keeps everything; the CSV says what the orbits use that it cannot hold
    assert [w[:45] for w in doc["warnings"]] == (
        [] if fmt == "lvm" else ["a CSV holds the time and the samples only: th"]
    )
    (workdir / "map.toml").write_text(SENSOR_MAP)
    imported = bench.json("import", f"washer.{fmt}", "-o", "back.h5", "--channels", "map.toml")
    assert imported["format"] == ("delimited" if fmt == "csv" else "lvm")
    assert imported["warnings"] == []
    back = read_record(workdir / "back.h5")
    assert_array_equal(bits(back.data), bits(original.data))
    assert back.channel_names == original.channel_names == ("bottom-x", "bottom-y", "top-x", "top-y")
    assert [c.unit for c in back.channels] == ["m/s^2"] * 4
    assert back.sample_rate == original.sample_rate == 1000.0
    assert back.start_time == original.start_time
    assert back.metadata["import"]["rate"]["derived_from"] == "X column"


def test_lvm_export_keeps_record_facts_in_notes(bench, workdir: Path, washer: Path) -> None:
    import json

    assert bench("export", str(washer), "--format", "lvm", "-o", "w.lvm").exit_code == 0
    text = (workdir / "w.lvm").read_bytes().decode()
    head = text.split("\r\n")[:30]
    for tag in ("Writer_Version\t2", "Separator\tTab", "Decimal_Separator\t.", "X_Columns\tOne"):
        assert tag in head
    assert "X_Value\tbottom-x\tbottom-y\ttop-x\ttop-y\tComment" in head
    bench("import", "w.lvm", "-o", "w.h5")
    back = read_record(workdir / "w.h5")
    notes = json.loads(back.metadata["import"]["segment_header"]["Notes"])
    original = read_record(washer)
    assert notes["source"] == "simulation"
    assert notes["channels"][0]["sensitivity_v_per_m_s2"] == original.channels[0].sensitivity
    assert notes["metadata"]["seed"] == 3
    assert back.channels[0].extra["header_Y_Unit_Label"] == "m/s^2"


@pytest.mark.parametrize("fmt", ["csv", "lvm"])
@pytest.mark.parametrize("example", [EXAMPLE, EXAMPLE_CSV], ids=["lvm", "ptbr-csv"])
def test_import_export_import_is_lossless(bench, workdir: Path, fmt: str, example: Path) -> None:
    first = bench.json("import", str(example), "-o", "a.h5", "--channels", str(EXAMPLE_MAP))
    a = read_record(workdir / "a.h5")
    assert bench("export", "a.h5", "--format", fmt, "-o", f"a.{fmt}").exit_code == 0
    # the exported columns carry the sensor names and the file's unit (V): a map with sensitivities
    sens = "".join(
        f'[channels."{c.name}"]\nsensor = "{c.name}"\nsensitivity = "100 mV/g"\n'
        + (f"sign = {int(c.extra['sign'])}\n" if "sign" in c.extra else "")
        for c in a.channels
    )
    (workdir / "m.toml").write_text(sens)
    bench.json("import", f"a.{fmt}", "-o", "b.h5", "--channels", "m.toml")
    b = read_record(workdir / "b.h5")
    assert_array_equal(bits(b.data), bits(a.data))
    assert b.channel_names == a.channel_names
    assert [c.unit for c in b.channels] == [c.unit for c in a.channels] == ["V"] * 4
    assert [c.sensitivity for c in b.channels] == [c.sensitivity for c in a.channels]
    assert [c.axis for c in b.channels] == [c.axis for c in a.channels]
    assert b.sample_rate == a.sample_rate == first["sample_rate_hz"]
    assert b.start_time == a.start_time
    if fmt == "lvm":
        assert b.start_datetime == a.start_datetime


def test_export_refuses_existing_output_and_bad_input(bench, workdir: Path, washer: Path) -> None:
    assert bench("export", str(washer), "--format", "csv", "-o", "x.csv").exit_code == 0
    before = (workdir / "x.csv").read_bytes()
    bench.assert_error(bench("export", str(washer), "--format", "csv", "-o", "x.csv"), "x.csv", "--overwrite")
    assert (workdir / "x.csv").read_bytes() == before
    assert bench("export", str(washer), "--format", "csv", "-o", "x.csv", "--overwrite").exit_code == 0
    bench.assert_error(bench("export", "missing.h5", "--format", "lvm"), "missing.h5", "no such file")
    result = bench("export", str(washer), "--format", "xls")
    assert result.exit_code == 2
    assert "xls" in result.stderr


def test_format_from_the_suffix_of_output(bench, workdir: Path, washer: Path) -> None:
    doc = bench.json("export", str(washer), "-o", "m.lvm")
    assert doc["format"] == "lvm"
    assert (workdir / "m.lvm").read_text(encoding="utf-8", errors="replace").startswith("LabVIEW")
    assert bench.json("export", str(washer), "-o", "m.csv")["format"] == "csv"
    bench.assert_error(bench("export", str(washer), "-o", "m.txt"), "cannot tell the format", ".lvm")
    bench.assert_error(bench("export", str(washer)), "--format")
    bench.assert_error(bench("export", str(washer), "--format", "csv", "-o", "x.lvm"), "says lvm")


def test_a_one_sample_csv_says_it_needs_the_rate(bench, workdir: Path) -> None:
    """A CSV of one sample has no time step: the import cannot give the rate back (exit 2 there), so the
    export says so, with the --rate that restores it; the other formats carry the rate."""
    from bench.records import ChannelInfo, Record

    rec = Record(data=np.ones((1, 1)), sample_rate=1000.0, channels=(ChannelInfo("a", "V"),), source="import")
    src = write_record(rec, workdir / "one.h5")
    doc = bench.json("export", str(src), "-o", str(workdir / "one.csv"))
    assert doc["warnings"] == ["a CSV of one sample has no time step; importing it needs --rate 1000.0Hz"]
    bench.assert_error(bench("import", str(workdir / "one.csv"), "-o", str(workdir / "a.h5")), "--rate")
    back = bench.json("import", str(workdir / "one.csv"), "--rate", "1000.0Hz", "-o", str(workdir / "b.h5"))
    assert back["sample_rate_hz"] == 1000.0
    assert bench.json("export", str(src), "-o", str(workdir / "one.lvm"))["warnings"] == []


@pytest.mark.parametrize("rate", [1000.0, 2048.0, 51200 / 31])
def test_a_record_starting_at_a_unix_time_round_trips_its_rate(bench, workdir: Path, rate: float) -> None:
    """At 1.7e9 s the time column's doubles are 2.4e-7 s apart: its steps scattered by that much were
    taken as a non-uniform time axis and the rate came back as 1000.07 Hz. Farther out (1e12 s), where
    a CSV cannot resolve the steps at all, the export says the import will need --rate."""
    from bench.records import ChannelInfo, Record

    for start in (1.7e9, -1.7e9):
        rec = Record(
            data=np.zeros((3000, 1)), sample_rate=rate, channels=(ChannelInfo("a", "V"),), source="import",
            start_time=start,
        )  # fmt: skip
        src = write_record(rec, workdir / "epoch.h5", overwrite=True)
        for fmt in ("csv", "lvm"):
            assert (
                bench.json("export", str(src), "-o", str(workdir / f"e.{fmt}"), "--overwrite")["warnings"]
                == []
            )
            back = bench.json("import", str(workdir / f"e.{fmt}"), "-o", str(workdir / "b.h5"), "--overwrite")
            assert (back["sample_rate_hz"], back["warnings"]) == (rate, [])
    far = Record(
        data=np.zeros((3000, 1)), sample_rate=51200.0, channels=(ChannelInfo("a", "V"),), source="import",
        start_time=1e12,
    )  # fmt: skip
    src = write_record(far, workdir / "far.h5")
    doc = bench.json("export", str(src), "-o", str(workdir / "far.csv"))
    assert doc["warnings"] == [
        "the time column (from 1000000000000.0 s) cannot resolve steps of 1/51200.0 s; importing this file "
        "needs --rate 51200.0Hz"
    ]
