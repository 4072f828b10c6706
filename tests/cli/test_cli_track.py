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
    record, _ = chirp_record(duration=9.0)  # 8 s would be all edge cuts of the passage's direct orbit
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
    # a synthetic chirp states no plane heights: the gravity tilt cannot be removed, and that is said
    (warning,) = doc["warnings"]
    assert warning.startswith("gravity tilt not corrected: the planes' heights are unknown")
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


def test_snapshots_and_full_spectrum_cascade(bench, chirp_file: Path, tmp_path: Path) -> None:
    out_png = tmp_path / "s.png"
    result = bench("track", str(chirp_file), "--plot", str(out_png), "--snapshots", "6Hz,7.5Hz")
    assert result.exit_code == 0, result.stderr
    assert out_png.stat().st_size > 10_000
    bench.assert_error(
        bench("track", str(chirp_file), "--plot", str(tmp_path / "x.png"), "--snapshots", "30Hz"),
        "30 Hz is outside the tracked",
    )
    bench.assert_error(bench("track", str(chirp_file), "--snapshots", "6Hz"), "--plot")
    bench.assert_error(
        bench("track", str(chirp_file), "--plot", str(tmp_path / "y.png"), "--snapshots", "fast"), "fast"
    )
    for text in ("5m", "Hz", "6Hz,nanHz"):  # the unit errors name the option too
        result = bench("track", str(chirp_file), "--plot", str(tmp_path / "z.png"), "--snapshots", text)
        bench.assert_error(result, "--snapshots: cannot parse")


def test_full_spectrum_cascade_puts_forward_whirl_at_plus_1x() -> None:
    """A forward circular whirl: the full spectrum's +1X line is far above its -1X line."""
    from bench.plots.track import plot_full_cascade, plot_snapshots, snapshot_instants
    from bench.signal.track import track_record

    record, _ = chirp_record(duration=8.0)
    track = track_record(record)
    fig = plot_full_cascade(record.data, record.sample_rate, track, "bottom")
    mesh = fig.axes[0].collections[0]
    edges = mesh.get_coordinates()  # (rows + 1, columns + 1, 2) cell corners
    level = np.asarray(mesh.get_array()).reshape(edges.shape[0] - 1, edges.shape[1] - 1)
    freqs = 0.5 * (edges[0, 1:, 0] + edges[0, :-1, 0])
    row = level[level.shape[0] // 2]
    f1 = float(track.speed_hz[len(track.speed_hz) // 2])
    plus = row[np.abs(freqs - f1) < 1.0].max()
    minus = row[np.abs(freqs + f1) < 1.0].max()
    assert plus - minus > 10.0  # the laws' backward part is 0.2 of the forward (-14 dB)
    assert snapshot_instants(track, [6.0])[0] == int(np.argmin(np.abs(track.speed_hz - 6.0)))
    assert len(plot_snapshots(track, [6.0, 7.0]).axes) == 2


@pytest.mark.parametrize("command", ["track", "orbits"])
def test_outputs_never_name_the_input_or_each_other(
    bench, chirp_file: Path, tmp_path: Path, command: str
) -> None:
    """--csv onto the input record replaced it with a CSV; --plot and --csv on one file kept only one."""
    record = tmp_path / "r.h5"
    record.write_bytes(chirp_file.read_bytes())
    before = record.read_bytes()
    same = tmp_path / "same.png"
    for args in (["--csv", str(record)], ["--plot", str(same), "--csv", str(same)]):
        result = bench(command, str(record), *args, "--overwrite")
        bench.assert_error(result, "give each output its own file")
    assert record.read_bytes() == before
    assert not same.exists()


@pytest.mark.parametrize("command", ["track", "orbits"])
def test_clipped_channels_are_warned_about(bench, tmp_path: Path, command: str) -> None:
    """A record clipped at +-1 V (2 V/g sensors) was tracked and orbited without a word."""
    path = tmp_path / "clip.h5"
    args = ["record", "--case", "tuned", "--range", "1V", "--sensitivity", "2V/g", "-o", str(path), "-q"]
    if command == "track":
        args += ["--profile", "ramp:0Hz:13Hz:10s,hold:2s"]
    assert bench(*args).exit_code == 0
    result = bench(command, str(path), "--json")
    assert result.exit_code == 0, result.stderr
    assert any("clipped samples in bottom-x" in w for w in bench.json(command, str(path))["warnings"])
