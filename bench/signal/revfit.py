"""Weighted least squares on every window of whole revolutions at once, from per-revolution sums.

The fits of :mod:`bench.signal.track` (the speed's phase fit and the order tracking) are linear least
squares over windows of ``N`` whole revolutions stepped by whole revolutions, so the windows overlap. Each
sample's regressors are built once: per revolution ``r`` the normal-equation sums
``sum u_m(i) b(i) b(i)^T``, ``sum u_m b y^T`` and ``sum u_m y^2`` are accumulated for the few functions
``u_m`` of the shaft angle whose combinations give each window's weights (Hann in the angle domain:
``w = 1/2 - 1/2 cos((theta - theta_0)/N)`` with ``theta_0`` the window's first revolution, so ``u`` is
``1, cos(theta/N), sin(theta/N)``), and each window sums its ``N`` revolutions. The cost is that of one
pass over the samples whatever ``N`` and the step, against ``N / step`` passes when every window gathers
its own samples.

Regressors: per-sample functions ``F`` (the first a constant) and a linear trend of the first
``n_trend`` of them, ``tau F`` with ``tau = t - t_c`` the time from the window's centre. The revolutions'
sums are kept about their own start time (``s = t - t_r``), and moved to each window's centre exactly
(``tau = s + (t_r - t_c)``), so no sum carries the record's absolute time (no cancellation on hour-long
records).

References
----------
Fyfe, K. R. & Munck, E. D. S. (1997), "Analysis of computed order tracking", MSSP 11(2):187-205.
``docs/orbits.md`` ("Order tracking").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["WindowFits", "fit_windows"]

Window = Literal["hann", "rectangular"]

#: samples gathered per batch of revolutions (memory: samples x 3 x columns x 8 bytes) [-]
BATCH_SAMPLES = 1 << 17


@dataclass(frozen=True)
class WindowFits:
    """Weighted least-squares fits of every window (``K`` windows, ``p`` columns, ``c`` signals)."""

    #: coefficients, shape (K, p, c): columns ``F`` then ``tau F[:, :n_trend]``
    coef: NDArray
    #: residual variance of each signal (white noise), shape (K, c)
    var: NDArray
    #: covariance of the coefficients per unit variance, shape (K, p, p)
    cov: NDArray
    #: shaft angle at each window's centre [rad], shape (K,)
    centre: NDArray
    #: time of each window's centre [s], shape (K,)
    time: NDArray
    #: weighted mean of each signal over the window (the constant column's normal sums), shape (K, c)
    mean: NDArray
    #: weighted mean time over the window [s], shape (K,)
    mean_time: NDArray


def _bounds(theta: NDArray) -> tuple[int, NDArray]:
    """First whole revolution ``k0`` and the first sample of each whole revolution from it."""
    rev = theta / (2.0 * np.pi)
    k0 = int(np.ceil(rev[0]))
    k1 = int(np.floor(rev[-1]))
    if k1 <= k0:
        return k0, np.zeros(0, dtype=int)
    return k0, np.searchsorted(rev, np.arange(k0, k1 + 1), side="left")


def _weights_basis(phase: NDArray, window: Window, revolutions: int) -> NDArray:
    """``u_m`` and the two more terms of ``w^2`` at each sample, shape (..., 5).

    Hann: 1, cos, sin of ``phase / N``, then cos, sin of ``2 phase / N``; rectangular: 1, then zeros.
    """
    if window == "rectangular":
        out = np.zeros((*phase.shape, 5))
        out[..., 0] = 1.0
        return out
    a = phase / revolutions
    c, s = np.cos(a), np.sin(a)
    return np.stack([np.ones_like(a), c, s, c * c - s * s, 2.0 * s * c], axis=-1)


def _batches(lengths: NDArray) -> list[tuple[int, int, int]]:
    """(first, end, longest) revolutions of each batch of at most :data:`BATCH_SAMPLES` padded samples."""
    out = []
    r0, n_rev = 0, lengths.size
    while r0 < n_rev:
        # revolutions of a batch are padded to its longest: take as many as fit at the running maximum
        running = np.maximum.accumulate(lengths[r0:])
        fits = running * np.arange(1, running.size + 1) <= BATCH_SAMPLES
        r1 = r0 + max(1, int(np.count_nonzero(fits)))
        out.append((r0, r1, int(running[r1 - r0 - 1])))
        r0 = r1
    return out


BasisFunction = Callable[[int, int], NDArray]


def _per_revolution(
    t: NDArray,
    basis: BasisFunction,
    shape: tuple[int, int, int],
    y: NDArray,
    phase: NDArray,
    edges: NDArray,
    weights: tuple[Window, int],
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Per revolution: ``sum u_m b b^T`` (R, M, p, p), ``sum u_m b y^T`` (R, M, p, c), ``sum u_m y^2``
    (R, M, c), and the sums of the five terms of the weights and their squares (R, 5)."""
    q, n_trend, n_u = shape
    c, p = y.shape[1], q + n_trend
    n_rev = edges.size - 1
    mm = np.empty((n_rev, n_u, p, p))
    vv = np.empty((n_rev, n_u, p, c))
    yy = np.empty((n_rev, n_u, c))
    scalar = np.empty((n_rev, 5))
    lengths = np.diff(edges)
    for r0, r1, longest in _batches(lengths):
        lo, hi = int(edges[r0]), int(edges[r1])
        pos = np.arange(longest)[None, :]
        inside = pos < lengths[r0:r1, None]
        idx = edges[r0:r1, None] - lo + np.where(inside, pos, 0)  # into the block lo:hi
        mask = inside.astype(float)
        f = basis(lo, hi)[idx] * mask[:, :, None]
        s = t[lo:hi][idx] - t[edges[r0:r1]][:, None]
        b = np.concatenate([f, s[:, :, None] * f[:, :, :n_trend]], axis=2)  # (R, L, p)
        yb = y[lo:hi][idx] * mask[:, :, None]
        uw = _weights_basis(phase[lo:hi][idx], *weights) * mask[:, :, None]  # (R, L, 5)
        bu = (b[:, :, None, :] * uw[:, :, :n_u, None]).reshape(r1 - r0, longest, n_u * p)
        but = bu.transpose(0, 2, 1)
        mm[r0:r1] = (but @ b).reshape(r1 - r0, n_u, p, p)
        vv[r0:r1] = (but @ yb).reshape(r1 - r0, n_u, p, c)
        yy[r0:r1] = uw[:, :, :n_u].transpose(0, 2, 1) @ (yb * yb)
        scalar[r0:r1] = uw.sum(axis=1)
    return mm, vv, yy, scalar


def _window_coefficients(starts: NDArray, window: Window, revolutions: int) -> tuple[NDArray, NDArray]:
    """Each window's weights as combinations of ``u`` (K, M), and of the scalar sums of ``w^2`` (K, 5)."""
    if window == "rectangular":
        return np.ones((starts.size, 1)), np.column_stack([np.ones(starts.size), np.zeros((starts.size, 4))])
    a = 2.0 * np.pi * starts / revolutions
    cw = np.column_stack([np.full(a.size, 0.5), -0.5 * np.cos(a), -0.5 * np.sin(a)])
    # w^2 = 3/8 - cos(phi)/2 + cos(2 phi)/8
    cw2 = np.column_stack(
        [
            np.full(a.size, 0.375),
            -0.5 * np.cos(a),
            -0.5 * np.sin(a),
            0.125 * np.cos(2 * a),
            0.125 * np.sin(2 * a),
        ]
    )
    return cw, cw2


def fit_windows(
    t: NDArray,
    theta: NDArray,
    basis: BasisFunction,
    n_basis: int,
    n_trend: int,
    y: NDArray,
    *,
    revolutions: int,
    step: int = 1,
    window: Window = "hann",
) -> WindowFits:
    """Weighted least squares of ``y`` on ``[F, tau F[:, :n_trend]]`` over every window of revolutions.

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times [s], increasing.
    theta : numpy.ndarray, shape (n,)
        Shaft angle at each sample [rad], increasing.
    basis : callable
        ``basis(lo, hi)`` gives the per-sample regressors ``F`` of samples ``lo:hi``, shape
        ``(hi - lo, n_basis)``; column 0 must be the constant 1.
    n_basis : int
        Columns of ``F``.
    n_trend : int
        How many of the first columns of ``F`` also get a linear trend in time (>= 1).
    y : numpy.ndarray, shape (n, c)
        The signals fitted.
    revolutions : int
        Whole revolutions per window ``N``.
    step : int, optional
        Revolutions between the windows' starts.
    window : {"hann", "rectangular"}, optional
        The weights over a window, in the angle domain.

    Returns
    -------
    WindowFits
        Empty arrays (K = 0) when the record holds fewer than ``N`` whole revolutions.

    Notes
    -----
    The covariance is the white-noise covariance of a weighted fit, ``G^-1 (X^T W^2 X) G^-1``, with
    ``X^T W^2 X`` approximated by ``(sum w^2 / sum w) G``: exact for regressors that oscillate within the
    window (the orders), an approximation for the trend columns.
    """
    k0, edges = _bounds(theta)
    n_rev = max(edges.size - 1, 0)
    starts = np.arange(0, max(n_rev - revolutions + 1, 0), step)
    q, c = n_basis, y.shape[1]
    p = q + n_trend
    if starts.size == 0:
        z = np.zeros(0)
        return WindowFits(
            np.zeros((0, p, c)), np.zeros((0, c)), np.zeros((0, p, p)), z, z, np.zeros((0, c)), z
        )
    n_u = 1 if window == "rectangular" else 3
    mm, vv, yy, scalar = _per_revolution(
        t, basis, (q, n_trend, n_u), y, theta - 2.0 * np.pi * k0, edges, (window, revolutions)
    )
    cw, cw2 = _window_coefficients(starts, window, revolutions)
    centre = 2.0 * np.pi * (k0 + starts + revolutions / 2.0)
    tc = np.interp(centre, theta, t)
    k = starts.size
    big = np.zeros((k, 1, p * (p + c) + c))
    w_sum2, counts = np.zeros(k), np.zeros(k)
    lengths, tr = np.diff(edges), t[edges[:-1]]
    flat = np.concatenate([mm.reshape(n_rev, n_u, -1), vv.reshape(n_rev, n_u, -1), yy], axis=2)
    for i in range(revolutions):
        r = slice(i, i + step * (k - 1) + 1, step)  # revolution i of every window
        part = cw[:, None, :] @ flat[r]  # (K, 1, p p + p c + c): the window's weights on that revolution
        m = part[:, 0, : p * p].reshape(k, p, p)
        v = part[:, 0, p * p : p * (p + c)].reshape(k, p, c)
        delta = (tr[r] - tc)[:, None, None]
        # move the revolution's trend columns from its own origin to the window's centre: tau = s + delta
        m[:, q:, :] += delta * m[:, :n_trend, :]
        m[:, :, q:] += delta * m[:, :, :n_trend]
        v[:, q:, :] += delta * v[:, :n_trend, :]
        big += part
        w_sum2 += np.sum(cw2 * scalar[r], axis=1)
        counts += lengths[r]
    big_g = big[:, 0, : p * p].reshape(k, p, p)
    big_v = big[:, 0, p * p : p * (p + c)].reshape(k, p, c)
    return _solve(big_g, big_v, big[:, 0, p * (p + c) :], w_sum2, counts, centre, tc, q)


def _solve(
    big_g: NDArray,
    big_v: NDArray,
    big_y: NDArray,
    w_sum2: NDArray,
    counts: NDArray,
    centre: NDArray,
    tc: NDArray,
    q: int,
) -> WindowFits:
    """Coefficients, residual variances and covariances from the windows' normal sums (column ``q``: tau)."""
    p = big_g.shape[1]
    inv = np.linalg.inv(big_g)
    coef = inv @ big_v
    w_sum = big_g[:, 0, 0]
    resid = big_y - np.einsum("kpc,kpc->kc", coef, big_v)
    resid = np.maximum(resid, 1e-15 * big_y)  # rounding of a near-exact fit
    dof = np.maximum(counts - p, 1.0)
    mean_w = w_sum / counts
    var = resid / dof[:, None] / mean_w[:, None]
    cov = inv * (w_sum2 / w_sum)[:, None, None]
    return WindowFits(
        coef=coef,
        var=var,
        cov=cov,
        centre=centre,
        time=tc,
        mean=big_v[:, 0, :] / w_sum[:, None],
        mean_time=tc + big_g[:, 0, q] / w_sum,
    )
