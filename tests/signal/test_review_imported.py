"""Hostile review of the analysis path on imported lab data: ``bench import`` -> orbits, track, compare, info.

Every record here is written by hand as a lab export (a CSV with a time column, or ``bench export`` of a
``bench record``) from analytic ellipses whose truth is known: x = a cos wt, y = b sin wt per plane
(forward), in acceleration, with the gravity-tilt term a real accelerometer senses when the plane heights
are given (planes at 0 and 0.46 m). ``docs/orbits.md`` claims the 1X semi-axes within 1 % and the speed
within 5 mHz; the checks below use that or tighter where the measurement allows. Tests marked ``xfail``
(strict) document behaviour that is wrong today.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner, Result

from bench.cli import cli

G = 9.80665
L = 0.46
#: bottom 1.0 x 0.6 mm, top 1.8 x 1.0 mm, both forward and in phase: an inverse cone
ORBIT = {"bottom": (1.0e-3, 0.6e-3), "top": (1.8e-3, 1.0e-3)}
SENSORS = ("bottom-x", "bottom-y", "top-x", "top-y")
COLS = ("ai0", "ai1", "ai2", "ai3")
GEOMETRY = '[geometry]\nbottom_z = "0 m"\ntop_z = "0.46 m"\n'


def _no_nan(text: str) -> Any:
    """JSON parsed strictly: NaN/Infinity tokens are not JSON."""

    def bad(token: str) -> Any:
        raise AssertionError(f"non-JSON token {token} in the output")

    return json.loads(text, parse_constant=bad)


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def run_json(*args: str) -> Any:
    result = run(*args, "--json")
    assert result.exit_code == 0, result.stderr
    assert "Traceback" not in result.stderr
    return _no_nan(result.stdout)


def one_line_error(result: Result, *needles: str) -> str:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("Error: "), result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def accel(
    *, fs: float = 1000.0, dur: float = 3.0, f: float = 13.0, orbit: dict | None = None, tilt: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Time and the four accelerations [m/s^2] of the known ellipses, white noise 20 ug/sqrt(Hz)."""
    orbit = ORBIT if orbit is None else orbit
    n = round(fs * dur)
    t = np.arange(n) / fs
    w = 2 * np.pi * f
    d = np.empty((n, 4))
    for i, (a, b) in enumerate(orbit.values()):
        d[:, 2 * i], d[:, 2 * i + 1] = a * np.cos(w * t), b * np.sin(w * t)
    acc = -(w**2) * d + 20e-6 * G * np.sqrt(fs / 2) * np.random.default_rng(0).standard_normal(d.shape)
    if tilt:  # horizontal accelerometers on a tilting tank read a - g (d_top - d_bottom) / L
        acc[:, :2] -= G * (d[:, 2:] - d[:, :2]) / L
        acc[:, 2:] -= G * (d[:, 2:] - d[:, :2]) / L
    return t, acc


def write_csv(path: Path, t: np.ndarray, cols: np.ndarray, names=COLS, units=("m/s^2",) * 4) -> Path:
    header = ",".join(["Time (s)"] + [f"{n} ({u})" for n, u in zip(names, units, strict=True)])
    np.savetxt(path, np.column_stack([t, cols]), delimiter=",", header=header, comments="", fmt="%.10g")
    return path


def write_map(
    path: Path, names=COLS, extra: str = "", geometry: str | None = GEOMETRY, more: str = ""
) -> Path:
    tables = [f'[channels."{c}"]\nsensor = "{s}"\n{extra}' for c, s in zip(names, SENSORS, strict=False)]
    path.write_text("\n".join(tables) + more + ("\n" + geometry if geometry else ""))
    return path


def export(tmp_path: Path, name: str = "run", **kw: Any) -> tuple[Path, Path]:
    t, acc = accel(**kw)
    return write_csv(tmp_path / f"{name}.csv", t, acc), write_map(tmp_path / f"{name}.toml")


def semi_axes(doc: dict) -> dict[str, tuple[float, float]]:
    return {k: (p["semi_major_mm"], p["semi_minor_mm"]) for k, p in doc["planes"].items()}


def assert_truth(doc: dict, rel: float = 0.005, orbit: dict | None = None) -> None:
    orbit = ORBIT if orbit is None else orbit
    for plane, (a, b) in orbit.items():
        p = doc["planes"][plane]
        assert p["semi_major_mm"] == pytest.approx(a * 1e3, rel=rel), plane
        assert p["semi_minor_mm"] == pytest.approx(b * 1e3, rel=rel), plane
        assert p["precession"] == "forward"
    assert doc["whirl_mode"] == "inverse-cone"


# --- units, sensitivities, signs, axes -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("unit", "scale", "extra"),
    [
        ("V", 0.1 / G, 'sensitivity = "100 mV/g"\n'),
        ("g", 1 / G, ""),
        ("m/s^2", 1.0, ""),
        ("V", 1.0 / 1000 * 10.2, 'sensitivity = "10.2 mV/(m/s^2)"\n'),
    ],
)
def test_volts_g_and_si_columns_give_the_same_true_orbit(tmp_path: Path, unit, scale, extra) -> None:
    t, acc = accel()
    csv = write_csv(tmp_path / "u.csv", t, acc * scale, units=(unit,) * 4)
    doc = run_json("orbits", str(csv), "--channels", str(write_map(tmp_path / "u.toml", extra=extra)))
    assert doc["speed_hz"] == pytest.approx(13.0, abs=5e-3)
    assert_truth(doc, rel=0.002)
    assert doc["warnings"] == []


def test_imported_record_and_the_export_itself_give_identical_orbits(tmp_path: Path) -> None:
    csv, cmap = export(tmp_path)
    assert run("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "r.h5")).exit_code == 0
    direct = run_json("orbits", str(csv), "--channels", str(cmap))
    imported = run_json("orbits", str(tmp_path / "r.h5"))
    assert semi_axes(direct) == semi_axes(imported)
    assert direct["speed_hz"] == imported["speed_hz"]


def test_a_sensor_mounted_backwards_with_sign_minus_one_gives_the_original_orbit(tmp_path: Path) -> None:
    t, acc = accel()
    flipped = acc.copy()
    flipped[:, 3] *= -1
    csv = write_csv(tmp_path / "s.csv", t, flipped)
    cmap = write_map(
        tmp_path / "s.toml", more='\n[channels."ai3"]\nsensor = "top-y"\nsign = -1\n', names=COLS[:3]
    )
    doc = run_json("orbits", str(csv), "--channels", str(cmap))
    ref = run_json(
        "orbits",
        str(write_csv(tmp_path / "o.csv", t, acc)),
        "--channels",
        str(write_map(tmp_path / "o.toml")),
    )
    assert_truth(doc, rel=0.002)
    for plane in ("bottom", "top"):
        for key in ("semi_major_mm", "semi_minor_mm", "phase_deg", "major_axis_angle_deg"):
            assert doc["planes"][plane][key] == pytest.approx(ref["planes"][plane][key], rel=1e-9, abs=1e-9)


def test_a_backward_sensor_without_its_sign_shows_as_a_reversed_plane(tmp_path: Path) -> None:
    """Not detectable as an error (a reverse-precessing top is physical), but it shows: the top reverses."""
    t, acc = accel()
    acc[:, 3] *= -1
    doc = run_json(
        "orbits",
        str(write_csv(tmp_path / "s.csv", t, acc)),
        "--channels",
        str(write_map(tmp_path / "m.toml")),
    )
    assert doc["planes"]["top"]["precession"] == "reverse"
    assert doc["planes"]["top"]["semi_major_mm"] == pytest.approx(1.8, rel=0.01)
    assert doc["planes"]["bottom"]["precession"] == "forward"


def test_swapped_x_and_y_columns_keep_the_ellipse_and_reverse_its_precession(tmp_path: Path) -> None:
    t, acc = accel()
    csv = write_csv(tmp_path / "w.csv", t, acc[:, [0, 1, 3, 2]])
    doc = run_json("orbits", str(csv), "--channels", str(write_map(tmp_path / "m.toml")))
    assert doc["planes"]["top"]["precession"] == "reverse"
    assert doc["planes"]["top"]["semi_major_mm"] == pytest.approx(1.8, rel=0.01)
    assert doc["planes"]["top"]["semi_minor_mm"] == pytest.approx(1.0, rel=0.01)


# --- geometry --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "geometry",
    [
        'bottom_z = "0 m"\ntop_z = "0 m"\n',
        'bottom_z = "0.46 m"\ntop_z = "0 m"\n',
        'bottom_z = "0 m"\ntop_z = "-0.46 m"\n',
    ],
)
def test_equal_or_inverted_plane_heights_are_refused_in_one_line(tmp_path: Path, geometry: str) -> None:
    csv, _ = export(tmp_path)
    cmap = write_map(tmp_path / "g.toml", geometry="[geometry]\n" + geometry)
    one_line_error(run("import", str(csv), "--channels", str(cmap)), "g.toml", "line", "top_z must be above")
    one_line_error(run("orbits", str(csv), "--channels", str(cmap)), "g.toml", "top_z")


def test_negative_heights_one_above_the_other_are_corrected_as_positive_ones(tmp_path: Path) -> None:
    csv, _ = export(tmp_path)
    cmap = write_map(tmp_path / "g.toml", geometry='[geometry]\nbottom_z = "-20 cm"\ntop_z = "260 mm"\n')
    doc = run_json("orbits", str(csv), "--channels", str(cmap))
    assert_truth(doc, rel=0.002)
    assert doc["warnings"] == []


def test_a_map_without_geometry_warns_truthfully_that_the_tilt_is_left_in(tmp_path: Path) -> None:
    csv, _ = export(tmp_path)
    doc = run_json("orbits", str(csv), "--channels", str(write_map(tmp_path / "n.toml", geometry=None)))
    assert any("tilt not corrected" in w for w in doc["warnings"])
    # the warning is true: the uncorrected 1X carries g / (L w^2) of the relative motion (0.25 % here)
    bottom = doc["planes"]["bottom"]["semi_major_mm"]
    assert abs(bottom / 1.0 - 1) > 1e-3
    assert bottom == pytest.approx(1.0, rel=0.01)


def test_a_geometry_with_only_top_z_is_refused_or_warned_at_import(tmp_path: Path) -> None:
    csv, _ = export(tmp_path)
    cmap = write_map(tmp_path / "h.toml", geometry='[geometry]\ntop_z = "0.46 m"\n')
    result = run("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "h.h5"), "--json")
    if result.exit_code == 2:
        one_line_error(result, "bottom_z")
        return
    doc = _no_nan(result.stdout)
    assert any("bottom_z" in w for w in doc["warnings"]), doc["warnings"]


def test_a_plane_height_of_hundreds_of_metres_is_not_silently_accepted(tmp_path: Path) -> None:
    csv, _ = export(tmp_path)
    cmap = write_map(tmp_path / "k.toml", geometry="[geometry]\nbottom_z = 0\ntop_z = 460\n")
    result = run("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "k.h5"), "--json")
    if result.exit_code == 2:
        one_line_error(result, "top_z")
        return
    assert any("top_z" in w for w in _no_nan(result.stdout)["warnings"])


def test_one_plane_mapped_gives_that_plane_and_no_whirl_mode(tmp_path: Path) -> None:
    csv, _ = export(tmp_path)
    cmap = write_map(tmp_path / "b.toml", names=COLS[:2], geometry=None)
    doc = run_json("orbits", str(csv), "--channels", str(cmap))
    assert list(doc["planes"]) == ["bottom"]
    assert doc["whirl_mode"] is None
    assert doc["planes"]["bottom"]["semi_major_mm"] == pytest.approx(1.0, rel=0.01)
    assert any("only the bottom plane" in w for w in doc["warnings"])
    track = run_json("track", str(csv), "--channels", str(cmap))
    assert list(track["planes"]) == ["bottom"]
    assert np.allclose(track["planes"]["bottom"]["semi_major_mm"], 1.0, rtol=0.01)


# --- rates, speeds, nuisances ----------------------------------------------------------------------------


@pytest.mark.parametrize("fs", [100.0, 200.0, 2048.0, 25600.0])
def test_ni_and_low_sample_rates_give_the_true_orbit(tmp_path: Path, fs: float) -> None:
    csv, cmap = export(tmp_path, fs=fs)
    doc = run_json("orbits", str(csv), "--channels", str(cmap))
    assert doc["speed_hz"] == pytest.approx(13.0, abs=5e-3)
    assert_truth(doc, rel=0.002)


@pytest.mark.parametrize("spin", [9.0, 20.0, 45.0])
def test_a_spin_other_than_13_hz_without_metadata_is_found(tmp_path: Path, spin: float) -> None:
    csv, cmap = export(tmp_path, f=spin)
    doc = run_json("orbits", str(csv), "--channels", str(cmap))
    assert doc["speed_hz"] == pytest.approx(spin, abs=5e-3)
    assert_truth(doc, rel=0.002)
    few = [w for w in doc["warnings"] if "revolutions" in w]
    assert bool(few) == (spin * 3 * 0.74 < 20)  # the warning about < 20 kept revolutions is true


def test_dc_offsets_and_quadratic_drift_do_not_move_the_1x(tmp_path: Path) -> None:
    small = {"bottom": (0.10e-3, 0.06e-3), "top": (0.18e-3, 0.10e-3)}
    t, acc = accel(orbit=small)
    acc += np.array([0.5, -0.3, 0.2, 1.0]) + 0.2 * t[:, None] + 0.05 * t[:, None] ** 2
    doc = run_json(
        "orbits",
        str(write_csv(tmp_path / "d.csv", t, acc)),
        "--channels",
        str(write_map(tmp_path / "m.toml")),
    )
    assert_truth(doc, rel=0.005, orbit=small)


def test_mains_hum_weaker_than_the_1x_is_ignored(tmp_path: Path) -> None:
    small = {"bottom": (0.10e-3, 0.06e-3), "top": (0.18e-3, 0.10e-3)}
    t, acc = accel(orbit=small)
    acc += 0.01 * G * np.sin(2 * np.pi * 50 * t)[:, None]
    doc = run_json(
        "orbits",
        str(write_csv(tmp_path / "h.csv", t, acc)),
        "--channels",
        str(write_map(tmp_path / "m.toml")),
    )
    assert doc["speed_hz"] == pytest.approx(13.0, abs=5e-3)
    assert_truth(doc, rel=0.005, orbit=small)


def test_mains_hum_stronger_than_a_small_1x_is_not_taken_for_it(tmp_path: Path) -> None:
    small = {"bottom": (0.10e-3, 0.06e-3), "top": (0.18e-3, 0.10e-3)}  # 1X: 0.67 m/s^2; hum 0.98 m/s^2
    t, acc = accel(orbit=small)
    acc += 0.1 * G * np.sin(2 * np.pi * 50 * t)[:, None]
    doc = run_json(
        "orbits",
        str(write_csv(tmp_path / "h.csv", t, acc)),
        "--channels",
        str(write_map(tmp_path / "m.toml")),
    )
    assert doc["speed_hz"] == pytest.approx(13.0, abs=0.05) or any("50" in w for w in doc["warnings"])


def test_a_single_sample_spike_is_warned_about_or_does_not_move_the_1x(tmp_path: Path) -> None:
    t, acc = accel()
    acc[1500, 0] += 50 * G
    doc = run_json(
        "orbits",
        str(write_csv(tmp_path / "p.csv", t, acc)),
        "--channels",
        str(write_map(tmp_path / "m.toml")),
    )
    ok = doc["planes"]["bottom"]["semi_major_mm"] == pytest.approx(1.0, rel=0.01)
    assert ok or doc["warnings"], doc["planes"]["bottom"]["semi_major_mm"]


def test_a_gap_of_empty_cells_is_imported_with_a_warning_and_refused_by_orbits(tmp_path: Path) -> None:
    csv, cmap = export(tmp_path)
    lines = csv.read_text().splitlines()
    for i in range(1001, 1011):
        cells = lines[i].split(",")
        cells[2] = ""
        lines[i] = ",".join(cells)
    csv.write_text("\n".join(lines) + "\n")
    doc = run_json("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "n.h5"))
    assert any("10 of 3000" in w for w in doc["warnings"])
    for target in (str(tmp_path / "n.h5"), str(csv)):
        for command in ("orbits", "track"):
            extra = ("--channels", str(cmap)) if target.endswith(".csv") else ()
            one_line_error(run(command, target, *extra), "bottom-y")


@pytest.mark.parametrize("extra", ["range = 1.2\n", ""])
def test_a_clipped_channel_is_warned_about_with_or_without_its_range(tmp_path: Path, extra: str) -> None:
    t, acc = accel()
    csv = write_csv(tmp_path / "c.csv", t, np.clip(acc, -1.2 * G, 1.2 * G) / G, units=("g",) * 4)
    doc = run_json("orbits", str(csv), "--channels", str(write_map(tmp_path / "c.toml", extra=extra)))
    clipped = [w for w in doc["warnings"] if "clipped" in w]
    assert len(clipped) == 1
    assert "top-x" in clipped[0]
    assert "bottom" not in clipped[0]


def test_a_half_second_record_keeps_the_1x_and_says_what_it_loses(tmp_path: Path) -> None:
    csv, cmap = export(tmp_path, dur=0.5)
    doc = run_json("orbits", str(csv), "--channels", str(cmap))
    assert_truth(doc, rel=0.002)
    text = " ".join(doc["warnings"])
    assert "too short for the high-pass" in text
    assert "fewer than 20" in text
    one_line_error(run("track", str(csv), "--channels", str(cmap)), "short")


# --- tachometer ------------------------------------------------------------------------------------------


def pulses(
    t: np.ndarray, f: float, *, marks: int = 1, invert: bool = False, noise: float = 0.0
) -> np.ndarray:
    x = np.where((f * t * marks) % 1.0 < 0.1, 5.0, 0.0)
    if invert:
        x = 5.0 - x
    return x + noise * np.random.default_rng(1).standard_normal(len(t))


def tacho_export(tmp_path: Path, table: str = "", **kw: Any) -> tuple[Path, Path]:
    t, acc = accel()
    names = (*COLS, "ai4")
    csv = write_csv(
        tmp_path / "t.csv", t, np.column_stack([acc, pulses(t, 13.0, **kw)]), names, ("m/s^2",) * 4 + ("V",)
    )
    cmap = write_map(tmp_path / "t.toml", more=f'\n[channels."ai4"]\nsensor = "tachometer"\n{table}')
    return csv, cmap


@pytest.mark.parametrize("kw", [{}, {"invert": True}, {"noise": 0.5}], ids=["clean", "active-low", "noisy"])
def test_a_tachometer_gives_the_speed_and_the_true_1x_on_a_steady_record(tmp_path: Path, kw: dict) -> None:
    csv, cmap = tacho_export(tmp_path, **kw)
    doc = run_json("track", str(csv), "--channels", str(cmap))
    assert doc["settings"]["phase_reference"].startswith("keyphasor")
    assert np.allclose(doc["speed_hz"], 13.0, rtol=0.01)
    assert np.allclose(doc["planes"]["top"]["semi_major_mm"], 1.8, rtol=0.01)
    assert set(doc["planes"]["top"]["precession"]) == {"forward"}
    orbits = run_json("orbits", str(csv), "--channels", str(cmap))  # the tachometer is no vibration channel
    assert_truth(orbits, rel=0.002)


def test_two_marks_declared_give_the_shaft_speed_undeclared_are_warned(tmp_path: Path) -> None:
    csv, cmap = tacho_export(tmp_path, "pulses_per_rev = 2\n", marks=2)
    doc = run_json("track", str(csv), "--channels", str(cmap))
    assert np.allclose(doc["speed_hz"], 13.0, rtol=0.01)
    assert not any("pulses a revolution" in w for w in doc["warnings"])
    csv, cmap = tacho_export(tmp_path, "", marks=2)
    doc = run_json("track", str(csv), "--channels", str(cmap))
    assert any("pulses_per_rev = 2" in w for w in doc["warnings"])


def test_a_tachometer_with_heavy_noise_is_refused_in_one_line(tmp_path: Path) -> None:
    csv, cmap = tacho_export(tmp_path, noise=1.5)
    one_line_error(run("track", str(csv), "--channels", str(cmap)), "t.csv", "tachometer", "--no-tachometer")


def test_the_tachometer_speed_error_is_within_its_stated_standard_error(tmp_path: Path) -> None:
    csv, cmap = tacho_export(tmp_path)
    doc = run_json("track", str(csv), "--channels", str(cmap))
    error = np.abs(np.array(doc["speed_hz"]) - 13.0)
    assert np.all(error <= 5 * np.array(doc["speed_stderr_hz"]) + 1e-4), error.max()


def test_step_tachometer_pulses_on_a_steady_record_track_within_a_quarter_percent(tmp_path: Path) -> None:
    csv, cmap = tacho_export(tmp_path)
    doc = run_json("track", str(csv), "--channels", str(cmap))
    assert np.allclose(doc["speed_hz"], 13.0, rtol=0.0025)


# --- track, compare, info, round trips -------------------------------------------------------------------


def test_track_of_a_steady_import_agrees_with_orbits(tmp_path: Path) -> None:
    csv, cmap = export(tmp_path)
    track = run_json("track", str(csv), "--channels", str(cmap))
    orbits = run_json("orbits", str(csv), "--channels", str(cmap))
    assert np.allclose(track["speed_hz"], orbits["speed_hz"], rtol=1e-4)
    for plane in ("bottom", "top"):
        assert np.allclose(
            track["planes"][plane]["semi_major_mm"], orbits["planes"][plane]["semi_major_mm"], rtol=5e-4
        )
    assert set(track["whirl_mode"]) == {"inverse-cone"}


def test_compare_of_two_imports_of_different_rates_units_and_maps(tmp_path: Path) -> None:
    t, acc = accel()
    base = write_csv(tmp_path / "b.csv", t, acc * 0.1 / G, units=("V",) * 4)
    bmap = write_map(tmp_path / "b.toml", extra='sensitivity = "100 mV/g"\n')
    half = {k: (a / 2, b / 2) for k, (a, b) in ORBIT.items()}
    t2, acc2 = accel(fs=2048.0, orbit=half)
    names = ("X", "Y", "Z", "W")
    cand = write_csv(tmp_path / "c.csv", t2, acc2 / G, names=names, units=("g",) * 4)
    cmap = write_map(tmp_path / "c.toml", names=names)
    for csv, m, out in ((base, bmap, "b.h5"), (cand, cmap, "c.h5")):
        assert run("import", str(csv), "--channels", str(m), "-o", str(tmp_path / out)).exit_code == 0
    result = run("compare", str(tmp_path / "b.h5"), str(tmp_path / "c.h5"), "--json")
    assert result.exit_code == 0, result.stderr
    doc = _no_nan(result.stdout)
    for plane in ("bottom", "top"):
        assert doc["planes"][plane]["reduction_pct"] == pytest.approx(50.0, abs=0.2)
    assert "sample rates differ" in result.stderr


def test_info_of_an_import_states_sensors_sensitivities_signs_and_geometry(tmp_path: Path) -> None:
    t, acc = accel()
    csv = write_csv(tmp_path / "i.csv", t, acc * 0.1 / G, units=("V",) * 4)
    more = '\n[channels."ai3"]\nsensor = "top-y"\nsensitivity = "100 mV/g"\nsign = -1\n'
    cmap = write_map(tmp_path / "i.toml", names=COLS[:3], extra='sensitivity = "100 mV/g"\n', more=more)
    assert run("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "i.h5")).exit_code == 0
    doc = run_json("info", str(tmp_path / "i.h5"))
    assert [c["name"] for c in doc["channels"]] == list(SENSORS)
    assert [c["sign"] for c in doc["channels"]] == [1, 1, 1, -1]
    assert doc["channels"][3]["axis"] == [0.0, -1.0, 0.0]
    assert doc["channels"][0]["sensitivity_v_per_m_s2"] == pytest.approx(0.1 / G)
    assert doc["geometry"] == {"bottom_z_m": 0.0, "top_z_m": 0.46}
    assert doc["spin_hz"] is None


@pytest.mark.parametrize("command", ["orbits", "track", "info", "compare"])
def test_json_of_a_one_plane_short_import_is_strict_json(tmp_path: Path, command: str) -> None:
    csv, _ = export(tmp_path, dur=2.5)
    cmap = write_map(tmp_path / "b.toml", names=COLS[:2], geometry=None)
    run_json("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "j.h5"))
    args = [str(tmp_path / "j.h5")]
    if command == "compare":
        csv2, _ = export(tmp_path, name="other", dur=2.5)
        run_json("import", str(csv2), "--channels", str(cmap), "-o", str(tmp_path / "k.h5"))
        args.append(str(tmp_path / "k.h5"))
    doc = run_json(command, *args)
    if command != "info":
        assert "top" not in doc["planes"]


def test_info_of_an_export_takes_the_channel_map(tmp_path: Path) -> None:
    csv, cmap = export(tmp_path)
    doc = run_json("info", str(csv), "--channels", str(cmap))
    assert [c["name"] for c in doc["channels"]] == list(SENSORS)


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("sim") / "rec.h5"
    assert run("record", "--case", "mistuned", "-o", str(path)).exit_code == 0
    return path


@pytest.mark.parametrize("fmt", ["lvm", "tdms"])
def test_a_record_exported_and_imported_back_gives_the_same_orbits(
    simulated: Path, tmp_path: Path, fmt: str
) -> None:
    out = tmp_path / f"rec.{fmt}"
    assert run("export", str(simulated), "-o", str(out)).exit_code == 0
    assert run("import", str(out), "-o", str(tmp_path / "back.h5")).exit_code == 0
    a, b = run_json("orbits", str(simulated)), run_json("orbits", str(tmp_path / "back.h5"))
    for plane in ("bottom", "top"):
        assert b["planes"][plane]["semi_major_mm"] == pytest.approx(
            a["planes"][plane]["semi_major_mm"], rel=1e-6
        )
        assert b["planes"][plane]["phase_deg"] == pytest.approx(a["planes"][plane]["phase_deg"], abs=1e-4)


def test_a_csv_export_says_what_it_drops_that_moves_the_orbit(simulated: Path, tmp_path: Path) -> None:
    out = tmp_path / "rec.csv"
    doc = run_json("export", str(simulated), "-o", str(out))
    assert run("import", str(out), "-o", str(tmp_path / "back.h5")).exit_code == 0
    a, b = run_json("orbits", str(simulated)), run_json("orbits", str(tmp_path / "back.h5"))
    moved = abs(b["planes"]["top"]["phase_deg"] - a["planes"]["top"]["phase_deg"])
    assert moved > 0.1  # the loss is real: 0.24 deg of phase, 0.3 % of semi-axis
    assert doc["warnings"], "the export names nothing it left out"


def test_a_2048_hz_time_column_printed_to_nine_digits_gives_2048_hz(tmp_path: Path) -> None:
    t, acc = accel(fs=2048.0)
    csv = tmp_path / "r.csv"
    np.savetxt(
        csv, np.column_stack([t, acc]), delimiter=",", header="Time (s),a,b,c,d", comments="", fmt="%.9g"
    )
    doc = run_json("import", str(csv), "-o", str(tmp_path / "r.h5"))
    assert doc["sample_rate_hz"] == pytest.approx(2048.0, rel=1e-7)
    assert not any("not uniform" in w for w in doc["warnings"])


@pytest.mark.parametrize("fmt", ["lvm", "tdms"])
def test_an_import_in_volts_exported_and_read_back_keeps_its_orbit(tmp_path: Path, fmt: str) -> None:
    """docs/interop.md: an LVM or TDMS export carries "everything the orbits need" in its Notes."""
    t, acc = accel()
    acc[:, 3] *= -1  # top-y mounted backwards, said by the map
    csv = write_csv(tmp_path / "v.csv", t, acc * 0.1 / G, units=("V",) * 4)
    more = '\n[channels."ai3"]\nsensor = "top-y"\nsensitivity = "100 mV/g"\nsign = -1\n'
    cmap = write_map(tmp_path / "v.toml", names=COLS[:3], extra='sensitivity = "100 mV/g"\n', more=more)
    assert run("import", str(csv), "--channels", str(cmap), "-o", str(tmp_path / "v.h5")).exit_code == 0
    out = tmp_path / f"v.{fmt}"
    assert run("export", str(tmp_path / "v.h5"), "-o", str(out)).exit_code == 0
    before = run_json("orbits", str(tmp_path / "v.h5"))
    assert_truth(before, rel=0.002)
    after = run_json("orbits", str(out))  # today: "channel 'bottom-x' is in V but states no sensitivity"
    for plane, axes in semi_axes(before).items():
        assert semi_axes(after)[plane] == pytest.approx(axes, rel=1e-9)
