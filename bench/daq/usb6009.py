"""The NI USB-6009 analog input: ranges, multiplexed sampling, 14-bit quantization and clipping.

Facts used (NI USB-6008/6009 User Guide and NI knowledge base, see ``docs/daq.md``): one 14-bit ADC in
differential mode behind a multiplexer and a programmable-gain amplifier; differential ranges +-20, 10,
5, 4, 2.5, 2, 1.25 and 1 V; 48 kS/s aggregate; no anti-alias filter of its own. Channels of one scan are
converted one after another, so channel ``c`` is sampled ``c * delta`` after the scan starts; ``delta`` is
not published and is a parameter (``"burst"``: 1/48 kHz, ``"round-robin"``: ``1 / (n_channels * rate)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from bench.errors import ParameterError

#: differential input ranges, +- [V]
RANGES_V = (1.0, 1.25, 2.0, 2.5, 4.0, 5.0, 10.0, 20.0)
#: ADC resolution in differential mode [bits]
RESOLUTION_BITS = 14
#: aggregate sample rate of the multiplexed ADC [S/s]
MAX_AGGREGATE_RATE = 48_000.0

MuxMode = Literal["burst", "round-robin"]


def code_step(range_v: float, bits: int = RESOLUTION_BITS) -> float:
    """Quantization step: the full span ``2 x range`` over ``2^bits`` codes [V].

    Parameters
    ----------
    range_v : float
        Input range ``+-range_v`` [V].
    bits : int, optional
        Converter resolution [bit].

    Examples
    --------
    >>> code_step(10.0) * 1e3  # 20 V / 2^14
    1.220703125
    """
    return 2.0 * range_v / 2**bits


def channel_delays(n_channels: int, sample_rate: float, mode: MuxMode = "burst") -> NDArray:
    """Delay of each channel after the scan instant [s] (multiplexer), shape (n_channels,).

    Parameters
    ----------
    n_channels : int
        Number of channels in the scan list.
    sample_rate : float
        Scan rate per channel [Hz]; used only in ``"round-robin"`` mode.
    mode : {"burst", "round-robin"}, optional
        ``"burst"``: channels converted back to back at the device's 48 kS/s; ``"round-robin"``: spread
        evenly over the scan period.

    Raises
    ------
    ParameterError
        If ``mode`` is neither.
    """
    if mode == "burst":
        delta = 1.0 / MAX_AGGREGATE_RATE
    elif mode == "round-robin":
        delta = 1.0 / (n_channels * sample_rate)
    else:
        raise ParameterError(f"multiplexer mode must be burst or round-robin; got {mode!r}")
    return np.arange(n_channels) * delta


def check_rate(n_channels: int, sample_rate: float) -> None:
    """Refuse a scan rate the device cannot sustain (48 kS/s shared by all channels).

    Parameters
    ----------
    n_channels : int
        Number of channels in the scan list.
    sample_rate : float
        Scan rate per channel [Hz].

    Raises
    ------
    ParameterError
        If ``sample_rate`` is not finite and positive, or ``n_channels * sample_rate`` exceeds 48 kS/s.
    """
    if not (np.isfinite(sample_rate) and sample_rate > 0):
        raise ParameterError(f"sample rate must be > 0 Hz, got {sample_rate}")
    if n_channels * sample_rate > MAX_AGGREGATE_RATE:
        raise ParameterError(
            f"{n_channels} channels at {sample_rate:g} Hz need {n_channels * sample_rate:g} S/s; "
            f"the USB-6009 converts at most {MAX_AGGREGATE_RATE:g} S/s in all"
        )


def choose_range(peak_v: float, *, headroom: float = 1.25) -> float:
    """Smallest input range holding ``peak_v * headroom`` [V] (the largest if none does)."""
    for r in RANGES_V:
        if peak_v * headroom <= r:
            return r
    return RANGES_V[-1]


def check_range(range_v: float) -> float:
    """Return ``range_v`` if it is one of :data:`RANGES_V`, else raise ParameterError."""
    if range_v not in RANGES_V:
        raise ParameterError(
            f"input range must be one of +-{', '.join(f'{r:g}' for r in RANGES_V)} V; got {range_v:g} V"
        )
    return range_v


@dataclass(frozen=True)
class Quantized:
    """ADC output of one channel."""

    #: integer codes, int16, in [-2^(bits-1), 2^(bits-1) - 1]
    codes: NDArray
    #: volts per code [V]
    step: float
    #: number of samples outside the range (clipped to the end codes)
    clipped: int


def quantize(volts: NDArray, range_v: float, *, bits: int = RESOLUTION_BITS) -> Quantized:
    """Round to the nearest code of a ``bits``-bit converter spanning ``+-range_v``; clip outside it.

    Parameters
    ----------
    volts : numpy.ndarray
        Analog input [V], any shape.
    range_v : float
        Input range ``+-range_v`` [V].
    bits : int, optional
        Converter resolution [bit].

    Returns
    -------
    Quantized
        The int16 codes (shape of ``volts``), the code step [V] and the number of clipped samples.
    """
    step = code_step(range_v, bits)
    lo, hi = -(2 ** (bits - 1)), 2 ** (bits - 1) - 1
    raw = np.round(np.asarray(volts) / step)
    clipped = int(np.count_nonzero((raw < lo) | (raw > hi)))
    return Quantized(codes=np.clip(raw, lo, hi).astype(np.int16), step=step, clipped=clipped)
