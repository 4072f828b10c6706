"""The time-domain chain equals the per-harmonic chain at constant speed (0.1 %, 0.1 deg); its noise."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.analog import AnalogChain
from bench.cases import load_case, with_unbalance
from bench.daq.chain import ChannelChain, noise, periodic_output
from bench.daq.sensors import paper_layout, sensed
from bench.daq.timechain import filter_signal, folded_noise, modal_chain, modal_recursion, stencil_weights
from bench.model.steady import fourier_coefficients, periodic_steady_state


@pytest.mark.parametrize("kind", ["butterworth", "bessel", "elliptic"])
def test_partial_fractions_match_response(kind: str) -> None:
    chain = ChannelChain(sensitivity=0.0102, gain=1.01, analog=AnalogChain(kind=kind))  # type: ignore[arg-type]
    f = np.array([0.05, 1.0, 13.0, 300.0, 800.0])
    assert_allclose(modal_chain(chain).response(f), chain.response(f), rtol=1e-7)


@pytest.mark.parametrize("phase_deg", [0.0, 0.4])
def test_time_domain_equals_per_harmonic(phase_deg: float) -> None:
    p = with_unbalance(load_case("tuned"), 0.5)
    ss = periodic_steady_state(p)
    sensor = paper_layout(p)[2]
    chain = ChannelChain(sensitivity=0.0102, phase=np.radians(phase_deg), analog=AnalogChain())
    fs = 1000.0
    ts = np.arange(int(9.0 * fs)) / fs  # 8 s for the IEPE transient (tau 1 s), 1 s compared
    volts = filter_signal(sensed(ss.evaluate(ts), sensor), fs, chain)  # at the record's own rate
    coeff = fourier_coefficients(sensed(ss.evaluate(np.arange(128) * ss.period / 128), sensor))
    want = periodic_output(coeff, p.spin_hz, chain, ts)
    keep = ts >= 8.0
    err = volts[keep] - want[keep]
    assert np.sqrt(np.mean(err**2)) / np.sqrt(np.mean(want[keep] ** 2)) < 1e-3
    # 1X phase and amplitude by least squares at the known spin
    w = p.spin * ts[keep]
    basis = np.stack([np.cos(w), np.sin(w), np.ones_like(w)], axis=1)
    a = np.linalg.lstsq(basis, volts[keep], rcond=None)[0]
    b = np.linalg.lstsq(basis, want[keep], rcond=None)[0]
    za, zb = complex(a[0], -a[1]), complex(b[0], -b[1])
    assert abs(abs(za) / abs(zb) - 1) < 1e-3
    assert abs(np.degrees(np.angle(za / zb))) < 0.1


def test_stencil_weights_exact_for_a_quintic() -> None:
    """One step of the discretization integrates ``z' = p z + u`` exactly for a quintic ``u``."""
    poles = np.array([-1.0, -50.0 + 300.0j, -1800.0 + 700.0j, -0.001])
    h = 1e-3
    lam, w = stencil_weights(poles, h)
    c = np.array([0.3, -1.0, 2.0, 0.5, -0.7, 0.2])  # u(t) = sum c_k (t / h)^k
    u = np.polynomial.polynomial.polyval(np.arange(-2, 4), c)
    s = np.linspace(0.0, 1.0, 20001)
    for p, lp, wp in zip(poles, lam, w, strict=True):
        f = np.exp(p * h * (1 - s)) * np.polynomial.polynomial.polyval(s, c)
        exact = h * np.sum(0.5 * (f[1:] + f[:-1])) / (len(s) - 1)  # fine trapezoid
        assert abs(wp @ u - exact) < 1e-8 * abs(exact)
        assert lp == pytest.approx(np.exp(p * h))


def test_modal_recursion_matches_loop() -> None:
    rng = np.random.default_rng(2)
    lam = np.array([0.2 + 0.3j, 0.999, -0.5])
    g = rng.normal(size=(1001, 3)) + 1j * rng.normal(size=(1001, 3))
    z0 = np.array([1.0, 2.0, 3.0j])
    want, y = [z0], z0
    for k in range(1, 1001):
        y = lam * y + g[k]
        want.append(y)
    assert_allclose(modal_recursion(lam, g, z0), want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(("kind", "corner"), [("butterworth", 0.0), ("elliptic", 5.0)])
def test_folded_noise_has_the_steady_noise_spectrum(kind: str, corner: float) -> None:
    """Drawn at the rate, the noise has the spectrum of bench.daq.chain.noise (drawn at 20x): 3 % bands."""
    chain = ChannelChain(sensitivity=0.0102, gain=1.03, analog=AnalogChain(kind=kind))  # type: ignore[arg-type]

    def band_power(x: np.ndarray) -> np.ndarray:
        segments = x.reshape(-1, 1000) * np.hanning(1000)
        spec = np.mean(np.abs(np.fft.rfft(segments, axis=1)) ** 2, axis=0)
        return np.array([spec[a:b].sum() for a, b in ((2, 20), (20, 150), (150, 300), (300, 500))])

    kw = {"density": 1.0, "corner": corner}
    rngs = [np.random.default_rng(s) for s in range(16)]
    steady = np.concatenate([noise(rngs[s], 30_000, 1e3, chain, **kw) for s in range(8)])
    drawn = np.concatenate([folded_noise(rngs[8 + s], 30_000, 1e3, chain, **kw) for s in range(8)])
    assert_allclose(band_power(drawn), band_power(steady), rtol=0.03)
    assert folded_noise(np.random.default_rng(0), 10, 1e3, chain, density=0.0).tolist() == [0.0] * 10


@pytest.mark.parametrize("kind", ["butterworth", "elliptic"])
def test_sinusoids_through_the_chain_at_the_record_rate(kind: str) -> None:
    """Known truth: a sinusoid's steady output is ``|H| sin(w t + arg H)``. At 1 kHz the quintic input is
    exact to 1e-8 at 13 Hz and 3e-5 at 65 Hz (5X); the machine's signal above 100 Hz is < 1e-7 of 1X."""
    chain = ChannelChain(sensitivity=1.0, analog=AnalogChain(kind=kind, iepe_tau=0.0))  # type: ignore[arg-type]
    fs = 1000.0
    t = np.arange(2000) / fs
    for f, tol in ((13.0, 1e-8), (65.0, 3e-5)):
        out = filter_signal(np.sin(2 * np.pi * f * t), fs, chain)
        gain = chain.response(f)
        want = np.abs(gain) * np.sin(2 * np.pi * f * t + np.angle(gain))
        assert np.max(np.abs(out - want)[t >= 1.0]) < tol * np.abs(gain)
