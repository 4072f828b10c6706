"""The orbit pipeline on a record: calibrate, estimate the speed, integrate twice, fit, measure, classify.

:func:`record_orbits` is what ``bench orbits`` calls; each stage is a function of
:mod:`~bench.signal.calibrate`, :mod:`~bench.signal.speed`, :mod:`~bench.signal.integrate` and
:mod:`~bench.signal.orbits`, and every choice made is stored in :attr:`Orbits.settings`. The pipeline knows
nothing of the machine model: it reads only the record (samples, channel names, units, sensitivities,
axes, positions, delays, and its typed chain and geometry), so a lab export is processed exactly like a
simulation. Each stage is a short function returning a small result: :func:`select_planes` and
:func:`calibrated_acceleration` (in :mod:`bench.signal.planes`), :func:`one_times_speed`,
:func:`highpass_corner`, :func:`chain_correction`, :func:`harmonic_displacement` and
:func:`displacement` (in :mod:`bench.signal.displacement`), and here :func:`plane_orbits` and
:func:`two_plane_whirl`; all are re-exported from this module. The harmonics (the 1X ellipse, phases,
whirl mode) are fitted on the calibrated acceleration over the whole record, with standard errors; the
double integration gives the direct orbit and Smax on the kept window.

References
----------
Campos & Nicoletti (2014), section 3 and Figs. 8, 11, DOI 10.1007/s40430-014-0161-1. ``docs/orbits.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.errors import ParameterError
from bench.records import Record
from bench.signal import integrate
from bench.signal.displacement import (
    HIGHPASS_RATIO,
    ChainCorrection,
    OneTimes,
    chain_correction,
    displacement,
    harmonic_displacement,
    highpass_corner,
    one_times_speed,
)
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
from bench.signal.planes import PLANES, PlaneSelection, calibrated_acceleration, select_planes, tilt_warning
from bench.signal.speed import DEFAULT_BAND, SpeedEstimate

__all__ = [
    "HIGHPASS_RATIO",
    "PLANES",
    "ChainCorrection",
    "OneTimes",
    "PlaneSelection",
    "TwoPlaneWhirl",
    "calibrated_acceleration",
    "chain_correction",
    "check_constant_speed",
    "displacement",
    "harmonic_displacement",
    "highpass_corner",
    "one_times_speed",
    "plane_orbits",
    "record_orbits",
    "select_planes",
    "tilt_warning",
    "two_plane_whirl",
    "window_warnings",
]

#: fewer revolutions than this in the kept window are warned about
MIN_REVOLUTIONS = 20


def check_constant_speed(record: Record, source: str) -> None:
    """Refuse a record of a speed program (``bench record --profile``): its 1X is not one line.

    Parameters
    ----------
    record : Record
        The record; a run-up states its ``profile`` in the metadata and no single spin.
    source : str
        Name of the input, for the message.

    Raises
    ------
    ParameterError
        Naming the profile and ``bench track``, which order-tracks such a record.
    """
    profile = record.metadata.get("profile")
    if profile is not None and record.spin_hz is None:
        text = profile.get("text", "") if isinstance(profile, Mapping) else ""
        raise ParameterError(
            f"{source}: the speed changes in this record (profile {text!r}); the orbit pipeline needs a "
            "constant speed; order-track it with `bench track`"
        )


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
        For a bad method, a high-pass corner not below the 1X frequency, or a record of a speed program
        (:func:`check_constant_speed`).

    Notes
    -----
    Accuracy (``docs/orbits.md``, ``tests/signal/test_accuracy.py``): on 3 s at 1 kHz with drift, DC,
    2X, a decaying 1.4 Hz mode and 20 micro-g/sqrt(Hz) noise the speed is within 5 mHz, the 1X semi-axes
    within 1 % and the phases within 1 deg (time route: 3 %).
    """
    integrate.check_method(method)
    if harmonics < 1:
        raise ParameterError(f"harmonics must be >= 1, got {harmonics}")
    check_constant_speed(record, source)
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
        warnings=window_warnings(record.n_samples, fs, window, highpass=fc, taper=taper, speed=estimate)
        + ([w] if correct_tilt and (w := tilt_warning(selection)) else []),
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
