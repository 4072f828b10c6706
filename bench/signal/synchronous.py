"""Synchronous harmonics by least squares, with standard errors that account for coloured noise.

The orbit pipeline fits the 1X ... HX harmonics on the *calibrated acceleration*: double integration of a
harmonic is then an exact division by ``-(h omega)^2``, so the fit needs no high-pass and no edge trimming,
and short records keep their accuracy (the high-pass route loses the semi-minor axis of a 1 s record at
8 Hz by 4 %). The model of each channel is a quadratic (offset and drift of the sensor) and the harmonics.

Standard errors: for a regression ``x = A beta + e`` the covariance of ``beta`` is ``sigma^2 (A^T A)^-1``
when the noise is white. The noise of an accelerometer record is not (the anti-alias filter, 1/f noise,
leakage of the suspension mode), and what matters for a harmonic at ``f`` is only the noise near ``f``: a
stationary noise of one-sided density ``S(f)`` acts on that harmonic like white noise of variance
``sigma_f^2 = S(f) fs / 2``. :func:`fit_synchronous` estimates ``S`` at each harmonic from the residual's
Welch spectrum on both sides of the harmonic (the bins the fit removed excluded; the band's power-law
shape fitted, so that a sloping density is not biased by its far bins) and uses
``sigma_f^2 (A^T A)^-1``. ``tests/signal/test_synchronous.py`` checks over many noise seeds, white and
coloured, that the stated errors match the scatter of the estimates within 20 %.

References
----------
Kay, S. M. (1993), *Fundamentals of Statistical Signal Processing: Estimation Theory*, ch. 4 (linear
model) and the asymptotic variance of sinusoidal amplitude estimates in coloured noise. Welch, P. D.
(1967), IEEE Trans. Audio Electroacoust. 15(2):70-73. ``docs/orbits.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.errors import ParameterError

__all__ = ["BAND_FRACTION", "HarmonicFit", "fit_harmonics", "fit_synchronous"]

#: the residual's density at harmonic ``h`` is averaged over ``h f (1 +- BAND_FRACTION)`` (at least a few
#: Welch bins each side) [-]
BAND_FRACTION = 0.4
#: Welch bins next to a fitted frequency left out of the density (the fit's notch) [-]
NOTCH_BINS = 1.5
#: fewest Welch bins averaged on each side of a harmonic [-]
MIN_SIDE_BINS = 2
#: steepest log-log slope of the residual density used to shape the band average [-]
SLOPE_LIMIT = 3.0
#: polynomial terms of the model besides the harmonics: constant, linear trend, curvature [-]
TREND_TERMS = 3
#: longest stretch of residual whose density is estimated [samples] (4.4 min at 1 kHz)
DENSITY_SAMPLES = 2**18
#: longest Welch segment [samples] (a resolution of 0.015 Hz at 1 kHz)
MAX_SEGMENT = 2**16
#: samples per chunk when the normal equations are accumulated (bounded memory on long records)
_CHUNK = 2**16


@dataclass(frozen=True)
class HarmonicFit:
    """Least-squares harmonics of each column of a signal, with their standard errors."""

    #: ``C[h - 1, c]`` with ``x_c(t) ~ a + b t + c t^2 + Re(sum_h C[h-1, c] exp(j 2 pi h f t))`` [unit of x],
    #: complex, shape (harmonics, n_channels)
    amplitudes: NDArray
    #: standard error of the real part and of the imaginary part of each amplitude (they are equal to
    #: first order and uncorrelated) [unit of x], shape (harmonics, n_channels)
    stderr: NDArray
    #: one-sided density of the residual at each harmonic [unit^2/Hz], shape (harmonics, n_channels)
    noise_density: NDArray
    #: 1X frequency [Hz]
    speed_hz: float
    #: samples fitted
    n_samples: int


def _design(n: int, lo: int, hi: int, sample_rate: float, w: float, t0: float, harmonics: int) -> NDArray:
    """Regression columns at samples ``lo:hi``: constant, trend, then cos/sin of each harmonic."""
    t = t0 + np.arange(lo, hi) / sample_rate
    e1 = np.exp(1j * w * t)
    s = (np.arange(lo, hi) - (n - 1) / 2.0) / max(n, 1)
    cols = [np.ones(hi - lo), s, s * s - 1.0 / 12.0]  # constant, trend, curvature (a drifting sensor)
    e = e1
    for _ in range(harmonics):
        cols += [e.real, e.imag]
        e = e * e1
    return np.stack(cols, axis=1)


def _residual_density(
    residual: NDArray, sample_rate: float, frequencies: NDArray, *, notches: NDArray
) -> NDArray:
    """One-sided density of each residual column at each frequency [unit^2/Hz], shape (n_f, n_channels)."""
    import scipy.signal

    n = residual.shape[0]
    nperseg = max(16, min(n // 2, MAX_SEGMENT))
    f, psd = scipy.signal.welch(residual, fs=sample_rate, nperseg=nperseg, axis=0, detrend=False)
    df = f[1] - f[0]
    away = np.all(np.abs(f[:, None] - notches[None, :]) > NOTCH_BINS * df, axis=1)
    out = np.empty((frequencies.size, residual.shape[1]))
    for i, fh in enumerate(frequencies):
        half = max(BAND_FRACTION * fh, (MIN_SIDE_BINS + NOTCH_BINS) * df)
        band = away & (np.abs(f - fh) <= half) & (f > 0)
        if not band.any():  # a record too short for a band: the whole residual spectrum
            band = f > 0
        out[i] = _level_at(f[band], psd[band], fh)
    return out


def _level_at(f: NDArray, psd: NDArray, fh: float) -> NDArray:
    """The density at ``fh`` from the band's bins: a power law fitted in log-log sets the shape (so a
    sloping spectrum, 1/f noise, is not biased by its low bins), the arithmetic mean of the bins
    corrected by that shape sets the level (a mean of logarithms would be biased low)."""
    if f.size < 3:
        return np.asarray(psd.mean(axis=0))
    x = np.log(f / fh)
    y = np.log(np.maximum(psd, np.finfo(float).tiny))
    slope = np.clip(np.polyfit(x, y, 1)[0], -SLOPE_LIMIT, SLOPE_LIMIT)  # one slope per column
    return np.asarray(np.mean(psd * np.exp(-np.outer(x, slope)), axis=0))


def _normal_equations(
    x: NDArray, sample_rate: float, speed_hz: float, start_time: float, harmonics: int
) -> tuple[NDArray, NDArray]:
    """``A^T A`` and ``A^T x``, accumulated in chunks (bounded memory for an hour of data)."""
    n, n_ch = x.shape
    p = TREND_TERMS + 2 * harmonics
    ata = np.zeros((p, p))
    aty = np.zeros((p, n_ch))
    w = 2.0 * np.pi * speed_hz
    for lo in range(0, n, _CHUNK):
        hi = min(n, lo + _CHUNK)
        a = _design(n, lo, hi, sample_rate, w, start_time, harmonics)
        ata += a.T @ a
        aty += a.T @ x[lo:hi]
    return ata, aty


def _amplitudes(beta: NDArray) -> NDArray:
    cos, sin = beta[TREND_TERMS::2], beta[TREND_TERMS + 1 :: 2]  # x = a cos + b sin = Re((a - j b) e^{jwt})
    return np.asarray(cos - 1j * sin)


def fit_harmonics(
    x: NDArray, sample_rate: float, speed_hz: float, *, start_time: float = 0.0, harmonics: int = 3
) -> NDArray:
    """Least-squares complex amplitudes of the synchronous harmonics of each column (no errors).

    Parameters
    ----------
    x : numpy.ndarray, shape (n_samples, n_channels)
        Samples.
    sample_rate : float
        [Hz].
    speed_hz : float
        1X frequency [Hz].
    start_time : float
        Time of the first sample [s]; the phases refer to ``t = 0``.
    harmonics : int
        Number of harmonics ``h = 1 ... harmonics``.

    Returns
    -------
    numpy.ndarray, complex, shape (harmonics, n_channels)
        ``C[h - 1, c]`` with ``x_c(t) ~ a + b t + c t^2 + Re(sum_h C[h-1, c] exp(j 2 pi h f t))`` [unit of x].
    """
    ata, aty = _normal_equations(x, sample_rate, speed_hz, start_time, harmonics)
    return _amplitudes(np.linalg.solve(ata, aty))


def fit_synchronous(
    x: NDArray, sample_rate: float, speed_hz: float, *, start_time: float = 0.0, harmonics: int = 3
) -> HarmonicFit:
    """Least-squares synchronous harmonics of each column and their standard errors.

    Parameters
    ----------
    x : numpy.ndarray, shape (n_samples, n_channels)
        Samples (calibrated acceleration [m/s^2] in the pipeline).
    sample_rate : float
        [Hz].
    speed_hz : float
        1X frequency [Hz].
    start_time : float
        Time of the first sample [s]; the phases refer to ``t = 0``.
    harmonics : int
        Number of harmonics ``h = 1 ... harmonics`` [-].

    Returns
    -------
    HarmonicFit

    Raises
    ------
    ParameterError
        If there are fewer samples than twice the regression's columns, or a harmonic lies at or above
        the Nyquist frequency.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(3000) / 1000.0
    >>> x = 2.0 * np.cos(2 * np.pi * 13.0 * t + 0.5) + 0.01 * np.random.default_rng(0).normal(size=t.size)
    >>> fit = fit_synchronous(x[:, None], 1000.0, 13.0, harmonics=1)
    >>> round(float(abs(fit.amplitudes[0, 0])), 3), round(float(np.angle(fit.amplitudes[0, 0])), 3)
    (2.0, 0.5)
    >>> bool(abs(fit.stderr[0, 0] - 0.01 * np.sqrt(2 / 3000)) < 0.1 * 0.01 * np.sqrt(2 / 3000))
    True
    """
    n, n_ch = x.shape
    p = TREND_TERMS + 2 * harmonics
    if n < 2 * p:
        raise ParameterError(f"{n} samples are too few to fit {harmonics} harmonics (at least {2 * p})")
    if harmonics * speed_hz >= sample_rate / 2:
        raise ParameterError(
            f"harmonic {harmonics} of {speed_hz:g} Hz lies at or above the Nyquist frequency "
            f"{sample_rate / 2:g} Hz; fit fewer harmonics"
        )
    w = 2.0 * np.pi * speed_hz
    ata, aty = _normal_equations(x, sample_rate, speed_hz, start_time, harmonics)
    beta = np.linalg.solve(ata, aty)
    # the noise density is read off a central stretch of at most DENSITY_SAMPLES (a stationary noise's
    # density needs no more; an hour of data would cost a second copy of itself)
    first = max(0, (n - DENSITY_SAMPLES) // 2)
    last = min(n, first + DENSITY_SAMPLES)
    residual = np.empty((last - first, n_ch))
    for lo in range(first, last, _CHUNK):
        hi = min(last, lo + _CHUNK)
        a = _design(n, lo, hi, sample_rate, w, start_time, harmonics)
        residual[lo - first : hi - first] = x[lo:hi] - a @ beta
    freqs = speed_hz * np.arange(1, harmonics + 1)
    density = _residual_density(residual, sample_rate, freqs, notches=freqs)
    inv = np.linalg.inv(ata)
    # white-equivalent variance near each harmonic, times the diagonal of (A^T A)^-1 for its cos and sin
    var_cos = np.diag(inv)[TREND_TERMS::2][:, None] * density * sample_rate / 2.0
    var_sin = np.diag(inv)[TREND_TERMS + 1 :: 2][:, None] * density * sample_rate / 2.0
    stderr = np.sqrt((var_cos + var_sin) / 2.0)
    return HarmonicFit(
        amplitudes=_amplitudes(beta),
        stderr=stderr,
        noise_density=density,
        speed_hz=float(speed_hz),
        n_samples=n,
    )
