"""Run-up records: truth series, round trip, summary (the 105 mm rods yield during the ramp), CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose

from bench.cases import load_case, with_unbalance
from bench.cli import cli
from bench.daq.config import DaqConfig
from bench.model.profile import parse_profile
from bench.records import read_record, write_record
from bench.runup import record_summary, simulate_runup


@pytest.fixture(scope="module")
def record_105() -> object:
    p = with_unbalance(load_case("tuned-105mm"), 0.5)
    return simulate_runup(p, parse_profile("ramp:0Hz:13Hz:10s,hold:2s"), config=DaqConfig(oversample=10))


def test_truth_series_and_round_trip(record_105: object, tmp_path: Path) -> None:
    rec = record_105
    assert rec.spin_hz is None  # type: ignore[attr-defined]
    tr = rec.truth  # type: ignore[attr-defined]
    assert_allclose(tr.series["speed_hz"][[0, 5000, 10000, -1]], [0.0, 6.5, 13.0, 13.0])
    assert_allclose(tr.series["angle_rad"][10000] / (2 * np.pi), 65.0)
    back = read_record(write_record(rec, tmp_path / "r.h5"))  # type: ignore[arg-type]
    assert back.truth is not None
    assert_allclose(back.truth.series["rod_stress_pa"], tr.series["rod_stress_pa"])
    assert back.metadata["profile"]["text"] == "ramp:0Hz:13Hz:10s,hold:2s"


def test_105mm_yields_during_the_ramp(record_105: object) -> None:
    s = record_summary(record_105)  # type: ignore[arg-type]
    assert s.first_yield_time is not None
    assert 8.0 < s.first_yield_time < 10.0  # before the spin speed is reached
    assert s.peak_stress > s.yield_strength
    # the passage through the suspension resonance (~1.4 Hz at rest, higher while spinning)
    assert 1.0 < s.peak["top"]["speed_hz"] < 4.0
    assert s.clearance_margin == pytest.approx(0.025 - max(v["radius"] for v in s.peak.values()))


def _steady_stress(params: object, spin_hz: float) -> float:
    """Peak rod stress of the periodic steady state at ``spin_hz`` (harmonic balance, Eq. 26')."""
    from bench.model.absorber import rod_bending_stress
    from bench.model.steady import periodic_steady_state

    p = params.with_overrides(spin_hz=spin_hz)  # type: ignore[attr-defined]
    ss = periodic_steady_state(p)
    m = ss.evaluate(np.linspace(0, ss.period, 64, endpoint=False))
    deflection = float(np.max(np.hypot(m.q[:, 4], m.q[:, 5])))
    return float(rod_bending_stress(p.E_rod, p.rod_diameter, p.rod_length, deflection, p.k_clamp))


def test_105mm_first_yield_agrees_with_the_steady_states(record_105: object) -> None:
    """The ramp (1.3 Hz/s) first yields where the steady state reaches yield; the hold ends at its stress.

    Independent route: the nonlinear periodic steady states (harmonic balance) at fixed spins. Between
    12.2 and 12.4 Hz their stress crosses the 1.5 GPa yield; the run-up's first yield must be within
    0.1 Hz of that crossing, and the stress at the end of the 2 s hold at 13 Hz within 2 % of the
    steady 13 Hz stress (the absorber's transient dies out in about a second).
    """
    p = with_unbalance(load_case("tuned-105mm"), 0.5)
    s = record_summary(record_105)  # type: ignore[arg-type]
    lo, hi = _steady_stress(p, 12.2), _steady_stress(p, 12.4)
    assert lo < s.yield_strength < hi
    crossing = 12.2 + 0.2 * (s.yield_strength - lo) / (hi - lo)
    assert s.first_yield_speed_hz is not None
    assert abs(s.first_yield_speed_hz - crossing) < 0.1
    stress = np.asarray(record_105.truth.series["rod_stress_pa"])  # type: ignore[attr-defined]
    end = stress[-1000:].max()  # the last second of the hold: about 13 revolutions
    assert end == pytest.approx(_steady_stress(p, 13.0), rel=0.02)


def test_cli_profile(tmp_path: Path) -> None:
    out = tmp_path / "r.h5"
    args = ["record", "--case", "tuned", "--profile", "ramp:0Hz:5Hz:2s", "-o", str(out), "--json"]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["runup"]["gap_m"] == 0.025
    assert doc["runup"]["first_yield_time_s"] is None
    res = CliRunner().invoke(cli, ["orbits", str(out)])
    assert res.exit_code == 2
    assert "speed changes" in res.output
    assert "bench track" in res.output


@pytest.mark.parametrize(
    ("profile", "match"),
    [("ramp:0Hz:35Hz:10s", "validity"), ("ramp:0Hz:13Hz:5s,hold:0.2s", "too short"), ("ramp:0:nan:1s", "")],
)
def test_cli_bad_profile(tmp_path: Path, profile: str, match: str) -> None:
    res = CliRunner().invoke(
        cli, ["record", "--case", "tuned", "--profile", profile, "-o", str(tmp_path / "x.h5")]
    )
    assert res.exit_code == 2
    assert match in res.output
    assert res.output.count("\n") == 1


def test_cli_says_when_the_105mm_rods_yield(tmp_path: Path) -> None:
    args = [
        "record",
        "--case",
        "tuned-105mm",
        "--unbalance",
        "500g",
        "--profile",
        "ramp:0Hz:13Hz:10s,hold:2s",
    ]
    res = CliRunner().invoke(cli, [*args, "-o", str(tmp_path / "r.h5")])
    assert res.exit_code == 0, res.output
    line = next(x for x in res.output.splitlines() if "yield first" in x)
    time_s = float(line.split(" at ")[1].split(" s")[0])
    assert 8.0 < time_s < 10.0  # during the ramp
    assert "peak rod stress" in res.output


def test_a_program_that_starts_spinning_is_warned_about() -> None:
    """A coast-down from 13 Hz starts the machine at rest with the unbalance at full speed: the summary's
    peak orbit (25 mm, clearance -0.1 mm on the mistuned case) is that start, not the passage. Warned."""
    from bench.cases import load_case, with_unbalance
    from bench.model.profile import parse_profile
    from bench.runup import simulate_runup

    params = with_unbalance(load_case("mistuned"), 0.25)
    rec = simulate_runup(params, parse_profile("ramp:13Hz:0Hz:3s"))
    assert any("starts at 13 Hz but the machine starts at rest" in w for w in rec.warnings)
    assert not any(
        "starts at rest" in w for w in simulate_runup(params, parse_profile("ramp:0:13:2s")).warnings
    )
