"""Analog chain against closed forms: Butterworth poles, first-order high-pass, delays, noise density."""

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose

from bench.analog import AnalogChain, ac_coupling_response
from bench.daq.chain import ChannelChain, noise, periodic_output
from bench.errors import ParameterError


def butterworth_closed_form(f, order, fc):
    # H(s) = prod_k (-p_k) / (s - p_k), p_k = wc exp(j pi (2k + n - 1) / (2n)), k = 1..n
    wc = 2 * np.pi * fc
    k = np.arange(1, order + 1)
    poles = wc * np.exp(1j * np.pi * (2 * k + order - 1) / (2 * order))
    s = 2j * np.pi * np.asarray(f)[..., None]
    return np.prod(-poles / (s - poles), axis=-1)


def test_butterworth_matches_its_pole_formula_and_the_notes():
    f = np.array([1.0, 13.0, 100.0, 300.0, 500.0])
    h = AnalogChain("butterworth", 8, 300.0).lowpass_response(f)
    assert_allclose(h, butterworth_closed_form(f, 8, 300.0), rtol=1e-10)
    assert np.degrees(np.angle(h[1])) == pytest.approx(-12.73, abs=0.01)  # notes: -12.7 deg at 13 Hz
    assert 20 * np.log10(abs(h[3])) == pytest.approx(-3.0103, abs=1e-3)
    assert 20 * np.log10(abs(h[4])) == pytest.approx(-35.5, abs=0.05)


@pytest.mark.parametrize("kind", ["butterworth", "bessel", "elliptic"])
def test_filters_match_scipy_analog_designs(kind):
    f = np.array([5.0, 13.0, 150.0, 299.0, 450.0, 900.0])
    wc = 2 * np.pi * 300.0
    design = {
        "butterworth": lambda: scipy.signal.butter(8, wc, analog=True, output="zpk"),
        "bessel": lambda: scipy.signal.bessel(8, wc, analog=True, output="zpk", norm="mag"),
        "elliptic": lambda: scipy.signal.ellip(8, 0.1, 80.0, wc, analog=True, output="zpk"),
    }[kind]
    _, ref = scipy.signal.freqs_zpk(*design(), worN=2 * np.pi * f)
    assert_allclose(AnalogChain(kind, 8, 300.0).lowpass_response(f), ref, rtol=1e-9, atol=1e-12)


def test_phase_at_13_hz_of_each_filter():
    # the notes' table: Bessel 8 -7.9 deg, elliptic 8 -12.6 deg
    phase = {
        k: np.degrees(np.angle(AnalogChain(k).lowpass_response([13.0])[0])) for k in ("bessel", "elliptic")
    }
    assert phase["bessel"] == pytest.approx(-7.9, abs=0.05)
    assert phase["elliptic"] == pytest.approx(-12.6, abs=0.05)


def test_bilinear_digital_filter_is_not_equivalent():
    # the reason the chain uses the analog response: butter(8, 300, fs=1000) lags only 8.7 deg at 13 Hz
    b, a = scipy.signal.butter(8, 300, fs=1000)
    _, hd = scipy.signal.freqz(b, a, worN=[13.0], fs=1000)
    ha = AnalogChain().lowpass_response([13.0])
    assert np.degrees(np.angle(hd[0])) == pytest.approx(-8.7, abs=0.05)
    assert abs(np.degrees(np.angle(ha[0]) - np.angle(hd[0]))) > 3.5


def test_ac_coupling_closed_form():
    tau = 1.0
    h = ac_coupling_response([13.0], tau)[0]
    w = 2 * np.pi * 13.0
    assert abs(h) == pytest.approx(w * tau / np.hypot(1, w * tau), rel=1e-12)
    assert np.degrees(np.angle(h)) == pytest.approx(np.degrees(np.arctan(1 / (w * tau))), rel=1e-12)
    assert np.degrees(np.angle(h)) == pytest.approx(0.70, abs=0.01)  # notes: +0.70 deg at 13 Hz
    assert ac_coupling_response([0.0], tau)[0] == 0
    assert ac_coupling_response([5.0], 0.0)[0] == 1


@pytest.mark.parametrize("delay", [0.0, 1 / 48e3, 3 / 48e3, 250e-6])
def test_known_sinusoid_comes_out_with_the_analytic_gain_and_phase(delay):
    # 13 Hz specific force of 10 m/s^2 through 100 mV/g, 1 s IEPE and 8-pole Butterworth, sampled late
    f0, amp = 13.0, 10.0
    chain = ChannelChain(sensitivity=0.1 / 9.80665, analog=AnalogChain(iepe_tau=1.0))
    coeff = np.array([0.0, amp])  # x(t) = amp cos(2 pi f0 t)
    t = np.arange(3000) / 1000.0
    v = periodic_output(coeff, f0, chain, t + delay)
    # least-squares fit of the sampled output at the nominal instants
    basis = np.column_stack([np.cos(2 * np.pi * f0 * t), -np.sin(2 * np.pi * f0 * t)])
    c, s = np.linalg.lstsq(basis, v, rcond=None)[0]
    fitted = complex(c, s)
    wc = 2 * np.pi * f0
    expected = (
        amp
        * chain.sensitivity
        * (1j * wc / (1 + 1j * wc))
        * butterworth_closed_form(f0, 8, 300.0)
        * np.exp(1j * wc * delay)  # sampled `delay` after the nominal instant
    )
    assert abs(fitted) == pytest.approx(abs(expected), rel=1e-3)
    assert np.degrees(np.angle(fitted / expected)) == pytest.approx(0.0, abs=0.1)


def test_noise_density_is_the_configured_one():
    rng = np.random.default_rng(5)
    density = 50e-6 * 9.80665
    chain = ChannelChain(sensitivity=0.01, analog=AnalogChain(iepe_tau=1.0))
    x = noise(rng, 30_000, 1000.0, chain, density=density)
    f, psd = scipy.signal.welch(x, fs=1000.0, nperseg=1000)
    band = (f > 20) & (f < 150)  # flat part of the chain
    measured = np.sqrt(psd[band].mean()) / chain.sensitivity
    assert measured == pytest.approx(density, rel=0.10)


def test_pink_noise_rises_below_its_corner():
    rng = np.random.default_rng(6)
    chain = ChannelChain(sensitivity=1.0, analog=AnalogChain(iepe_tau=0.0))
    x = noise(rng, 120_000, 1000.0, chain, density=1.0, corner=10.0)
    f, psd = scipy.signal.welch(x, fs=1000.0, nperseg=4000)
    low = psd[(f >= 0.75) & (f <= 1.25)].mean()
    high = psd[(f >= 90) & (f <= 110)].mean()
    expected = np.mean(1 + 10 / f[(f >= 0.75) & (f <= 1.25)]) / (1 + 10 / 100)
    assert low / high == pytest.approx(expected, rel=0.15)


def test_without_anti_alias_filter_noise_folds_into_the_band():
    # no filter ahead of the sampler: the internal band up to 10 kHz aliases into 0-500 Hz
    rng = np.random.default_rng(7)
    chain = ChannelChain(sensitivity=1.0, analog=AnalogChain("none", iepe_tau=0.0))
    x = noise(rng, 30_000, 1000.0, chain, density=1.0, oversample=20)
    f, psd = scipy.signal.welch(x, fs=1000.0, nperseg=1000)
    assert np.sqrt(psd[(f > 20) & (f < 400)].mean()) == pytest.approx(np.sqrt(20.0), rel=0.1)


def test_filter_parsing_and_errors():
    f = AnalogChain.parse("bessel:4:250Hz")
    assert (f.kind, f.order, f.cutoff) == ("bessel", 4, 250.0)
    assert AnalogChain.parse("none").kind == "none"
    with pytest.raises(ParameterError, match="filter kind must be one of"):
        AnalogChain.parse("chebyshev:8:300Hz")
    with pytest.raises(ParameterError, match="expected KIND:ORDER:CUTOFF"):
        AnalogChain.parse("butterworth")
    with pytest.raises(ParameterError, match="ORDER must be an integer"):
        AnalogChain.parse("butterworth:eight:300Hz")


def test_chain_parse_keeps_the_coupling_and_validates_it():
    chain = AnalogChain.parse("butterworth:8:300Hz", iepe_tau=0.5)
    assert (chain.kind, chain.order, chain.cutoff, chain.iepe_tau) == ("butterworth", 8, 300.0, 0.5)
    f = np.array([0.3, 13.0, 250.0])
    assert_allclose(chain.response(f), ac_coupling_response(f, 0.5) * chain.lowpass_response(f), rtol=1e-14)
    with pytest.raises(ParameterError, match="IEPE time constant must be >= 0"):
        AnalogChain(iepe_tau=-1.0)
    with pytest.raises(ParameterError, match="filter order must be an integer"):
        AnalogChain(order=8.5)  # type: ignore[arg-type]
