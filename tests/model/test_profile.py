"""Speed programs: parsing, files, exact angle, validation (one-line errors)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.errors import InputFormatError, ParameterError
from bench.model.profile import load_profile, parse_profile, profile_from_text_or_file


def test_text_profile_breakpoints_and_angle() -> None:
    p = parse_profile("ramp:0Hz:13Hz:10s,hold:5s,ramp:13Hz:0Hz:20s")
    assert_allclose(p.time, [0, 10, 15, 35])
    assert_allclose(p.speed_hz, [0, 13, 13, 0])
    # revolutions: 65 in the ramp, 65 in the hold, 130 in the coast-down
    assert_allclose(p.angle([10.0, 15.0, 35.0]) / (2 * np.pi), [65.0, 130.0, 260.0])
    t = np.linspace(0, 35, 20001)
    numeric = np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (p.speed(t)[1:] + p.speed(t)[:-1]))])
    assert_allclose(p.angle(t) / (2 * np.pi), numeric, atol=1e-6)
    assert_allclose(p.acceleration([5.0, 12.0, 20.0]) / (2 * np.pi), [1.3, 0.0, -0.65])


def test_rpm_units_and_named_hold() -> None:
    p = parse_profile("hold:780rpm:2s,ramp:13Hz:20Hz:60s")
    assert_allclose(p.speed_hz, [13, 13, 20])
    assert_allclose(p.time, [0, 2, 62])


def test_csv_and_toml(tmp_path: Path) -> None:
    csv = tmp_path / "p.csv"
    csv.write_text("time_s,speed_hz\n0,0\n10,13\n15,13\n")
    toml = tmp_path / "p.toml"
    toml.write_text("time_s = [0, 10, 15]\nspeed_hz = [0, 13, 13]\n")
    for path in (csv, toml):
        p = profile_from_text_or_file(str(path))
        assert_allclose(p.speed_hz, [0, 13, 13])
    assert load_profile(csv).duration == 15.0


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("ramp:0Hz:40Hz:10s", "outside the model's validity"),
        ("ramp:0Hz:13Hz:10s,hold:0.1s", "too short"),
        ("ramp:0Hz:13Hz:10s,ramp:12Hz:0Hz:5s", "previous segment ends at 13"),
        ("ramp:0Hz:13Hz:-1s", "duration must be > 0"),
        ("ramp:0Hz:nanHz:1s", "NaN|not a number|cannot"),
        ("spin:13Hz", "expected ramp"),
        ("hold:5s", "first hold must name its speed"),
    ],
)
def test_bad_text(text: str, match: str) -> None:
    with pytest.raises(ParameterError, match=match) as err:
        parse_profile(text)
    assert "\n" not in str(err.value)


def test_bad_files(tmp_path: Path) -> None:
    back = tmp_path / "back.csv"
    back.write_text("0,0\n10,13\n9,13\n")
    with pytest.raises(ParameterError, match="time steps must be positive; point 3"):
        load_profile(back)
    nan = tmp_path / "nan.csv"
    nan.write_text("0,0\n10,nan\n")
    with pytest.raises(ParameterError, match="not a number"):
        load_profile(nan)
    junk = tmp_path / "junk.csv"
    junk.write_text("0,0\n10,abc\n")
    with pytest.raises(InputFormatError, match="line 2"):
        load_profile(junk)
    bad_toml = tmp_path / "b.toml"
    bad_toml.write_text("time = [0, 1]\n")
    with pytest.raises(InputFormatError, match="time_s and speed_hz"):
        load_profile(bad_toml)


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("bom.csv", "\ufeff0,0\n5,13\n10,13\n"),  # a BOM on a headerless first row: the row was dropped
        ("bom_header.csv", "\ufefftime,speed\n0,0\n5,13\n10,13\n"),
        ("comment.csv", "# logged by the drive\ntime,speed\n0,0\n5,13\n10,13\n"),  # was refused
        ("units.csv", "time [ms];speed [rpm]\n0;0\n5000;780\n10000;780\n"),  # was read as s and Hz
        ("suffix.csv", "time_s,speed_rpm\n0,0\n5,780\n10,780\n"),
        ("spaces.txt", "Time (s)  Speed (rpm)\n0 0\n5 780\n10 780\n"),
        ("bom.toml", "\ufefftime_s = [0, 5, 10]\nspeed_hz = [0, 13, 13]\n"),
        ("rpm.toml", "time_s = [0, 5, 10]\nspeed_rpm = [0, 780, 780]\n"),
    ],
)
def test_file_headers_units_and_byte_order_marks(tmp_path: Path, name: str, content: str) -> None:
    path = tmp_path / name
    path.write_text(content, encoding="utf-8")
    p = load_profile(path)
    assert_allclose(p.time, [0.0, 5.0, 10.0])
    assert_allclose(p.speed_hz, [0.0, 13.0, 13.0])


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("unit.csv", "time,speed [m/s]\n0,0\n5,13\n", r"'m/s', not a speed unit"),
        ("bool.toml", "time_s = [0, 5]\nspeed_hz = [true, false]\n", "array of numbers"),  # was 1, 0 Hz
        ("lengths.toml", "time_s = [0, 5]\nspeed_hz = [0, 13, 13]\n", "time_s has 2 values but speed_hz"),
        ("nested.toml", "time_s = [0, 5]\nspeed_hz = [[0], [13]]\n", "array of numbers"),
        ("both.toml", "time_s = [0, 5]\nspeed_hz = [0, 13]\nspeed_rpm = [0, 780]\n", "or speed_rpm"),
    ],
)
def test_bad_file_units_and_arrays(tmp_path: Path, name: str, content: str, match: str) -> None:
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(InputFormatError, match=match):
        load_profile(path)
