"""Order tracking of records whose speed changes: speed without a tachometer, then 1X/2X versus speed.

What ``bench track`` calls (:func:`track_record`). Three stages, each a function:

1. :func:`speed_ridge`: the coarse speed, the ridge of a short-time spectrum (Hann frames of
   :data:`RIDGE_WINDOW_S`, all plane channels' power summed, x8 zero padding, a parabola on the log
   power, the lowest of 1/3, 1/2 or 1 of the strongest line taken as 1X as in
   :mod:`bench.signal.speed`), frames without a clear line left out.
2. :func:`track_speed`: the speed refined by a local phase fit. With the angle integrated from the
   current speed, each window of ``revolutions`` whole revolutions is fitted by least squares with a 1X
   whose complex amplitude changes linearly in time, ``Re((C + D tau) e^{j theta})``: the phase slope
   ``Im(D / C)`` is the speed error [rad/s], combined over channels by inverse variance.
   Passes on windows of 2, 4, then N revolutions (three times).
   Its standard error comes from the same fit.
3. :func:`order_track`: per window of ``revolutions`` revolutions, stepped by ``step`` revolutions, a
   least-squares fit on each channel's calibrated acceleration of a constant, a trend and the
   displacement harmonics ``Re(D_h (j h theta'' - h^2 theta'^2) e^{j h theta})`` (the second derivative
   of a displacement ``Re(D_h e^{j h theta})`` at the varying speed: this divides the acceleration
   harmonic by ``-(h omega(t))^2`` sample by sample, as :func:`~bench.signal.pipeline.harmonic_displacement`
   does at constant speed, and keeps the tangential ``theta''`` term). The analog chain
   (:func:`~bench.signal.calibrate.response_correction`) and each channel's delay are divided out at
   ``h f`` of the window, the gravity tilt removed per harmonic. This is angle-domain order tracking:
   the regressors are functions of the shaft angle at each sample (the exact samples, no interpolation
   onto an angle grid), over a whole number of revolutions, so the orders and the mean are orthogonal.

Bandwidth: the windows are Hann-weighted by default: an order's envelope passes with an equivalent
noise bandwidth of ``1.5/N`` orders, ``1.5 f/N`` [Hz] (0.19 order at N = 8: 2.4 Hz at 13 Hz, 0.56 Hz at
3 Hz), side lobes at -31 dB. The rectangular window has ``1/N`` orders and side lobes at -13 dB.
Constant in orders, as order analysis asks; :func:`vold_kalman` (second generation, bandwidth in Hz) is
the alternative it is compared with (``docs/orbits.md``).

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1 (the machine). Vold, H. & Leuridan, J. (1993),
"High resolution order tracking at extreme slew rates using Kalman tracking filters", SAE 931288.
Fyfe, K. R. & Munck, E. D. S. (1997), "Analysis of computed order tracking", MSSP 11(2):187-205.
``docs/orbits.md`` ("Order tracking").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError, ParameterError
from bench.records import Record
from bench.signal.orbits import WhirlThresholds, ellipse, whirl_mode
from bench.signal.pipeline import (
    ChainCorrection,
    PlaneSelection,
    calibrated_acceleration,
    chain_correction,
    select_planes,
)
from bench.units import G_N

__all__ = [
    "DEFAULT_REVOLUTIONS",
    "MIN_DURATION_S",
    "RIDGE_WINDOW_S",
    "PlaneTrack",
    "SpeedTrack",
    "Track",
    "order_track",
    "speed_ridge",
    "track_record",
    "track_speed",
    "vold_kalman",
]

Window = Literal["hann", "rectangular"]

#: equivalent noise bandwidth of the window's weights, times 1/revolutions orders [-]
ENBW = {"hann": 1.5, "rectangular": 1.0}
#: revolutions per tracking window (Hann: equivalent noise bandwidth 1.5/8 = 0.19 order) [-]
DEFAULT_REVOLUTIONS = 8
#: harmonics tracked: 1X and 2X [-]
DEFAULT_HARMONICS = 2
#: length of a frame of the coarse short-time spectrum [s]
RIDGE_WINDOW_S = 2.0
#: hop between frames of the short-time spectrum [s]
RIDGE_HOP_S = 0.25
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
#: passes of the phase refinement of the speed [-]
REFINE_PASSES = 3


@dataclass(frozen=True)
class SpeedTrack:
    """The speed over a record, without a tachometer."""

    #: window centres [s] (record time), shape (n,)
    time: NDArray
    #: speed at the window centres [Hz], shape (n,)
    speed_hz: NDArray
    #: its standard error from the phase fit (noise only) [Hz], shape (n,)
    speed_stderr_hz: NDArray
    #: speed at every sample [Hz], shape (n_samples,); NaN outside the tracked span
    sample_speed_hz: NDArray = field(repr=False)
    #: shaft angle at every sample [rad] (origin arbitrary: no keyphasor), shape (n_samples,); NaN outside
    angle: NDArray = field(repr=False)

    def __post_init__(self) -> None:
        n = self.time.shape
        if self.speed_hz.shape != n or self.speed_stderr_hz.shape != n:
            raise ValueError("speed_hz and speed_stderr_hz must have the shape of time")
        if self.angle.shape != self.sample_speed_hz.shape:
            raise ValueError("angle must have the shape of sample_speed_hz")


@dataclass(frozen=True)
class PlaneTrack:
    """One plane's 1X orbit versus time: forward/backward components, ellipse, phase."""

    #: plane name (``bottom``, ``top``)
    plane: str
    #: complex 1X displacement of x and of y [m], shape (n,)
    cx: NDArray
    #: complex 1X displacement of y [m], shape (n,)
    cy: NDArray
    #: phase of the forward 1X relative to the bottom-x 1X [deg], shape (n,); NaN without a bottom plane
    phase_deg: NDArray

    @property
    def forward(self) -> NDArray:
        """Forward whirl component ``R_f = (C_x + j C_y) / 2`` [m], complex, shape (n,)."""
        return (self.cx + 1j * self.cy) / 2.0

    @property
    def backward(self) -> NDArray:
        """Backward whirl component ``R_b = conj(C_x - j C_y) / 2`` [m], complex, shape (n,)."""
        return np.conj(self.cx - 1j * self.cy) / 2.0

    @property
    def semi_major(self) -> NDArray:
        """``|R_f| + |R_b|`` [m], shape (n,)."""
        return np.abs(self.forward) + np.abs(self.backward)

    @property
    def semi_minor(self) -> NDArray:
        """``||R_f| - |R_b||`` [m], shape (n,)."""
        return np.abs(np.abs(self.forward) - np.abs(self.backward))

    @property
    def precession(self) -> list[str]:
        """``"forward"`` or ``"reverse"`` at each instant (as ``Ellipse.precession``)."""
        return [ellipse(complex(a), complex(b)).precession for a, b in zip(self.cx, self.cy, strict=True)]


@dataclass(frozen=True)
class Track:
    """Order-tracked harmonics of every plane channel, and each plane's 1X orbit, versus speed."""

    #: the speed and angle used
    speed: SpeedTrack
    #: complex displacement harmonics ``D[i, h - 1, c]`` [m], shape (n, harmonics, n_channels)
    amplitudes: NDArray
    #: standard error of the real and of the imaginary part of each (white-noise least squares) [m]
    stderr: NDArray
    #: channel names in column order (x, y of each plane)
    channels: tuple[str, ...]
    #: plane name -> its 1X orbit versus time
    planes: Mapping[str, PlaneTrack]
    #: whirl mode of the two planes at each instant (empty with one plane)
    whirl_mode: list[str]
    #: every choice made (window, bandwidth, corrections, warnings)
    settings: dict[str, Any]

    def __post_init__(self) -> None:
        n = self.speed.time.shape[0]
        if self.amplitudes.shape[0] != n or self.amplitudes.shape != self.stderr.shape:
            raise ValueError("amplitudes and stderr must have shape (n, harmonics, n_channels)")

    @property
    def time(self) -> NDArray:
        """Tracked instants [s], shape (n,)."""
        return self.speed.time

    @property
    def speed_hz(self) -> NDArray:
        """Speed at the tracked instants [Hz], shape (n,)."""
        return self.speed.speed_hz

    def peak(self, plane: str) -> dict[str, float]:
        """The largest 1X semi-major axis of a plane and where it occurs.

        Parameters
        ----------
        plane : str
            ``bottom`` or ``top``.

        Returns
        -------
        dict
            ``semi_major_mm`` [mm], ``speed_hz`` [Hz], ``time_s`` [s].
        """
        a = self.planes[plane].semi_major
        i = int(np.argmax(a))
        return {
            "semi_major_mm": 1e3 * float(a[i]),
            "speed_hz": float(self.speed_hz[i]),
            "time_s": float(self.time[i]),
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict: the issue-14 contract (lengths in mm, phases in deg), plus extras."""
        planes: dict[str, Any] = {}
        for name, p in self.planes.items():
            planes[name] = {
                "semi_major_mm": (1e3 * p.semi_major).tolist(),
                "semi_minor_mm": (1e3 * p.semi_minor).tolist(),
                "phase_deg": [None if not np.isfinite(v) else float(v) for v in p.phase_deg],
                "precession": p.precession,
                "forward_mm": (1e3 * np.abs(p.forward)).tolist(),
                "backward_mm": (1e3 * np.abs(p.backward)).tolist(),
            }
        return {
            "time_s": self.time.tolist(),
            "speed_hz": self.speed_hz.tolist(),
            "speed_stderr_hz": self.speed.speed_stderr_hz.tolist(),
            "planes": planes,
            "peak": {name: self.peak(name) for name in self.planes},
            "whirl_mode": list(self.whirl_mode),
            "settings": self.settings,
        }


def _check_acc(acc: NDArray, sample_rate: float) -> None:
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
            f"{MIN_DURATION_S:g} s (and {DEFAULT_REVOLUTIONS} revolutions)"
        )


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
    _check_acc(acc, sample_rate)
    n = acc.shape[0]
    nper = min(round(RIDGE_WINDOW_S * sample_rate), n)
    hop = max(1, round(RIDGE_HOP_S * sample_rate))
    starts = np.arange(0, n - nper + 1, hop)
    nfft = 8 * nper
    freqs = np.fft.rfftfreq(nfft, 1.0 / sample_rate)
    inside = np.flatnonzero((freqs >= band[0]) & (freqs <= min(band[1], 0.45 * sample_rate)))
    if inside.size < 3:
        raise ParameterError(f"the band {band} Hz holds no frequency at {sample_rate:g} Hz")
    window = np.hanning(nper)
    centres = (starts + (nper - 1) / 2.0) / sample_rate
    spectra = np.empty((starts.size, inside.size))
    for i, s in enumerate(starts):
        seg = acc[s : s + nper]
        seg = seg - seg.mean(axis=0)
        power = np.sum(np.abs(np.fft.rfft(seg * window[:, None], nfft, axis=0)) ** 2, axis=1)
        spectra[i] = power[inside]
    floor = np.median(spectra, axis=1)
    fb = freqs[inside]
    speed = np.full(starts.size, np.nan)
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
        return centres, speed
    speed[first] = _parabola(spectra[first], k, fb)
    for order in (range(first + 1, starts.size), range(first - 1, -1, -1)):
        previous = speed[first]
        for i in order:  # follow the line: within RIDGE_JUMP of the last clear frame
            near = np.abs(fb - previous) <= RIDGE_JUMP * previous + 2.0 / RIDGE_WINDOW_S
            if not near.any():
                continue
            j = int(np.flatnonzero(near)[np.argmax(spectra[i][near])])
            if spectra[i][j] >= RIDGE_CLEAR * floor[i]:
                speed[i] = previous = _parabola(spectra[i], j, fb)
    return centres, speed


def _parabola(power: NDArray, k: int, freqs: NDArray) -> float:
    """Frequency of the peak at bin ``k`` refined by a parabola on the log power [Hz]."""
    if 0 < k < power.size - 1:
        a, b, c = np.log(power[k - 1 : k + 2] + 1e-300)
        den = a - 2 * b + c
        delta = float(np.clip(0.5 * (a - c) / den, -0.5, 0.5)) if den < 0 else 0.0
    else:
        delta = 0.0
    return float(freqs[k] + delta * (freqs[1] - freqs[0]))


def _weight(n: int, window: Window) -> NDArray:
    """Least-squares weights over a window of ``n`` samples: ``"hann"`` or ``"rectangular"`` [-]."""
    if window == "rectangular":
        return np.ones(n)
    return np.sin(np.pi * (np.arange(n) + 0.5) / n) ** 2


#: windows fitted at once (memory: windows x samples x columns)
BATCH = 256


def _gather(wins: list[tuple[int, int, float]], window: Window) -> tuple[NDArray, NDArray, NDArray]:
    """Sample indices (K, L) of a batch of windows, their weights (0 past a window's end), centres (K,)."""
    lo = np.array([a for a, _, _ in wins])
    length = np.array([b - a for a, b, _ in wins])
    span = int(length.max())
    pos = np.arange(span)[None, :]
    inside = pos < length[:, None]
    idx = lo[:, None] + np.where(inside, pos, 0)
    if window == "rectangular":
        weight = inside.astype(float)
    else:
        weight = np.where(inside, np.sin(np.pi * (pos + 0.5) / length[:, None]) ** 2, 0.0)
    return idx, weight, np.array([c for _, _, c in wins])


def _solve(design: NDArray, weight: NDArray, y: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Weighted least squares of a batch: coefficients (K, p, c), variance (K, c), covariance (K, p, p).

    The covariance is the sandwich ``G^-1 (X^T W^2 X) G^-1 / mean(w)`` with ``G = X^T W X``, times the
    weighted residual variance: the white-noise covariance of a weighted fit.
    """
    wd = design * weight[:, :, None]
    wdt = wd.transpose(0, 2, 1)
    inv = np.linalg.inv(wdt @ design)
    coef = inv @ (wdt @ y)
    resid = y - design @ coef
    n_eff = np.sum(weight > 0, axis=1)
    dof = np.maximum(n_eff - design.shape[2], 1)
    mean_w = np.sum(weight, axis=1) / n_eff
    var = np.sum(weight[:, :, None] * resid**2, axis=1) / dof[:, None] / mean_w[:, None]
    cov = inv @ ((wdt * weight[:, None, :]) @ design) @ inv
    return coef, var, cov


def _angle(t: NDArray, f: NDArray) -> NDArray:
    """Cumulative trapezoid of ``2 pi f`` over ``t`` [rad], starting at 0."""
    out = np.zeros_like(f)
    out[1:] = np.cumsum(np.pi * (f[1:] + f[:-1]) * np.diff(t))
    return out


def _windows(theta: NDArray, revolutions: int, step: int) -> list[tuple[int, int, float]]:
    """(first sample, end sample, centre angle) of each window of whole revolutions inside ``theta``."""
    rev = theta / (2.0 * np.pi)
    first, last = np.nanmin(rev), np.nanmax(rev)
    k0 = int(np.ceil(first))
    out = []
    k = k0
    valid = np.where(np.isfinite(rev), rev, -np.inf)
    while k + revolutions <= last:
        lo = int(np.searchsorted(valid, k, side="left"))
        hi = int(np.searchsorted(valid, k + revolutions, side="left"))
        if hi - lo >= 8:
            out.append((lo, hi, 2.0 * np.pi * (k + revolutions / 2.0)))
        k += step
    return out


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
        Refinement passes [-].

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
    _check_acc(acc, sample_rate)
    if int(revolutions) != revolutions or revolutions < 2:
        raise ParameterError(f"revolutions must be an integer >= 2, got {revolutions!r}")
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
    span = slice(lo, hi)
    ts = t[span]
    f = np.interp(ts, c_t, c_f)
    est_t, est_f, est_se, shift = (np.array([]) for _ in range(4))
    schedule = [min(2, revolutions), min(4, revolutions)] + [revolutions] * max(1, passes)
    for i_pass, revs in enumerate(schedule):
        theta = _angle(ts, f)
        wins = _windows(theta, revs, 1)
        if not wins:
            raise InputFormatError(
                f"the record is too short to track: fewer than {revolutions} revolutions in its "
                f"{n / sample_rate:.3g} s at about {np.nanmedian(c_f):.3g} Hz"
            )
        parts = []
        for k0 in range(0, len(wins), BATCH):
            idx, weight, centre = _gather(wins[k0 : k0 + BATCH], "hann")
            tc = np.interp(centre, theta, ts)  # the angle increases: the time of each window's centre
            tau = ts[idx] - tc[:, None]
            th = theta[idx] - centre[:, None]
            cos, sin = np.cos(th), np.sin(th)
            design = np.stack(
                [np.ones_like(tau), tau, cos, -sin, tau * cos, -tau * sin, np.cos(2 * th), -np.sin(2 * th)],
                axis=2,
            )
            coef, var, cov = _solve(design, weight, acc[lo + idx])
            cc = coef[:, 2] + 1j * coef[:, 3]
            dd = coef[:, 4] + 1j * coef[:, 5]
            mag2 = np.abs(cc) ** 2
            var_d = var * 0.5 * (cov[:, 4, 4] + cov[:, 5, 5])[:, None]
            w = np.where(mag2 > 0, mag2 / np.maximum(var_d, 1e-300), 0.0)
            dw = np.imag(dd * np.conj(cc)) / np.where(mag2 > 0, mag2, 1.0)  # Im(D / C) [rad/s]
            total = np.sum(w, axis=1)
            # the phase slope is the speed error of the angle used, on average over the window: the
            # estimate is the weighted mean speed used plus that error, at the weighted mean time
            sw = np.sum(weight, axis=1)
            t_w = np.sum(weight * ts[idx], axis=1) / sw
            f_used = np.sum(weight * f[idx], axis=1) / sw
            safe = np.where(total > 0, total, 1.0)
            f_new = f_used + np.where(total > 0, np.sum(w * dw, axis=1) / safe, 0.0) / (2.0 * np.pi)
            se = np.where(total > 0, 1.0 / np.sqrt(safe) / (2.0 * np.pi), np.inf)
            parts.append((t_w, f_new, se, f_new - np.interp(t_w, ts, f)))
        est_t, est_f, est_se, shift = (np.concatenate([q[j] for q in parts]) for j in range(4))
        f = np.interp(ts, est_t, est_f)
        if i_pass == len(schedule) - 1:
            break
    converged = np.abs(shift) <= CONVERGED * est_f  # windows at the ends the passes did not settle
    if not converged.any():
        raise InputFormatError("the speed could not be tracked: the phase fit did not settle in any window")
    est_t, est_f, est_se = est_t[converged], est_f[converged], est_se[converged]
    theta = _angle(ts, f)
    sample_speed = np.full(n, np.nan)
    angle = np.full(n, np.nan)
    sample_speed[span], angle[span] = f, theta
    return SpeedTrack(
        time=est_t, speed_hz=est_f, speed_stderr_hz=est_se, sample_speed_hz=sample_speed, angle=angle
    )


def _tilt(amps: NDArray, var: NDArray, f: NDArray, spacing: float) -> None:
    """Remove the gravity tilt per harmonic in place (as ``pipeline.harmonic_displacement``).

    ``amps``, ``var``: shape (..., harmonics, 4) (columns bottom-x, bottom-y, top-x, top-y); ``f``: the
    harmonics' frequencies [Hz], shape (..., harmonics).
    """
    k = -G_N / (spacing * (2.0 * np.pi * f) ** 2)
    for axis in (0, 1):
        b, t = amps[..., axis].copy(), amps[..., 2 + axis].copy()
        vb, vt = var[..., axis].copy(), var[..., 2 + axis].copy()
        amps[..., axis], amps[..., 2 + axis] = b + k * (t - b), t + k * (t - b)
        var[..., axis] = (1 - k) ** 2 * vb + k**2 * vt
        var[..., 2 + axis] = k**2 * vb + (1 + k) ** 2 * vt


def order_track(
    acc: NDArray,
    sample_rate: float,
    speed: SpeedTrack,
    *,
    revolutions: int = DEFAULT_REVOLUTIONS,
    step: int = 1,
    harmonics: int = DEFAULT_HARMONICS,
    correction: ChainCorrection | None = None,
    tilt_spacing: float | None = None,
    window: Window = "hann",
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Order tracking: displacement harmonics of every channel per window of whole revolutions.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2].
    sample_rate : float
        [Hz].
    speed : SpeedTrack
        The speed and angle, from :func:`track_speed`.
    revolutions : int, optional
        Revolutions per window [-] (equivalent noise bandwidth ``1/revolutions`` orders).
    step : int, optional
        Revolutions between windows [-].
    harmonics : int, optional
        Orders ``h = 1 ... harmonics`` fitted [-].
    correction : ChainCorrection, optional
        The chain response and channel delays to divide out at ``h f``.
    tilt_spacing : float, optional
        Vertical distance between the bottom and top planes [m] (columns bottom-x, bottom-y, top-x,
        top-y); None skips the gravity-tilt correction.
    window : {"hann", "rectangular"}, optional
        Least-squares weights over each window.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray, numpy.ndarray)
        Window centres [s from the first sample], shape (n,); speed there [Hz], shape (n,); complex
        displacement amplitudes [m], shape (n, harmonics, n_channels); their standard errors [m].
    """
    if window not in ENBW:
        raise ParameterError(f"window must be one of {', '.join(ENBW)}, got {window!r}")
    if int(step) != step or step < 1:
        raise ParameterError(f"step must be an integer >= 1, got {step!r}")
    if int(harmonics) != harmonics or harmonics < 1:
        raise ParameterError(f"harmonics must be an integer >= 1, got {harmonics!r}")
    n, n_ch = acc.shape
    t = np.arange(n) / sample_rate
    ok = np.isfinite(speed.angle)
    idx = np.flatnonzero(ok)
    theta, f_s = speed.angle[idx], speed.sample_speed_hz[idx]
    ts = t[idx]
    dfdt = np.gradient(f_s, ts) if ts.size > 1 else np.zeros_like(ts)
    wins = _windows(theta, revolutions, step)
    if not wins:
        raise InputFormatError(f"the record is too short to track: fewer than {revolutions} revolutions")
    hs = np.arange(1, harmonics + 1)
    response = None if correction is None else correction.response
    delays = None if correction is None else correction.delays
    at = np.interp([c for _, _, c in wins], theta, ts)
    keep = [win for win, t_c in zip(wins, at, strict=True) if speed.time[0] <= t_c <= speed.time[-1]]
    if not keep:  # only where the speed settled
        raise InputFormatError(f"the record is too short to track: fewer than {revolutions} revolutions")
    wins = keep
    parts = []
    for k0 in range(0, len(wins), BATCH):
        sel, weight, centre = _gather(wins[k0 : k0 + BATCH], window)
        tc = np.interp(centre, theta, ts)
        fc = np.interp(tc, ts, f_s)
        th = theta[sel] - centre[:, None]
        w = 2.0 * np.pi * f_s[sel]
        wdot = 2.0 * np.pi * dfdt[sel]
        cols = [np.ones_like(th), ts[sel] - tc[:, None]]
        for h in hs:
            g = (1j * h * wdot - (h * w) ** 2) * np.exp(1j * h * th)  # d^2/dt^2 of e^{j h theta}
            cols += [g.real, -g.imag]
        coef, var, cov = _solve(np.stack(cols, axis=2), weight, acc[idx[sel]])
        diag = np.diagonal(cov, axis1=1, axis2=2)
        d = coef[:, 2::2] + 1j * coef[:, 3::2]  # (K, harmonics, n_ch), phase relative to the centre angle
        d = d * np.exp(-1j * hs[None, :] * centre[:, None])[:, :, None]  # relative to the angle's origin
        v = var[:, None, :] * (0.5 * (diag[:, 2::2] + diag[:, 3::2]))[:, :, None]
        fh = hs[None, :] * fc[:, None]  # (K, harmonics) [Hz]
        factor = (
            np.ones(fh.shape, dtype=complex) if response is None else response(fh.ravel()).reshape(fh.shape)
        )
        per = np.repeat(factor[:, :, None], n_ch, axis=2)
        if delays is not None:
            for c, delay in enumerate(delays):
                if delay:
                    per[:, :, c] *= np.exp(-2j * np.pi * fh * delay)  # calibrate.delay_correction
        d = d * per
        v = v * np.abs(per) ** 2
        if tilt_spacing is not None and n_ch == 4:
            _tilt(d, v, fh, tilt_spacing)
        parts.append((tc, fc, d, np.sqrt(v)))
    times, speeds, amps, errs = (np.concatenate([q[j] for q in parts]) for j in range(4))
    return times, speeds, amps, errs


def track_record(
    record: Record,
    *,
    revolutions: int = DEFAULT_REVOLUTIONS,
    step: int = 1,
    harmonics: int = DEFAULT_HARMONICS,
    band: tuple[float, float] = DEFAULT_BAND,
    correct_chain: bool = True,
    correct_tilt: bool = True,
    window: Window = "hann",
    thresholds: WhirlThresholds | None = None,
    source: str = "record",
) -> Track:
    """Order-track a record whose speed changes: speed, 1X/2X per channel, each plane's 1X orbit.

    Parameters
    ----------
    record : Record
        Accelerations of the planes (``bottom-x``, ``bottom-y``, ``top-x``, ``top-y``).
    revolutions : int, optional
        Revolutions per window [-]; the bandwidth is ``1/revolutions`` orders.
    step : int, optional
        Revolutions between tracked instants [-].
    harmonics : int, optional
        Orders tracked [-].
    band : (float, float), optional
        Where the 1X line is looked for [Hz].
    correct_chain : bool, optional
        Divide out the record's analog chain and the channels' delays.
    correct_tilt : bool, optional
        Remove the gravity component of the tilt (needs both planes and their heights).
    window : {"hann", "rectangular"}, optional
        Least-squares weights over each window (Hann: side lobes at -31 dB, bandwidth 1.5x).
    thresholds : WhirlThresholds, optional
        Where the whirl-mode words change.
    source : str, optional
        Name of the input for messages.

    Returns
    -------
    Track
        Times in record time [s].

    Raises
    ------
    InputFormatError
        For a record with no plane, gaps, no clear 1X, or too short to track.
    """
    selection: PlaneSelection = select_planes(record, source)
    acc = calibrated_acceleration(record, selection, source)
    try:
        speed = track_speed(acc, record.sample_rate, revolutions=revolutions, band=band)
    except InputFormatError as err:
        raise InputFormatError(f"{source}: {err}") from err
    correction = chain_correction(record, selection, enabled=correct_chain)
    spacing = selection.spacing if (correct_tilt and len(selection.planes) == 2) else None
    times, speeds, amps, errs = order_track(
        acc,
        record.sample_rate,
        speed,
        revolutions=revolutions,
        step=step,
        harmonics=harmonics,
        correction=correction,
        tilt_spacing=spacing,
        window=window,
    )
    t0 = record.start_time
    se_speed = np.interp(times, speed.time, speed.speed_stderr_hz)
    tracked = SpeedTrack(
        time=times + t0,
        speed_hz=speeds,
        speed_stderr_hz=se_speed,
        sample_speed_hz=speed.sample_speed_hz,
        angle=speed.angle,
    )
    reference = amps[:, 0, 0]
    planes: dict[str, PlaneTrack] = {}
    for i, plane in enumerate(selection.planes):
        cx, cy = amps[:, 0, 2 * i], amps[:, 0, 2 * i + 1]
        rf = (cx + 1j * cy) / 2.0
        if "bottom" in selection.planes:
            safe = np.where(reference != 0, reference, 1.0)
            phase = np.where(reference != 0, np.degrees(np.angle(rf / safe)), np.nan)
        else:
            phase = np.full(cx.shape, np.nan)
        planes[plane] = PlaneTrack(plane=plane, cx=cx, cy=cy, phase_deg=phase)
    modes: list[str] = []
    enbw = ENBW[window]
    if len(planes) == 2:
        modes = [
            whirl_mode(complex(b), complex(t), thresholds)
            for b, t in zip(planes["bottom"].forward, planes["top"].forward, strict=True)
        ]
    settings: dict[str, Any] = {
        "method": "angle-domain least squares per window of whole revolutions",
        "revolutions": int(revolutions),
        "step_revolutions": int(step),
        "harmonics": int(harmonics),
        "window": window,
        "bandwidth_orders": enbw / revolutions,
        "bandwidth_hz_at_median_speed": enbw * float(np.median(speeds)) / revolutions,
        "speed": "short-time spectrum ridge refined by a local phase fit (no tachometer)",
        "ridge_window_s": RIDGE_WINDOW_S,
        "band_hz": list(band),
        "chain_corrected": correction.chain is not None,
        "tilt_corrected": spacing is not None,
        "channels": [record.channels[c].name for c in selection.columns],
        "warnings": [],
    }
    return Track(
        speed=tracked,
        amplitudes=amps,
        stderr=errs,
        channels=tuple(settings["channels"]),
        planes=planes,
        whirl_mode=modes,
        settings=settings,
    )


def vold_kalman(signal: NDArray, angle: NDArray, sample_rate: float, bandwidth_hz: float) -> NDArray:
    """Second-generation Vold-Kalman filter: the complex envelope of one order, given the shaft angle.

    Solves ``min sum (y - Re(x e^{j theta}))^2 + r^2 sum |x_i - 2 x_{i+1} + x_{i+2}|^2`` for the
    envelope ``x`` of every sample at once (one sparse linear system per channel): the data equation plus a
    second-order structural equation (a smooth envelope). Used to check the angle-domain least squares of
    :func:`order_track` (``tests/signal/test_track.py``); ``bench track`` does not use it.

    Parameters
    ----------
    signal : numpy.ndarray, shape (n_samples,) or (n_samples, n_channels)
        The signal [any unit].
    angle : numpy.ndarray, shape (n_samples,)
        The order's angle ``h theta`` at each sample [rad].
    sample_rate : float
        [Hz].
    bandwidth_hz : float
        Half-width of the envelope filter at -3 dB [Hz]: ``r^2 (2 - 2 cos(2 pi B / fs))^2 = sqrt(2) - 1``.

    Returns
    -------
    numpy.ndarray, complex, shape of ``signal``
        Envelope ``x`` with ``signal ~ Re(x e^{j angle})`` [unit of signal].

    References
    ----------
    Vold, H. & Leuridan, J. (1993), SAE 931288; Tuma, J. (2005), "Setting the passband width in the
    Vold-Kalman order tracking filter", ICSV12.
    """
    import scipy.sparse
    import scipy.sparse.linalg

    y = np.asarray(signal, dtype=float)
    single = y.ndim == 1
    y2 = y[:, None] if single else y
    n = y2.shape[0]
    if angle.shape != (n,):
        raise ParameterError(f"angle must have shape ({n},), got {angle.shape}")
    if not (0 < bandwidth_hz < sample_rate / 4):
        raise ParameterError(f"bandwidth must be between 0 and {sample_rate / 4:g} Hz, got {bandwidth_hz!r}")
    r = np.sqrt(np.sqrt(2.0) - 1.0) / (2.0 - 2.0 * np.cos(2.0 * np.pi * bandwidth_hz / sample_rate))
    c, s = np.cos(angle), np.sin(angle)
    d2 = scipy.sparse.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(n - 2, n))
    smooth = (r**2) * (d2.T @ d2)
    normal = scipy.sparse.bmat(
        [
            [scipy.sparse.diags(c * c) + smooth, scipy.sparse.diags(-c * s)],
            [scipy.sparse.diags(-c * s), scipy.sparse.diags(s * s) + smooth],
        ],
        format="csc",
    )
    solve = scipy.sparse.linalg.factorized(normal)
    out = np.empty(y2.shape, dtype=complex)
    for k in range(y2.shape[1]):
        uv = solve(np.concatenate([c * y2[:, k], -s * y2[:, k]]))
        out[:, k] = uv[:n] + 1j * uv[n:]
    return out[:, 0] if single else out
