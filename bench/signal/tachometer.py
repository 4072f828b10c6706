"""Speed and shaft angle from a tachometer (keyphasor) channel: once-per-revolution pulses.

A channel named ``tachometer`` (``sensor = "tachometer"`` in the channel map, ``docs/channel-map.md``)
carries TTL-like pulses, one per revolution. :func:`pulse_edges` finds the rising edges: the threshold
is the mid-level between the low and high levels (the 1st and 99th percentiles; the 0.1th and 99.9th
for pulses filling less than 1 % of the samples), with a hysteresis of
:data:`HYSTERESIS` of the swing either side (an edge counts once the signal has been below the lower and
then above the upper threshold), and the instant of each edge is interpolated linearly between the two
samples that straddle the mid-level (sub-sample). :func:`tachometer_speed` then puts the angle
``2 pi k`` at edge ``k`` (the keyphasor's edge is the angle's origin: phases become absolute) and
interpolates it between the edges with a cubic spline; the speed is its derivative. When the edge
jitter exceeds :data:`JITTER_SMOOTHED` of a sample (edges that are steps between two samples: half a
sample of quantization), the edge times are first smoothed against the revolution count by a local
cubic of the count against time over :data:`SMOOTHING_EDGES` edges (:func:`smooth_edges`), which keeps
a smooth speed change, a start from rest included.

A keyphasor with ``p`` marks on the shaft (``pulses_per_rev = p`` in the channel map) gives ``p``
pulses a revolution: every ``p``-th edge is kept, the first one found being the angle's origin. An
undeclared one would double the speed without a word, so :func:`pulses_warning` compares the
vibration's order-locked content: at a speed twice the shaft's the 1X of the unbalance sits at order
1/2 of the pulse train, which a real once-per-revolution train never shows.

Uncertainty: the edge jitter ``sigma_t`` is estimated from the third differences of the edge times
(``var(d^3 t) = 20 sigma_t^2`` for white jitter; a smooth speed change adds little), and each
revolution's speed ``1 / T`` has the standard error ``f^2 sqrt(2) sigma_t``.

References
----------
Bently, D. E. & Hatch, C. T. (2002), *Fundamentals of Rotating Machinery Diagnostics*, ch. 5 (the
Keyphasor). ``docs/orbits.md`` ("Order tracking", "With a tachometer").
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError
from bench.records import Record
from bench.signal.speed_track import SpeedTrack

__all__ = [
    "HYSTERESIS",
    "MAX_RATIO",
    "MIN_PULSES",
    "TACHOMETER",
    "pulse_edges",
    "pulses_warning",
    "record_pulses_per_rev",
    "smooth_edges",
    "tachometer_speed",
]

#: the channel name (channel map: ``sensor = "tachometer"``)
TACHOMETER = "tachometer"
#: hysteresis either side of the mid-level, as a fraction of the swing between the levels [-]
HYSTERESIS = 0.2
#: edge times are smoothed when their jitter exceeds this fraction of a sample [-]
JITTER_SMOOTHED = 0.05
#: edges in the local cubic that smooths jittery edge times [-]
SMOOTHING_EDGES = 9
#: fewest pulses a tachometer channel must hold [-]
MIN_PULSES = 4
#: largest ratio of one revolution's duration to the one before (or its inverse) [-]: a missing pulse
#: gives 2, an extra one less than 1/1.6 or, after it, more than 1.6; speeds do not change that fast
MAX_RATIO = 1.6
#: an order of the pulse train this many times stronger than order 1 says the pulses per revolution are
#: wrong (:func:`pulses_warning`) [-]
ORDER_RATIO = 3.0
#: samples :func:`pulses_warning` demodulates at most (a longer record is taken every k-th sample) [-]
ORDER_SAMPLES = 200_000


def _levels(x: NDArray) -> tuple[float, float]:
    """The low and high levels of a pulse train: the 1st and 99th percentiles, or the 0.1th and 99.9th
    when the pulses fill less than 1 % of the samples (short keyphasor notches at a low speed: the 1st
    and 99th percentiles then both sit on the base level). A glitch of fewer than 0.1 % of the samples
    moves neither."""
    low, high, low2, high2 = (float(v) for v in np.percentile(x, [1.0, 99.0, 0.1, 99.9]))
    if high - low < 0.5 * (high2 - low2):
        return low2, high2
    return low, high


def pulse_edges(signal: NDArray, sample_rate: float, *, hysteresis: float = HYSTERESIS) -> NDArray:
    """Instants of the rising edges of a pulse train [s from the first sample], sub-sample.

    Parameters
    ----------
    signal : numpy.ndarray, shape (n,)
        The tachometer's samples [any unit].
    sample_rate : float
        [Hz].
    hysteresis : float, optional
        Half-width of the dead band about the mid-level, as a fraction of the swing [-].

    Returns
    -------
    numpy.ndarray
        Edge times, increasing; empty when the signal has no swing or no complete edge.
    """
    x = np.asarray(signal, dtype=float)
    if x.size < 3 or not np.all(np.isfinite(x)):
        return np.zeros(0)
    low, high = _levels(x)
    swing = high - low
    if not swing > 1e-9 * max(abs(high), abs(low), 1e-300):
        return np.zeros(0)
    mid = 0.5 * (low + high)
    upper, lower = mid + hysteresis * swing, mid - hysteresis * swing
    state = np.where(x >= upper, 1, np.where(x <= lower, -1, 0))
    set_at = np.flatnonzero(state)
    if set_at.size < 2:
        return np.zeros(0)
    held = state[set_at]
    rises = set_at[1:][(held[1:] == 1) & (held[:-1] == -1)]  # first sample above upper after a low
    below = np.maximum.accumulate(np.where(x < mid, np.arange(x.size), -1))
    j = below[rises]  # the last sample below the mid-level before it
    j = j[(j >= 0) & (j + 1 < x.size)]
    frac = (mid - x[j]) / (x[j + 1] - x[j])
    return (j + frac) / sample_rate


def _check_intervals(edges: NDArray, source: str) -> None:
    """Refuse a pulse train with a missing or an extra pulse: a revolution that lasts :data:`MAX_RATIO`
    times the one before, or 1/:data:`MAX_RATIO` of it (a missing pulse doubles an interval, an extra
    one splits it). The first and last ratios are not checked: from rest (or to rest) the first
    revolution lasts 2.4 times the second.

    Parameters
    ----------
    edges : numpy.ndarray
        Edge times [s], increasing.
    source : str
        Name of the channel or input for messages.
    """
    periods = np.diff(edges)
    ratio = periods[1:] / periods[:-1]
    inner = np.arange(1, ratio.size - 1)
    bad = inner[(ratio[inner] > MAX_RATIO) | (ratio[inner] < 1.0 / MAX_RATIO)]
    if bad.size:
        k = int(bad[0]) + 1
        raise InputFormatError(
            f"{source}: the tachometer's revolution from {edges[k]:.4g} s lasts {ratio[k - 1]:.2f} times "
            f"the one before ({bad.size} such jump{'s' if bad.size != 1 else ''}): a missing or an extra "
            "pulse; fix the channel or track without it (--no-tachometer)"
        )


def smooth_edges(edges: NDArray, width: int = SMOOTHING_EDGES) -> NDArray:
    """Jittery edge times smoothed by a local cubic of the revolution count against time.

    Each edge is moved to where the cubic fitted (least squares) to the ``width`` edges about it, the
    count ``k`` as a function of ``t``, reaches its own count (one Newton step). From rest at a constant
    rate the count is a quadratic in time, so the first revolutions keep no bias; smoothing the times
    against the count instead (Savitzky-Golay), ``t ~ sqrt(k)`` there, put the first tracked instant's
    speed 1.5-7 % off.

    Parameters
    ----------
    edges : numpy.ndarray, shape (n,)
        Edge times [s], increasing, ``n >= width``.
    width : int, optional
        Edges per local fit (odd) [-]; the first and last ``width // 2`` edges use the end windows.

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    n = edges.size
    start = np.clip(np.arange(n) - width // 2, 0, n - width)
    idx = start[:, None] + np.arange(width)
    tw = edges[idx] - edges[:, None]  # about each edge's own time
    scale = np.abs(tw).max(axis=1)
    basis = (tw / scale[:, None])[..., None] ** np.arange(4)  # (n, width, 4)
    counts = (idx - np.arange(n)[:, None]).astype(float)
    normal = np.einsum("nwi,nwj->nij", basis, basis)
    coef = np.linalg.solve(normal, np.einsum("nwi,nw->ni", basis, counts)[..., None])[..., 0]
    return np.asarray(edges - scale * coef[:, 0] / coef[:, 1])  # p(t_i) = k_i, p' = coef_1 / scale


def tachometer_speed(
    signal: NDArray,
    sample_rate: float,
    *,
    delay: float = 0.0,
    source: str = "tachometer",
    pulses_per_rev: int = 1,
) -> SpeedTrack:
    """Speed and absolute shaft angle at every sample from a pulse train of ``pulses_per_rev`` a revolution.

    Parameters
    ----------
    signal : numpy.ndarray, shape (n,)
        The tachometer's samples [any unit].
    sample_rate : float
        [Hz].
    delay : float, optional
        The channel's delay after the nominal scan instant [s] (multiplexer), taken off the edges.
    source : str, optional
        Name of the channel or input for messages.
    pulses_per_rev : int, optional
        Marks on the shaft [-]: every ``pulses_per_rev``-th edge is kept, from the first.

    Returns
    -------
    SpeedTrack
        ``time``: the middle of each revolution [s from the first sample], ``speed_hz`` the spline's speed
        there, ``speed_stderr_hz`` from the edge jitter; the angle is ``2 pi k`` at edge ``k``, NaN
        outside the first and last edges.

    Raises
    ------
    InputFormatError
        If the channel holds fewer than :data:`MIN_PULSES` pulses.
    """
    from scipy.interpolate import CubicSpline

    x = np.asarray(signal, dtype=float)
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise InputFormatError(
            f"{source}: the tachometer channel holds {bad.size} NaN or infinite sample"
            f"{'s' if bad.size != 1 else ''}, the first at {bad[0] / sample_rate:g} s; fix the channel or "
            "track without it (--no-tachometer)"
        )
    if not (isinstance(pulses_per_rev, int | np.integer) and pulses_per_rev >= 1):
        raise InputFormatError(f"{source}: pulses_per_rev must be an integer >= 1, got {pulses_per_rev!r}")
    found = pulse_edges(x, sample_rate)[:: int(pulses_per_rev)]
    edges = found - delay
    if edges.size < MIN_PULSES:
        raise InputFormatError(
            f"{source}: the tachometer channel has {edges.size} pulse{'s' if edges.size != 1 else ''}; "
            f"bench track needs at least {MIN_PULSES} once-per-revolution pulses (or drop the channel "
            "to track without it)"
        )
    if np.any(np.diff(edges) <= 0):
        raise InputFormatError(f"{source}: the tachometer's pulses are not in order")
    _check_intervals(edges, source)
    k = np.arange(edges.size, dtype=float)
    d3 = np.diff(edges, 3)
    jitter = 1.4826 * float(np.median(np.abs(d3 - np.median(d3)))) / np.sqrt(20.0) if d3.size >= 3 else 0.0
    # hard steps (no sample on the edge): every edge at the same fraction of a sample, its time quantized
    # to the sample grid; at a steady speed the third differences hide that (their median is 0)
    fraction = np.mod(found * sample_rate, 1.0)
    if found.size >= 3 and np.ptp(fraction) < 1e-6:
        jitter = max(jitter, 1.0 / (np.sqrt(12.0) * sample_rate))
    if jitter > JITTER_SMOOTHED / sample_rate and edges.size >= SMOOTHING_EDGES:
        edges = smooth_edges(edges)
    spline = CubicSpline(edges, 2.0 * np.pi * k)
    n = np.asarray(signal).shape[0]
    t = np.arange(n) / sample_rate
    inside = (t >= edges[0]) & (t <= edges[-1])
    angle = np.full(n, np.nan)
    speed = np.full(n, np.nan)
    angle[inside] = spline(t[inside])
    speed[inside] = spline(t[inside], 1) / (2.0 * np.pi)
    mids = 0.5 * (edges[1:] + edges[:-1])
    per_rev = 1.0 / np.diff(edges)
    return SpeedTrack(
        time=mids,
        speed_hz=spline(mids, 1) / (2.0 * np.pi),
        speed_stderr_hz=per_rev**2 * np.sqrt(2.0) * jitter,
        sample_speed_hz=speed,
        angle=angle,
        source="tachometer",
    )


def record_pulses_per_rev(record: Record) -> Any:
    """The pulses a revolution of the ``record``'s tachometer channel: its ``pulses_per_rev`` (from the
    channel map, kept in the channel's ``extra``) as stored, else 1 (:func:`tachometer_speed` refuses
    what is not an integer >= 1)."""
    c = record.channel_names.index(TACHOMETER)
    return record.channels[c].extra.get("pulses_per_rev", 1)


def pulses_warning(angle: NDArray, acceleration: NDArray, pulses_per_rev: int = 1) -> str | None:
    """A warning when the vibration says the tachometer gives another number of pulses a revolution.

    The mean-free ``acceleration`` (n, channels) is demodulated at orders 1/4, 1/3, 1/2, 1, 2, 3 and
    4 of the tachometer's ``angle`` [rad] (NaN outside its first and last edges): the unbalance's 1X is
    order-locked to the shaft, so when order ``1/p`` (or ``p``) is more than :data:`ORDER_RATIO`
    times order 1, the train has ``p`` times more (or fewer) pulses a revolution than the
    ``pulses_per_rev`` assumed, and the speed is ``p`` times too high (or low).

    Examples
    --------
    >>> t = np.arange(20_000) / 1000.0
    >>> shaft = 2 * np.pi * 13.0 * t
    >>> acc = np.cos(shaft)[:, None]
    >>> pulses_warning(shaft, acc) is None, pulses_warning(2 * shaft, acc)[:44]
    (True, 'the vibration is strongest at order 1/2 of t')
    """
    inside = np.isfinite(angle)
    if np.count_nonzero(inside) < 16:
        return None
    rows = np.flatnonzero(inside)
    rows = rows[:: -(-rows.size // ORDER_SAMPLES)]  # the means need no more samples (an hour: 3.6 million)
    acc = acceleration[rows] - acceleration[rows].mean(axis=0)
    # orders 1/4, 1/3, 1/2, 1, 2, 3, 4: powers of one phasor at order 1/12, by multiplication
    u = {1: np.exp(-1j * angle[rows] / 12)}
    for n, (a, b) in {2: (1, 1), 3: (2, 1), 4: (3, 1), 6: (3, 3), 12: (6, 6), 24: (12, 12)}.items():
        u[n] = u[a] * u[b]
    u[36], u[48] = u[24] * u[12], u[24] * u[24]
    orders = (1 / 4, 1 / 3, 1 / 2, 1.0, 2.0, 3.0, 4.0)
    power = [float(np.sum(np.abs(u[round(12 * m)] @ acc) ** 2)) for m in orders]
    k = int(np.argmax(power))
    m = orders[k]
    implied = pulses_per_rev * round(1 / m) if m < 1 else pulses_per_rev / m
    if m == 1.0 or power[k] <= ORDER_RATIO**2 * power[3] or implied != int(implied):
        return None  # order 2 of a once-per-revolution train: a 2X, not a pulse count
    name = f"1/{round(1 / m)}" if m < 1 else f"{m:g}"
    return (
        f"the vibration is strongest at order {name} of the tachometer's revolution "
        f"({np.sqrt(power[k] / max(power[3], 1e-300)):.1f} times order 1): the channel may give "
        f"{implied:g} pulses a revolution, not {pulses_per_rev}, and the speeds be {1 / m:g} times the "
        f"shaft's; set pulses_per_rev = {implied:g} for the tachometer in the channel map"
    )
