"""Synchronous least squares: amplitudes, and standard errors that are right over many noise seeds."""

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose

from bench.errors import ParameterError
from bench.signal.synchronous import fit_synchronous

FS = 1000.0


def _noise(rng, n, kind):
    e = rng.normal(size=n + 500)
    if kind == "ar1":  # strongly coloured: AR(1), pole at 0.95
        e = scipy.signal.lfilter([1.0], [1.0, -0.95], e)
    elif kind == "lowpass":  # a 20 Hz filter edge next to the harmonics
        e = scipy.signal.lfilter(*scipy.signal.butter(2, 20.0, fs=FS), e)
    elif kind == "pink":  # 1/f density
        spec = np.fft.rfft(e)
        f = np.fft.rfftfreq(e.size, 1.0 / FS)
        f[0] = f[1]
        e = np.fft.irfft(spec / np.sqrt(f), e.size)
    return e[500:]


def test_exact_amplitudes_of_a_noise_free_signal_with_trend():
    t = np.arange(2000) / FS
    c = np.array([1.5 * np.exp(0.3j), 0.4 * np.exp(-2.0j), 0.1j])
    x = 0.7 + 0.2 * t + sum((c[h] * np.exp(2j * np.pi * 13.0 * (h + 1) * t)).real for h in range(3))
    fit = fit_synchronous(np.column_stack([x, 2 * x]), FS, 13.0, harmonics=3)
    assert_allclose(fit.amplitudes[:, 0], c, atol=1e-12)
    assert_allclose(fit.amplitudes[:, 1], 2 * c, atol=1e-12)
    assert np.all(fit.stderr < 1e-12)


def test_phase_refers_to_t_zero_when_the_record_starts_later():
    t = 2.5 + np.arange(1000) / FS
    x = np.cos(2 * np.pi * 8.0 * t + 1.0)
    fit = fit_synchronous(x[:, None], FS, 8.0, start_time=2.5, harmonics=1)
    assert_allclose(fit.amplitudes[0, 0], np.exp(1j), atol=1e-10)


@pytest.mark.parametrize(
    ("kind", "n", "speed"),
    [("white", 3000, 13.0), ("ar1", 3000, 13.0), ("lowpass", 3000, 13.0), ("white", 1000, 8.0),
     ("pink", 1000, 8.0), ("ar1", 1000, 8.0)],
)  # fmt: skip
def test_stated_standard_error_matches_the_scatter_over_seeds(kind, n, speed):
    # 300 seeds: the scatter of the estimate is known to about 6 %; the issue asks for 20 %
    rng = np.random.default_rng(11)
    t = np.arange(n) / FS
    signal = np.cos(2 * np.pi * speed * t) + 0.5 * np.cos(4 * np.pi * speed * t + 1.0)
    est, stated = [], []
    for _ in range(300):
        fit = fit_synchronous((signal + 0.05 * _noise(rng, n, kind))[:, None], FS, speed, harmonics=3)
        est.append(fit.amplitudes[:, 0])
        stated.append(fit.stderr[:, 0])
    est, stated = np.array(est), np.array(stated)
    empirical = np.sqrt((est.real.var(axis=0) + est.imag.var(axis=0)) / 2.0)
    assert_allclose(stated.mean(axis=0) / empirical, 1.0, atol=0.2)


def test_refuses_too_few_samples_and_harmonics_beyond_nyquist():
    with pytest.raises(ParameterError, match="too few to fit 3 harmonics"):
        fit_synchronous(np.ones((10, 1)), FS, 13.0, harmonics=3)
    with pytest.raises(ParameterError, match="at or above the Nyquist"):
        fit_synchronous(np.ones((1000, 1)), FS, 200.0, harmonics=3)
