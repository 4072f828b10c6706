"""The CSV and LVM writers: special values, odd names, pandas, odd rates, errors."""

import io
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.errors import OutputExistsError, ParameterError
from bench.export.writers import export_record, write_csv
from bench.records import ChannelInfo, Record
from bench.replay import import_file


def record(data: np.ndarray, names=("a", "b"), units=("V", "g"), rate=1000.0, start=0.0, dt="") -> Record:
    return Record(
        data=data,
        channels=tuple(ChannelInfo(n, u) for n, u in zip(names, units, strict=True)),
        sample_rate=rate,
        source="import",
        start_time=start,
        start_datetime=dt,
    )


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint64)


HARD = [0.1, -0.0, 5e-324, 2.2250738585072011e-308, 1.7976931348623157e308, 1 / 3, 123456789.0, -1e-300]


@pytest.mark.parametrize("fmt", ["csv", "lvm"])
def test_special_values_round_trip(tmp_path: Path, fmt: str) -> None:
    col = np.array([*HARD, np.nan, np.inf, -np.inf, 0.0])
    rec = record(np.column_stack([col, col[::-1]]), start=-2.5, dt="2026-03-14T10:20:31.250000")
    back = import_file(export_record(rec, tmp_path / f"x.{fmt}", fmt=fmt))
    assert_array_equal(bits(back.data), bits(rec.data))
    assert back.start_time == -2.5
    assert back.sample_rate == 1000.0
    assert back.channel_names == ("a", "b")
    assert [c.unit for c in back.channels] == ["V", "g"]
    if fmt == "lvm":
        assert back.start_datetime == "2026-03-14T10:20:31.250000"


def test_csv_is_plain_and_pandas_reads_it(tmp_path: Path) -> None:
    import pandas as pd

    rng = np.random.default_rng(5)
    data = rng.standard_normal((50, 3)) * 10.0 ** rng.integers(-10, 10, (50, 3))
    rec = record(data, names=("x, left", 'say "hi"', "Dev1/ai0"), units=("V", "m/s^2", ""))
    path = export_record(rec, tmp_path / "x.csv", fmt="csv")
    lines = path.read_text().splitlines()
    assert lines[0] == 'time,"x, left","say ""hi""",Dev1/ai0'
    assert lines[1] == "s,V,m/s^2,"
    frame = pd.read_csv(path, skiprows=[1])
    assert list(frame.columns) == ["time", "x, left", 'say "hi"', "Dev1/ai0"]
    assert_array_equal(bits(frame.to_numpy()[:, 1:]), bits(data))
    back = import_file(path)
    assert back.channel_names == rec.channel_names
    assert [c.unit for c in back.channels] == ["V", "m/s^2", ""]
    assert_array_equal(bits(back.data), bits(data))


@pytest.mark.parametrize("rate", [2048.0, 51200 / 31, 1250.0, 12.5, 1234.5])
@pytest.mark.parametrize("fmt", ["csv", "lvm"])
def test_rates_come_back_exactly_from_a_zero_start(tmp_path: Path, rate: float, fmt: str) -> None:
    rec = record(np.ones((7, 2)), rate=rate)
    back = import_file(export_record(rec, tmp_path / f"x.{fmt}", fmt=fmt))
    assert back.sample_rate == rate
    assert back.metadata["import"]["warnings"] == []


def test_export_warns_when_the_rate_would_not_come_back(tmp_path: Path) -> None:
    import json

    from click.testing import CliRunner

    from bench.cli import cli
    from bench.records import write_record

    path = write_record(record(np.ones((100, 2)), rate=1234.5, start=12.345), tmp_path / "odd.h5")
    result = CliRunner().invoke(
        cli, ["export", str(path), "--format", "csv", "-o", str(tmp_path / "odd.csv"), "--json"]
    )
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert len(doc["warnings"]) == 1
    assert "not a round rate" in doc["warnings"][0]
    assert "--rate" in doc["warnings"][0]
    back = import_file(tmp_path / "odd.csv")
    assert back.sample_rate == pytest.approx(1234.5, rel=1e-12)
    assert import_file(tmp_path / "odd.csv", rate=1234.5).sample_rate == 1234.5


def test_writer_errors(tmp_path: Path) -> None:
    rec = record(np.zeros((3, 2)), names=("a\tb", "c"))
    with pytest.raises(ParameterError, match=r"'a\\tb'.*cannot be exported"):
        export_record(rec, tmp_path / "x.lvm", fmt="lvm")
    assert not (tmp_path / "x.lvm").exists()
    with pytest.raises(ParameterError, match="unknown export format 'xls'; expected one of csv, lvm"):
        export_record(rec, tmp_path / "x.xls", fmt="xls")  # type: ignore[arg-type]
    (tmp_path / "y.csv").write_text("keep")
    with pytest.raises(OutputExistsError, match="exists"):
        export_record(record(np.zeros((3, 2))), tmp_path / "y.csv", fmt="csv")
    assert (tmp_path / "y.csv").read_text() == "keep"


def test_progress_reports_rows(monkeypatch: pytest.MonkeyPatch) -> None:
    import bench.export.writers as writers

    monkeypatch.setattr(writers, "CHUNK_ROWS", 4)
    seen: list[tuple[int, int]] = []
    write_csv(record(np.zeros((10, 2))), io.StringIO(), progress=lambda d, t: seen.append((d, t)))
    assert seen == [(4, 10), (8, 10), (10, 10)]


@pytest.mark.parametrize("names", [("a", "X_Value"), ("X_Value", "b"), ("Comment", "b")])
def test_a_channel_named_like_an_lvm_column_round_trips(tmp_path: Path, names: tuple[str, str]) -> None:
    """In an ``X_Columns One`` file only the first column is the X column: a channel named X_Value
    was dropped (first) or read past the row (an internal IndexError, last)."""
    rec = record(np.column_stack([np.arange(50.0), -np.arange(50.0)]), names=names)
    path = export_record(rec, tmp_path / "x.lvm", fmt="lvm")
    back = import_file(path)
    assert back.channel_names == names
    assert_array_equal(bits(back.data), bits(rec.data))
    # without X_Columns (or Multi), an X_Value column with no channel after it is a channel too
    text = path.read_text(encoding="utf-8").replace("X_Columns\tOne\r\n", "")
    path.write_text(text, encoding="utf-8", newline="")
    assert import_file(path).channel_names == names
