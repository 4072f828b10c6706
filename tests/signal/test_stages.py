"""The pipeline's stages one by one: each against an independent route or a closed form."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose
from synthetic import CASES, make_synthetic

from bench.analog import AnalogChain
from bench.errors import InputFormatError, ParameterError
from bench.records import ChannelInfo, Record, legacy_fields
from bench.signal import calibrate, integrate, speed
from bench.signal.orbits import (
    WhirlThresholds,
    ellipse,
    node_height,
    smax_pk,
    whirl_mode,
)
from bench.signal.pipeline import record_orbits
from bench.signal.synchronous import fit_harmonics
from bench.units import G_N

FS = 1000.0


# ---------------------------------------------------------------------------------------- integrate


def test_detrend_removes_the_least_squares_line() -> None:
    rng = np.random.default_rng(1)
    x = rng.standard_normal((500, 3)) + np.arange(500)[:, None] * [0.1, -2.0, 0.0] + 5.0
    assert_allclose(integrate.detrend_linear(x), scipy.signal.detrend(x, axis=0, type="linear"), atol=1e-9)


@pytest.mark.parametrize(("n", "fraction"), [(3000, 0.1), (1001, 0.05), (64, 0.5)])
def test_detrend_taper_pad_matches_scipy(n: int, fraction: float) -> None:
    x = np.random.default_rng(2).standard_normal(n) + 0.01 * np.arange(n)
    buf = np.empty(n + 20)
    s = np.arange(n) - (n - 1) / 2
    integrate._prepare_into(buf, x, 10, integrate._taper_lobe(n, fraction), s)
    want = scipy.signal.detrend(x) * scipy.signal.windows.tukey(n, fraction)
    assert_allclose(buf[10 : 10 + n], want, atol=1e-12)
    assert_allclose(integrate.tukey_window(n, fraction), scipy.signal.windows.tukey(n, fraction))
    assert not buf[:10].any()
    assert not buf[10 + n :].any()


def test_pads_are_at_least_1_5_n_over_fc() -> None:
    pad = integrate.pad_samples(2.6, FS, 4)
    assert 2 * pad >= 1.5 * 4 / 2.6 * FS


def test_highpass_and_trapezoid_gains() -> None:
    assert integrate.highpass_magnitude(2.6, 2.6)[()] == pytest.approx(2**-0.5)
    assert integrate.highpass_magnitude(0.0, 2.6)[()] == 0.0
    assert integrate.trapezoid_gain(13.0, FS)[()] == pytest.approx(0.99944, abs=1e-5)
    # the digital stage of the time route against its own formula
    h = integrate.digital_highpass_magnitude([1.0, 13.0, 100.0], 2.6, FS, 4)
    assert_allclose(h, 1 / (1 + (2.6 / np.array([1.0, 13.0, 100.0])) ** 4), rtol=2e-3)


def test_kept_window_drops_the_edges() -> None:
    w = integrate.kept_window(3000, FS, 2.6)
    assert w.start == 3000 - w.stop >= 150  # beyond the 5 % taper
    assert integrate.kept_window(1000, FS, 0.5) == slice(250, 750)  # never more than a quarter


@pytest.mark.parametrize("method", ["frequency", "time"])
def test_double_integral_of_a_known_sinusoid(method: str) -> None:
    t = np.arange(3000) / FS
    w = 2 * np.pi * 12.9
    acc = -(w**2) * np.cos(w * t + 0.3)[:, None] * [1.0, 2.0]
    fn = integrate.integrate_frequency if method == "frequency" else integrate.integrate_time
    d = fn(acc, FS, highpass=2.6)
    keep = integrate.kept_window(3000, FS, 2.6)
    gain = integrate.processing_gain(12.9, method=method, highpass=2.6, sample_rate=FS)
    c = fit_harmonics(d[keep], FS, 12.9, start_time=keep.start / FS, harmonics=1)[0] / gain
    assert_allclose(c, np.exp(0.3j) * np.array([1.0, 2.0]), rtol=1e-3)


def test_unknown_method_is_refused() -> None:
    with pytest.raises(ParameterError, match="frequency, time"):
        integrate.check_method("spline")


# -------------------------------------------------------------------------------------------- speed


@pytest.mark.parametrize("f0", [12.87, 12.9, 13.1, 25.3])
def test_speed_of_a_noisy_sine(f0: float) -> None:
    rng = np.random.default_rng(3)
    t = np.arange(3000) / FS
    acc = np.stack([np.cos(2 * np.pi * f0 * t + 1), 0.4 * np.sin(2 * np.pi * f0 * t)], axis=1)
    acc += 0.1 * rng.standard_normal(acc.shape)
    est = speed.estimate_speed(acc, FS)
    assert est.speed_hz == pytest.approx(f0, abs=2e-3)
    assert est.method == "sine-fit"


def test_speed_band_errors() -> None:
    acc = np.zeros((3000, 1))
    with pytest.raises(ParameterError, match="low < high"):
        speed.estimate_speed(acc, FS, band=(5.0, 2.0))
    with pytest.raises(ParameterError, match="too few FFT bins"):
        speed.fft_peak(acc, FS, band=(10.0, 10.01))


# ---------------------------------------------------------------------------------------- calibrate


def _channel(name: str, **kw: object) -> ChannelInfo:
    return ChannelInfo(name=name, **kw)  # type: ignore[arg-type]


def test_units_sensitivity_and_axis_sign() -> None:
    chans = [
        _channel("a", unit="V", sensitivity=0.01),
        _channel("b", unit="g"),
        _channel("c", unit="m/s^2", axis=(0.0, -1.0, 0.0)),
        _channel("d", unit="mV", sensitivity=0.01),
    ]
    out = calibrate.to_acceleration(np.ones((2, 4)), chans, [0, 0, 1, 1])
    assert_allclose(out[0], [100.0, G_N, -1.0, 0.1])
    same = np.ones((2, 1))
    assert calibrate.to_acceleration(same, [_channel("e")], [0]) is same


def test_unit_errors_name_the_channel() -> None:
    with pytest.raises(InputFormatError, match="'a' is in V but states no sensitivity"):
        calibrate.to_acceleration(np.ones((2, 1)), [_channel("a", unit="V")], [0])
    with pytest.raises(InputFormatError, match="unit 'counts'; expected one of m/s"):
        calibrate.to_acceleration(np.ones((2, 1)), [_channel("a", unit="counts")], [0])


def test_response_correction_undoes_the_chain_in_the_passband() -> None:
    spec = AnalogChain("butterworth", 8, 300.0, iepe_tau=1.0)
    f = np.linspace(0.0, 500.0, 20001)  # long: the interpolated multiplier
    mult = calibrate.response_correction(spec)(f)
    passband = (f > 1.0) & (f < 280.0)
    assert_allclose((mult * spec.response(f))[passband], 1.0, atol=1e-5)
    assert np.abs(mult).max() <= 1 / calibrate.DEFAULT_FLOOR + 1e-9
    assert_allclose(calibrate.delay_correction(f, 2e-5), np.exp(-2j * np.pi * f * 2e-5), atol=1e-9)


def test_legacy_chain_errors() -> None:
    # a format-1 record kept the chain in its metadata; malformed entries are named
    with pytest.raises(ValueError, match=r"daq\.filter"):
        legacy_fields({"daq": {"filter": "butterworth"}})
    with pytest.raises(ValueError, match=r"daq\.filter is malformed"):
        legacy_fields({"daq": {"filter": {"order": 8}}})
    typed, rest = legacy_fields({"daq": {"filter": {"kind": "bessel", "order": 4, "cutoff_hz": 250.0},
                                         "iepe_tau_s": 0.5, "device": "x"}, "spin_hz": 13.0})  # fmt: skip
    assert typed == {"chain": AnalogChain("bessel", 4, 250.0, iepe_tau=0.5), "spin_hz": 13.0}
    assert rest == {"daq": {"device": "x"}}


# ------------------------------------------------------------------------------------------- orbits


@pytest.mark.parametrize(
    ("cx", "cy"), [(1.0, -0.6j), (1.0 + 0.2j, 0.3 - 0.8j), (0.5, 0.5), (0.3j, 1.0 + 0.1j)]
)
def test_ellipse_against_the_eigenvalues_of_the_orbit(cx: complex, cy: complex) -> None:
    """ROSS's route: the semi-axes are the square roots of the eigenvalues of T T^T."""
    t = np.array([[cx.real, -cx.imag], [cy.real, -cy.imag]])
    minor, major = np.sqrt(np.linalg.eigvalsh(t @ t.T))
    e = ellipse(cx, cy)
    assert e.semi_major == pytest.approx(major)
    assert e.semi_minor == pytest.approx(minor, abs=1e-12)
    theta = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    x, y = (cx * np.exp(1j * theta)).real, (cy * np.exp(1j * theta)).real
    assert smax_pk(x, y) == pytest.approx(major, rel=1e-6)
    k = np.argmax(x * x + y * y)
    assert np.degrees(np.arctan2(y[k], x[k])) % 180 == pytest.approx(e.angle_deg, abs=0.05)
    sense = np.mean(x * np.gradient(y) - y * np.gradient(x))  # > 0: turning from x to y
    assert e.precession == ("forward" if sense > 0 else "reverse")


def test_whirl_mode_thresholds_are_configurable() -> None:
    assert whirl_mode(1.0, 1.04) == "cylindrical"
    assert whirl_mode(1.0, 1.04, WhirlThresholds(cylindrical_tolerance=0.01)) == "inverse-cone"
    lagging = np.exp(1j * np.radians(100.0))
    assert whirl_mode(1.0, 2.0 * lagging) == "bi-conical"
    assert whirl_mode(1.0, 2.0 * lagging, WhirlThresholds(opposite_phase_deg=120.0)) == "inverse-cone"
    with pytest.raises(ParameterError, match="opposite_phase_deg"):
        WhirlThresholds(opposite_phase_deg=0.0)


def test_node_height() -> None:
    assert node_height(2.0, 1.0, 0.0, 0.46) == pytest.approx(0.92)  # top half the bottom: node above
    assert node_height(1.0, -1.0, 0.0, 0.46) == pytest.approx(0.23)  # bi-conical: node mid-way
    assert node_height(1.0, 1.0, 0.0, 0.46) is None  # cylindrical: no node


# ----------------------------------------------------------------------------------------- pipeline


def test_errors_of_the_pipeline() -> None:
    rec = Record(
        data=np.zeros((100, 2)), channels=(_channel("a"), _channel("b")), sample_rate=FS, source="import"
    )
    with pytest.raises(InputFormatError, match=r"bottom-x and bottom-y.*a, b.*--channels"):
        record_orbits(rec, source="lab.csv")
    speed0, bottom, top, _ = CASES["inverse-cone 12.9 Hz"]
    s = make_synthetic(speed0, bottom, top)
    with pytest.raises(ParameterError, match="frequency, time"):
        record_orbits(s.record, method="spline")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="--highpass must be between 0 and the 1X"):
        record_orbits(s.record, highpass=20.0)
    with pytest.raises(ParameterError, match="--speed must be between 0 and 500"):
        record_orbits(s.record, speed=600.0)


def test_one_plane_only_and_settings_recorded() -> None:
    speed0, bottom, top, _ = CASES["inverse-cone 12.9 Hz"]
    s = make_synthetic(speed0, bottom, top, gravity=False)
    r = s.record
    one = Record(data=r.data[:, :2], channels=r.channels[:2], sample_rate=r.sample_rate, source="import")
    orbits = record_orbits(one)
    assert list(orbits.planes) == ["bottom"]
    assert orbits.whirl_mode is None
    assert orbits.planes["bottom"].semi_major == pytest.approx(bottom.a, rel=0.01)
    st = orbits.settings
    assert st["gravity_tilt_correction"] is False
    assert st["highpass_hz"] == pytest.approx(0.2 * orbits.speed_hz)
    assert 2 * st["pad_samples_each_end"] >= 1.5 * st["highpass_order"] / st["highpass_hz"] * FS
    doc = orbits.to_dict()
    assert doc["planes"]["bottom"]["harmonics"][1]["order"] == 2


@pytest.mark.parametrize("second", [0.26, 0.5, 1.0])
def test_speed_is_the_fundamental_when_2x_dominates_the_acceleration(second: float) -> None:
    # in acceleration nX weighs n^2: a 2X orbit above a quarter of 1X makes 2X the strongest line
    from bench.signal.speed import estimate_speed

    t = np.arange(3000) / 1000.0
    w = 2 * np.pi * 13.37
    x = -(w**2) * (np.cos(w * t) + second * np.cos(2 * w * t + 0.3)) * 1e-3
    y = -(w**2) * (np.sin(w * t) + second * np.sin(2 * w * t + 0.3)) * 1e-3
    acc = np.stack([x, y], axis=1) + np.random.default_rng(1).normal(0, 2e-3, (3000, 2))
    assert estimate_speed(acc, 1000.0).speed_hz == pytest.approx(13.37, abs=5e-3)


def test_non_finite_samples_are_one_clear_error() -> None:
    t = np.arange(2000) / 1000.0
    data = np.stack([np.cos(80 * t), np.sin(80 * t)], axis=1)
    data[700, 1] = np.nan
    rec = Record(
        data=data, channels=(_channel("bottom-x"), _channel("bottom-y")), sample_rate=1000.0, source="import"
    )
    with pytest.raises(
        InputFormatError, match=r"bottom-y has 1 empty or non-finite samples \(the first at sample 700"
    ):
        record_orbits(rec, source="gap.lvm")


def test_the_gravity_tilt_left_in_is_said():
    from bench.cases import load_case, with_unbalance
    from bench.simulate import simulate_record

    rec = simulate_record(with_unbalance(load_case("mistuned"), 0.25), seed=1)
    assert not [w for w in record_orbits(rec).settings["warnings"] if "gravity tilt" in w]
    bottom = Record(
        data=rec.data[:, :2], channels=rec.channels[:2], sample_rate=rec.sample_rate, source="import"
    )
    (warning,) = [w for w in record_orbits(bottom).settings["warnings"] if "gravity tilt" in w]
    assert "only the bottom plane" in warning
    assert not [w for w in record_orbits(bottom, correct_tilt=False).settings["warnings"] if "tilt" in w]


def test_a_plane_orbit_checks_the_shape_of_its_direct_orbit():
    from bench.signal.orbits import PlaneOrbit, ellipse

    c = np.array([1e-3 + 0j, 0j, 0j])
    el = ellipse(complex(c[0]), complex(1j * c[0]))

    def orbit(direct: np.ndarray) -> PlaneOrbit:
        return PlaneOrbit("bottom", c, 1j * c, el, 1e-3, 2e-3, 2e-3, 0.0, direct)

    orbit(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="direct must have shape"):
        orbit(np.zeros(10))
