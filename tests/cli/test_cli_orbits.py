"""``bench orbits``: the JSON contract, the printed table, --plot/--csv outputs and the bad-input paths.

Records are built here from known elliptical orbits and written with ``write_record``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.records import ChannelInfo, Record, Truth, write_record
from bench.units import G_N

FS = 1000.0
SPEED = 12.9
#: bottom: 1.0 x 0.6 mm forward; top: 1.8 x 1.0 mm forward, in phase (inverse cone)
ORBITS = {"bottom": (1.0e-3, 0.6e-3), "top": (1.8e-3, 1.0e-3)}


def _record(*, unit: str = "m/s^2", truth: bool = True, names: tuple[str, ...] | None = None) -> Record:
    """Circular-phase ellipses aligned with the axes: x = a cos wt, y = b sin wt (forward)."""
    n = 3000
    t = np.arange(n) / FS
    w = 2 * np.pi * SPEED
    disp = np.empty((n, 4))
    for i, (a, b) in enumerate(ORBITS.values()):
        disp[:, 2 * i] = a * np.cos(w * t)
        disp[:, 2 * i + 1] = b * np.sin(w * t)
    acc = -(w**2) * disp + 0.05  # DC offset
    acc += 20e-6 * G_N * np.sqrt(FS / 2) * np.random.default_rng(0).standard_normal(acc.shape)
    sens = 0.1 / G_N
    data = acc * sens if unit == "V" else acc
    names = names or ("bottom-x", "bottom-y", "top-x", "top-y")
    channels = tuple(
        ChannelInfo(name=name, unit=unit, sensitivity=sens if unit == "V" else None) for name in names
    )
    tr = None
    if truth:
        planes = np.zeros((n, 2, 3))
        planes[:, 0, :2], planes[:, 1, :2] = disp[:, :2], disp[:, 2:]
        tr = Truth(
            sensor_displacement=np.zeros((n, 4, 3)),
            sensor_acceleration=acc,
            plane_displacement=planes,
            absorber_displacement=np.full((n, 2), np.nan),
        )
    return Record(data=data, channels=channels, sample_rate=FS, source="simulation", truth=tr)


@pytest.fixture
def record_file(tmp_path: Path) -> Path:
    path = tmp_path / "run.h5"
    write_record(_record(), path)
    return path


def test_json_contract(bench, record_file: Path) -> None:
    doc = bench.json("orbits", str(record_file))
    assert doc["speed_hz"] == pytest.approx(SPEED, abs=5e-3)
    assert set(doc["planes"]) == {"bottom", "top"}
    for plane, (a, b) in ORBITS.items():
        p = doc["planes"][plane]
        assert {"semi_major_mm", "semi_minor_mm", "precession", "smax_mm", "phase_deg"} <= set(p)
        assert p["semi_major_mm"] == pytest.approx(1e3 * a, rel=0.01)
        assert p["semi_minor_mm"] == pytest.approx(1e3 * b, rel=0.01)
        assert p["precession"] == "forward"
        assert p["smax_mm"] == pytest.approx(1e3 * a, rel=0.02)
        assert p["phase_deg"] == pytest.approx(0.0, abs=1.0)  # R_f is in phase with bottom-x
    assert doc["whirl_mode"] == "inverse-cone"
    assert doc["settings"]["method"] == "frequency"
    assert doc["plot"] is None


def test_options_reach_the_pipeline(bench, record_file: Path) -> None:
    doc = bench.json("orbits", str(record_file), "--highpass", "2Hz", "--method", "time", "--speed", "774rpm")
    assert doc["speed_hz"] == pytest.approx(12.9)
    assert doc["settings"]["speed"]["method"] == "given"
    assert doc["settings"]["highpass_hz"] == pytest.approx(2.0)
    assert doc["settings"]["method"] == "time"
    assert doc["planes"]["top"]["semi_major_mm"] == pytest.approx(1.8, rel=0.03)


def test_volts_are_calibrated_with_the_sensitivity(bench, tmp_path: Path) -> None:
    path = tmp_path / "volts.h5"
    write_record(_record(unit="V"), path)
    doc = bench.json("orbits", str(path))
    assert doc["planes"]["bottom"]["semi_major_mm"] == pytest.approx(1.0, rel=0.01)


def test_table(bench, record_file: Path) -> None:
    result = bench("orbits", str(record_file))
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    assert "speed       12.9" in out
    assert "1X semi-major [mm]" in out
    assert "whirl mode: inverse-cone" in out
    lines = {line.split()[0]: line.split() for line in out.splitlines() if line.startswith(("bottom", "top"))}
    assert float(lines["top"][1]) == pytest.approx(1.8, rel=0.01)


def test_plot_and_csv(bench, record_file: Path, tmp_path: Path) -> None:
    png, csv = tmp_path / "orbits.png", tmp_path / "orbits.csv"
    doc = bench.json("orbits", str(record_file), "--plot", str(png), "--csv", str(csv))
    assert png.stat().st_size > 1000
    assert doc["plot"] == str(png)
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert csv.read_text().splitlines()[0] == "time_s,bottom_x_mm,bottom_y_mm,top_x_mm,top_y_mm"
    lo, hi = doc["settings"]["kept_window_samples"]
    assert table.shape == (hi - lo, 5)
    assert_allclose(table[:, 0], np.arange(lo, hi) / FS)
    assert np.ptp(table[:, 3]) == pytest.approx(3.6, rel=0.02)
    # outputs are not clobbered without --overwrite
    again = bench("orbits", str(record_file), "--csv", str(csv))
    bench.assert_error(again, str(csv), "--overwrite")
    assert bench("orbits", str(record_file), "--csv", str(csv), "--overwrite").exit_code == 0


def test_bad_inputs(bench, tmp_path: Path, record_file: Path) -> None:
    bench.assert_error(bench("orbits", str(tmp_path / "missing.h5")), "missing.h5", "no such file")
    broken = tmp_path / "broken.h5"
    broken.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 64)
    bench.assert_error(bench("orbits", str(broken)), "broken.h5")
    unnamed = tmp_path / "unnamed.h5"
    write_record(_record(names=("a0", "a1", "a2", "a3")), unnamed)
    bench.assert_error(
        bench("orbits", str(unnamed)), "unnamed.h5", "bottom-x", "a0, a1, a2, a3", "--channels"
    )
    bench.assert_error(bench("orbits", str(record_file), "--highpass", "20Hz"), "--highpass", "1X")
    bench.assert_error(bench("orbits", str(record_file), "--speed", "13parsecs"), "13parsecs")
    bench.assert_error(bench("orbits", str(record_file), "--plot", str(tmp_path / "x.bmpx")), "suffix")
    result = bench("orbits", str(record_file), "--method", "spline")
    assert result.exit_code == 2


def test_json_is_strict(bench, record_file: Path) -> None:
    result = bench("orbits", str(record_file), "--json")
    json.loads(result.stdout)  # no NaN/Infinity: strict JSON
    assert "NaN" not in result.stdout


def test_short_records_are_warned_and_the_tilt_correction_can_be_switched_off(bench, tmp_path: Path) -> None:
    from bench.cases import load_case
    from bench.simulate import DaqConfig, simulate_record

    path = write_record(
        simulate_record(load_case("mistuned"), config=DaqConfig(duration=1.0)), tmp_path / "s.h5"
    )
    result = bench("orbits", str(path))
    assert result.exit_code == 0
    assert "Warning: record too short for the high-pass" in result.stderr
    assert "revolutions (fewer than 20)" in result.stderr
    doc = json.loads(bench("orbits", str(path), "--no-tilt-correction", "--json").stdout)
    assert doc["settings"]["gravity_tilt_correction"] is False
    assert (
        json.loads(bench("orbits", str(path), "--json").stdout)["settings"]["gravity_tilt_correction"] is True
    )
