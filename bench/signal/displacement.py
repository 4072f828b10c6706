"""Stages 3-6 of the orbit pipeline: the 1X speed, the high-pass corner, the chain undone, displacement.

From the calibrated acceleration (:mod:`bench.signal.planes`): :func:`one_times_speed` (estimated or
given), :func:`highpass_corner`, :func:`chain_correction` (the record's analog chain and channel
delays), then the two routes to displacement: :func:`displacement` (the double integration of the
whole signal, for the direct orbit and Smax) and :func:`harmonic_displacement` (the synchronous
harmonics fitted on the acceleration and divided by ``-(h omega)^2`` exactly).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from bench.analog import AnalogChain
from bench.errors import ParameterError
from bench.records import Record
from bench.signal import calibrate, integrate
from bench.signal.planes import PlaneSelection
from bench.signal.speed import SpeedEstimate, estimate_speed
from bench.signal.synchronous import fit_synchronous
from bench.units import G_N

__all__ = [
    "HIGHPASS_RATIO",
    "MIN_FIT_REVOLUTIONS",
    "ChainCorrection",
    "OneTimes",
    "chain_correction",
    "displacement",
    "harmonic_displacement",
    "highpass_corner",
    "one_times_speed",
]

#: default high-pass corner as a fraction of the 1X frequency (``f_1X / 5``: 2.6 Hz at 13 Hz) [-]
HIGHPASS_RATIO = 0.2

#: fewest revolutions of a given ``--speed`` the record must hold for a 1X fit [1]
MIN_FIT_REVOLUTIONS = 3
#: longest zero pad of the high-pass, in record lengths: a corner whose pads are longer is refused (a
#: ``--highpass 1e-9Hz`` asked for pads of 3e12 samples and ended in "out of memory") [1]
MAX_PAD_RECORDS = 100


def one_times_speed(
    acc: NDArray, sample_rate: float, *, speed: float | None, band: tuple[float, float], harmonics: int
) -> SpeedEstimate:
    """Stage 3: the 1X frequency, estimated from the data or as given (checked against Nyquist).

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2].
    sample_rate : float
        [Hz].
    speed : float or None
        The 1X frequency given (``--speed``) [Hz]; None to estimate it (:func:`estimate_speed`).
    band : (float, float)
        Where to look for the 1X line [Hz]; with a given ``speed`` only recorded.
    harmonics : int
        Harmonics of the sine-fit model [-]; with a given ``speed`` only recorded.

    Returns
    -------
    SpeedEstimate

    Raises
    ------
    ParameterError
        If a given ``speed`` is not strictly between 0 and the Nyquist frequency, or the record holds
        fewer than :data:`MIN_FIT_REVOLUTIONS` revolutions of it.
    """
    if speed is None:
        return estimate_speed(acc, sample_rate, band=band, harmonics=harmonics)
    if not (np.isfinite(speed) and 0 < speed < sample_rate / 2):
        raise ParameterError(f"--speed must be between 0 and {sample_rate / 2:g} Hz, got {speed:g} Hz")
    if speed * acc.shape[0] / sample_rate < MIN_FIT_REVOLUTIONS:
        raise ParameterError(
            f"--speed {speed:g} Hz gives {speed * acc.shape[0] / sample_rate:.3g} revolutions in the record; "
            f"a 1X fit needs at least {MIN_FIT_REVOLUTIONS}"
        )
    return SpeedEstimate(speed, float("nan"), "given", band, harmonics, acc.shape[0])


def highpass_corner(speed_hz: float, highpass: float | None) -> float:
    """Stage 4: the high-pass corner [Hz], ``HIGHPASS_RATIO x f_1X`` unless given; below the 1X.

    Parameters
    ----------
    speed_hz : float
        1X frequency [Hz].
    highpass : float or None
        The corner asked for (``--highpass``) [Hz]; None for the default ratio.

    Raises
    ------
    ParameterError
        If the corner is not finite and strictly between 0 and ``speed_hz``.
    """
    fc = HIGHPASS_RATIO * speed_hz if highpass is None else float(highpass)
    if not (np.isfinite(fc) and 0 < fc < speed_hz):
        raise ParameterError(
            f"--highpass must be between 0 and the 1X frequency {speed_hz:.3f} Hz, got {fc:g} Hz"
        )
    return fc


def _check_pads(highpass: float, sample_rate: float, n: int, order: int) -> None:
    """Refuse a corner so low that the high-pass's zero pads (:func:`~bench.signal.integrate.pad_samples`)
    would exceed :data:`MAX_PAD_RECORDS` record lengths."""
    pad = 0.75 * order / highpass * sample_rate  # float: a denormal corner must not overflow an int
    if pad > MAX_PAD_RECORDS * max(n, 1):
        lowest = 0.75 * order * sample_rate / (MAX_PAD_RECORDS * max(n, 1))
        raise ParameterError(
            f"--highpass {highpass:g} Hz is far below what a {n / sample_rate:g} s record resolves: its zero "
            f"pads would be {pad:.3g} samples, {pad / max(n, 1):.3g} times the record; give at least "
            f"{lowest:.3g} Hz"
        )


@dataclass(frozen=True)
class ChainCorrection:
    """What is undone of the acquisition: the record's analog chain and each channel's delay."""

    #: the chain undone (None: unknown or not corrected)
    chain: AnalogChain | None
    #: per channel in processing order, the sampling delay undone [s] (None: not corrected)
    delays: list[float] | None

    @property
    def response(self) -> integrate.Correction | None:
        """Spectrum multiplier undoing the chain, or None."""
        return None if self.chain is None else calibrate.response_correction(self.chain)


def chain_correction(record: Record, selection: PlaneSelection, *, enabled: bool) -> ChainCorrection:
    """Stage 5: the corrections the record allows (:attr:`Record.chain`, channel delays).

    Parameters
    ----------
    record : Record
        The record; its analog chain and the channels' sampling delays [s] are used.
    selection : PlaneSelection
        The planes' columns, from :func:`select_planes`.
    enabled : bool
        False corrects nothing (both fields None).

    Returns
    -------
    ChainCorrection
    """
    if not enabled:
        return ChainCorrection(chain=None, delays=None)
    return ChainCorrection(chain=record.chain, delays=[record.channels[c].delay for c in selection.columns])


def _apply_corrections(acc: NDArray, sample_rate: float, correction: ChainCorrection, pad: int) -> NDArray:
    """Undo the chain's response and the channels' delays on the padded acceleration (time route only)."""
    response, delays = correction.response, correction.delays
    if response is None and not (delays is not None and any(delays)):
        return acc
    n, n_ch = acc.shape
    m = scipy.fft.next_fast_len(n + 2 * pad, real=True)
    f = np.fft.rfftfreq(m, 1.0 / sample_rate)
    common = np.ones(f.size, dtype=complex) if response is None else response(f)
    out = np.empty((n, n_ch))
    for c in range(n_ch):
        mean = acc[:, c].mean()
        x = np.zeros(m)
        x[pad : pad + n] = acc[:, c] - mean
        spec = scipy.fft.rfft(x) * common
        if delays is not None and delays[c]:
            spec *= calibrate.delay_correction(f, delays[c])
        out[:, c] = scipy.fft.irfft(spec, m)[pad : pad + n] + mean
    return out


def displacement(
    acc: NDArray,
    sample_rate: float,
    *,
    method: integrate.Method,
    highpass: float,
    order: int,
    taper: float,
    correction: ChainCorrection,
    tilt_spacing: float | None,
) -> NDArray:
    """Stage 6: double integration by the chosen route, then the gravity-tilt correction.

    Both routes add the double integral of the one tilt term
    (:func:`~bench.signal.calibrate.gravity_tilt_acceleration`), integrated by the frequency route's
    kernel: in the spectrum, in the same pass, on the frequency route
    (:func:`~bench.signal.calibrate.gravity_tilt_hook`); after the integration on the time route
    (:func:`~bench.signal.calibrate.correct_gravity_tilt`). Applied when ``tilt_spacing`` is given and the
    columns are ``bottom-x, bottom-y, top-x, top-y``.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2], from :func:`calibrated_acceleration`.
    sample_rate : float
        [Hz].
    method : {"frequency", "time"}
        The integration route (:func:`~bench.signal.integrate.integrate_frequency` or
        :func:`~bench.signal.integrate.integrate_time`).
    highpass : float
        Corner of the high-pass [Hz], from :func:`highpass_corner`.
    order : int
        Butterworth order of the high-pass [-].
    taper : float
        Tukey fraction [-].
    correction : ChainCorrection
        The chain response and channel delays to undo, from :func:`chain_correction`.
    tilt_spacing : float or None
        Vertical distance between the bottom and top planes [m]; None skips the tilt correction.

    Returns
    -------
    numpy.ndarray, shape (n_samples, n_channels)
        Displacement [m].
    """
    _check_pads(highpass, sample_rate, acc.shape[0], order)
    options: dict[str, Any] = {"highpass": highpass, "order": order, "taper": taper}
    if method == "frequency":
        tilt = tilt_spacing is not None
        return integrate.integrate_frequency(
            acc,
            sample_rate,
            **options,
            response=correction.response,
            delays=correction.delays,
            groups=[(0, 2), (1, 3)] if tilt else None,
            group_hook=calibrate.gravity_tilt_hook(tilt_spacing) if tilt_spacing is not None else None,
        )
    else:
        pad = integrate.pad_samples(highpass, sample_rate, order)
        disp = integrate.integrate_time(
            _apply_corrections(acc, sample_rate, correction, pad), sample_rate, **options
        )
    if tilt_spacing is not None:

        def integrate_one(a: NDArray) -> NDArray:
            return integrate.integrate_frequency(a[:, None], sample_rate, **options)[:, 0]

        for axis in (0, 1):
            b, t = calibrate.correct_gravity_tilt(
                disp[:, axis], disp[:, 2 + axis], tilt_spacing, integrate_one
            )
            disp[:, axis], disp[:, 2 + axis] = b, t
    return disp


@dataclass(frozen=True)
class OneTimes:
    """The synchronous harmonics of each plane channel as displacement, with standard errors."""

    #: complex displacement amplitudes [m], shape (harmonics, channels in processing order)
    amplitudes: NDArray
    #: standard error of the real and of the imaginary part of each amplitude [m], same shape
    stderr: NDArray


def harmonic_displacement(
    acc: NDArray,
    sample_rate: float,
    speed_hz: float,
    *,
    start_time: float,
    harmonics: int,
    correction: ChainCorrection,
    tilt_spacing: float | None,
) -> OneTimes:
    """Stage 6b: the harmonics fitted on the calibrated acceleration, turned into displacement exactly.

    The fit (:func:`~bench.signal.synchronous.fit_synchronous`, whole record, no high-pass) gives each
    harmonic ``A_h`` of the acceleration; the displacement is ``D_h = -A_h / (h omega)^2`` (the double
    integral of ``exp(j h omega t)``), with the chain's response and the channel's delay divided out at
    ``h f`` and the gravity tilt removed per harmonic, ``d = D - g / (L (h omega)^2) (D_top - D_bottom)``
    (:func:`~bench.signal.calibrate.correct_gravity_tilt` in closed form). Errors follow linearly.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2], from :func:`calibrated_acceleration`.
    sample_rate : float
        [Hz].
    speed_hz : float
        1X frequency ``f`` [Hz].
    start_time : float
        Time of the first sample [s]; the phases refer to ``t = 0``.
    harmonics : int
        Number of harmonics ``h = 1 ... harmonics`` [-].
    correction : ChainCorrection
        The chain response and channel delays to divide out, from :func:`chain_correction`.
    tilt_spacing : float or None
        Vertical distance ``L`` between the bottom and top planes [m]; None skips the tilt correction.

    Returns
    -------
    OneTimes
        Complex displacement amplitudes and their standard errors [m], shape (harmonics, n_channels).
    """
    fit = fit_synchronous(acc, sample_rate, speed_hz, start_time=start_time, harmonics=harmonics)
    f = speed_hz * np.arange(1, harmonics + 1)
    factor = (-1.0 / (2.0 * np.pi * f) ** 2).astype(complex)
    if correction.response is not None:
        factor = factor * correction.response(f)
    per_channel = np.repeat(factor[:, None], acc.shape[1], axis=1)
    if correction.delays is not None:
        for c, delay in enumerate(correction.delays):
            if delay:
                per_channel[:, c] *= calibrate.delay_correction(f, delay)
    amps = fit.amplitudes * per_channel
    var = (fit.stderr * np.abs(per_channel)) ** 2
    if tilt_spacing is not None:
        k = -G_N / (tilt_spacing * (2.0 * np.pi * f) ** 2)  # Eq. of correct_gravity_tilt, per harmonic
        for axis in (0, 1):
            b, t = amps[:, axis].copy(), amps[:, 2 + axis].copy()
            vb, vt = var[:, axis].copy(), var[:, 2 + axis].copy()
            amps[:, axis], amps[:, 2 + axis] = b + k * (t - b), t + k * (t - b)
            var[:, axis] = (1 - k) ** 2 * vb + k**2 * vt
            var[:, 2 + axis] = k**2 * vb + (1 + k) ** 2 * vt
    return OneTimes(amplitudes=amps, stderr=np.sqrt(var))
