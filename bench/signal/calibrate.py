"""Calibration: channel samples to acceleration in m/s^2, and corrections of what the sensor chain did.

* Units: each channel's samples (``m/s^2``, ``g``, ``mg``, ``V``, ``mV``) become m/s^2 with the channel's
  sensitivity [V/(m/s^2)]; the sign follows the channel's sensing axis (a sensor mounted along ``-x`` is
  read as ``+x``).
* Analog response: the record states its chain as :attr:`~bench.records.Record.chain` (an
  :class:`~bench.analog.AnalogChain`: AC coupling and low-pass). :func:`response_correction` and
  :func:`delay_correction` undo that response and the channel's multiplexer delay in the frequency
  domain. The filter lag common to all channels does not change an orbit's shape, but it moves the orbit
  in time against the truth; the delay between channels does change the shape (0.1 deg per channel at
  13 Hz with the USB-6009's 48 kS/s multiplexer).
* Gravity: a horizontal accelerometer on a rocking tank senses ``-g`` times the tilt. With two planes of
  sensors the tilt is the difference of their displacements over the spacing, and
    :func:`correct_gravity_tilt` (:func:`gravity_tilt_hook` in the spectrum) removes it exactly; both
  forms add the double integral of the one term :func:`gravity_tilt_acceleration` (0.1 to
  0.3 % of the 1X orbit in the paper's cases).

References
----------
The Modal Shop, "Accelerometer frequency range: a tale of two specs" (IEPE high-pass). NI USB-6008/6009
User Guide (multiplexed sampling). ``docs/orbits.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from bench.analog import AnalogChain
from bench.errors import InputFormatError
from bench.records import ChannelInfo
from bench.units import ACCELERATION_UNITS, G_N, VOLTAGE_UNITS

__all__ = [
    "ACCELERATION_UNITS",
    "DEFAULT_FLOOR",
    "axis_sign",
    "correct_gravity_tilt",
    "delay_correction",
    "gravity_tilt_acceleration",
    "gravity_tilt_hook",
    "response_correction",
    "to_acceleration",
]

#: the response correction never amplifies by more than ``1 / DEFAULT_FLOOR`` (it is applied in full
#: where the chain passes more than half the signal, and capped beyond, phase still corrected) [-]
DEFAULT_FLOOR = 0.5


def axis_sign(channel: ChannelInfo, component: int) -> float:
    """+1 or -1: the sign of the channel's sensing axis along ``component`` (0 = x, 1 = y).

    A channel without an axis, or whose axis is mostly along another direction, reads +1.
    """
    if channel.axis is None:
        return 1.0
    axis = np.asarray(channel.axis, dtype=float)
    if np.argmax(np.abs(axis)) != component:
        return 1.0
    return -1.0 if axis[component] < 0 else 1.0


def _factor(channel: ChannelInfo, source: str) -> float:
    """Multiplier from the channel's unit to m/s^2."""
    unit = channel.unit.strip()
    if unit in ACCELERATION_UNITS:
        return ACCELERATION_UNITS[unit]
    if unit in VOLTAGE_UNITS:
        if not channel.sensitivity:
            raise InputFormatError(
                f"{source}: channel {channel.name!r} is in {unit} but states no sensitivity; "
                "give it in the channel map (e.g. sensitivity = '100 mV/g')"
            )
        return VOLTAGE_UNITS[unit] / channel.sensitivity
    allowed = ", ".join([*ACCELERATION_UNITS, *VOLTAGE_UNITS])
    raise InputFormatError(f"{source}: channel {channel.name!r} has unit {unit!r}; expected one of {allowed}")


def to_acceleration(
    data: NDArray, channels: Sequence[ChannelInfo], components: Sequence[int], *, source: str = "record"
) -> NDArray:
    """Samples to acceleration along the nominal axes [m/s^2], shape (n_samples, n_channels).

    Parameters
    ----------
    data : numpy.ndarray, shape (n_samples, n_channels)
        Samples in each channel's unit.
    channels : sequence of ChannelInfo
        One per column.
    components : sequence of int
        Nominal direction of each channel (0 = x, 1 = y), for the axis sign.
    source : str
        Name of the input, for error messages.

    Returns
    -------
    numpy.ndarray
        ``data`` itself when nothing changes, else a new array.

    Raises
    ------
    InputFormatError
        For a unit that is not an acceleration or a voltage, or volts without a sensitivity.
    """
    factors = np.array(
        [_factor(ch, source) * axis_sign(ch, k) for ch, k in zip(channels, components, strict=True)]
    )
    if np.all(factors == 1.0):
        return data  # already m/s^2 along the nominal axes: no copy (an hour of data is large)
    return data * factors


#: the chain's response is evaluated on at most this many frequencies and interpolated in between [-]
RESPONSE_GRID = 8193


def response_correction(chain: AnalogChain, *, floor: float = DEFAULT_FLOOR) -> Callable[[NDArray], NDArray]:
    """Spectrum multiplier that undoes the chain's response, ``multiplier(f)`` for ``f`` [Hz] >= 0.

    Parameters
    ----------
    chain : AnalogChain
        The record's chain (:attr:`~bench.records.Record.chain`).
    floor : float
        Smallest response magnitude divided out; below it the magnitude correction is capped at
        ``1 / floor`` (the phase is still corrected) [-].

    Notes
    -----
    ``H`` is undone as ``(conj(H) / |H|) / max(|H|, floor)``: exact where ``|H| >= floor`` (up to 0.94 of
    the cut-off for the 8-pole Butterworth), bounded elsewhere. On long spectra the multiplier is computed
    on :data:`RESPONSE_GRID` frequencies (half evenly, half logarithmically spaced) and interpolated
    linearly (error below 2e-6 for the paper's chain), since an 8-pole response costs about 0.5 us per
    frequency.
    """

    def exact(f: NDArray) -> NDArray:
        h = chain.response(f)
        mag = np.abs(h)
        safe = np.where(mag > 0, mag, 1.0)
        phase = np.where(mag > 0, np.conj(h) / safe, 1.0)
        return np.asarray(phase / np.maximum(mag, floor), dtype=complex)

    def multiplier(f: NDArray) -> NDArray:
        if f.size <= RESPONSE_GRID:
            return exact(f)
        lo, hi = float(f.min()), float(f.max())
        positive = float(np.min(f[f > 0])) if np.any(f > 0) else 1.0
        grid = np.union1d(  # even spacing, plus a log-spaced part for the fast changes near 0 Hz
            np.linspace(lo, hi, RESPONSE_GRID // 2), np.geomspace(positive, hi, RESPONSE_GRID // 2)
        )
        return np.asarray(np.interp(f, grid, exact(grid)), dtype=complex)

    return multiplier


def delay_correction(f: NDArray, delay: float) -> NDArray:
    """``exp(-2j pi f delay)``: the spectrum multiplier that undoes a sampling delay [-].

    A sample taken ``delay`` [s] late is ``s(t + delay)``; this multiplier turns it into ``s(t)``. On an
    evenly spaced ``f`` starting at 0 (an rfft grid) it is computed as a geometric sequence (one complex
    multiplication per bin instead of an exponential; error about 1e-10 over 2 million bins).
    """
    if f.size > 2 and f[0] == 0.0 and np.isclose(f[-1], (f.size - 1) * f[1], rtol=1e-12):
        step = np.full(f.size, np.exp(-2j * np.pi * f[1] * delay))
        step[0] = 1.0
        return np.cumprod(step, out=step)
    return np.exp(-2j * np.pi * f * delay)


def gravity_tilt_acceleration(difference: NDArray, spacing: float) -> NDArray:
    """The acceleration a tilting tank puts on both planes' horizontal sensors, with its sign undone.

    ``(g / L) (d_top - d_bottom)`` [m/s^2], the one definition of the gravity-tilt term: its double
    integral is added to both planes' displacement, in the time domain (:func:`correct_gravity_tilt`) or
    in the spectrum (:func:`gravity_tilt_hook`), so both integration routes correct the same term.

    Parameters
    ----------
    difference : numpy.ndarray
        Displacement of the top plane minus the bottom one, or its spectrum [m].
    spacing : float
        Height of the top plane above the bottom one, ``L`` [m].
    """
    return difference * (G_N / spacing)


def gravity_tilt_hook(spacing: float) -> Callable[[list[NDArray], NDArray, NDArray], None]:
    """Spectral form of :func:`correct_gravity_tilt` for :func:`~bench.signal.integrate.integrate_frequency`.

    The returned hook takes the displacement spectra ``[D_bottom, D_top]`` of one axis, the frequencies and
    the integration kernel ``K = -|H_hp|^3 / omega^2`` and adds ``K`` times
    :func:`gravity_tilt_acceleration` of ``D_top - D_bottom`` to both: no FFT beyond the integration's own
    (the time-domain form costs two more per axis, half the pipeline's FFT work again on long records).

    Parameters
    ----------
    spacing : float
        Height of the top plane above the bottom one, ``L`` [m].
    """

    def hook(spectra: list[NDArray], f: NDArray, kernel: NDArray) -> None:
        bottom, top = spectra
        term = gravity_tilt_acceleration(top - bottom, spacing)
        term *= kernel
        bottom += term
        top += term

    return hook


def correct_gravity_tilt(
    bottom: NDArray,
    top: NDArray,
    spacing: float,
    integrate: Callable[[NDArray], NDArray],
) -> tuple[NDArray, NDArray]:
    """Remove the gravity component a tilting tank puts on horizontal accelerometers.

    Parameters
    ----------
    bottom, top : numpy.ndarray, shape (n_samples,)
        Displacement obtained from the bottom and top sensors of one axis [m].
    spacing : float
        Height of the top plane above the bottom one, ``L`` [m].
    integrate : callable
        The pipeline's double integration of one channel, acceleration (n,) -> displacement (n,).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Corrected bottom and top displacement [m].

    Notes
    -----
    A sensor's axis tilts by ``Delta / L`` when the top plane moves ``Delta = d_top - d_bottom`` more than
    the bottom one, so both sensors read ``a - g Delta / L``. The double integral of the reading is then
    ``d + g Delta / (omega^2 L)`` on both planes, so the measured difference *is* ``Delta``, and
    ``d = D + II[(g / L) (D_top - D_bottom)]`` exactly, ``II`` being the double integration.
    """
    term = integrate(gravity_tilt_acceleration(top - bottom, spacing))
    return bottom + term, top + term
