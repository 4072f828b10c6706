"""The orbit pipeline on a record: calibrate, estimate the speed, integrate twice, fit, measure, classify.

:func:`record_orbits` is what ``bench orbits`` calls; each stage is a function of
:mod:`~bench.signal.calibrate`, :mod:`~bench.signal.speed`, :mod:`~bench.signal.integrate` and
:mod:`~bench.signal.orbits`, and every choice made is stored in :attr:`Orbits.settings`. The pipeline knows
nothing of the machine model: it reads only the record (samples, channel names, units, sensitivities,
axes, positions, delays and the analog chain the metadata states), so a lab export is processed exactly
like a simulation.

References
----------
Campos & Nicoletti (2014), section 3 and Figs. 8, 11, DOI 10.1007/s40430-014-0161-1. ``docs/orbits.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from bench.errors import InputFormatError, ParameterError
from bench.records import Record
from bench.signal import calibrate, integrate
from bench.signal.orbits import (
    DEFAULT_HARMONICS,
    Orbits,
    PlaneOrbit,
    WhirlThresholds,
    ellipse,
    fit_harmonics,
    node_height,
    peak_to_peak,
    smax_pk,
    whirl_mode,
)
from bench.signal.speed import DEFAULT_BAND, SpeedEstimate, estimate_speed

__all__ = ["HIGHPASS_RATIO", "PLANES", "record_orbits"]

#: measurement planes and their channels
PLANES = ("bottom", "top")
#: default high-pass corner as a fraction of the 1X frequency (``f_1X / 5``: 2.6 Hz at 13 Hz) [-]
HIGHPASS_RATIO = 0.2


#: fewer revolutions than this in the kept window are warned about
MIN_REVOLUTIONS = 20


def _plane_channels(record: Record, source: str) -> dict[str, tuple[int, int]]:
    names = record.channel_names
    found: dict[str, tuple[int, int]] = {}
    for plane in PLANES:
        x, y = f"{plane}-x", f"{plane}-y"
        if x in names and y in names:
            found[plane] = (names.index(x), names.index(y))
    if not found:
        raise InputFormatError(
            f"{source}: no measurement plane: orbits need channels bottom-x and bottom-y and/or top-x and "
            f"top-y; the record has {', '.join(names) or 'none'} (name them with --channels MAP)"
        )
    return found


def _heights(record: Record, planes: Mapping[str, tuple[int, int]]) -> dict[str, float]:
    """Plane heights [m] from the channel positions, else from ``metadata["geometry"]``."""
    out: dict[str, float] = {}
    geometry = record.metadata.get("geometry", {})
    for plane, cols in planes.items():
        pos = [record.channels[c].position for c in cols]
        if all(p is not None for p in pos):
            out[plane] = float(np.mean([p[2] for p in pos if p is not None]))
        elif isinstance(geometry, Mapping) and f"{plane}_z_m" in geometry:
            out[plane] = float(geometry[f"{plane}_z_m"])
    return out


def _apply_corrections(
    acc: NDArray,
    sample_rate: float,
    response: integrate.Correction | None,
    delays: list[float] | None,
    pad: int,
) -> NDArray:
    """Undo the chain's response and the channels' delays on the padded acceleration (time route only)."""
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
        Undo the analog chain stated in ``metadata["daq"]`` and each channel's multiplexer delay.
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
    planes = _plane_channels(record, source)
    cols = [c for pair in planes.values() for c in pair]
    data = record.data if cols == list(range(record.data.shape[1])) else record.data[:, cols]
    channels = [record.channels[c] for c in cols]
    acc = calibrate.to_acceleration(data, channels, [0, 1] * len(planes), source=source)
    bad = ~np.isfinite(acc)
    if bad.any():
        c = int(np.flatnonzero(bad.any(axis=0))[0])
        first = int(np.flatnonzero(bad[:, c])[0])
        raise InputFormatError(
            f"{source}: channel {channels[c].name} has {int(bad[:, c].sum())} empty or non-finite samples "
            f"(the first at sample {first}, t = {record.time[first]:g} s); the orbit pipeline needs gap-free "
            "channels: cut the record to a clean stretch or fill the gap"
        )

    if speed is None:
        estimate = estimate_speed(acc, fs, band=band, harmonics=harmonics)
    else:
        if not (np.isfinite(speed) and 0 < speed < fs / 2):
            raise ParameterError(f"--speed must be between 0 and {fs / 2:g} Hz, got {speed:g} Hz")
        estimate = SpeedEstimate(speed, float("nan"), "given", band, harmonics, record.n_samples)
    f1 = estimate.speed_hz
    fc = HIGHPASS_RATIO * f1 if highpass is None else float(highpass)
    if not (np.isfinite(fc) and 0 < fc < f1):
        raise ParameterError(f"--highpass must be between 0 and the 1X frequency {f1:.3f} Hz, got {fc:g} Hz")

    chain = calibrate.chain_from_metadata(record.metadata) if correct_response else None
    response = None if chain is None else calibrate.response_correction(chain)
    delays = [ch.delay for ch in channels] if correct_response else None
    heights = _heights(record, planes)
    tilt = correct_tilt and len(planes) == 2 and len(heights) == 2 and heights["top"] != heights["bottom"]
    spacing = heights["top"] - heights["bottom"] if tilt else float("nan")
    pad = integrate.pad_samples(fc, fs, order)
    options: dict[str, Any] = {"highpass": fc, "order": order, "taper": taper}
    if method == "frequency":
        disp = integrate.integrate_frequency(
            acc,
            fs,
            **options,
            response=response,
            delays=delays,
            groups=[(0, 2), (1, 3)] if tilt else None,
            group_hook=calibrate.gravity_tilt_hook(spacing) if tilt else None,
        )
    else:
        if response is not None or (delays is not None and any(delays)):
            acc = _apply_corrections(acc, fs, response, delays, pad)
        disp = integrate.integrate_time(acc, fs, **options)
        if tilt:

            def integrate_one(a: NDArray) -> NDArray:
                return integrate.integrate_frequency(a[:, None], fs, **options)[:, 0]

            for axis in (0, 1):
                b, t = calibrate.correct_gravity_tilt(
                    disp[:, axis], disp[:, 2 + axis], spacing, integrate_one
                )
                disp[:, axis], disp[:, 2 + axis] = b, t
    del acc

    window = integrate.kept_window(record.n_samples, fs, fc, taper)
    t0 = record.start_time + window.start / fs
    warnings = []
    wanted_edge = max(int(np.ceil(taper / 2.0 * record.n_samples)), int(np.ceil(fs / fc)))
    revolutions = (window.stop - window.start) / fs * f1
    if window.start < wanted_edge:
        warnings.append(
            f"record too short for the high-pass at {fc:.3g} Hz: only {window.start} of the {wanted_edge} "
            "edge samples could be dropped, so its transient reaches the kept window (accuracy below the "
            "stated 1 %); record longer or raise --highpass"
        )
    if revolutions < MIN_REVOLUTIONS:
        warnings.append(
            f"the kept window holds {revolutions:.1f} revolutions (fewer than {MIN_REVOLUTIONS}); the stated "
            "accuracy is for 3 s records at 1 kHz (about 29 revolutions at 13 Hz)"
        )
    if estimate.method != "given":
        lo, hi = estimate.band_hz
        if min(f1 - lo, hi - f1) < 2 * fs / record.n_samples:
            warnings.append(f"the speed {f1:.3f} Hz lies at the edge of the search band {lo:g}-{hi:g} Hz")
    kept = disp[window]
    gains = integrate.processing_gain(
        f1 * np.arange(1, harmonics + 1), method=method, highpass=fc, sample_rate=fs, order=order
    )
    amps = fit_harmonics(kept, fs, f1, start_time=t0, harmonics=harmonics) / gains[:, None]

    reference = amps[0, 0]  # bottom-x if present, else the first plane's x
    result: dict[str, PlaneOrbit] = {}
    for i, plane in enumerate(planes):
        cx, cy = amps[:, 2 * i], amps[:, 2 * i + 1]
        e = ellipse(complex(cx[0]), complex(cy[0]))
        x, y = kept[:, 2 * i], kept[:, 2 * i + 1]
        # relative to bottom-x (the JSON contract); unknown without the bottom plane
        known = reference != 0 and "bottom" in planes
        phase = float(np.degrees(np.angle(e.forward / reference))) if known else float("nan")
        result[plane] = PlaneOrbit(
            plane=plane,
            cx=cx,
            cy=cy,
            ellipse=e,
            smax=smax_pk(x, y),
            pp_x=peak_to_peak(x),
            pp_y=peak_to_peak(y),
            phase_deg=phase,
            direct=kept[:, 2 * i : 2 * i + 2],
            z=heights.get(plane),
        )

    mode = ratio = dphase = node = None
    if len(result) == 2:
        rb, rt = result["bottom"].ellipse.forward, result["top"].ellipse.forward
        mode = whirl_mode(rb, rt, thresholds)
        ratio = abs(rt) / abs(rb) if rb != 0 else float("inf")
        dphase = float(np.degrees(np.angle(rt / rb))) if rb != 0 else float("nan")
        if len(heights) == 2:
            node = node_height(rb, rt, heights["bottom"], heights["top"])

    truth = None
    if record.truth is not None:
        truth = {plane: record.truth.plane_displacement[window, PLANES.index(plane), :2] for plane in result}
    th = WhirlThresholds() if thresholds is None else thresholds
    settings: dict[str, Any] = {
        "method": method,
        "highpass_hz": fc,
        "highpass_default": highpass is None,
        "highpass_order": order,
        "highpass_kind": "magnitude-only Butterworth (zero phase)"
        if method == "frequency"
        else "sosfiltfilt Butterworth at each stage (zero phase)",
        "detrend": "linear least squares",
        "taper_fraction": taper,
        "pad_samples_each_end": pad,
        "kept_window_samples": [window.start, window.stop],
        "harmonics": harmonics,
        "gain_correction": [float(g) for g in gains],
        "response_correction": None if chain is None else chain.to_dict(),
        "delay_correction_s": [ch.delay for ch in channels] if correct_response else None,
        "gravity_tilt_correction": tilt,
        "plane_spacing_m": spacing if tilt else None,
        "spin_direction": "x -> y",
        "phase_reference": "bottom-x 1X" if "bottom" in planes else None,
        "whirl_thresholds": th.to_dict(),
        "speed": estimate.to_dict(),
        "channels": [ch.name for ch in channels],
        "warnings": warnings,
    }
    return Orbits(
        speed_hz=f1,
        planes=result,
        whirl_mode=mode,
        ratio=ratio,
        phase_difference_deg=dphase,
        node_height=node,
        time=record.start_time + np.arange(window.start, window.stop) / fs,
        settings=settings,
        truth=truth,
    )
