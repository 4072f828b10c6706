"""Order tracking (``bench.signal.track``) against known truth: synthetic chirps and a simulated slow ramp."""

from __future__ import annotations

import numpy as np
import pytest

from bench.errors import InputFormatError
from bench.records import ChannelInfo, Record
from bench.signal.track import track_record

FS = 1000.0
NAMES = ("bottom-x", "bottom-y", "top-x", "top-y")


def _envelope(t: np.ndarray, e0: complex, slope: float) -> tuple[np.ndarray, np.ndarray]:
    """A linear amplitude law ``E = e0 (1 + slope t)`` and its derivative [m], [m/s]."""
    return e0 * (1.0 + slope * t), e0 * slope * np.ones_like(t)


def chirp_record(
    f0: float = 5.0, rate: float = 0.5, duration: float = 20.0, noise: float = 1e-3, seed: int = 0
) -> tuple[Record, dict[str, tuple[complex, complex, float]]]:
    """Four channels of a linear chirp, forward and backward whirl with linear amplitude laws.

    The acceleration is the exact second derivative of ``Re(E(t) e^{j theta(t)})``; white noise [m/s^2 rms].
    """
    t = np.arange(round(duration * FS)) / FS
    theta = 2 * np.pi * (f0 * t + 0.5 * rate * t**2)
    w = 2 * np.pi * (f0 + rate * t)
    wd = 2 * np.pi * rate
    laws = {"bottom": (1.0e-3, 0.2e-3, 0.03), "top": (2.0e-3 * np.exp(0.5j), 0.6e-3 * np.exp(-1j), -0.02)}
    rng = np.random.default_rng(seed)
    cols = []
    for rf0, rb0, slope in laws.values():
        # z = x + j y = Rf e^{j theta} + conj(Rb) e^{-j theta}: a forward and a backward component
        z_dd = np.zeros(t.size, dtype=complex)
        for amp, sign in ((rf0, 1), (np.conj(rb0), -1)):
            e, ed = _envelope(t, amp, slope)
            z_dd += (2j * sign * w * ed + 1j * sign * wd * e - w**2 * e) * np.exp(1j * sign * theta)
        cols += [z_dd.real, z_dd.imag]
    data = np.column_stack(cols) + noise * rng.standard_normal((t.size, 4))
    record = Record(
        data=data,
        channels=tuple(ChannelInfo(name=n) for n in NAMES),
        sample_rate=FS,
        source="simulation",
        metadata={"created_by": "tests/signal/test_track.py"},
    )
    return record, laws


def test_chirp_speed_and_order_amplitudes_within_1_percent() -> None:
    record, laws = chirp_record()
    track = track_record(record)
    t = track.time
    truth_speed = 5.0 + 0.5 * t
    inner = (t > 2.0) & (t < 18.0)  # away from the ends
    assert inner.sum() > 100
    np.testing.assert_allclose(track.speed_hz[inner], truth_speed[inner], rtol=2e-4)
    for plane, (rf0, rb0, slope) in laws.items():
        p = track.planes[plane]
        fwd = abs(rf0) * (1 + slope * t)
        bwd = abs(rb0) * (1 + slope * t)
        np.testing.assert_allclose(np.abs(p.forward)[inner], fwd[inner], rtol=0.01)
        np.testing.assert_allclose(np.abs(p.backward)[inner], bwd[inner], rtol=0.01)
        np.testing.assert_allclose(p.semi_major[inner], (fwd + bwd)[inner], rtol=0.01)
        np.testing.assert_allclose(p.semi_minor[inner], (fwd - bwd)[inner], rtol=0.01)
        assert set(p.precession) == {"forward"}
    # the top's forward component leads the bottom-x reference by the law's phase (0.5 rad on a bottom
    # forward circle with its own backward part: reference = Cx of the bottom = Rf + conj(Rb))
    ref = 1.0e-3 + np.conj(0.2e-3)
    expected = np.degrees(np.angle(2.0e-3 * np.exp(0.5j) / ref))
    np.testing.assert_allclose(track.planes["top"].phase_deg[inner], expected, atol=0.5)


def test_vold_kalman_and_least_squares_agree_on_the_chirp() -> None:
    """The two order trackers on the same angle: both within 1 % of the amplitude law (and of each other)."""
    from bench.signal.track import vold_kalman

    record, laws = chirp_record()
    track = track_record(record)
    ok = np.isfinite(track.speed.angle)
    t = record.time[ok]
    x = vold_kalman(record.data[ok], track.speed.angle[ok], FS, 1.0)
    disp = x / -((2 * np.pi * track.speed.sample_speed_hz[ok])[:, None] ** 2)
    inner = (t > 2.0) & (t < 18.0)
    for i, (plane, (rf0, rb0, slope)) in enumerate(laws.items()):
        cx, cy = disp[:, 2 * i], disp[:, 2 * i + 1]
        major = np.abs(cx + 1j * cy) / 2 + np.abs(cx - 1j * cy) / 2
        truth = (abs(rf0) + abs(rb0)) * (1 + slope * t)
        np.testing.assert_allclose(major[inner], truth[inner], rtol=0.01)
        ls = np.interp(t, track.time, track.planes[plane].semi_major)
        np.testing.assert_allclose(major[inner], ls[inner], rtol=0.01)


def test_chirp_speed_stderr_is_honest() -> None:
    record, _ = chirp_record(noise=0.2)
    track = track_record(record)
    inner = (track.time > 2.0) & (track.time < 18.0)
    err = track.speed_hz[inner] - (5.0 + 0.5 * track.time[inner])
    se = track.speed.speed_stderr_hz[inner]
    ratio = np.sqrt(np.mean(err**2)) / np.sqrt(np.mean(se**2))
    assert 0.3 < ratio < 3.0  # windows overlap (correlated errors): a loose check of the scale


def test_json_contract_keys() -> None:
    record, _ = chirp_record(duration=6.0)
    doc = track_record(record).to_dict()
    assert {"time_s", "speed_hz", "planes", "peak"} <= set(doc)
    n = len(doc["time_s"])
    for plane in ("bottom", "top"):
        entry = doc["planes"][plane]
        for key in ("semi_major_mm", "semi_minor_mm", "phase_deg", "precession"):
            assert len(entry[key]) == n
        assert set(doc["peak"][plane]) == {"semi_major_mm", "speed_hz", "time_s"}


@pytest.mark.parametrize(
    ("duration", "match"),
    [(1.5, "too short to track"), (2.5, "too short to track|no clear 1X")],
)
def test_too_short_records_are_refused(duration: float, match: str) -> None:
    record, _ = chirp_record(f0=1.2, rate=0.0, duration=duration)
    with pytest.raises(InputFormatError, match=match):
        track_record(record)


def test_nan_is_refused() -> None:
    record, _ = chirp_record(duration=4.0)
    data = record.data.copy()
    data[100, 2] = np.nan
    bad = Record(data=data, channels=record.channels, sample_rate=FS, source="simulation")
    with pytest.raises(InputFormatError, match="top-x has 1 empty or non-finite"):
        track_record(bad)


def test_noise_only_is_refused() -> None:
    rng = np.random.default_rng(1)
    record = Record(
        data=1e-3 * rng.standard_normal((5000, 4)),
        channels=tuple(ChannelInfo(name=n) for n in NAMES),
        sample_rate=FS,
        source="simulation",
    )
    with pytest.raises(InputFormatError, match="no clear 1X"):
        track_record(record)


@pytest.fixture(scope="module")
def slow_ramp() -> tuple[Record, object]:
    """The tuned case at 500 g through the virtual bench: 0 -> 3 Hz in 3 s, then 0.1 Hz/s to 20 Hz (173 s,
    about 20 s to simulate)."""
    from bench.cases import load_case, with_unbalance
    from bench.daq.config import DaqConfig
    from bench.model.profile import parse_profile
    from bench.runup import simulate_runup

    params = with_unbalance(load_case("tuned"), 0.5)
    profile = parse_profile("ramp:0Hz:3Hz:3s,ramp:3Hz:20Hz:170s")
    return simulate_runup(params, profile, config=DaqConfig(oversample=10), seed=3), params


def true_semi_major(record: Record, times: np.ndarray, revolutions: int = 8) -> dict[str, np.ndarray]:
    """The 1X semi-major of the model's plane displacements (the record's truth) at ``times`` [m]: a
    least-squares fit on the displacements themselves with the true angle, windows as ``bench track``'s."""
    from bench.signal.revfit import fit_windows

    truth = record.truth
    assert truth is not None
    angle = truth.series["angle_rad"]

    def basis(lo: int, hi: int) -> np.ndarray:
        c, s = np.cos(angle[lo:hi]), np.sin(angle[lo:hi])
        return np.stack([np.ones_like(c), c, -s, c * c - s * s, -2 * s * c], axis=1)

    d = truth.plane_displacement
    y = np.column_stack([d[:, 0, 0], d[:, 0, 1], d[:, 1, 0], d[:, 1, 1]])
    fits = fit_windows(record.time, angle, basis, 5, 3, y, revolutions=revolutions)
    out = {}
    for i, plane in enumerate(("bottom", "top")):
        cx = fits.coef[:, 1, 2 * i] + 1j * fits.coef[:, 2, 2 * i]
        cy = fits.coef[:, 1, 2 * i + 1] + 1j * fits.coef[:, 2, 2 * i + 1]
        major = np.abs(cx + 1j * cy) / 2 + np.abs(cx - 1j * cy) / 2
        out[plane] = np.interp(times, fits.time, major)
    return out


def steady_semi_major(params: object, speeds: np.ndarray) -> dict[str, np.ndarray]:
    """The 1X semi-major of the model's nonlinear periodic steady state (harmonic balance) at ``speeds``
    [m], from a 0.05 Hz grid (linear interpolation: the curve is smooth on that scale)."""
    from bench.model.linear import output_rows
    from bench.model.steady import periodic_steady_state

    grid = np.arange(np.floor(speeds.min() * 20) / 20, speeds.max() + 0.1, 0.05)
    out: dict[str, list[float]] = {"A": [], "B": []}
    for f in grid:
        case = params.with_overrides(spin_hz=float(f))  # type: ignore[attr-defined]
        c1 = periodic_steady_state(case).coefficients[1]
        rx, ry = output_rows(case), output_rows(case, "y")
        for point in out:
            cx, cy = c1 @ rx[point], c1 @ ry[point]
            out[point].append(abs(cx + 1j * cy) / 2 + abs(cx - 1j * cy) / 2)
    return {point: np.interp(speeds, grid, values) for point, values in out.items()}


def test_slow_ramp_matches_the_steady_state_response(slow_ramp: tuple[Record, object]) -> None:
    """3-20 Hz at 0.1 Hz/s: the tracked 1X against the model's steady state and against the truth's 1X."""
    from bench.model.response import unbalance_response

    record, params = slow_ramp
    track = track_record(record)
    truth = record.truth
    assert truth is not None
    true_speed = np.interp(track.time, record.time, truth.series["speed_hz"])
    after = track.time > 1.0
    np.testing.assert_allclose(track.speed_hz[after], true_speed[after], rtol=2e-3)  # speed within 0.2 %
    f = track.speed_hz
    assert f.max() > 19.8
    whole = (f > 3.3) & (f < 19.8)  # away from the kink at 3 Hz and the record's last windows
    steady = steady_semi_major(params, f[whole])
    linear = unbalance_response(params, f[whole])  # type: ignore[arg-type]
    scale = params.m_D * params.e_D  # type: ignore[attr-defined]
    actual = true_semi_major(record, track.time)
    for plane, point in (("bottom", "A"), ("top", "B")):
        tracked = track.planes[plane].semi_major[whole]
        # the check: the model's (nonlinear) steady state over 3-20 Hz, within 2 %, except in the
        # anti-resonance notches (top 0.28 mm near 15 Hz, bottom 0.34 mm near 17 Hz), where 2 % is a few
        # micrometres: there within 15 um (measured 9 um, 3.3 %: the motion itself lags the notch by 2 %)
        notch = steady[point] < 0.5e-3
        np.testing.assert_allclose(tracked[~notch], steady[point][~notch], rtol=0.02)
        np.testing.assert_allclose(tracked[notch], steady[point][notch], atol=15e-6)
        np.testing.assert_allclose(tracked, actual[plane][whole], rtol=0.02)
        # the linear response is not that steady state near the 20.7 Hz mode: the nonlinear model softens
        # by 3.0-3.4 % at 19.8 Hz, so against it the same track misses 2 % there
        lin = scale * linear.amplitude(point)
        late = f[whole] > 19.5
        assert np.max(np.abs(steady[point][late] / lin[late] - 1)) > 0.02
    assert {track.whirl_mode[i] for i in np.flatnonzero((f > 3.3) & (f < 8.0))} == {"inverse-cone"}


def test_a_constant_speed_record_agrees_with_bench_orbits() -> None:
    """A steady 3 s record of the paper's machine: the tracked 1X equals the orbit pipeline's."""
    from bench.cases import load_case, with_unbalance
    from bench.signal.pipeline import record_orbits
    from bench.simulate import simulate_record

    record = simulate_record(with_unbalance(load_case("mistuned"), 0.25), seed=1)
    track = track_record(record)
    orbits = record_orbits(record)
    np.testing.assert_allclose(track.speed_hz, orbits.speed_hz, rtol=1e-5)
    for plane, orbit in orbits.planes.items():
        np.testing.assert_allclose(track.planes[plane].semi_major, orbit.semi_major, rtol=2e-4)
        np.testing.assert_allclose(track.planes[plane].phase_deg, orbit.phase_deg, atol=0.05)
    assert set(track.whirl_mode) == {orbits.whirl_mode}


@pytest.mark.parametrize("revolutions", [float("nan"), float("inf"), 1.5, 0])
def test_revolutions_that_are_not_a_count_are_one_line(revolutions: float) -> None:
    """NaN raised numpy's "cannot convert float NaN to integer" (a ValueError, not a ParameterError)."""
    from bench.errors import ParameterError

    record, _ = chirp_record(duration=4.0)
    with pytest.raises(ParameterError, match="revolutions must be an integer"):
        track_record(record, revolutions=revolutions)
