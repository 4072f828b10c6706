"""``bench record --profile``: every bad speed program the issue names gives one line and exit 2.

Negative (and zero) time steps, speeds above the model's validity (and below zero), holds that are too
short, NaN and infinite values; in the compact text and in CSV/TOML files alike.
"""

import os
from pathlib import Path

import pytest


@pytest.fixture
def in_tmp(tmp_path):
    cwd = Path.cwd()
    os.chdir(tmp_path)
    yield tmp_path
    os.chdir(cwd)


FILES = {
    "back.csv": "time_s,speed_hz\n0,0\n10,13\n9,13\n",
    "same.csv": "0,0\n10,13\n10,13\n",
    "fast.csv": "0,0\n10,40\n",
    "negative.csv": "0,0\n5,-2\n",
    "nan.csv": "0,0\n10,nan\n",
    "nan_time.csv": "0,0\nnan,13\n",
    "inf.toml": "time_s = [0, 10]\nspeed_hz = [0, inf]\n",
    "short_hold.csv": "0,0\n10,13\n10.1,13\n20,0\n",
    "short_hold.toml": "time_s = [0, 10, 10.2]\nspeed_hz = [0, 13, 13]\n",
    "junk.csv": "0,0\n10,abc\n",
}


@pytest.mark.parametrize(
    ("profile", "needles"),
    [
        ("ramp:0Hz:13Hz:-1s", ["segment 1", "duration must be > 0", "-1 s"]),
        ("ramp:0Hz:13Hz:0s", ["duration must be > 0"]),
        ("back.csv", ["back.csv", "time steps must be positive", "point 3"]),
        ("same.csv", ["time steps must be positive", "point 3"]),
        ("ramp:0Hz:35Hz:10s", ["35 Hz", "outside the model's validity", "30 Hz"]),
        ("ramp:0Hz:13Hz:5s,ramp:13Hz:31Hz:5s", ["31 Hz", "validity"]),
        ("ramp:0Hz:-3Hz:5s", ["-3 Hz", "validity"]),
        ("fast.csv", ["fast.csv", "40 Hz", "validity"]),
        ("negative.csv", ["-2 Hz", "validity"]),
        ("ramp:0Hz:13Hz:5s,hold:0.2s", ["segment 2", "hold of 0.2 s at 13 Hz is too short", "5 revolutions"]),
        ("hold:0Hz:0.05s,ramp:0Hz:13Hz:5s", ["segment 1", "too short"]),
        ("short_hold.csv", ["short_hold.csv, points 2-3", "hold of 0.1 s at 13 Hz is too short"]),
        ("short_hold.toml", ["short_hold.toml, points 2-3", "too short"]),
        ("ramp:0:nan:1s", ["segment 1", "nan"]),
        ("ramp:0Hz:13Hz:nans", ["segment 1", "nans"]),
        ("ramp:0Hz:infHz:1s", ["segment 1", "inf"]),
        ("nan.csv", ["nan.csv", "speed of point 2", "not a number"]),
        ("nan_time.csv", ["time of point 2", "not a number"]),
        ("inf.toml", ["speed of point 2", "not a number"]),
        ("junk.csv", ["junk.csv, line 2", "two numbers"]),
        ("missing.csv", ["missing.csv", "cannot read"]),
        ("spin:13Hz", ["expected ramp"]),
    ],
)
def test_bad_profiles(bench, in_tmp, profile, needles):
    for name, text in FILES.items():
        (in_tmp / name).write_text(text)
    bench.assert_error(bench("record", "--case", "tuned", "--profile", profile, "-o", "x.h5"), *needles)
    assert not (in_tmp / "x.h5").exists()


def test_a_hold_over_several_file_points_passes(bench, in_tmp):
    """A hold made of several file points counts as one, by its total length."""
    (in_tmp / "ok.csv").write_text("0,0\n2,4\n2.8,4\n3.5,4\n4.5,0\n")  # 1.5 s at 4 Hz: 6 revolutions
    result = bench("record", "--case", "tuned", "--profile", "ok.csv", "-o", "ok.h5", "--json")
    assert result.exit_code == 0, result.stderr


def test_yield_is_used_by_the_runup_summary(bench, in_tmp):
    """``--yield`` with ``--profile`` sets the summary's yield strength (it was silently the default)."""
    import json

    args = ["record", "--case", "tuned", "--profile", "ramp:0Hz:13Hz:3s", "-o", "y.h5", "--json"]
    result = bench(*args, "--yield", "100MPa")
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)["runup"]
    assert summary["yield_strength_pa"] == pytest.approx(1e8)
    assert summary["first_yield_time_s"] is not None  # 100 MPa is reached on the way to 13 Hz
