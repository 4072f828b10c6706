"""The analog conditioning of one channel: IEPE sensor, noise, AC coupling and anti-alias filter.

Every stage is a linear time-invariant analog system, given here by its exact frequency response
``H(f)`` (complex, dimensionless unless stated). The deterministic part of a steady record is periodic,
so its output is obtained harmonic by harmonic, ``sum_h c_h H(h f0) e^{j h w t}``, evaluated at the exact
sample instants: the steady state of the analog chain with no start-up transient, and without the
bilinear-transform error of a digital filter run at the sample rate (an 8-pole Butterworth at 300 Hz
lags 12.7 deg at 13 Hz; ``butter(8, 300, fs=1000)`` lags 8.7 deg). The noise is generated at an internal
rate of ``oversample x`` the sample rate and filtered by the same analog responses in the frequency
domain (circularly, so it is stationary from the first sample).

References
----------
The Modal Shop, "Accelerometer frequency range: a tale of two specs" (IEPE discharge time constant and
the first-order high-pass it sets). NI SCXI-1143 user manual (8th-order Butterworth anti-alias
conditioner). See ``docs/daq.md``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.analog import AnalogChain
from bench.model.steady import harmonic_phasors

__all__ = ["ChannelChain", "noise", "periodic_output"]


@dataclass(frozen=True)
class ChannelChain:
    """The analog chain of one channel, from specific force [m/s^2] to volts at the DAQ input.

    The part every channel shares (AC coupling and low-pass) is the record's :class:`AnalogChain`; this
    adds the channel's own sensitivity and calibration errors.
    """

    #: sensitivity [V/(m/s^2)], nominal
    sensitivity: float
    #: actual/nominal gain of this channel (calibration tolerance) [-]
    gain: float = 1.0
    #: constant phase error of this channel [rad] (calibration tolerance)
    phase: float = 0.0
    #: AC coupling and anti-alias low-pass, shared by every channel
    analog: AnalogChain = field(default_factory=AnalogChain)

    def response(self, f: ArrayLike) -> NDArray:
        """Volts per m/s^2 at ``f`` [Hz]: sensitivity x gain x phase x AC coupling x anti-alias."""
        f = np.asarray(f, dtype=float)
        rot = np.exp(1j * self.phase * np.sign(f))
        return self.sensitivity * self.gain * rot * self.analog.response(f)


def periodic_output(coefficients: NDArray, fundamental: float, chain: ChannelChain, t: ArrayLike) -> NDArray:
    """Steady output of the chain for a periodic input given by its Fourier coefficients.

    Parameters
    ----------
    coefficients : numpy.ndarray, shape (n_harmonics + 1,)
        ``x(t) = Re(sum_h c_h e^{j h 2 pi f0 t})`` [m/s^2]; ``c_0`` real.
    fundamental : float
        ``f0`` [Hz].
    chain : ChannelChain
    t : array_like
        Instants [s].

    Returns
    -------
    numpy.ndarray
        Volts at the instants ``t``.
    """
    h = np.arange(len(coefficients))
    gain = chain.response(h * fundamental)
    phase = harmonic_phasors(2.0 * np.pi * fundamental, np.asarray(t, float), len(coefficients))
    return (phase @ (coefficients * gain)).real


def noise(
    rng: np.random.Generator,
    n_samples: int,
    sample_rate: float,
    chain: ChannelChain,
    *,
    density: float,
    corner: float = 0.0,
    oversample: int = 20,
) -> NDArray:
    """Sensor noise through the chain, sampled at the record's instants [V], shape (n_samples,).

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator (one per channel).
    n_samples, sample_rate
        The record's length and rate [Hz].
    chain : ChannelChain
    density : float
        One-sided white noise density of the sensor, acceleration-equivalent [m/s^2/sqrt(Hz)].
    corner : float
        1/f corner [Hz]: the density is ``density * sqrt(1 + corner / f)`` (0: white only).
    oversample : int
        Internal rate factor; the analog responses are applied up to ``oversample * sample_rate / 2``.
    """
    if density == 0:
        return np.zeros(n_samples)
    m = int(oversample)
    fs = m * sample_rate
    n = n_samples * m
    white = rng.standard_normal(n) * density * np.sqrt(fs / 2.0)
    spec = np.fft.rfft(white)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    shape = np.ones_like(f)
    if corner > 0:
        shape[1:] = np.sqrt(1.0 + corner / f[1:])
        shape[0] = 0.0
    rot = np.exp(1j * chain.phase * np.sign(f))
    response = chain.sensitivity * chain.gain * rot * _analog_on_grid(chain.analog, n, fs)
    out = np.fft.irfft(spec * shape * response, n)
    return out[::m]


@functools.lru_cache(maxsize=4)
def _analog_on_grid(analog: AnalogChain, n: int, fs: float) -> NDArray:
    """The shared analog response on the rfft grid of ``n`` samples at ``fs`` [Hz], computed once for
    all channels of a record (read-only; the 8-pole response costs ~0.5 us a frequency)."""
    out = analog.response(np.fft.rfftfreq(n, 1.0 / fs))
    out.flags.writeable = False
    return out
