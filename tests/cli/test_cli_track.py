"""``bench track``: the JSON contract, --csv and --plot outputs, the printed table and the bad-input paths."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from bench.records import Record, write_record
from tests.signal.test_track import chirp_record


@pytest.fixture(scope="module")
def chirp_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("track") / "chirp.h5"
    record, _ = chirp_record(duration=8.0)
    write_record(record, path)
    return path


def test_json_contract(bench, chirp_file: Path) -> None:
    doc = bench.json("track", str(chirp_file))
    n = len(doc["time_s"])
    assert n > 20
    assert len(doc["speed_hz"]) == n
    for plane in ("bottom", "top"):
        entry = doc["planes"][plane]
        for key in ("semi_major_mm", "semi_minor_mm", "phase_deg", "precession"):
            assert len(entry[key]) == n, key
        peak = doc["peak"][plane]
        assert set(peak) == {"semi_major_mm", "speed_hz", "time_s"}
        assert peak["semi_major_mm"] == pytest.approx(max(entry["semi_major_mm"]))
    assert doc["warnings"] == []
    assert doc["settings"]["bandwidth_orders"] == pytest.approx(1.5 / 8)


def test_table_csv_and_plot(bench, chirp_file: Path, tmp_path: Path) -> None:
    out_csv, out_png = tmp_path / "t.csv", tmp_path / "t.png"
    result = bench("track", str(chirp_file), "--csv", str(out_csv), "--plot", str(out_png))
    assert result.exit_code == 0, result.stderr
    assert "peak 1X semi-major [mm]" in result.stdout
    assert out_png.stat().st_size > 10_000
    with out_csv.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["time_s", "speed_hz", "speed_stderr_hz"]
    speeds = np.array([float(r[1]) for r in rows[1:]])
    times = np.array([float(r[0]) for r in rows[1:]])
    inner = (times > 2.0) & (times < 6.0)  # away from the ends
    np.testing.assert_allclose(speeds[inner], 5.0 + 0.5 * times[inner], rtol=1e-3)
    again = bench("track", str(chirp_file), "--csv", str(out_csv))
    bench.assert_error(again, "exists")


def test_too_short_record(bench, tmp_path: Path) -> None:
    record, _ = chirp_record(duration=1.0)
    path = tmp_path / "short.h5"
    write_record(record, path)
    bench.assert_error(bench("track", str(path)), "too short to track")


def test_nan_record(bench, tmp_path: Path) -> None:
    record, _ = chirp_record(duration=4.0)
    data = record.data.copy()
    data[10, 0] = np.nan
    path = tmp_path / "nan.h5"
    write_record(
        Record(data=data, channels=record.channels, sample_rate=record.sample_rate, source="import"), path
    )
    bench.assert_error(bench("track", str(path)), "bottom-x", "non-finite")
