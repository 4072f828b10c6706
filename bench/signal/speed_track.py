"""The speed of a record without a tachometer: a short-time-spectrum ridge refined by a local phase fit.

Stages 1 and 2 of ``bench track`` (:mod:`bench.signal.track`):

1. :func:`speed_ridge`: the coarse speed, the ridge of a short-time spectrum (Hann frames of
   :data:`RIDGE_WINDOW_S`, all plane channels' power summed, x4 zero padding, a parabola on the log
   power, the lowest of 1/3, 1/2 or 1 of the strongest line taken as 1X as in
   :mod:`bench.signal.speed`), frames without a clear line left out.
2. :func:`track_speed`: the speed refined by a local phase fit. With the angle integrated from the
   current speed, each window of whole revolutions is fitted by least squares with a 1X whose complex
   amplitude changes linearly in time, ``Re((C + D tau) e^{j theta})`` (plus 2X, a constant and a
   trend): the phase slope ``Im(D / C)`` is the speed error [rad/s], combined over channels by inverse
   variance. Passes on windows of 2, 4, then N revolutions (:func:`refine_schedule`); all windows of a
   pass at once (:func:`bench.signal.revfit.fit_windows`). Its standard error comes from the same fit.

References
----------
``docs/orbits.md`` ("Order tracking").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError, ParameterError
from bench.signal.revfit import fit_windows

__all__ = [
    "MIN_DURATION_S",
    "RIDGE_WINDOW_S",
    "SpeedTrack",
    "check_acceleration",
    "refine_schedule",
    "shaft_angle",
    "speed_ridge",
    "track_speed",
]

#: length of a frame of the coarse short-time spectrum [s]
RIDGE_WINDOW_S = 2.0
#: hop between frames of the short-time spectrum [s] (longer on long records: :data:`RIDGE_MAX_FRAMES`)
RIDGE_HOP_S = 0.25
#: at most this many frames: the hop grows on records longer than 500 s, up to the frame length [-]
RIDGE_MAX_FRAMES = 2000
#: the short-time spectrum runs on block means at no less than this many times the band's top [-]
RIDGE_OVERSAMPLE = 2.5
#: zero padding of a frame [-]
RIDGE_PAD = 4
#: a frame's line is clear when its power exceeds this many times the band's median power [-]
RIDGE_CLEAR = 30.0
#: the ridge follows the line within this fraction of the speed from frame to frame (plus 2 bins) [-]
RIDGE_JUMP = 0.2
#: where the 1X line is looked for [Hz]
DEFAULT_BAND = (1.0, 100.0)
#: shortest record tracked [s]
MIN_DURATION_S = 2.0
#: a window's speed counts as settled when the last pass moved it by less than this fraction [-]
CONVERGED = 1e-3
#: passes of the phase refinement at the full window [-]
REFINE_PASSES = 3
#: revolutions per window of the speed's phase fit at the full window [-]
DEFAULT_REVOLUTIONS = 8


@dataclass(frozen=True)
class SpeedTrack:
    """The speed over a record (from the data, or from a tachometer)."""

    #: window centres or pulse instants [s], shape (n,)
    time: NDArray
    #: speed there [Hz], shape (n,)
    speed_hz: NDArray
    #: its standard error (noise or edge jitter only) [Hz], shape (n,)
    speed_stderr_hz: NDArray
    #: speed at every sample [Hz], shape (n_samples,); NaN outside the tracked span
    sample_speed_hz: NDArray = field(repr=False)
    #: shaft angle at every sample [rad], shape (n_samples,); NaN outside. Origin arbitrary without a
    #: tachometer, the keyphasor's edge with one
    angle: NDArray = field(repr=False)
    #: where it comes from: ``"phase fit"`` (no tachometer) or ``"tachometer"``
    source: str = "phase fit"

    def __post_init__(self) -> None:
        n = self.time.shape
        if self.speed_hz.shape != n or self.speed_stderr_hz.shape != n:
            raise ValueError("speed_hz and speed_stderr_hz must have the shape of time")
        if self.angle.shape != self.sample_speed_hz.shape:
            raise ValueError("angle must have the shape of sample_speed_hz")


def check_acceleration(acc: NDArray, sample_rate: float, revolutions: int = DEFAULT_REVOLUTIONS) -> None:
    """Refuse what cannot be tracked: a wrong shape, a bad rate, non-finite samples, too short.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2].
    sample_rate : float
        [Hz].
    revolutions : int, optional
        Revolutions per window, for the message.

    Raises
    ------
    ParameterError
        For a wrong shape or rate.
    InputFormatError
        For empty or non-finite samples, or a record shorter than :data:`MIN_DURATION_S`.
    """
    if acc.ndim != 2 or acc.shape[1] < 1:
        raise ParameterError("acceleration must have shape (n_samples, n_channels)")
    if not (np.isfinite(sample_rate) and sample_rate > 0):
        raise ParameterError(f"sample rate must be > 0 Hz, got {sample_rate!r}")
    if not np.all(np.isfinite(acc)):
        raise InputFormatError(
            "acceleration has empty or non-finite samples; cut the record to a clean stretch"
        )
    duration = acc.shape[0] / sample_rate
    if duration < MIN_DURATION_S:
        raise InputFormatError(
            f"the record is too short to track: {duration:.3g} s; bench track needs at least "
            f"{MIN_DURATION_S:g} s (and {revolutions} revolutions)"
        )


def _frame_power(acc: NDArray, starts: NDArray, nper: int, nfft: int, inside: NDArray) -> NDArray:
    """Summed power spectrum of all channels in each frame, in the band ``inside``, shape (frames, bins)."""
    import scipy.fft

    window = np.hanning(nper)
    out = np.empty((starts.size, inside.size))
    chunk = max(1, (1 << 22) // (nfft * acc.shape[1]))
    for c0 in range(0, starts.size, chunk):
        s = starts[c0 : c0 + chunk]
        seg = acc[s[:, None] + np.arange(nper)[None, :]]  # (F, nper, channels)
        seg = seg - seg.mean(axis=1, keepdims=True)
        spec = scipy.fft.rfft(seg * window[None, :, None], nfft, axis=1)[:, inside, :]
        out[c0 : c0 + chunk] = np.sum(spec.real**2 + spec.imag**2, axis=2)
    return out


def speed_ridge(
    acc: NDArray, sample_rate: float, *, band: tuple[float, float] = DEFAULT_BAND
) -> tuple[NDArray, NDArray]:
    """Coarse 1X speed from the ridge of a short-time spectrum of all channels.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2].
    sample_rate : float
        [Hz].
    band : (float, float), optional
        Where the 1X line is looked for [Hz].

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Frame centres [s from the first sample] and the speed there [Hz], NaN where no line is clear
        (power below :data:`RIDGE_CLEAR` times the band's median).
    """
    check_acceleration(acc, sample_rate)
    top = min(band[1], 0.45 * sample_rate)
    d = max(1, int(sample_rate // (RIDGE_OVERSAMPLE * top)))  # block means: the band up to top stays
    x, rate = block_mean(acc, d), sample_rate / d
    n = x.shape[0]
    nper = min(round(RIDGE_WINDOW_S * rate), n)
    hop_s = min(max(RIDGE_HOP_S, n / sample_rate / RIDGE_MAX_FRAMES), RIDGE_WINDOW_S)
    hop = max(1, round(hop_s * rate))
    starts = np.arange(0, n - nper + 1, hop)
    nfft = RIDGE_PAD * nper
    freqs = np.fft.rfftfreq(nfft, 1.0 / rate)
    inside = np.flatnonzero((freqs >= band[0]) & (freqs <= top))
    if inside.size < 3:
        raise ParameterError(f"the band {band} Hz holds no frequency at {sample_rate:g} Hz")
    centres = (d * (starts + (nper - 1) / 2.0) + (d - 1) / 2.0) / sample_rate
    spectra = _frame_power(x, starts, nper, nfft, inside)
    return centres, _follow_ridge(spectra, freqs[inside])


def _follow_ridge(spectra: NDArray, fb: NDArray) -> NDArray:
    """The 1X ridge through the frames' spectra [Hz], NaN where no line is clear."""
    floor = np.median(spectra, axis=1)
    speed = np.full(spectra.shape[0], np.nan)
    first = int(np.argmax(spectra.max(axis=1) / floor))  # the clearest frame starts the ridge
    k = int(np.argmax(spectra[first]))
    for div in (3, 2):  # there, the lowest of f/3, f/2 with a clear line is the 1X (an nX weighs n^2)
        near = np.abs(fb - fb[k] / div) <= 2.0 / RIDGE_WINDOW_S
        if near.any():
            j = int(np.flatnonzero(near)[np.argmax(spectra[first][near])])
            if (
                spectra[first][j] >= 0.01 * spectra[first][k]
                and spectra[first][j] >= RIDGE_CLEAR * floor[first]
            ):
                k = j
                break
    if spectra[first][k] < RIDGE_CLEAR * floor[first]:
        return speed
    speed[first] = _parabola(spectra[first], k, fb)
    for order in (range(first + 1, spectra.shape[0]), range(first - 1, -1, -1)):
        previous = speed[first]
        for i in order:  # follow the line: within RIDGE_JUMP of the last clear frame
            near = np.abs(fb - previous) <= RIDGE_JUMP * previous + 2.0 / RIDGE_WINDOW_S
            if not near.any():
                continue
            j = int(np.flatnonzero(near)[np.argmax(spectra[i][near])])
            if spectra[i][j] >= RIDGE_CLEAR * floor[i]:
                speed[i] = previous = _parabola(spectra[i], j, fb)
    return speed


def _parabola(power: NDArray, k: int, freqs: NDArray) -> float:
    """Frequency of the peak at bin ``k`` refined by a parabola on the log power [Hz]."""
    if 0 < k < power.size - 1:
        a, b, c = np.log(power[k - 1 : k + 2] + 1e-300)
        den = a - 2 * b + c
        delta = float(np.clip(0.5 * (a - c) / den, -0.5, 0.5)) if den < 0 else 0.0
    else:
        delta = 0.0
    return float(freqs[k] + delta * (freqs[1] - freqs[0]))


def shaft_angle(t: NDArray, f: NDArray) -> NDArray:
    """Cumulative trapezoid of ``2 pi f`` over ``t`` [rad], starting at 0.

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Times [s].
    f : numpy.ndarray, shape (n,)
        Speed [Hz].

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    out = np.zeros_like(f)
    out[1:] = np.cumsum(np.pi * (f[1:] + f[:-1]) * np.diff(t))
    return out


def refine_schedule(revolutions: int, passes: int, n_revolutions: float) -> list[tuple[int, int]]:
    """(revolutions, step) of each pass of the phase refinement.

    Windows of 2 and 4 revolutions pull the ridge's speed in (a phase error grows with the window), then
    ``passes`` at the full window, every window stepped by one revolution. Records of more than
    :data:`LONG_RECORD_REVOLUTIONS` revolutions (26 min at 13 Hz) take one pass of 2 revolutions and two
    at the full window stepped by ``revolutions / 4`` (the speed is interpolated between windows: a
    window's Hann response is zero at ``2 / N`` orders, sampled every ``N / 4`` revolutions).

    Parameters
    ----------
    revolutions : int
        The full window [-].
    passes : int
        Passes at the full window [-].
    n_revolutions : float
        Revolutions in the record [-].

    Returns
    -------
    list of (int, int)
    """
    if n_revolutions > LONG_RECORD_REVOLUTIONS:
        return [(min(2, revolutions), 1)] + [(revolutions, max(1, revolutions // 4))] * 2
    return [(min(2, revolutions), 1), (min(4, revolutions), 1)] + [(revolutions, 1)] * max(1, passes)


#: the speed's phase fit runs on block means keeping at least this many samples per revolution [-]
SAMPLES_PER_REVOLUTION = 24


def block_mean(x: NDArray, d: int) -> NDArray:
    """Means of consecutive blocks of ``d`` samples (a trailing partial block dropped).

    A low-pass (``sin(pi d f / fs) / (d sin(pi f / fs))``, 0.998 at 1/24 of the reduced rate) and a
    decimation by ``d``; the block's time is the mean of its samples' times.

    Parameters
    ----------
    x : numpy.ndarray, shape (n, ...)
        Samples.
    d : int
        Block length [-].

    Returns
    -------
    numpy.ndarray, shape (n // d, ...)
    """
    if d == 1:
        return x
    m = x.shape[0] // d
    return x[: m * d].reshape(m, d, *x.shape[1:]).mean(axis=1)


#: records of more revolutions than this step the full-window passes by N/4 revolutions [-]
LONG_RECORD_REVOLUTIONS = 20000


def _phase_pass(
    ts: NDArray, f: NDArray, acc: NDArray, revs: int, step: int
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """One pass: (weighted mean time, new speed, its standard error, shift from the speed used)."""
    theta = shaft_angle(ts, f)

    def basis(lo: int, hi: int) -> NDArray:
        cos, sin = np.cos(theta[lo:hi]), np.sin(theta[lo:hi])
        return np.stack([np.ones_like(cos), cos, -sin, cos * cos - sin * sin, -2.0 * sin * cos], axis=1)

    n_ch = acc.shape[1]
    fits = fit_windows(ts, theta, basis, 5, 3, np.column_stack([acc, f]), revolutions=revs, step=step)
    coef, var, cov = fits.coef[:, :, :n_ch], fits.var[:, :n_ch], fits.cov
    cc = coef[:, 1] + 1j * coef[:, 2]
    dd = coef[:, 6] + 1j * coef[:, 7]
    mag2 = np.abs(cc) ** 2
    var_d = var * 0.5 * (cov[:, 6, 6] + cov[:, 7, 7])[:, None]
    w = np.where(mag2 > 0, mag2 / np.maximum(var_d, 1e-300), 0.0)
    dw = np.imag(dd * np.conj(cc)) / np.where(mag2 > 0, mag2, 1.0)  # Im(D / C) [rad/s]
    total = np.sum(w, axis=1)
    # the phase slope is the speed error of the angle used, on average over the window: the estimate is
    # the weighted mean speed used plus that error, at the weighted mean time
    f_used = fits.mean[:, n_ch]
    safe = np.where(total > 0, total, 1.0)
    f_new = f_used + np.where(total > 0, np.sum(w * dw, axis=1) / safe, 0.0) / (2.0 * np.pi)
    se = np.where(total > 0, 1.0 / np.sqrt(safe) / (2.0 * np.pi), np.inf)
    return fits.mean_time, f_new, se, f_new - np.interp(fits.mean_time, ts, f)


def _ridge_span(acc: NDArray, sample_rate: float, band: tuple[float, float]) -> tuple[slice, NDArray]:
    """The span the ridge covers and the ridge's speed at each of its samples [Hz]."""
    n = acc.shape[0]
    t = np.arange(n) / sample_rate
    centres, ridge = speed_ridge(acc, sample_rate, band=band)
    clear = np.isfinite(ridge)
    if not clear.any():
        raise InputFormatError(
            f"no clear 1X line in {band[0]:g}-{band[1]:g} Hz in any {RIDGE_WINDOW_S:g} s frame: "
            "nothing to track (is the machine turning?)"
        )
    idx = np.flatnonzero(clear)
    c_t, c_f = centres[idx], ridge[idx]
    if c_f.size >= 5:  # a 5-frame median against a frame caught by another line
        padded = np.pad(c_f, 2, mode="edge")
        c_f = np.median(np.lib.stride_tricks.sliding_window_view(padded, 5), axis=1)
    half = RIDGE_WINDOW_S / 2.0
    lo = int(np.searchsorted(t, max(c_t[0] - half, 0.0)))
    hi = int(np.searchsorted(t, c_t[-1] + half, side="right"))
    return slice(lo, hi), np.interp(t[lo:hi], c_t, c_f)


def track_speed(
    acc: NDArray,
    sample_rate: float,
    *,
    revolutions: int = DEFAULT_REVOLUTIONS,
    band: tuple[float, float] = DEFAULT_BAND,
    passes: int = REFINE_PASSES,
) -> SpeedTrack:
    """The speed over the record: the short-time-spectrum ridge refined by a local phase fit.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2].
    sample_rate : float
        [Hz].
    revolutions : int, optional
        Revolutions per window of the phase fit [-].
    band : (float, float), optional
        Where the 1X line is looked for [Hz].
    passes : int, optional
        Refinement passes at the full window [-].

    Returns
    -------
    SpeedTrack
        Times in seconds from the first sample.

    Raises
    ------
    InputFormatError
        If no frame has a clear line, or the record holds fewer than ``revolutions`` revolutions.

    Notes
    -----
    Without a tachometer the phase slope measured is that of the response, so the rate of change of the
    response's phase, ``(d phase / d f) (d f / d t) / 2 pi``, adds to the speed: negligible away from
    resonances on slow ramps (0.1 Hz/s and 36 deg/Hz make 0.01 Hz), not at a fast resonance passage.
    """
    check_acceleration(acc, sample_rate, revolutions)
    if not (np.isfinite(revolutions) and int(revolutions) == revolutions and revolutions >= 2):  # NaN, inf
        raise ParameterError(f"revolutions must be an integer >= 2, got {revolutions!r}")
    n = acc.shape[0]
    span, f = _ridge_span(acc, sample_rate, band)
    ts = np.arange(n)[span] / sample_rate
    schedule = refine_schedule(revolutions, passes, float(shaft_angle(ts, f)[-1] / (2.0 * np.pi)))
    # the phase fit needs only the 1X and 2X: block means of d samples keep SAMPLES_PER_REVOLUTION
    d = max(1, int(sample_rate // (SAMPLES_PER_REVOLUTION * float(np.max(f)))))
    acc_d, ts_d = block_mean(acc[span], d), ts[0] + (d - 1) / (2.0 * sample_rate)
    ts_d = ts_d + d * np.arange(acc_d.shape[0]) / sample_rate
    f_d = np.interp(ts_d, ts, f)
    est_t = est_f = est_se = shift = np.array([])
    for revs, step in schedule:
        est_t, est_f, est_se, shift = _phase_pass(ts_d, f_d, acc_d, revs, step)
        if est_t.size == 0:
            raise InputFormatError(
                f"the record is too short to track: fewer than {revolutions} revolutions in its "
                f"{n / sample_rate:.3g} s at about {np.median(f):.3g} Hz"
            )
        f_d = np.interp(ts_d, est_t, est_f)
    f = np.interp(ts, est_t, est_f)
    converged = np.abs(shift) <= CONVERGED * est_f  # windows at the ends the passes did not settle
    if not converged.any():
        raise InputFormatError("the speed could not be tracked: the phase fit did not settle in any window")
    est_t, est_f, est_se = est_t[converged], est_f[converged], est_se[converged]
    sample_speed = np.full(n, np.nan)
    angle = np.full(n, np.nan)
    sample_speed[span], angle[span] = f, shaft_angle(ts, f)
    return SpeedTrack(
        time=est_t, speed_hz=est_f, speed_stderr_hz=est_se, sample_speed_hz=sample_speed, angle=angle
    )
