"""Running speed without a tachometer: the 1X frequency from the accelerations themselves.

Two steps (``docs/orbits.md``):

1. interpolated FFT peak: Hann window, zero padding x4, the strongest line of the summed power spectrum of
   all channels in the search band, refined by a parabola through the log magnitudes of the three bins
   around it (QIFFT; Werner & Germain 2016). Good to a few mHz on 3 s;
2. 1-D least-squares sine-fit search: the frequency that maximizes the energy the model
   ``{1, t, t^2, cos/sin(2 pi h f t), h = 1..H}`` explains in all channels together (the multi-harmonic
   IEEE Std 1057 fit, whose 1-D search is the maximum-likelihood estimator; Handel 2000), by a bounded
   Brent search within half an FFT bin of step 1. Reaches the Cramer-Rao bound: a fraction of a mHz on 3 s.

A 0.1 Hz error costs about 14 % of a 3 s least-squares 1X amplitude and 10 mHz 0.17 %, hence the care.
Long records are analysed on a central segment of at most ``max_samples`` samples.

References
----------
Werner, K. J. & Germain, F. G. (2016), Appl. Sci. 6(10), 306 (QIFFT). Handel, P. (2000), "Properties of
the IEEE-STD-1057 four-parameter sine wave fit algorithm", IEEE Trans. Instrum. Meas. 49(6), 1189-1193.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from bench.errors import ParameterError

__all__ = ["DEFAULT_BAND", "SpeedEstimate", "estimate_speed", "fft_peak", "sine_fit_energy"]

#: search band for the 1X line [Hz]: above the suspension modes, below a typical anti-alias corner
DEFAULT_BAND = (2.0, 100.0)
#: longest central segment used for the estimate [samples] (65 s at 1 kHz)
DEFAULT_MAX_SAMPLES = 2**16


@dataclass(frozen=True)
class SpeedEstimate:
    """The estimated running speed and how it was obtained."""

    #: 1X frequency [Hz]
    speed_hz: float
    #: interpolated FFT peak (step 1) [Hz]
    fft_peak_hz: float
    #: ``"sine-fit"`` (estimated) or ``"given"`` (``--speed``)
    method: str
    #: search band [Hz]
    band_hz: tuple[float, float]
    #: harmonics in the sine-fit model [-]
    harmonics: int
    #: samples of the central segment used [-]
    segment_samples: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict."""
        return {
            "speed_hz": self.speed_hz,
            "fft_peak_hz": self.fft_peak_hz,
            "method": self.method,
            "band_hz": list(self.band_hz),
            "harmonics": self.harmonics,
            "segment_samples": self.segment_samples,
        }


def _segment(acc: NDArray, max_samples: int) -> NDArray:
    n = acc.shape[0]
    if n <= max_samples:
        return acc
    start = (n - max_samples) // 2
    return acc[start : start + max_samples]


def fft_peak(acc: NDArray, sample_rate: float, band: tuple[float, float] = DEFAULT_BAND) -> float:
    """Interpolated peak of the summed power spectrum of the channels within ``band`` [Hz].

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Acceleration [m/s^2] (any unit).
    sample_rate : float
        [Hz].
    band : (float, float)
        Lowest and highest frequency searched [Hz].

    Returns
    -------
    float
        Frequency of the strongest line [Hz] (QIFFT: parabola through the log magnitudes).

    Raises
    ------
    ParameterError
        If the band holds fewer than three bins.
    """
    n = acc.shape[0]
    x = acc - acc.mean(axis=0)
    x = x * np.hanning(n)[:, None]
    m = 4 * n
    spec = np.fft.rfft(x, m, axis=0)
    power = np.sum(np.abs(spec) ** 2, axis=1)
    f = np.fft.rfftfreq(m, 1.0 / sample_rate)
    inside = np.flatnonzero((f >= band[0]) & (f <= min(band[1], sample_rate / 2)))
    if inside.size < 3:
        raise ParameterError(
            f"speed search band {band[0]:g} to {band[1]:g} Hz holds too few FFT bins "
            f"({n} samples at {sample_rate:g} Hz)"
        )
    k = _fundamental(power, inside, int(inside[np.argmax(power[inside])]))
    k = min(max(k, 1), len(f) - 2)
    a, b, c = np.log(power[k - 1 : k + 2] + 1e-300)
    denom = a - 2 * b + c
    delta = 0.5 * (a - c) / denom if denom != 0 else 0.0
    return float(f[k] + np.clip(delta, -0.5, 0.5) * (f[1] - f[0]))


#: a sub-multiple of the strongest line is taken as the fundamental when its power is at least this
#: fraction of the strongest line's (amplitude 10 %) and it stands this far above the band's median
SUBHARMONIC_POWER = 1e-2
SUBHARMONIC_CONTRAST = 1e2


def _fundamental(power: NDArray, inside: NDArray, k_peak: int) -> int:
    """The bin of the 1X line given the strongest line's bin.

    In acceleration the nX lines are weighted by n^2, so a 2X orbit component of more than a quarter of
    the 1X one is the strongest line: look for a line at 1/3 and 1/2 of its frequency and take the lowest
    that carries one (rotating machinery has no line below 1X at a sub-multiple of its harmonics).
    """
    floor = float(np.median(power[inside]))
    lo, hi = int(inside[0]), int(inside[-1])
    for divisor in (3, 2):
        centre = round(k_peak / divisor)
        if centre - 3 < lo:
            continue
        window = np.arange(max(lo, centre - 3), min(hi, centre + 3) + 1)
        j = int(window[np.argmax(power[window])])
        strong = power[j] >= SUBHARMONIC_POWER * power[k_peak] and power[j] >= SUBHARMONIC_CONTRAST * floor
        if strong and lo < j < hi:  # a line inside the band, not an edge of the search
            return j
    return k_peak


def sine_fit_energy(acc: NDArray, sample_rate: float, frequency: float, harmonics: int = 3) -> float:
    """Energy of all channels explained by a least-squares harmonic fit at ``frequency`` [unit^2].

    The model holds a quadratic baseline and ``harmonics`` cosine/sine pairs; the search of
    :func:`estimate_speed` maximizes this (equivalently minimizes the fit residual). Computed from the
    normal equations, ``trace(Y^T A (A^T A)^-1 A^T Y)``.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Samples ``Y`` (acceleration [m/s^2] in the pipeline).
    sample_rate : float
        [Hz].
    frequency : float
        Trial 1X frequency [Hz].
    harmonics : int, optional
        Harmonics of the model [-].

    Returns
    -------
    float
        Sum over channels and samples of the fitted signal squared, in the samples' unit squared.
    """
    n = acc.shape[0]
    u = (np.arange(n) - (n - 1) / 2.0) / max(n / 2.0, 1.0)  # in [-1, 1]: a well-conditioned baseline
    e1 = np.exp(2j * np.pi * frequency * (u * n / 2.0) / sample_rate)
    cols = [np.ones(n), u, u * u]
    e = e1
    for _ in range(harmonics):
        cols += [e.real, e.imag]
        e = e * e1
    a = np.stack(cols, axis=1)
    aty = a.T @ acc
    beta = np.linalg.solve(a.T @ a, aty)
    return float(np.sum(aty * beta))


def estimate_speed(
    acc: NDArray,
    sample_rate: float,
    *,
    band: tuple[float, float] = DEFAULT_BAND,
    harmonics: int = 3,
    max_samples: int = DEFAULT_MAX_SAMPLES,
) -> SpeedEstimate:
    """Estimate the 1X (running speed) frequency from acceleration records.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Acceleration of every channel [m/s^2].
    sample_rate : float
        [Hz].
    band : (float, float)
        Where to look for the 1X line [Hz]; it is taken as the strongest line there.
    harmonics : int
        Harmonics of the sine-fit model (1X ... HX) [-].
    max_samples : int
        Longest central segment analysed [samples].

    Returns
    -------
    SpeedEstimate

    Raises
    ------
    ParameterError
        If the band is empty or holds too few bins.

    Notes
    -----
    On 3 s at 1 kHz with the paper's orbits and 20 micro-g/sqrt(Hz) noise the error is below 1 mHz
    (``tests/signal/test_accuracy.py::test_speed_within_5_mhz``).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(3000) / 1000.0
    >>> acc = np.stack([np.cos(2 * np.pi * 12.9 * t), np.sin(2 * np.pi * 12.9 * t)], axis=1)
    >>> round(estimate_speed(acc, 1000.0).speed_hz, 6)
    12.9
    """
    if not (0 <= band[0] < band[1]):
        raise ParameterError(f"speed search band must satisfy 0 <= low < high, got {band}")
    seg = _segment(acc, max_samples)
    seg = seg - seg.mean(axis=0)
    peak = fft_peak(seg, sample_rate, band)
    half_bin = 0.5 * sample_rate / seg.shape[0]
    res = scipy.optimize.minimize_scalar(
        lambda f: -sine_fit_energy(seg, sample_rate, f, harmonics),
        bounds=(max(peak - half_bin, 1e-6), peak + half_bin),
        method="bounded",
        options={"xatol": 1e-7},
    )
    return SpeedEstimate(
        speed_hz=float(res.x),
        fft_peak_hz=peak,
        method="sine-fit",
        band_hz=(float(band[0]), float(band[1])),
        harmonics=harmonics,
        segment_samples=int(seg.shape[0]),
    )
