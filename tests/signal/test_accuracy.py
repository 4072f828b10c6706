"""Accuracy of the orbit pipeline against known truth (issue 4): the numbers ``docs/orbits.md`` states.

Synthetic records (``synthetic.py``) hold known elliptical orbits at off-grid speeds (12.9 and 13.1 Hz: not
a whole number of revolutions in 3 s) with 2X content, DC offset, drift, a decaying 1.4 Hz mode, white
noise at 20 micro-g/sqrt(Hz), the gravity component of the tank's tilt and multiplexer delays. The truth
is the ellipse the record was built from, not anything the pipeline computes.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
from synthetic import CASES, FS, Ellipse1X, Synthetic, make_synthetic

from bench.signal.orbits import ellipse
from bench.signal.pipeline import record_orbits
from bench.signal.synchronous import fit_harmonics

SEEDS = (0, 1)


@pytest.fixture(scope="module", params=[(name, seed) for name in CASES for seed in SEEDS], ids=str)
def case(request: pytest.FixtureRequest) -> tuple[Synthetic, str]:
    name, seed = request.param
    speed, bottom, top, mode = CASES[name]
    return make_synthetic(speed, bottom, top, seed=seed), mode


def _truth(s: Synthetic, plane: str) -> Ellipse1X:
    return s.bottom if plane == "bottom" else s.top


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def test_speed_within_5_mhz(case: tuple[Synthetic, str]) -> None:
    s, _ = case
    orbits = record_orbits(s.record)
    assert abs(orbits.speed_hz - s.speed) < 5e-3
    # and the interpolated FFT peak alone is already close (the sine fit only refines it)
    assert abs(orbits.settings["speed"]["fft_peak_hz"] - s.speed) < 0.05


def test_semi_axes_within_1_percent(case: tuple[Synthetic, str]) -> None:
    s, _ = case
    orbits = record_orbits(s.record)
    for plane in ("bottom", "top"):
        truth, got = _truth(s, plane), orbits.planes[plane]
        assert got.semi_major == pytest.approx(truth.a, rel=0.01)
        assert got.semi_minor == pytest.approx(truth.b, rel=0.01)
        assert abs(_wrap(got.ellipse.angle_deg - truth.angle_deg)) < 1.0


def test_phase_within_1_degree(case: tuple[Synthetic, str]) -> None:
    s, _ = case
    orbits = record_orbits(s.record)
    assert orbits.planes["bottom"].phase_deg == pytest.approx(s.phase_deg("bottom"), abs=1.0)
    assert orbits.planes["top"].phase_deg == pytest.approx(s.phase_deg("top"), abs=1.0)
    assert abs(_wrap(orbits.phase_difference_deg - (s.phase_deg("top") - s.phase_deg("bottom")))) < 1.0


def test_precession_and_whirl_mode(case: tuple[Synthetic, str]) -> None:
    s, mode = case
    orbits = record_orbits(s.record)
    for plane in ("bottom", "top"):
        want = "forward" if _truth(s, plane).forward else "reverse"
        assert orbits.planes[plane].ellipse.precession == want
    assert orbits.whirl_mode == mode


def test_time_domain_route_within_3_percent(case: tuple[Synthetic, str]) -> None:
    s, mode = case
    orbits = record_orbits(s.record, method="time")
    assert orbits.settings["method"] == "time"
    for plane in ("bottom", "top"):
        truth, got = _truth(s, plane), orbits.planes[plane]
        assert got.semi_major == pytest.approx(truth.a, rel=0.03)
        assert got.semi_minor == pytest.approx(truth.b, rel=0.03)
    assert orbits.whirl_mode == mode


def test_smax_of_the_direct_orbit(case: tuple[Synthetic, str]) -> None:
    """Smax(pk) on the kept window against the passband truth (1X + 2X), within 2 %."""
    s, _ = case
    orbits = record_orbits(s.record)
    window = slice(*orbits.settings["kept_window_samples"])
    for i, plane in enumerate(("bottom", "top")):
        xy = s.passband[window, i]
        want = np.sqrt(np.max(np.sum((xy - xy.mean(axis=0)) ** 2, axis=1)))
        assert orbits.planes[plane].smax == pytest.approx(want, rel=0.02)


def test_the_naive_route_is_wrong() -> None:
    """Cumulative trapezoids without detrend, taper, pads or high-pass: the reason the pipeline exists.

    On the same record the naive displacement drifts by tens of millimetres (p-p over 50x the orbit) and
    even its least-squares 1X, fitted with a quadratic trend at the true speed over the same window, is off
    by more than 5 % (7.6 %), while the pipeline is within 1 %.
    """
    speed, bottom, top, _ = CASES["inverse-cone 12.9 Hz"]
    s = make_synthetic(speed, bottom, top, seed=0)
    acc = s.record.data
    vel = scipy.integrate.cumulative_trapezoid(acc, dx=1 / FS, axis=0, initial=0)
    naive = scipy.integrate.cumulative_trapezoid(vel, dx=1 / FS, axis=0, initial=0)
    orbits = record_orbits(s.record)
    window = slice(*orbits.settings["kept_window_samples"])
    c = fit_harmonics(naive[window], FS, speed, start_time=window.start / FS)
    naive_major = ellipse(complex(c[0, 0]), complex(c[0, 1])).semi_major
    assert abs(naive_major / bottom.a - 1) > 0.05
    assert np.ptp(naive[window, 0]) > 50 * 2 * bottom.a
    assert orbits.planes["bottom"].semi_major == pytest.approx(bottom.a, rel=0.01)


def test_a_wrong_speed_costs_amplitude() -> None:
    """Why the speed must be estimated: 0.1 Hz off, the least-squares 1X over the kept 2.2 s loses 8 %."""
    speed, bottom, top, _ = CASES["upside-cone 13.1 Hz"]
    s = make_synthetic(speed, bottom, top, seed=0)
    off = record_orbits(s.record, speed=speed + 0.1)
    assert off.planes["bottom"].semi_major < 0.95 * bottom.a
    given = record_orbits(s.record, speed=speed)
    assert given.settings["speed"]["method"] == "given"
    assert given.planes["bottom"].semi_major == pytest.approx(bottom.a, rel=0.01)


def test_corrections_matter() -> None:
    """Without the gravity-tilt correction the error is the predicted g / (omega^2 L) effect (0.1-1 %),
    without the delay correction the channels' phases are off by 2 pi f delay."""
    speed, bottom, top, _ = CASES["bi-conical 13.1 Hz, reverse top"]
    s = make_synthetic(speed, bottom, top, seed=0, noise=0.0)
    good = record_orbits(s.record)
    no_tilt = record_orbits(s.record, correct_tilt=False)
    assert good.settings["gravity_tilt_correction"] is True
    assert good.planes["top"].semi_major == pytest.approx(top.a, rel=1e-3)
    assert abs(no_tilt.planes["top"].semi_major / top.a - 1) > 3e-3
    no_delay = record_orbits(s.record, correct_response=False)
    lag = np.degrees(2 * np.pi * speed * s.record.channels[2].delay)  # sampled late: reads ahead
    got = np.degrees(np.angle(no_delay.planes["top"].cx[0] / good.planes["top"].cx[0]))
    assert got == pytest.approx(lag, abs=0.01)
