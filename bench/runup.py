"""The virtual bench through a whole spin: case + speed profile -> transient motion -> DAQ -> Record.

What ``bench record --profile`` calls. The machine starts at rest in its gravity equilibrium and follows
the speed program (:mod:`bench.model.transient`); each channel senses the specific force along its axis
at its own sample instants (the record's grid shifted by its multiplexer delay); the analog chain runs
in the time domain from rest, discretized exactly for the interpolated input
(:mod:`bench.daq.timechain`); seeded sensor noise through the same chain is added (the distribution
of a steady record's noise, drawn at the record's rate: :func:`bench.daq.timechain.folded_noise`); the
14-bit USB-6009 quantizes and clips. The record has ``spin_hz`` None (the speed changes), the profile
in ``metadata["profile"]`` and the truth with its time series (speed, angle, rod stress;
:class:`~bench.records.Truth`). The summary (:class:`RunupSummary`) gives the peak orbit of each plane
during the passage, the clearance margin against the tub-to-cabinet gap, and the peak rod stress with
the first instant above yield.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench import __version__
from bench.cases import Params
from bench.daq import usb6009
from bench.daq.chain import ChannelChain
from bench.daq.config import DaqConfig
from bench.daq.sensors import displacement, paper_layout, sensed_from_force, specific_force
from bench.daq.timechain import filter_signal, folded_noise
from bench.errors import ParameterError, SimulationError, StabilityError
from bench.model.absorber import DEFAULT_YIELD, rod_bending_stress
from bench.model.eom import Formulation
from bench.model.profile import SpeedProfile
from bench.model.transient import Transient, simulate_transient
from bench.records import Record, Truth
from bench.simulate import digitize, plane_displacement

__all__ = ["DEFAULT_GAP", "RunupSummary", "simulate_runup", "summarize_runup"]

#: tub-to-cabinet clearance of a vertical washer [m] (a typical value; configurable)
DEFAULT_GAP = 0.025
Progress = Callable[[float], None]


@dataclass(frozen=True)
class RunupSummary:
    """What a run-up record says about the machine (SI units)."""

    #: per plane ("bottom", "top"): peak distance of the plane centre from rest [m], its time [s] and
    #: the speed then [Hz]
    peak: dict[str, dict[str, float]]
    #: tub-to-cabinet gap [m]
    gap: float
    #: gap minus the larger peak of the two planes [m] (negative: the tub hits the cabinet)
    clearance_margin: float
    #: peak rod bending stress [Pa] (NaN for a locked absorber), its time [s] and speed [Hz]
    peak_stress: float
    peak_stress_time: float
    peak_stress_speed_hz: float
    #: yield strength used [Pa]
    yield_strength: float
    #: first time the rod stress reaches yield [s], None if it never does
    first_yield_time: float | None
    #: the speed then [Hz], None if never
    first_yield_speed_hz: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary, SI units, keys with their unit."""
        return {
            "peak": {
                plane: {"radius_m": v["radius"], "time_s": v["time"], "speed_hz": v["speed_hz"]}
                for plane, v in self.peak.items()
            },
            "gap_m": self.gap,
            "clearance_margin_m": self.clearance_margin,
            "peak_rod_stress_pa": None if math.isnan(self.peak_stress) else self.peak_stress,
            "peak_rod_stress_time_s": self.peak_stress_time,
            "peak_rod_stress_speed_hz": self.peak_stress_speed_hz,
            "yield_strength_pa": self.yield_strength,
            "first_yield_time_s": self.first_yield_time,
            "first_yield_speed_hz": self.first_yield_speed_hz,
        }


def summarize_runup(
    t: NDArray,
    speed_hz: NDArray,
    planes: NDArray,
    rod_stress: NDArray | None,
    *,
    gap: float = DEFAULT_GAP,
    yield_strength: float = DEFAULT_YIELD,
) -> RunupSummary:
    """Peak orbits, clearance margin and rod stress of a run-up from its truth.

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Time [s].
    speed_hz : numpy.ndarray, shape (n,)
        Spin [Hz].
    planes : numpy.ndarray, shape (n, 2, 3)
        Displacement of the plane centres A and B from rest [m].
    rod_stress : numpy.ndarray or None, shape (n,)
        Peak rod bending stress [Pa]; None for a locked absorber.
    gap : float, optional
        Tub-to-cabinet gap [m], > 0.
    yield_strength : float, optional
        Rod yield strength [Pa].

    Returns
    -------
    RunupSummary
    """
    if not (math.isfinite(gap) and gap > 0):
        raise ParameterError(f"gap must be > 0 m, got {gap!r}")
    peak = {}
    for i, plane in enumerate(("bottom", "top")):
        radius = np.hypot(planes[:, i, 0], planes[:, i, 1])
        k = int(np.argmax(radius))
        peak[plane] = {"radius": float(radius[k]), "time": float(t[k]), "speed_hz": float(speed_hz[k])}
    margin = gap - max(v["radius"] for v in peak.values())
    if rod_stress is None:
        stress, ts, fs, first, first_f = math.nan, math.nan, math.nan, None, None
    else:
        k = int(np.argmax(rod_stress))
        stress, ts, fs = float(rod_stress[k]), float(t[k]), float(speed_hz[k])
        above = np.flatnonzero(rod_stress >= yield_strength)
        first = float(t[above[0]]) if above.size else None
        first_f = float(speed_hz[above[0]]) if above.size else None
    return RunupSummary(
        peak=peak,
        gap=gap,
        clearance_margin=float(margin),
        peak_stress=stress,
        peak_stress_time=ts,
        peak_stress_speed_hz=fs,
        yield_strength=yield_strength,
        first_yield_time=first,
        first_yield_speed_hz=first_f,
    )


def _channel_volts(
    tr: Transient, sensor: Any, t_c: NDArray, fs: float, chain: ChannelChain
) -> tuple[NDArray, NDArray, NDArray]:
    """Noise-free volts at the channel's samples ``t_c``, and the truth (displacement, specific force)."""
    motion = tr.evaluate(t_c)
    force = specific_force(motion, sensor)
    volts = filter_signal(sensed_from_force(force, sensor), fs, chain)
    return volts, displacement(motion, sensor), force @ np.asarray(sensor.axis)


def _start_warning(profile: SpeedProfile) -> list[str]:
    """A warning when the program starts spinning: the machine starts at rest all the same."""
    f0 = float(profile.speed_hz[0])
    if f0 == 0:
        return []
    return [
        f"the profile starts at {f0:g} Hz but the machine starts at rest: its first seconds are the "
        "transient of an unbalance applied at full speed (no real run-up or coast-down does that), and "
        "the run-up summary's peak orbit includes it; start the program from 0 Hz (e.g. "
        f"ramp:0Hz:{f0:g}Hz:10s,hold:10s,...) to simulate a passage from a steady spin"
    ]


def _unstable_speeds(
    params: Params, profile: SpeedProfile, formulation: Formulation
) -> list[tuple[float, str]]:
    """The speeds of the program (201 instants) at which the linearized machine grows, each with its
    growing mode ("mode at 2.6 Hz grows at 15.7 1/s")."""
    from bench.model.linear import check_stability

    t = np.linspace(profile.start, profile.start + profile.duration, 201)
    grows = []
    for f in np.unique(np.round(profile.speed(t), 6)):
        try:
            check_stability(params, formulation=formulation, spin_hz=max(float(f), 0.0))
        except StabilityError as unstable:
            grows.append((float(f), str(unstable).split(": ", 1)[-1]))
    return grows


def _unstable_text(params: Params, grows: list[tuple[float, str]], formulation: Formulation) -> str:
    (f0, mode), f1 = grows[0], grows[-1][0]
    span = f"{f0:g} Hz" if f0 == f1 else f"{f0:g} to {f1:g} Hz"
    return (
        f"case {params.name!r} is unstable at {span} of the speed program ({formulation} formulation; at "
        f"{f0:g} Hz the {mode})"
    )


def _explain_divergence(
    params: Params, profile: SpeedProfile, formulation: Formulation, err: SimulationError
) -> None:
    """Raise :class:`StabilityError` naming the speeds of the program at which the linearized machine
    grows, when a failed transient has that cause (a top-heavy machine falls over at rest); else return."""
    grows = _unstable_speeds(params, profile, formulation)
    if grows:
        raise StabilityError(
            f"{_unstable_text(params, grows, formulation)}: the run-up diverges ({err})"
        ) from None


def simulate_runup(
    params: Params,
    profile: SpeedProfile,
    *,
    config: DaqConfig | None = None,
    formulation: Formulation = "paper",
    seed: int = 0,
    dt: float = 2e-3,
    progress: Progress | None = None,
) -> Record:
    """Simulate a four-accelerometer recording of the machine through a speed program.

    Parameters
    ----------
    params : Params
        The case with its unbalance; its ``spin_hz`` is ignored.
    profile : SpeedProfile
        The speed program; the record spans it (``config.duration`` is ignored).
    config : DaqConfig, optional
        Acquisition settings (rate, chain, noise, range, multiplexer, tolerances).
    formulation : {"paper", "consistent"}, optional
        Equations of motion.
    seed : int, optional
        Seed of the noise and the calibration tolerances.
    dt : float, optional
        Step of the transient integrator [s] (:func:`bench.model.transient.simulate_transient`).
    progress : callable, optional
        Called with the fraction done, 0 to 1.

    Returns
    -------
    Record
        ``spin_hz`` None; ``metadata["profile"]``; truth with ``series`` ``speed_hz``, ``angle_rad`` and
        ``rod_stress_pa`` (absent for a locked absorber).
    """
    base = DaqConfig() if config is None else config
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    fs = base.sample_rate
    n = math.floor(round(profile.duration * fs, 6)) + 1
    cfg = DaqConfig(**{**base.__dict__, "duration": n / fs, "start_time": profile.start})
    sensors = paper_layout(params, radius=cfg.sensor_radius, transverse=cfg.transverse)
    n_ch = len(sensors)
    delays = usb6009.channel_delays(n_ch, fs, cfg.mux)
    seq = np.random.SeedSequence(seed).spawn(n_ch + 1)
    rng_tol, rng_noise = np.random.default_rng(seq[0]), [np.random.default_rng(s) for s in seq[1:]]
    gains = 1.0 + rng_tol.uniform(-cfg.gain_tolerance, cfg.gain_tolerance, n_ch)
    phases = np.radians(rng_tol.uniform(-cfg.phase_tolerance_deg, cfg.phase_tolerance_deg, n_ch))
    t_nom = profile.start + np.arange(n) / fs
    t_end = t_nom[-1] + float(delays[-1]) + 2.0 / fs

    def sub(a: float, b: float) -> Progress | None:
        return None if progress is None else (lambda x: progress(a + b * x))

    try:
        tr = simulate_transient(
            params, profile, formulation=formulation, dt=dt, t_end=t_end, progress=sub(0, 0.7)
        )
    except SimulationError as err:
        _explain_divergence(params, profile, formulation, err)
        raise
    volts = np.empty((n, n_ch))
    truth_disp = np.empty((n, n_ch, 3))
    truth_acc = np.empty((n, n_ch))
    for c, sensor in enumerate(sensors):
        chain = ChannelChain(sensitivity=cfg.sensitivity, gain=gains[c], phase=phases[c], analog=cfg.chain)
        volts[:, c], truth_disp[:, c], truth_acc[:, c] = _channel_volts(
            tr, sensor, t_nom + float(delays[c]), fs, chain
        )
        volts[:, c] += folded_noise(
            rng_noise[c],
            n,
            fs,
            chain,
            density=cfg.noise_density,
            corner=cfg.noise_corner,
            oversample=cfg.oversample,
        )
        if progress is not None:
            progress(0.7 + 0.3 * (c + 1) / n_ch)
    dig = digitize(volts, sensors, cfg, delays, gains, phases)
    codes, infos, range_v = dig.codes, list(dig.infos), dig.range_v
    warnings = [*dig.warnings, *_start_warning(profile)]
    grows = _unstable_speeds(params, profile, formulation)
    if grows:  # it did not diverge within the program, but grows there rather than responding steadily
        warnings.append(f"{_unstable_text(params, grows, formulation)}: the record there shows that growth")
    data = codes.astype(float) * usb6009.code_step(range_v) / cfg.sensitivity
    motion = tr.evaluate(t_nom)
    planes = plane_displacement(motion, params.L_B)
    series = {"speed_hz": profile.speed(t_nom), "angle_rad": profile.angle(t_nom)}
    if params.absorber:
        absorber = motion.q[:, 4:6]
        deflection = np.hypot(absorber[:, 0], absorber[:, 1])
        series["rod_stress_pa"] = np.asarray(
            rod_bending_stress(
                params.E_rod, params.rod_diameter, params.rod_length, deflection, params.k_clamp
            )
        )  # Eq. (26')
    else:
        absorber = np.full((n, 2), np.nan)
    case = {k: v for k, v in params.to_dict().items() if v is not None and k != "spin_hz"}
    metadata: dict[str, Any] = {
        "case": {**case, "formulation": formulation},
        "solver": tr.info,
        "profile": profile.to_dict(),
        "daq": {**cfg.to_dict(), "range_v": range_v, "mux_delay_s": float(delays[1] if n_ch > 1 else 0.0)},
        "seed": int(seed),
        "time_origin": "t = 0 at the start of the speed profile, machine at rest, unbalance along x2",
        "warnings": warnings,
        "created_by": f"bench {__version__} simulate_runup",
    }
    truth = Truth(
        sensor_displacement=truth_disp,
        sensor_acceleration=truth_acc,
        plane_displacement=planes,
        absorber_displacement=absorber,
        series=series,
    )
    return Record(
        data=data,
        channels=tuple(infos),
        sample_rate=fs,
        source="simulation",
        start_time=profile.start,
        codes=codes,
        chain=cfg.chain,
        spin_hz=None,
        unbalance=params.m_D,
        metadata=metadata,
        truth=truth,
    )


def record_summary(
    record: Record, *, gap: float = DEFAULT_GAP, yield_strength: float = DEFAULT_YIELD
) -> RunupSummary:
    """:func:`summarize_runup` of a simulated run-up record (from its truth).

    Parameters
    ----------
    record : Record
        Made by :func:`simulate_runup` (its truth has the ``speed_hz`` series).
    gap : float, optional
        Tub-to-cabinet gap [m].
    yield_strength : float, optional
        Rod yield strength [Pa].
    """
    if record.truth is None or "speed_hz" not in record.truth.series:
        raise ParameterError("the record has no run-up truth (made by bench record --profile)")
    tr = record.truth
    return summarize_runup(
        record.time,
        np.asarray(tr.series["speed_hz"]),
        tr.plane_displacement,
        np.asarray(tr.series["rod_stress_pa"]) if "rod_stress_pa" in tr.series else None,
        gap=gap,
        yield_strength=yield_strength,
    )
