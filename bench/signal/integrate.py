"""Acceleration to displacement: detrend, taper, pad, zero-phase high-pass and double integration.

Two routes, both on the whole record and both returning displacement at the record's own samples:

* frequency domain (default, "omega arithmetic"): least-squares linear detrend, Tukey taper, zero pads of
  at least ``1.5 n / f_c`` in total, FFT, multiplication by ``-1 / omega^2`` and by a magnitude-only
  (zero-phase) Butterworth high-pass once per stage (acceleration, velocity, displacement: ``|H|^3``),
  inverse FFT, pads stripped (gmprocess style; Boore 2005);
* time domain: the same detrend, taper and pads, then a zero-phase Butterworth high-pass
  (``sosfiltfilt``) before each cumulative trapezoid and on the displacement (Boore & Bommer 2005;
  the enDAQ/ObsPy chains, with the pads they lack).

Both routes bias a harmonic by a real, known gain (high-pass magnitude, trapezoid gain), returned by
:func:`processing_gain` so the harmonic fit can divide it out. The samples near the ends carry the taper
and the filters' edge transients; :func:`kept_window` says which samples to measure on.

References
----------
Boore, D. M. (2005), "On pads and filters: processing strong-motion data", BSSA 95(2), 745-750.
Boore, D. M. & Bommer, J. J. (2005), Soil Dyn. Earthq. Eng. 25, 93-115, doi 10.1016/j.soildyn.2004.10.007.
Converse, A. M. & Brady, A. G. (1992), BAP: basic strong-motion accelerogram processing software, USGS
OFR 92-296 (pad length ``1.5 n / f_c``). Campos & Nicoletti (2014), section 3 (orbits by integrating the
acceleration twice), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal, get_args

import numpy as np
import scipy.fft
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from bench.errors import ParameterError

__all__ = [
    "DEFAULT_ORDER",
    "DEFAULT_TAPER",
    "METHODS",
    "STAGES",
    "Method",
    "check_method",
    "detrend_linear",
    "digital_highpass_magnitude",
    "highpass_magnitude",
    "integrate_frequency",
    "integrate_time",
    "kept_window",
    "pad_samples",
    "processing_gain",
    "trapezoid_gain",
    "tukey_window",
]

Method = Literal["frequency", "time"]
METHODS: tuple[str, ...] = get_args(Method)

#: order of the magnitude-only Butterworth high-pass (frequency route) and of the total zero-phase
#: high-pass per stage (time route: ``sosfiltfilt`` of order/2 runs twice) [-]
DEFAULT_ORDER = 4
#: total fraction of the record inside the Tukey taper (half at each end) [-]
DEFAULT_TAPER = 0.1
#: the high-pass acts on acceleration, velocity and displacement (both routes) [-]. Once only, a
#: 4th-order corner at f_1X / 5 leaves 8 % of a 1.4 Hz suspension transient, whose leakage costs up to
#: 0.4 % of a small 1X orbit on 3 s; three times, 0.06 % and 0.05 % (tests/signal/test_accuracy.py).
STAGES = 3

#: frequency multiplier applied to each channel's spectrum, ``correction(f) -> complex array``
Correction = Callable[[NDArray], NDArray]
#: a hook run on the spectra of a group of channels before the inverse FFT:
#: ``hook(spectra, f, kernel)``, modifying ``spectra`` (list of complex arrays) in place
GroupHook = Callable[[list[NDArray], NDArray, NDArray], None]


def check_method(method: str) -> Method:
    """Return ``method`` if it is a known integration route, else raise ParameterError."""
    if method not in METHODS:
        raise ParameterError(f"integration method must be one of {', '.join(METHODS)}; got {method!r}")
    return method  # type: ignore[return-value]


def detrend_linear(x: NDArray) -> NDArray:
    """Remove the least-squares straight line from each column (closed form, no design matrix).

    Parameters
    ----------
    x : numpy.ndarray, shape (n_samples,) or (n_samples, n_channels)

    Returns
    -------
    numpy.ndarray
        A new array, same shape.

    Examples
    --------
    >>> import numpy as np
    >>> bool(np.allclose(detrend_linear(np.arange(5.0) * 3 + 2), 0))
    True
    """
    n = x.shape[0]
    s = np.arange(n, dtype=float) - (n - 1) / 2.0  # centred abscissa: slope and mean decouple
    mean = x.mean(axis=0)
    slope = np.tensordot(s, x, axes=(0, 0)) / np.dot(s, s) if n > 1 else np.zeros_like(mean)
    return x - mean - np.multiply.outer(s, slope)


def tukey_window(n: int, fraction: float = DEFAULT_TAPER) -> NDArray:
    """Tukey (tapered cosine) window with ``fraction`` of the samples inside the cosine lobes [-].

    ``fraction`` = 0.1 tapers 5 % at each end (ObsPy/SAC default 5 % Hann; enDAQ's example 5 %).

    Parameters
    ----------
    n : int
        Length of the window [samples].
    fraction : float, optional
        Share of the samples in the two lobes together, in [0, 1] [-].

    Returns
    -------
    numpy.ndarray, shape (n,)
        Window [-].

    Raises
    ------
    ParameterError
        If ``fraction`` is outside [0, 1].
    """
    if not 0.0 <= fraction <= 1.0:
        raise ParameterError(f"taper fraction must be in [0, 1], got {fraction!r}")
    return np.asarray(scipy.signal.windows.tukey(n, fraction), dtype=float)


def pad_samples(highpass: float, sample_rate: float, order: int = DEFAULT_ORDER) -> int:
    """Zero pad at *each* end: ``0.75 order / f_c`` [samples], i.e. ``1.5 order / f_c`` in total.

    Parameters
    ----------
    highpass : float
        Corner ``f_c`` of the high-pass [Hz].
    sample_rate : float
        [Hz]; converts the pad from seconds to samples (rounded up).
    order : int, optional
        Butterworth order of the high-pass [-].

    References
    ----------
    Converse & Brady (1992) via gmprocess ``zero_pad(length="fhp")``; Boore (2005).

    Examples
    --------
    >>> pad_samples(2.6, 1000.0)  # 4th order, 2.6 Hz: 1.15 s each end
    1154
    """
    return int(np.ceil(0.75 * order / highpass * sample_rate))


def highpass_magnitude(f: ArrayLike, highpass: float, order: int = DEFAULT_ORDER) -> NDArray:
    """Magnitude of an ``order``-pole Butterworth high-pass, ``1 / sqrt(1 + (f_c / f)^(2 order))`` [-].

    Zero at ``f = 0``; applied to the magnitude only, so it has no phase (gmprocess's frequency-domain
    high-pass). 0.707 at the corner.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz]; the sign is ignored.
    highpass : float
        Corner ``f_c`` [Hz].
    order : int, optional
        Butterworth order [-].

    Returns
    -------
    numpy.ndarray
        Magnitude [-], the shape of ``f``.
    """
    fa: NDArray = np.abs(np.asarray(f, dtype=float))
    with np.errstate(divide="ignore"):
        ratio = np.where(fa > 0, highpass / np.where(fa > 0, fa, 1.0), np.inf)
    return 1.0 / np.sqrt(1.0 + ratio ** (2 * order))


def trapezoid_gain(f: ArrayLike, sample_rate: float) -> NDArray:
    """Gain of the trapezoid rule relative to the exact integral ``1/(j omega)`` [-].

    ``(omega dt / 2) cot(omega dt / 2)``: 0.99944 at 13 Hz and 1 kHz, per integration; the phase is exact.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz]; the sign is ignored (1 at 0 Hz).
    sample_rate : float
        ``1 / dt`` [Hz].

    Returns
    -------
    numpy.ndarray
        Gain [-], the shape of ``f``.
    """
    x = np.pi * np.abs(np.asarray(f, dtype=float)) / sample_rate
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(x > 0, x / np.tan(np.where(x > 0, x, 1.0)), 1.0)


def processing_gain(
    f: ArrayLike, *, method: Method, highpass: float, sample_rate: float, order: int = DEFAULT_ORDER
) -> NDArray:
    """Real gain the route applies to a displacement harmonic at ``f`` [Hz], relative to exact [-].

    Frequency route: the high-pass magnitude to the power :data:`STAGES`. Time route: three zero-phase
    digital high-passes (on acceleration, velocity and displacement) and two trapezoid integrations.
    Dividing a fitted harmonic by it removes the deterministic bias (``docs/orbits.md``).

    Parameters
    ----------
    f : array_like
        Frequencies of the harmonics [Hz].
    method : {"frequency", "time"}
        The integration route.
    highpass : float
        Corner of the high-pass [Hz].
    sample_rate : float
        [Hz]; used by the time route only.
    order : int, optional
        Butterworth order of the high-pass [-].

    Returns
    -------
    numpy.ndarray
        Gain [-], the shape of ``f``.
    """
    if method == "frequency":
        return highpass_magnitude(f, highpass, order) ** STAGES
    stage = digital_highpass_magnitude(f, highpass, sample_rate, order)
    return stage**3 * trapezoid_gain(f, sample_rate) ** 2


def kept_window(n_samples: int, sample_rate: float, highpass: float, taper: float = DEFAULT_TAPER) -> slice:
    """The samples on which orbits are measured: the record minus its tapered and transient edges.

    At each end ``max(taper / 2 x n, 1 / f_c)`` samples are dropped (the taper, then one period of the
    high-pass corner, the length of its edge transient), but never more than a quarter of the record.

    Parameters
    ----------
    n_samples : int
        Length of the record [samples].
    sample_rate : float
        [Hz].
    highpass : float
        Corner ``f_c`` of the high-pass [Hz].
    taper : float, optional
        Tukey fraction [-], see :func:`tukey_window`.

    Returns
    -------
    slice
        The kept samples.

    Examples
    --------
    >>> kept_window(3000, 1000.0, 2.6)
    slice(385, 2615, None)
    """
    edge = max(int(np.ceil(taper / 2.0 * n_samples)), int(np.ceil(sample_rate / highpass)))
    edge = min(edge, n_samples // 4)
    return slice(edge, n_samples - edge)


def _taper_lobe(n: int, fraction: float) -> NDArray:
    """The rising half-cosine of :func:`tukey_window` (``scipy.signal.windows.tukey``'s formula)."""
    if fraction <= 0 or n < 2:
        return np.ones(0)
    width = int(np.floor(fraction * (n - 1) / 2.0))
    k = np.arange(width + 1)
    return 0.5 * (1.0 + np.cos(np.pi * (-1.0 + 2.0 * k / (fraction * (n - 1)))))


def _prepare_into(buf: NDArray, acc: NDArray, pad: int, lobe: NDArray, s: NDArray) -> None:
    """Write one channel detrended, tapered and zero-padded into ``buf`` (in place, no full-size temporaries
    beyond one). ``s`` is the centred sample index, ``lobe`` the taper's rising half."""
    n = acc.shape[0]
    buf[:pad] = 0.0
    buf[pad + n :] = 0.0
    seg = buf[pad : pad + n]
    seg[:] = acc
    mean = seg.mean()
    slope = float(np.dot(s, seg)) / float(np.dot(s, s)) if n > 1 else 0.0
    seg -= mean
    seg -= slope * s
    k = lobe.size
    if k:
        seg[:k] *= lobe
        seg[n - k :] *= lobe[::-1]


def integrate_frequency(
    acc: NDArray,
    sample_rate: float,
    *,
    highpass: float,
    order: int = DEFAULT_ORDER,
    taper: float = DEFAULT_TAPER,
    response: Correction | None = None,
    delays: Sequence[float] | None = None,
    groups: Sequence[Sequence[int]] | None = None,
    group_hook: GroupHook | None = None,
) -> NDArray:
    """Displacement from acceleration by omega arithmetic with a magnitude-only high-pass.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Acceleration [m/s^2].
    sample_rate : float
        [Hz].
    highpass : float
        Corner of the zero-phase Butterworth high-pass [Hz] (``f_1X / 5`` by default in the pipeline).
    order : int
        Butterworth order of the high-pass [-].
    taper : float
        Tukey fraction [-], see :func:`tukey_window`.
    response : callable, optional
        ``response(f)``: complex multiplier common to all channels at ``f`` [Hz] (the correction of the
        analog chain, :func:`bench.signal.calibrate.response_correction`).
    delays : sequence of float, optional
        Per channel, the delay of its samples after the nominal instant [s], undone exactly
        (:func:`bench.signal.calibrate.delay_correction`).
    groups : sequence of sequence of int, optional
        Channels whose spectra are held together (e.g. the x sensors of both planes); default one channel
        at a time.
    group_hook : callable, optional
        ``hook(spectra, f, kernel)`` run on a group's spectra before the inverse FFT (the gravity-tilt
        correction in its spectral form, :func:`bench.signal.calibrate.gravity_tilt_hook`).

    Returns
    -------
    numpy.ndarray, shape (n_samples, n_channels)
        Displacement [m] at the record's samples (pads stripped).

    Notes
    -----
    ``D(f) = -A(f) |H_hp(f)|^3 / (2 pi f)^2`` on the padded spectrum, a group of channels at a time (memory of
    a few channel-lengths). The FFT length is the next fast length of ``n + 2 pad``, pads of
    :func:`pad_samples`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(3000) / 1000.0
    >>> w = 2 * np.pi * 13.0
    >>> d = integrate_frequency((-(w**2) * np.cos(w * t))[:, None], 1000.0, highpass=2.6)
    >>> bool(np.abs(d[385:2615, 0] - np.cos(w * t[385:2615])).max() < 5e-3)  # kept window: 0.3 %
    True
    """
    from bench.signal.calibrate import delay_correction

    n, n_ch = acc.shape
    pad = pad_samples(highpass, sample_rate, order)
    m = scipy.fft.next_fast_len(n + 2 * pad, real=True)
    f = np.fft.rfftfreq(m, 1.0 / sample_rate)
    w2 = (2.0 * np.pi * f) ** 2
    w2[0] = 1.0
    kernel = highpass_magnitude(f, highpass, order) ** STAGES
    kernel /= w2
    kernel *= -1.0  # zero at DC
    del w2
    full = kernel if response is None else kernel * response(f)
    lobe = _taper_lobe(n, taper)
    s = np.arange(n, dtype=float) - (n - 1) / 2.0
    result = np.empty((n, n_ch), order="F")  # columns contiguous: one channel is written at a time
    buf = np.empty(m)
    for group in groups if groups is not None else [[c] for c in range(n_ch)]:
        spectra = []
        for c in group:
            _prepare_into(buf, acc[:, c], pad, lobe, s)
            spec = scipy.fft.rfft(buf)
            spec *= full
            if delays is not None and delays[c]:
                spec *= delay_correction(f, delays[c])
            spectra.append(spec)
        if group_hook is not None:
            group_hook(spectra, f, kernel)
        for c, spec in zip(group, spectra, strict=True):
            result[:, c] = scipy.fft.irfft(spec, m, overwrite_x=True)[pad : pad + n]
        del spectra
    return result


def _highpass_sos(highpass: float, sample_rate: float, order: int) -> NDArray:
    """Digital Butterworth of order ``order / 2`` (run forward and back: ``order`` in magnitude)."""
    half = max(1, order // 2)
    return np.asarray(scipy.signal.butter(half, highpass, btype="highpass", fs=sample_rate, output="sos"))


def integrate_time(
    acc: NDArray,
    sample_rate: float,
    *,
    highpass: float,
    order: int = DEFAULT_ORDER,
    taper: float = DEFAULT_TAPER,
) -> NDArray:
    """Displacement by cumulative trapezoids with a zero-phase high-pass at each stage.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Acceleration [m/s^2], already corrected for the sensor chain if wanted.
    sample_rate, highpass, order, taper
        As in :func:`integrate_frequency`; the high-pass is ``sosfiltfilt`` of a Butterworth of order
        ``order / 2``, so each stage has the magnitude ``|H|^2`` of that filter.

    Returns
    -------
    numpy.ndarray, shape (n_samples, n_channels)
        Displacement [m].

    Notes
    -----
    acceleration -> high-pass -> trapezoid -> high-pass -> trapezoid -> high-pass, on the detrended,
    tapered and padded record (Boore & Bommer 2005). ``sosfiltfilt`` is told not to add its own pads:
    the zero pads are there. Its harmonic bias is :func:`processing_gain` with ``method="time"``.
    """
    import scipy.integrate

    n, n_ch = acc.shape
    pad = pad_samples(highpass, sample_rate, order)
    sos = _highpass_sos(highpass, sample_rate, order)
    dt = 1.0 / sample_rate
    lobe = _taper_lobe(n, taper)
    s = np.arange(n, dtype=float) - (n - 1) / 2.0
    result = np.empty((n, n_ch))
    for c in range(n_ch):
        x = np.empty(n + 2 * pad)
        _prepare_into(x, acc[:, c], pad, lobe, s)
        for _ in range(2):
            x = scipy.signal.sosfiltfilt(sos, x, padtype=None)
            x = scipy.integrate.cumulative_trapezoid(x, dx=dt, initial=0.0)
        x = scipy.signal.sosfiltfilt(sos, x, padtype=None)
        result[:, c] = x[pad : pad + n]
    return result


def digital_highpass_magnitude(f: ArrayLike, highpass: float, sample_rate: float, order: int) -> NDArray:
    """Exact magnitude of one zero-phase stage of :func:`integrate_time` at ``f`` [Hz] [-].

    Parameters
    ----------
    f : array_like
        Frequencies [Hz]; the sign is ignored.
    highpass : float
        Corner of the high-pass [Hz].
    sample_rate : float
        [Hz].
    order : int
        Order of the zero-phase stage [-] (a Butterworth of ``order / 2`` run forward and backward).

    Returns
    -------
    numpy.ndarray
        ``|H|^2`` of the one-way filter [-], the shape of ``f``.
    """
    sos = _highpass_sos(highpass, sample_rate, order)
    _, h = scipy.signal.sosfreqz(sos, worN=np.abs(np.asarray(f, dtype=float)), fs=sample_rate)
    return np.asarray(np.abs(h) ** 2, dtype=float)
