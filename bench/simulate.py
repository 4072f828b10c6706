"""The virtual bench: case -> periodic steady motion -> sensors -> conditioning -> USB-6009 -> Record.

What ``bench record`` calls. The machine's periodic steady state at the case's spin (harmonic balance,
:mod:`bench.model.steady`) is evaluated at the exact sample instants of every channel (the nominal scan
instant plus the multiplexer delay); the sensors sense the specific force along their tilted axes; each
channel's analog chain (sensitivity, AC coupling, anti-alias filter) is applied harmonic by harmonic, so
the kept window is in the steady state of the analog filters too; seeded noise goes through the same
chain; the 14-bit converter quantizes and clips. The record carries the ground truth for checking the
orbit pipeline.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench import __version__
from bench.cases import Params
from bench.daq import usb6009
from bench.daq.chain import ChannelChain, noise, periodic_output
from bench.daq.config import DaqConfig
from bench.daq.sensors import Sensor, displacement, paper_layout, sensed, specific_force
from bench.errors import ParameterError
from bench.model.eom import Formulation
from bench.model.kinematics import point_motion
from bench.model.linear import check_stability
from bench.model.steady import SteadyState, fourier_coefficients, periodic_steady_state
from bench.records import ChannelInfo, Record, Truth

#: instants per period at which the sensed signal is sampled to get its harmonics
N_PERIOD_POINTS = 128


def _harmonics(ss: SteadyState, sensor: Sensor) -> NDArray:
    """Fourier coefficients (h = 0 ... N/2 - 1) of what ``sensor`` senses over one period."""
    t = np.arange(N_PERIOD_POINTS) * ss.period / N_PERIOD_POINTS
    return fourier_coefficients(sensed(ss.evaluate(t), sensor))


def _rngs(seed: int, n_channels: int) -> tuple[np.random.Generator, list[np.random.Generator]]:
    seq = np.random.SeedSequence(seed)
    children = seq.spawn(n_channels + 1)
    return np.random.default_rng(children[0]), [np.random.default_rng(c) for c in children[1:]]


def _drop_none(values: dict[str, Any]) -> dict[str, Any]:
    """Metadata without None entries (the HDF5 layout stores an unknown value as an absent attribute)."""
    return {k: _drop_none(v) if isinstance(v, dict) else v for k, v in values.items() if v is not None}


def simulate_record(
    params: Params,
    *,
    config: DaqConfig | None = None,
    formulation: Formulation = "paper",
    seed: int = 0,
    steady: SteadyState | None = None,
) -> Record:
    """Simulate a four-channel accelerometer recording of the case at its spin.

    Parameters
    ----------
    params : Params
        The case, with its unbalance and spin.
    config : DaqConfig, optional
        Acquisition settings (defaults: the paper's 1 kHz, 3 s, 300 Hz filter; see :class:`DaqConfig`).
    formulation : {"paper", "consistent"}
        Equations of motion.
    seed : int
        Seed of the noise and of the calibration tolerances; the same seed gives the same record.
    steady : SteadyState, optional
        A precomputed steady state of ``params`` (it is solved for otherwise).

    Returns
    -------
    Record
        ``source="simulation"``, channels ``bottom-x bottom-y top-x top-y`` in m/s^2, raw 14-bit codes,
        metadata (case, solver, DAQ chain, seed, warnings) and the ground truth.

    Raises
    ------
    StabilityError
        If the linearized machine is unstable at the spin.
    SimulationError
        If the steady state cannot be found.
    """
    cfg = DaqConfig() if config is None else config
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    check_stability(params, formulation=formulation)
    ss = periodic_steady_state(params, formulation=formulation) if steady is None else steady
    sensors = paper_layout(params, radius=cfg.sensor_radius, transverse=cfg.transverse)
    n_ch, n = len(sensors), cfg.n_samples
    t_nom = cfg.start_time + np.arange(n) / cfg.sample_rate
    delays = usb6009.channel_delays(n_ch, cfg.sample_rate, cfg.mux)
    rng_tol, rng_noise = _rngs(seed, n_ch)
    gains = 1.0 + rng_tol.uniform(-cfg.gain_tolerance, cfg.gain_tolerance, n_ch)
    phases = np.radians(rng_tol.uniform(-cfg.phase_tolerance_deg, cfg.phase_tolerance_deg, n_ch))

    volts = np.empty((n, n_ch))
    truth_disp = np.empty((n, n_ch, 3))
    truth_acc = np.empty((n, n_ch))
    for c, sensor in enumerate(sensors):
        chain = ChannelChain(sensitivity=cfg.sensitivity, gain=gains[c], phase=phases[c], analog=cfg.chain)
        t_c = t_nom + delays[c]
        volts[:, c] = periodic_output(_harmonics(ss, sensor), params.spin_hz, chain, t_c) + noise(
            rng_noise[c],
            n,
            cfg.sample_rate,
            chain,
            density=cfg.noise_density,
            corner=cfg.noise_corner,
            oversample=cfg.oversample,
        )
        motion = ss.evaluate(t_c)
        truth_disp[:, c] = displacement(motion, sensor)
        truth_acc[:, c] = specific_force(motion, sensor) @ np.asarray(sensor.axis)

    dig = digitize(volts, sensors, cfg, delays, gains, phases)
    codes, infos, warnings, range_v = dig.codes, list(dig.infos), dig.warnings, dig.range_v
    nyquist = cfg.sample_rate / 2.0
    if not cfg.chain.has_lowpass or cfg.chain.cutoff >= nyquist:
        cut = (
            f"the {cfg.chain.cutoff:g} Hz anti-alias cut-off"
            if cfg.chain.has_lowpass
            else "no anti-alias filter"
        )
        warnings.append(
            f"{cut} at {cfg.sample_rate:g} Hz sampling (Nyquist {nyquist:g} Hz): noise and harmonics alias"
        )
    step = usb6009.code_step(range_v)
    data = codes.astype(float) * step / cfg.sensitivity

    motion = ss.evaluate(t_nom)
    planes = plane_displacement(motion, params.L_B)
    absorber = motion.q[:, 4:6] if params.absorber else np.full((n, 2), np.nan)

    metadata: dict[str, Any] = {
        "case": {**_drop_none(params.to_dict()), "formulation": formulation},
        "solver": _drop_none(ss.to_dict()),
        "daq": {**cfg.to_dict(), "range_v": range_v, "mux_delay_s": float(delays[1] if n_ch > 1 else 0.0)},
        "seed": int(seed),
        "time_origin": "t = 0 when the unbalance points along the tank's x axis (x2)",
        "warnings": warnings,
        "created_by": f"bench {__version__} simulate_record",
    }
    truth = Truth(
        sensor_displacement=truth_disp,
        sensor_acceleration=truth_acc,
        plane_displacement=planes,
        absorber_displacement=absorber,
    )
    return Record(
        data=data,
        channels=tuple(infos),
        sample_rate=cfg.sample_rate,
        source="simulation",
        start_time=cfg.start_time,
        codes=codes,
        chain=cfg.chain,
        spin_hz=params.spin_hz,
        unbalance=params.m_D,
        metadata=metadata,
        truth=truth,
    )


@dataclass(frozen=True)
class Digitized:
    """The converter's output for every channel: codes, samples, channel facts and warnings."""

    #: raw 14-bit codes, shape (n_samples, n_channels)
    codes: NDArray
    #: the channel facts (sensor, position, axis, sensitivity, range, code scale, delay, clipping)
    infos: tuple[ChannelInfo, ...]
    #: clipped channels, one line each
    warnings: list[str]
    #: input range used, +- [V]
    range_v: float


def digitize(
    volts: NDArray,
    sensors: Sequence[Sensor],
    cfg: DaqConfig,
    delays: NDArray,
    gains: NDArray,
    phases: NDArray,
) -> Digitized:
    """Quantize every channel's volts with the USB-6009 and describe the channels (steady and run-up).

    Parameters
    ----------
    volts : numpy.ndarray, shape (n_samples, n_channels)
        Analog input at the channels' sample instants [V].
    sensors : sequence of Sensor
        One per column.
    cfg : DaqConfig
        The acquisition settings (range, sensitivity).
    delays : numpy.ndarray, shape (n_channels,)
        Multiplexer delay of each channel [s].
    gains, phases : numpy.ndarray, shape (n_channels,)
        Calibration gain [-] and phase error [rad] drawn for each channel.
    """
    n, n_ch = volts.shape
    range_v = cfg.range_v if cfg.range_v is not None else usb6009.choose_range(float(np.max(np.abs(volts))))
    codes = np.empty((n, n_ch), dtype=np.int16)
    infos, warnings = [], []
    for c, sensor in enumerate(sensors):
        qz = usb6009.quantize(volts[:, c], range_v)
        codes[:, c] = qz.codes
        if qz.clipped:
            warnings.append(f"channel {sensor.name}: {qz.clipped} samples clipped at +-{range_v:g} V")
        infos.append(
            ChannelInfo(
                name=sensor.name,
                unit="m/s^2",
                position=sensor.position,
                axis=sensor.axis,
                sensitivity=cfg.sensitivity,
                range_v=range_v,
                code_scale=qz.step,
                delay=float(delays[c]),
                clipped=qz.clipped,
                extra={
                    "transverse": sensor.transverse,
                    "gain_error": float(gains[c] - 1.0),
                    "phase_error_deg": float(np.degrees(phases[c])),
                },
            )
        )
    return Digitized(codes=codes, infos=tuple(infos), warnings=warnings, range_v=range_v)


def plane_displacement(motion: Any, L_B: float) -> NDArray:
    """Displacement of the plane centres A (bottom) and B (top) [m], shape (n_samples, 2, 3).

    Parameters
    ----------
    motion : SteadyMotion or the transient's motion
        ``q``, ``qd``, ``qdd`` at the instants, shape (n_samples, n_dof).
    L_B : float
        Height of B above A [m].
    """
    n = motion.q.shape[0]
    planes = np.empty((n, 2, 3))
    for i, z in enumerate((0.0, L_B)):
        r = np.broadcast_to([0.0, 0.0, z], (n, 3))
        planes[:, i] = point_motion(motion.q, motion.qd, motion.qdd, r).position - np.array([0.0, 0.0, z])
    return planes


def default_output_name(params: Params) -> str:
    """``<case>-<unbalance>g.h5``, e.g. ``mistuned-250g.h5``.

    Parameters
    ----------
    params : Params
        The case; its ``name`` and unbalance mass ``m_D`` [kg] (written in grams) are used.
    """
    grams = params.m_D * 1e3
    text = f"{grams:.0f}" if abs(grams - round(grams)) < 1e-9 else f"{grams:g}"
    return f"{params.name}-{text}g.h5"


__all__ = [
    "DaqConfig",
    "Digitized",
    "default_output_name",
    "digitize",
    "plane_displacement",
    "simulate_record",
]
