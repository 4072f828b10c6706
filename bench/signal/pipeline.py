"""The orbit pipeline on a record: calibrate, estimate the speed, integrate twice, fit, measure, classify.

:func:`record_orbits` is what ``bench orbits`` calls; each stage is a function of
:mod:`~bench.signal.calibrate`, :mod:`~bench.signal.speed`, :mod:`~bench.signal.integrate` and
:mod:`~bench.signal.orbits`, and every choice made is stored in :attr:`Orbits.settings`. The pipeline knows
nothing of the machine model: it reads only the record (samples, channel names, units, sensitivities,
axes, positions, delays, and its typed chain and geometry), so a lab export is processed exactly like a
simulation. Each stage is a short function returning a small result (:func:`select_planes`,
:func:`calibrated_acceleration`, :func:`one_times_speed`, :func:`highpass_corner`,
:func:`chain_correction`, :func:`harmonic_displacement`, :func:`displacement`, :func:`plane_orbits`,
:func:`two_plane_whirl`). The harmonics (the 1X ellipse, phases, whirl mode) are fitted on the calibrated
acceleration over the whole record, with standard errors; the double integration gives the direct orbit
and Smax on the kept window.

References
----------
Campos & Nicoletti (2014), section 3 and Figs. 8, 11, DOI 10.1007/s40430-014-0161-1. ``docs/orbits.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from bench.analog import AnalogChain
from bench.errors import InputFormatError, ParameterError
from bench.records import Record
from bench.signal import calibrate, integrate
from bench.signal.orbits import (
    DEFAULT_HARMONICS,
    Orbits,
    PlaneOrbit,
    WhirlMode,
    WhirlThresholds,
    ellipse,
    node_height,
    peak_to_peak,
    smax_pk,
    whirl_mode,
)
from bench.signal.speed import DEFAULT_BAND, SpeedEstimate, estimate_speed
from bench.signal.synchronous import fit_synchronous
from bench.units import G_N

__all__ = [
    "HIGHPASS_RATIO",
    "PLANES",
    "ChainCorrection",
    "OneTimes",
    "PlaneSelection",
    "TwoPlaneWhirl",
    "calibrated_acceleration",
    "chain_correction",
    "displacement",
    "harmonic_displacement",
    "highpass_corner",
    "one_times_speed",
    "plane_orbits",
    "record_orbits",
    "select_planes",
    "two_plane_whirl",
    "window_warnings",
]

#: measurement planes and their channels
PLANES = ("bottom", "top")
#: default high-pass corner as a fraction of the 1X frequency (``f_1X / 5``: 2.6 Hz at 13 Hz) [-]
HIGHPASS_RATIO = 0.2


#: fewer revolutions than this in the kept window are warned about
MIN_REVOLUTIONS = 20


@dataclass(frozen=True)
class PlaneSelection:
    """Which columns of a record make the measurement planes, and where the planes are."""

    #: plane name -> (column of x, column of y) in the record, bottom first
    planes: Mapping[str, tuple[int, int]]
    #: plane heights above point A [m], for the planes whose height is known
    heights: Mapping[str, float]

    @property
    def columns(self) -> list[int]:
        """Record columns in processing order: x, y of each plane."""
        return [c for pair in self.planes.values() for c in pair]

    @property
    def spacing(self) -> float | None:
        """Height of the top plane above the bottom one [m], when both are known and differ."""
        if len(self.heights) == 2 and self.heights["top"] != self.heights["bottom"]:
            return self.heights["top"] - self.heights["bottom"]
        return None


def select_planes(record: Record, source: str = "record") -> PlaneSelection:
    """Stage 1: the complete planes (``<plane>-x`` and ``<plane>-y``) and their heights.

    Heights come from the channels' positions, else from :attr:`Record.geometry`.

    Parameters
    ----------
    record : Record
        The record, channels named as in the glossary.
    source : str, optional
        Name of the input (file) for error messages.

    Returns
    -------
    PlaneSelection

    Raises
    ------
    InputFormatError
        If the record has no complete plane.
    """
    names = record.channel_names
    planes: dict[str, tuple[int, int]] = {}
    for plane in PLANES:
        x, y = f"{plane}-x", f"{plane}-y"
        if x in names and y in names:
            planes[plane] = (names.index(x), names.index(y))
    if not planes:
        raise InputFormatError(
            f"{source}: no measurement plane: orbits need channels bottom-x and bottom-y and/or top-x and "
            f"top-y; the record has {', '.join(names) or 'none'} (name them with --channels MAP)"
        )
    heights: dict[str, float] = {}
    for plane, cols in planes.items():
        pos = [record.channels[c].position for c in cols]
        stated = None if record.geometry is None else record.geometry.height(plane)
        if all(p is not None for p in pos):
            heights[plane] = float(np.mean([p[2] for p in pos if p is not None]))
        elif stated is not None:
            heights[plane] = stated
    return PlaneSelection(planes=planes, heights=heights)


def calibrated_acceleration(record: Record, selection: PlaneSelection, source: str = "record") -> NDArray:
    """Stage 2: the planes' channels as acceleration along the nominal axes [m/s^2], gap-free.

    Parameters
    ----------
    record : Record
        The record (codes, volts or accelerations, with each channel's unit and sensitivity).
    selection : PlaneSelection
        The planes' columns, from :func:`select_planes`.
    source : str, optional
        Name of the input (file) for error messages.

    Returns
    -------
    numpy.ndarray, shape (n_samples, 2 n_planes)
        Acceleration [m/s^2], columns in processing order (x, y of each plane).

    Raises
    ------
    InputFormatError
        For a unit that is not an acceleration or voltage, empty/non-finite samples, or a constant
        (all-zero) channel.
    """
    cols = selection.columns
    data = record.data if cols == list(range(record.data.shape[1])) else record.data[:, cols]
    channels = [record.channels[c] for c in cols]
    acc = calibrate.to_acceleration(data, channels, [0, 1] * len(selection.planes), source=source)
    bad = ~np.isfinite(acc)
    if bad.any():
        c = int(np.flatnonzero(bad.any(axis=0))[0])
        first = int(np.flatnonzero(bad[:, c])[0])
        raise InputFormatError(
            f"{source}: channel {channels[c].name} has {int(bad[:, c].sum())} empty or non-finite samples "
            f"(the first at sample {first}, t = {record.time[first]:g} s); the orbit pipeline needs gap-free "
            "channels: cut the record to a clean stretch or fill the gap"
        )
    flat = np.ptp(acc, axis=0) == 0
    if flat.any():  # an all-zero (or constant) channel holds no 1X: no orbit, no whirl mode for nothing
        raise InputFormatError(
            f"{source}: channel {channels[int(np.flatnonzero(flat)[0])].name} is constant (every sample "
            "equal): no 1X found, no orbit to compute"
        )
    return acc


#: fewest revolutions of a given ``--speed`` the record must hold for a 1X fit [1]
MIN_FIT_REVOLUTIONS = 3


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


def window_warnings(
    n_samples: int, sample_rate: float, window: slice, *, highpass: float, taper: float, speed: SpeedEstimate
) -> list[str]:
    """Stage 7: what limits the accuracy of the kept window (short record, few revolutions, band edge).

    Parameters
    ----------
    n_samples : int
        Length of the record [samples].
    sample_rate : float
        [Hz].
    window : slice
        The kept window, from :func:`~bench.signal.integrate.kept_window`.
    highpass : float
        Corner of the high-pass [Hz].
    taper : float
        Tukey fraction [-].
    speed : SpeedEstimate
        The 1X estimate; its band edge is checked unless it was given.

    Returns
    -------
    list of str
        One sentence per limitation; empty when none applies.
    """
    warnings = []
    f1 = speed.speed_hz
    wanted_edge = max(int(np.ceil(taper / 2.0 * n_samples)), int(np.ceil(sample_rate / highpass)))
    revolutions = (window.stop - window.start) / sample_rate * f1
    if window.start < wanted_edge:
        warnings.append(
            f"record too short for the high-pass at {highpass:.3g} Hz: only {window.start} of the "
            f"{wanted_edge} edge samples could be dropped, so its transient reaches the kept window: Smax "
            "and the direct orbit are below the stated 1 % (the 1X ellipse, fitted on the acceleration, is "
            "not affected); record longer or raise --highpass"
        )
    if revolutions < MIN_REVOLUTIONS:
        warnings.append(
            f"the kept window holds {revolutions:.1f} revolutions (fewer than {MIN_REVOLUTIONS}); the stated "
            "accuracy is for 3 s records at 1 kHz (about 29 revolutions at 13 Hz)"
        )
    if speed.method != "given":
        lo, hi = speed.band_hz
        if not lo <= f1 <= hi:
            warnings.append(f"the speed {f1:.3f} Hz lies outside the search band {lo:g}-{hi:g} Hz")
        elif min(f1 - lo, hi - f1) < 2 * sample_rate / n_samples:
            warnings.append(f"the speed {f1:.3f} Hz lies at the edge of the search band {lo:g}-{hi:g} Hz")
    return warnings


def plane_orbits(kept: NDArray, one_times: OneTimes, selection: PlaneSelection) -> dict[str, PlaneOrbit]:
    """Stage 8: each plane's orbit from the kept displacement and its harmonic amplitudes.

    Phases are relative to bottom-x 1X (NaN without the bottom plane, the JSON contract's reference).

    Parameters
    ----------
    kept : numpy.ndarray, shape (n_kept, n_channels)
        Displacement on the kept window [m], columns in processing order.
    one_times : OneTimes
        Harmonic displacement amplitudes and standard errors [m], from :func:`harmonic_displacement`.
    selection : PlaneSelection
        The planes and their heights [m], from :func:`select_planes`.

    Returns
    -------
    dict of str to PlaneOrbit
        Plane name -> orbit (1X ellipse, Smax(pk), peak-to-peak, phase, direct orbit).
    """
    amps, se = one_times.amplitudes, one_times.stderr
    reference = amps[0, 0]
    known = reference != 0 and "bottom" in selection.planes
    result: dict[str, PlaneOrbit] = {}
    for i, plane in enumerate(selection.planes):
        cx, cy = amps[:, 2 * i], amps[:, 2 * i + 1]
        e = ellipse(complex(cx[0]), complex(cy[0]))
        x, y = kept[:, 2 * i], kept[:, 2 * i + 1]
        result[plane] = PlaneOrbit(
            plane=plane,
            cx=cx,
            cy=cy,
            ellipse=e,
            smax=smax_pk(x, y),
            pp_x=peak_to_peak(x),
            pp_y=peak_to_peak(y),
            phase_deg=float(np.degrees(np.angle(e.forward / reference))) if known else float("nan"),
            direct=kept[:, 2 * i : 2 * i + 2],
            z=selection.heights.get(plane),
            cx_stderr=se[:, 2 * i],
            cy_stderr=se[:, 2 * i + 1],
        )
    return result


@dataclass(frozen=True)
class TwoPlaneWhirl:
    """The whirl of the two planes together (all None with one plane)."""

    mode: WhirlMode | None = None
    #: |top| / |bottom| of the forward 1X [-]
    ratio: float | None = None
    #: arg(top / bottom) of the forward 1X [deg]
    phase_difference_deg: float | None = None
    #: height of the conical node above point A [m]
    node_height: float | None = None


def two_plane_whirl(
    planes: Mapping[str, PlaneOrbit], heights: Mapping[str, float], thresholds: WhirlThresholds | None
) -> TwoPlaneWhirl:
    """Stage 9: the whirl mode, amplitude ratio, phase difference and node of the two planes.

    Parameters
    ----------
    planes : Mapping of str to PlaneOrbit
        The planes' orbits, from :func:`plane_orbits`; with fewer than two everything is None.
    heights : Mapping of str to float
        Plane heights above A [m]; the node needs both.
    thresholds : WhirlThresholds or None
        Where the whirl-mode words change; None for the defaults.

    Returns
    -------
    TwoPlaneWhirl
    """
    if len(planes) != 2:
        return TwoPlaneWhirl()
    rb, rt = planes["bottom"].ellipse.forward, planes["top"].ellipse.forward
    return TwoPlaneWhirl(
        mode=whirl_mode(rb, rt, thresholds),
        ratio=abs(rt) / abs(rb) if rb != 0 else float("inf"),
        phase_difference_deg=float(np.degrees(np.angle(rt / rb))) if rb != 0 else float("nan"),
        node_height=node_height(rb, rt, heights["bottom"], heights["top"]) if len(heights) == 2 else None,
    )


def record_orbits(
    record: Record,
    *,
    method: integrate.Method = "frequency",
    highpass: float | None = None,
    speed: float | None = None,
    harmonics: int = DEFAULT_HARMONICS,
    order: int = integrate.DEFAULT_ORDER,
    taper: float = integrate.DEFAULT_TAPER,
    correct_response: bool = True,
    correct_tilt: bool = True,
    band: tuple[float, float] = DEFAULT_BAND,
    thresholds: WhirlThresholds | None = None,
    source: str = "record",
) -> Orbits:
    """Orbits of the bottom and top planes of a record of accelerations (the paper's Figs. 8 and 11).

    Parameters
    ----------
    record : Record
        Channels ``bottom-x``, ``bottom-y``, ``top-x``, ``top-y`` (either plane may be missing) in m/s^2,
        g or volts.
    method : {"frequency", "time"}
        Double integration route, :func:`~bench.signal.integrate.integrate_frequency` or
        :func:`~bench.signal.integrate.integrate_time`.
    highpass : float, optional
        Zero-phase high-pass corner [Hz]; default ``f_1X / 5``.
    speed : float, optional
        1X frequency [Hz]; default estimated from the data (:func:`~bench.signal.speed.estimate_speed`).
    harmonics : int
        Synchronous harmonics fitted (1X ... HX) [-].
    order : int
        High-pass order [-].
    taper : float
        Tukey fraction [-].
    correct_response : bool
        Undo the record's analog chain (:attr:`Record.chain`) and each channel's multiplexer delay.
    correct_tilt : bool
        Remove the gravity component of the tank's tilt (needs both planes and their heights).
    band : (float, float)
        Search band of the speed estimate [Hz].
    thresholds : WhirlThresholds, optional
        Where the whirl-mode words change.
    source : str
        Name of the input for error messages.

    Returns
    -------
    Orbits

    Raises
    ------
    InputFormatError
        If the record has no complete plane, or a channel unit that is not an acceleration or voltage.
    ParameterError
        For a bad method, or a high-pass corner not below the 1X frequency.

    Notes
    -----
    Accuracy (``docs/orbits.md``, ``tests/signal/test_accuracy.py``): on 3 s at 1 kHz with drift, DC,
    2X, a decaying 1.4 Hz mode and 20 micro-g/sqrt(Hz) noise the speed is within 5 mHz, the 1X semi-axes
    within 1 % and the phases within 1 deg (time route: 3 %).
    """
    integrate.check_method(method)
    if harmonics < 1:
        raise ParameterError(f"harmonics must be >= 1, got {harmonics}")
    fs = record.sample_rate
    selection = select_planes(record, source)
    acc = calibrated_acceleration(record, selection, source)
    estimate = one_times_speed(acc, fs, speed=speed, band=band, harmonics=harmonics)
    f1 = estimate.speed_hz
    fc = highpass_corner(f1, highpass)
    correction = chain_correction(record, selection, enabled=correct_response)
    tilt = selection.spacing if correct_tilt and len(selection.planes) == 2 else None
    one_times = harmonic_displacement(
        acc,
        fs,
        f1,
        start_time=record.start_time,
        harmonics=harmonics,
        correction=correction,
        tilt_spacing=tilt,
    )
    disp = displacement(
        acc,
        fs,
        method=method,
        highpass=fc,
        order=order,
        taper=taper,
        correction=correction,
        tilt_spacing=tilt,
    )
    del acc
    window = integrate.kept_window(record.n_samples, fs, fc, taper)
    kept = disp[window]
    planes = plane_orbits(kept, one_times, selection)
    whirl = two_plane_whirl(planes, selection.heights, thresholds)
    truth = None
    if record.truth is not None:
        truth = {plane: record.truth.plane_displacement[window, PLANES.index(plane), :2] for plane in planes}
    settings = _settings(
        method=method, highpass=highpass, fc=fc, order=order, taper=taper, window=window, harmonics=harmonics,
        correction=correction, tilt=tilt, selection=selection, thresholds=thresholds,
        estimate=estimate, record=record,
        warnings=window_warnings(record.n_samples, fs, window, highpass=fc, taper=taper, speed=estimate),
    )  # fmt: skip
    return Orbits(
        speed_hz=f1,
        planes=planes,
        whirl_mode=whirl.mode,
        ratio=whirl.ratio,
        phase_difference_deg=whirl.phase_difference_deg,
        node_height=whirl.node_height,
        time=record.start_time + np.arange(window.start, window.stop) / fs,
        settings=settings,
        truth=truth,
    )


def _settings(
    *,
    method: str,
    highpass: float | None,
    fc: float,
    order: int,
    taper: float,
    window: slice,
    harmonics: int,
    correction: ChainCorrection,
    tilt: float | None,
    selection: PlaneSelection,
    thresholds: WhirlThresholds | None,
    estimate: SpeedEstimate,
    record: Record,
    warnings: list[str],
) -> dict[str, Any]:
    """Every choice the pipeline made, JSON-safe (``Orbits.settings``)."""
    th = WhirlThresholds() if thresholds is None else thresholds
    return {
        "method": method,
        "highpass_hz": fc,
        "highpass_default": highpass is None,
        "highpass_order": order,
        "highpass_kind": "magnitude-only Butterworth (zero phase)"
        if method == "frequency"
        else "sosfiltfilt Butterworth at each stage (zero phase)",
        "detrend": "linear least squares",
        "taper_fraction": taper,
        "pad_samples_each_end": integrate.pad_samples(fc, record.sample_rate, order),
        "kept_window_samples": [window.start, window.stop],
        "harmonics": harmonics,
        "harmonic_fit": "least squares on the calibrated acceleration over the whole record (constant, "
        "trend, 1X..HX), divided by -(h omega)^2 with the chain, delays and tilt undone per harmonic; "
        "standard errors from the residual's density at each harmonic",
        "response_correction": None if correction.chain is None else correction.chain.to_dict(),
        "delay_correction_s": correction.delays,
        "gravity_tilt_correction": tilt is not None,
        "plane_spacing_m": tilt,
        "spin_direction": "x -> y",
        "phase_reference": "bottom-x 1X" if "bottom" in selection.planes else None,
        "whirl_thresholds": th.to_dict(),
        "speed": estimate.to_dict(),
        "channels": [record.channels[c].name for c in selection.columns],
        "warnings": warnings,
    }
