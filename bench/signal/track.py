"""Order tracking of records whose speed changes: the speed, then 1X/2X versus speed.

What ``bench track`` calls (:func:`track_record`). Stages, each a function:

1. The speed and the shaft angle: from a ``tachometer`` channel's pulse edges when the record has one
   (:func:`bench.signal.tachometer.tachometer_speed`: the angle's origin is the keyphasor, phases are
   absolute), else from the data (:mod:`bench.signal.speed_track`: :func:`speed_ridge`, the ridge of a
   short-time spectrum, refined by a local phase fit in :func:`track_speed`).
2. :func:`~bench.signal.ordertrack.order_track`: per window of whole revolutions, the displacement
   harmonics of every channel by angle-domain least squares (the chain, the delays and the gravity tilt
   divided out).
3. Per plane (:class:`PlaneTrack`): forward/backward 1X, semi-axes, phase, whirl mode.

Bandwidth: Hann weights in the shaft angle by default, ``1.5/N`` orders (:mod:`~bench.signal.ordertrack`);
:func:`~bench.signal.vold_kalman.vold_kalman` (bandwidth in Hz) is the alternative it is compared with
(``docs/orbits.md``).

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1 (the machine). Vold, H. & Leuridan, J. (1993),
"High resolution order tracking at extreme slew rates using Kalman tracking filters", SAE 931288.
``docs/orbits.md`` ("Order tracking").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError, ParameterError
from bench.records import Record
from bench.signal.orbits import WhirlThresholds, ellipse, whirl_mode
from bench.signal.ordertrack import DEFAULT_HARMONICS, DEFAULT_REVOLUTIONS, ENBW, Window, order_track
from bench.signal.passage import EDGE_PERIODS, DirectOrbits, PassagePeak, direct_orbits
from bench.signal.pipeline import (
    PlaneSelection,
    calibrated_acceleration,
    chain_correction,
    select_planes,
)
from bench.signal.planes import clipping_warnings, tilt_warning
from bench.signal.speed_track import (
    DEFAULT_BAND,
    MIN_DURATION_S,
    RIDGE_WINDOW_S,
    SpeedTrack,
    check_acceleration,
    speed_ridge,
    track_speed,
)
from bench.signal.tachometer import TACHOMETER, pulses_warning, record_pulses_per_rev, tachometer_speed
from bench.signal.vold_kalman import vold_kalman

#: a track whose speeds spread by less than this fraction of their median is a steady run [-]
STEADY_SPREAD = 0.05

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
    #: plane name -> its largest excursion over the record, from the direct orbit
    #: (:mod:`bench.signal.passage`: the whole motion, the suspension mode's free vibration included)
    passage: Mapping[str, PassagePeak] = field(default_factory=dict)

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
            "passage_peak": {name: peak.to_dict() for name, peak in self.passage.items()},
            "whirl_mode": list(self.whirl_mode),
            "settings": self.settings,
        }


def _speed(
    record: Record,
    acc: NDArray,
    revolutions: int,
    band: tuple[float, float],
    tachometer: bool | None,
    source: str,
) -> SpeedTrack:
    """The speed and angle: from the ``tachometer`` channel when there is one (and not refused)."""
    has = TACHOMETER in record.channel_names
    if tachometer and not has:
        raise InputFormatError(
            f'{source}: no tachometer channel (name one with sensor = "tachometer" in the channel map)'
        )
    try:
        if has and tachometer is not False:
            check_acceleration(acc, record.sample_rate, revolutions)
            c = record.channel_names.index(TACHOMETER)
            return tachometer_speed(
                record.data[:, c],
                record.sample_rate,
                delay=record.channels[c].delay,
                source=source,
                pulses_per_rev=record_pulses_per_rev(record),
            )
        if revolutions < 2:
            raise ParameterError(f"revolutions must be >= 2 without a tachometer, got {revolutions!r}")
        return track_speed(acc, record.sample_rate, revolutions=revolutions, band=band)
    except InputFormatError as err:
        message = str(err)
        raise InputFormatError(message if message.startswith(source) else f"{source}: {message}") from err


def _plane_tracks(amps: NDArray, planes: tuple[str, ...], absolute: bool) -> dict[str, PlaneTrack]:
    """Each plane's 1X: phase from the keyphasor (``absolute``) or relative to the bottom-x 1X."""
    reference = amps[:, 0, 0]
    out: dict[str, PlaneTrack] = {}
    for i, plane in enumerate(planes):
        cx, cy = amps[:, 0, 2 * i], amps[:, 0, 2 * i + 1]
        rf = (cx + 1j * cy) / 2.0
        if absolute:
            phase = np.degrees(np.angle(rf))
        elif "bottom" in planes:
            safe = np.where(reference != 0, reference, 1.0)
            phase = np.where(reference != 0, np.degrees(np.angle(rf / safe)), np.nan)
        else:
            phase = np.full(cx.shape, np.nan)
        out[plane] = PlaneTrack(plane=plane, cx=cx, cy=cy, phase_deg=phase)
    return out


def track_record(
    record: Record,
    *,
    revolutions: int = DEFAULT_REVOLUTIONS,
    step: float = 1,
    harmonics: int = DEFAULT_HARMONICS,
    band: tuple[float, float] = DEFAULT_BAND,
    correct_chain: bool = True,
    correct_tilt: bool = True,
    window: Window = "hann",
    thresholds: WhirlThresholds | None = None,
    tachometer: bool | None = None,
    source: str = "record",
) -> Track:
    """Order-track a record whose speed changes: speed, 1X/2X per channel, each plane's 1X orbit.

    Parameters
    ----------
    record : Record
        Accelerations of the planes (``bottom-x``, ``bottom-y``, ``top-x``, ``top-y``), and optionally a
        ``tachometer`` channel of once-per-revolution pulses.
    revolutions : int, optional
        Revolutions per window [-]; the bandwidth is ``1.5/revolutions`` orders (Hann). At least 2
        without a tachometer, 1 with one.
    step : int or float, optional
        Revolutions between tracked instants [-]: an integer, or ``1/m`` revolution.
    harmonics : int, optional
        Orders tracked [-].
    band : (float, float), optional
        Where the 1X line is looked for [Hz] (no tachometer).
    correct_chain : bool, optional
        Divide out the record's analog chain and the channels' delays.
    correct_tilt : bool, optional
        Remove the gravity component of the tilt (needs both planes and their heights).
    window : {"hann", "rectangular"}, optional
        Least-squares weights over each window (Hann: side lobes at -31 dB, bandwidth 1.5x).
    thresholds : WhirlThresholds, optional
        Where the whirl-mode words change.
    tachometer : bool or None, optional
        Speed and angle from the ``tachometer`` channel: None uses it when there is one, True requires
        it, False ignores it.
    source : str, optional
        Name of the input for messages.

    Returns
    -------
    Track
        Times in record time [s]. With a tachometer ``phase_deg`` is absolute: the angle of the forward
        1X at the keyphasor's edge.

    Raises
    ------
    InputFormatError
        For a record with no plane, gaps, no clear 1X, too short to track, or a tachometer channel with
        too few pulses.
    """
    if not (np.isfinite(revolutions) and int(revolutions) == revolutions and revolutions >= 1):  # NaN, inf
        raise ParameterError(f"revolutions must be an integer >= 1, got {revolutions!r}")
    selection: PlaneSelection = select_planes(record, source)
    acc = calibrated_acceleration(record, selection, source)
    speed = _speed(record, acc, revolutions, band, tachometer, source)
    correction = chain_correction(record, selection, enabled=correct_chain)
    spacing = selection.spacing if (correct_tilt and len(selection.planes) == 2) else None
    try:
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
    except InputFormatError as err:  # name the input, as the other refusals do
        raise InputFormatError(f"{source}: {err}") from None
    tracked = SpeedTrack(
        time=times + record.start_time,
        speed_hz=speeds,
        speed_stderr_hz=np.interp(times, speed.time, speed.speed_stderr_hz),
        sample_speed_hz=speed.sample_speed_hz,
        angle=speed.angle,
        source=speed.source,
    )
    planes = _plane_tracks(amps, tuple(selection.planes), absolute=speed.source == "tachometer")
    direct: DirectOrbits = direct_orbits(
        acc, record.time, record.sample_rate, selection, correction=correction, tilt_spacing=spacing
    )
    modes: list[str] = []
    if len(planes) == 2:
        modes = [
            whirl_mode(complex(b), complex(t), thresholds)
            for b, t in zip(planes["bottom"].forward, planes["top"].forward, strict=True)
        ]
    enbw = ENBW[window]
    by_tacho = speed.source == "tachometer"
    settings: dict[str, Any] = {
        "method": "angle-domain least squares per window of whole revolutions",
        "revolutions": int(revolutions),
        "step_revolutions": float(step),
        "harmonics": int(harmonics),
        "window": window,
        "bandwidth_orders": enbw / revolutions,
        "bandwidth_hz_at_median_speed": enbw * float(np.median(speeds)) / revolutions,
        "speed": "tachometer pulse edges (cubic spline of the angle)"
        if by_tacho
        else "short-time spectrum ridge refined by a local phase fit (no tachometer)",
        "phase_reference": "keyphasor (tachometer rising edge)" if by_tacho else "bottom-x 1X",
        "ridge_window_s": None if by_tacho else RIDGE_WINDOW_S,
        "band_hz": list(band),
        "chain_corrected": correction.chain is not None,
        "tilt_corrected": spacing is not None,
        "channels": [record.channels[c].name for c in selection.columns],
        "passage": "direct orbit: frequency-route double integration of the whole record, zero-phase "
        f"Butterworth high-pass order {direct.order} at {direct.highpass_hz:g} Hz, edge transients cut "
        "except where the machine is at rest",
        "warnings": [],
    }
    settings["warnings"].extend(clipping_warnings(record, selection))
    if by_tacho and (wrong := pulses_warning(speed.angle, acc, record_pulses_per_rev(record))):
        settings["warnings"].append(wrong)
    if correct_tilt and (tilt := tilt_warning(selection)):
        settings["warnings"].append(tilt)
    passage = direct.peaks(_speed_where_tracked(speed, record.time, tracked.time))
    steady = speeds.size > 0 and float(np.ptp(speeds)) <= STEADY_SPREAD * float(np.median(speeds))
    if not passage and not steady:  # a steady run has no passage to look for
        settings["warnings"].append(
            f"no largest excursion (passage_peak): the record's {record.duration:g} s are all within the "
            f"direct orbit's edge transients ({EDGE_PERIODS:g} periods of its {direct.highpass_hz:g} Hz "
            "high-pass cut at each end where the machine moves); record longer, from rest"
        )
    return Track(
        speed=tracked,
        amplitudes=amps,
        stderr=errs,
        channels=tuple(settings["channels"]),
        planes=planes,
        whirl_mode=modes,
        settings=settings,
        passage=passage,
    )


def _speed_where_tracked(speed: SpeedTrack, time: NDArray, tracked: NDArray) -> NDArray:
    """The speed at every sample, NaN outside the tracked instants unless it comes from a tachometer (the
    ridge's 2 s frames give a biased speed in the first seconds of a run-up from rest)."""
    out = np.array(speed.sample_speed_hz, dtype=float)
    if speed.source != "tachometer" and tracked.size:
        out[(time < tracked[0]) | (time > tracked[-1])] = np.nan
    return out
