"""Settings of the virtual acquisition: sensors, conditioning and the NI USB-6009, in one frozen object.

Defaults follow the paper's experiment (section 3: 1 kHz for 3 s behind a 300 Hz filter) and typical
hardware (``docs/daq.md``): 100 mV/g IEPE accelerometers with a 1 s discharge time constant and
10 micro-g/sqrt(Hz) noise, an 8-pole analog Butterworth at 300 Hz, the USB-6009's 14-bit differential
input with the smallest range that holds the signal, multiplexed at 48 kS/s. Ideal transducers by default
(no transverse sensitivity, no gain or phase tolerance); switch them on to study their effect.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bench.analog import AnalogChain
from bench.daq import usb6009
from bench.daq.sensors import DEFAULT_RADIUS
from bench.errors import ParameterError
from bench.units import G_N

#: bound on samples per channel at the internal noise rate (memory: ~8 bytes each, a few arrays at once)
MAX_INTERNAL_SAMPLES = 2e7
#: largest sensor radius on the tank wall [m]: beyond it a value is a slip of the unit (as for case lengths)
MAX_SENSOR_RADIUS = 100.0


@dataclass(frozen=True)
class DaqConfig:
    """The virtual bench's acquisition settings (SI units)."""

    #: scan rate [Hz]
    sample_rate: float = 1000.0
    #: record length [s]
    duration: float = 3.0
    #: input range +- [V]; None chooses the smallest range holding the signal with 25 % headroom
    range_v: float | None = None
    #: accelerometer sensitivity [V/(m/s^2)] (100 mV/g)
    sensitivity: float = 0.1 / G_N
    #: sensor noise, one-sided white density, acceleration-equivalent [m/s^2/sqrt(Hz)] (10 ug/rtHz)
    noise_density: float = 10e-6 * G_N
    #: 1/f corner of the sensor noise [Hz]; 0 for white noise only
    noise_corner: float = 0.0
    #: IEPE AC coupling and the external anti-alias filter (stored as the record's ``chain``)
    chain: AnalogChain = field(default_factory=AnalogChain)
    #: multiplexer: "burst" (1/48 kHz between channels) or "round-robin" (1/(n rate))
    mux: usb6009.MuxMode = "burst"
    #: transverse sensitivity of every sensor [-]
    transverse: float = 0.0
    #: calibration tolerance: each channel's gain is drawn uniformly in 1 +- this [-]
    gain_tolerance: float = 0.0
    #: calibration tolerance: each channel's phase is drawn uniformly in +- this [deg]
    phase_tolerance_deg: float = 0.0
    #: radius of the sensor positions on the tank wall [m]
    sensor_radius: float = DEFAULT_RADIUS
    #: internal rate factor for the noise (analog responses applied up to oversample x rate / 2)
    oversample: int = 20
    #: time of the first sample [s], measured from the instant the unbalance points along x2
    start_time: float = 0.0

    def __post_init__(self) -> None:
        usb6009.check_rate(4, self.sample_rate)
        n = self.duration * self.sample_rate
        if not (np.isfinite(n) and n >= 16):
            raise ParameterError(f"duration x rate must give at least 16 samples, got {n:g}")
        if n * self.oversample > MAX_INTERNAL_SAMPLES:
            raise ParameterError(
                f"{self.duration:g} s at {self.sample_rate:g} Hz is {n:.3g} samples per channel, "
                f"{n * self.oversample:.3g} at the internal rate; at most {MAX_INTERNAL_SAMPLES:.0e} "
                f"(e.g. {MAX_INTERNAL_SAMPLES / self.oversample / self.sample_rate:g} s at this rate)"
            )
        if self.range_v is not None:
            usb6009.check_range(self.range_v)
        checks = {
            "sensitivity": (self.sensitivity, self.sensitivity > 0, "> 0 V/(m/s^2)"),
            "noise density": (self.noise_density, self.noise_density >= 0, ">= 0 m/s^2/rtHz"),
            "noise corner": (self.noise_corner, self.noise_corner >= 0, ">= 0 Hz"),
            "transverse sensitivity": (self.transverse, 0 <= self.transverse < 1, "in [0, 1)"),
            "gain tolerance": (self.gain_tolerance, 0 <= self.gain_tolerance < 1, "in [0, 1)"),
            "phase tolerance": (
                self.phase_tolerance_deg,
                0 <= self.phase_tolerance_deg < 90,
                "in [0, 90) deg",
            ),
            "sensor radius": (
                self.sensor_radius,
                0 <= self.sensor_radius <= MAX_SENSOR_RADIUS,
                f"in [0, {MAX_SENSOR_RADIUS:g}] m (on the tank wall; check the unit)",
            ),
            "oversample": (self.oversample, self.oversample >= 2, ">= 2"),
        }
        for name, (value, ok, rule) in checks.items():
            if not (np.isfinite(value) and ok):
                raise ParameterError(f"{name} must be {rule}, got {value!r}")
        if self.chain.has_lowpass and self.chain.cutoff >= self.oversample * self.sample_rate / 2:
            raise ParameterError("the anti-alias cut-off must lie below the internal Nyquist frequency")

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return round(self.duration * self.sample_rate)

    def to_dict(self) -> dict[str, Any]:
        """The settings stored in ``Record.metadata["daq"]`` (provenance; the chain is ``Record.chain``)."""
        return {
            "device": "NI USB-6009 (simulated), differential",
            "sample_rate_hz": self.sample_rate,
            "duration_s": self.duration,
            "n_samples": self.n_samples,
            "adc_bits": usb6009.RESOLUTION_BITS,
            "range_mode": "auto" if self.range_v is None else "fixed",
            "sensitivity_v_per_m_s2": self.sensitivity,
            "noise_density_m_s2_rthz": self.noise_density,
            "noise_corner_hz": self.noise_corner,
            "mux_mode": self.mux,
            "transverse": self.transverse,
            "gain_tolerance": self.gain_tolerance,
            "phase_tolerance_deg": self.phase_tolerance_deg,
            "sensor_radius_m": self.sensor_radius,
            "oversample": self.oversample,
        }
