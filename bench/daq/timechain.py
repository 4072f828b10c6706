"""The analog chain in the time domain, for signals that are not periodic (run-ups, coast-downs).

The chain of :class:`~bench.daq.chain.ChannelChain` (sensitivity and gain, IEPE high-pass
``s / (s + 1/tau)``, the anti-alias low-pass ``k prod(s - z) / prod(s - p)``) is one continuous
linear system. Its partial fractions ``H(s) = D + sum_j r_j / (s - p_j)`` (distinct poles) give a
diagonal state-space form ``z_j' = p_j z_j + u``, output ``Re(sum_j r_j z_j) + D u``. It is discretized
exactly at the record's own rate for an input that is, between two samples, the quintic through the six
nearest samples (docs/daq.md, Eq. D1): ``z_{n+1} = e^{p h} z_n + sum_i w_i u_{n-2+i}``, the weights
``w = h I(p h) V^-1`` from the moments ``I_k(x) = int_0^1 e^{x (1 - s)} s^k ds`` of the exponential and
the stencil's Vandermonde matrix ``V``. The sensed signal is smooth (its content is the spin's first
harmonics, far below the 300 Hz anti-alias cut-off), so the quintic is exact to ~1e-9 at 1X and 13 Hz
at 1 kHz; nothing is run at an oversampled rate. Each mode is a first-order recursion run by
:func:`modal_recursion` (chunked, ``O(sqrt N)`` numpy calls). The chain starts at rest under the first
sample (the machine starts at rest: the input is held at its first value before the start), so
nothing is assumed periodic. A channel's constant phase error (a calibration tolerance, not a causal
filter) is applied through the analytic signal. The noise is not a smooth signal; it is added at the
samples by :func:`bench.daq.chain.noise` (generated at ``oversample x`` the rate, as for a steady record).

At a constant speed the result equals the per-harmonic route (:func:`bench.daq.chain.periodic_output`)
once the IEPE transient has died out (``tests/daq/test_timechain.py``: 0.1 % and 0.1 deg).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.analog import AnalogChain
from bench.daq.chain import ChannelChain

__all__ = ["ModalChain", "filter_signal", "modal_chain", "modal_recursion", "stencil_weights"]

#: samples of the interpolating polynomial between two samples (even; a quintic)
STENCIL = 6
#: |p h| below which the moments I_k come from their power series (above: the stable recursion)
_SERIES_BELOW = 2.0


@dataclass(frozen=True)
class ModalChain:
    """Partial fractions of a chain, ``H(s) = direct + sum_j residues_j / (s - poles_j)`` [V/(m/s^2)]."""

    #: poles [rad/s], shape (n,)
    poles: NDArray
    #: residues [V/(m/s^2) rad/s], shape (n,)
    residues: NDArray
    #: direct feed-through [V/(m/s^2)]
    direct: float

    def response(self, f: NDArray) -> NDArray:
        """Complex response at ``f`` [Hz] (checks against :meth:`ChannelChain.response`).

        Parameters
        ----------
        f : numpy.ndarray
            Frequencies [Hz], >= 0.
        """
        s = 2j * np.pi * np.asarray(f, dtype=float)[..., None]
        return np.asarray(self.direct + np.sum(self.residues / (s - self.poles), axis=-1))


def modal_chain(chain: ChannelChain) -> ModalChain:
    """The chain's partial fractions: IEPE high-pass times low-pass, times sensitivity and gain.

    Parameters
    ----------
    chain : ChannelChain
        One channel's chain; its phase error is not part of it (see :func:`filter_signal`).

    Returns
    -------
    ModalChain
        Residues ``r_j = k prod_i (p_j - z_i) / prod_{i != j} (p_j - p_i)`` (docs/daq.md, Eq. D1).
    """
    z0, p0, k = chain.analog.zpk()
    zeros, poles = list(np.asarray(z0, complex)), list(np.asarray(p0, complex))
    if chain.analog.iepe_tau > 0:
        zeros.append(0.0 + 0.0j)
        poles.append(-1.0 / chain.analog.iepe_tau + 0.0j)
    gain = chain.sensitivity * chain.gain * k
    zz, pp = np.array(zeros, complex), np.array(poles, complex)
    direct = gain if len(zz) == len(pp) else 0.0
    residues = np.array(
        [gain * np.prod(pj - zz) / np.prod(np.delete(pj - pp, j)) for j, pj in enumerate(pp)], dtype=complex
    )
    return ModalChain(poles=pp, residues=residues, direct=float(np.real(direct)))


def _moments(x: NDArray, n: int) -> NDArray:
    """``I_k(x) = int_0^1 e^{x (1 - s)} s^k ds`` for k = 0 ... n-1, shape (len(x), n).

    Power series ``sum_j x^j k! / (j + k + 1)!`` for small ``|x|`` (the recursion cancels there),
    else ``I_0 = (e^x - 1) / x``, ``I_k = (k I_{k-1} - 1) / x``.
    """
    x = np.asarray(x, dtype=complex)
    out = np.empty((len(x), n), dtype=complex)
    small = np.abs(x) < _SERIES_BELOW
    xs = x[small][:, None]
    k = np.arange(n)
    term = np.broadcast_to(1.0 / (k + 1.0), (len(xs), n)).astype(complex)  # j = 0: k! / (k + 1)!
    total = term.copy()
    for j in range(40):  # term_{j+1} = term_j x / (j + k + 2); |x| < 2: 2^40 / 40! ~ 1e-36
        term = term * xs / (j + k + 2)
        total = total + term
    out[small] = total
    xl = x[~small]
    if xl.size:
        cur = np.expm1(xl) / xl
        out[~small, 0] = cur
        for kk in range(1, n):
            cur = (kk * cur - 1.0) / xl
            out[~small, kk] = cur
    return out


def stencil_weights(poles: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """Exact one-step discretization of ``z' = p z + u`` for the piecewise-quintic input (Eq. D1).

    Parameters
    ----------
    poles : numpy.ndarray, shape (m,)
        Poles ``p`` [rad/s].
    h : float
        Sample interval [s].

    Returns
    -------
    lam : numpy.ndarray, shape (m,)
        ``e^{p h}``.
    weights : numpy.ndarray, shape (m, STENCIL)
        ``z_{n+1} = lam z_n + sum_i w_i u_{n - STENCIL/2 + 1 + i}``.
    """
    nodes = np.arange(STENCIL) - (STENCIL // 2 - 1)
    vinv = np.linalg.inv(np.vander(nodes, STENCIL, increasing=True).astype(float))
    poles = np.asarray(poles, dtype=complex)
    return np.exp(poles * h), h * _moments(poles * h, STENCIL) @ vinv


def modal_recursion(lam: NDArray, g: NDArray, z0: NDArray) -> NDArray:
    """``z_n = lam z_{n-1} + g_n`` for n = 1 ... N-1 from ``z_0 = z0``, per mode, O(sqrt N) numpy calls.

    The steps are cut into chunks: every chunk's response from a zero start is run for all chunks at
    once, the chunk starts are propagated in order, and each chunk adds ``lam^k`` times its start.

    Parameters
    ----------
    lam : numpy.ndarray, shape (m,)
        Per-step factors.
    g : numpy.ndarray, shape (N, m)
        Inputs (``g_0`` unused).
    z0 : numpy.ndarray, shape (m,)
        Initial state.

    Returns
    -------
    numpy.ndarray, shape (N, m)

    Examples
    --------
    >>> z = modal_recursion(np.array([0.5]), np.ones((4, 1)), np.array([2.0]))
    >>> z[:, 0].real.tolist()
    [2.0, 2.0, 2.0, 2.0]
    """
    n_all, m = g.shape
    n = n_all - 1
    out = np.empty((n_all, m), dtype=complex)
    out[0] = z0
    if n == 0:
        return out
    length = max(1, math.isqrt(n))
    n_chunks = -(-n // length)
    padded = np.zeros((n_chunks * length, m), dtype=complex)
    padded[:n] = g[1:]
    g_t = padded.reshape(n_chunks, length, m).transpose(1, 0, 2).copy()  # step in chunk first: contiguous
    y = np.zeros((n_chunks, m), dtype=complex)
    for k in range(length):  # every chunk from a zero start, all chunks at once (in place)
        y *= lam
        y += g_t[k]
        g_t[k] = y
    lam_len = lam**length
    starts = np.empty((n_chunks, m), dtype=complex)
    s = np.asarray(z0, dtype=complex)
    for c in range(n_chunks):  # the chunk starts, in order
        starts[c] = s
        s = lam_len * s + g_t[-1, c]
    powers = lam[None, :] ** np.arange(1, length + 1)[:, None]
    g_t += powers[:, None, :] * starts[None, :, :]  # each chunk from its true start
    out[1:] = g_t.transpose(1, 0, 2).reshape(-1, m)[:n]
    return out


def _padded(u: NDArray) -> NDArray:
    """``u`` held at its first value before the start, continued by the quintic through its last six."""
    half = STENCIL // 2 - 1
    nodes = np.arange(STENCIL, dtype=float)
    vinv = np.linalg.inv(np.vander(nodes, STENCIL, increasing=True))
    ahead = np.vander(STENCIL + np.arange(half, dtype=float), STENCIL, increasing=True) @ vinv
    return np.concatenate([np.full(half, u[0]), u, ahead @ u[-STENCIL:]])


def _rotate_phase(u: NDArray, phase: float) -> NDArray:
    """``Re(analytic(u) e^{j phase})``: every frequency's phase shifted by ``phase`` (DC and Nyquist scaled
    by ``cos(phase)``, as the analytic signal gives)."""
    spec = np.fft.rfft(u)
    rot = np.full(spec.shape, np.exp(1j * phase))
    rot[0] = math.cos(phase)
    if len(u) % 2 == 0:
        rot[-1] = math.cos(phase)
    return np.fft.irfft(spec * rot, len(u))


def filter_signal(u: NDArray, rate: float, chain: ChannelChain) -> NDArray:
    """Volts out of the chain for a smooth input sampled at ``rate``, starting at rest.

    Parameters
    ----------
    u : numpy.ndarray, shape (n,), n >= STENCIL
        What the sensor senses [m/s^2] at ``k / rate``; between samples the quintic through the six
        nearest; before the first sample it is held at ``u[0]``, the chain at rest under it.
    rate : float
        Sample rate [Hz].
    chain : ChannelChain
        Sensitivity, gain, phase error and analog chain of the channel.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Output [V] at the same instants.

    References
    ----------
    docs/daq.md, Eq. (D1) (exact discretization of each mode for the piecewise-polynomial input).
    """
    u = np.asarray(u, dtype=float)
    if len(u) < STENCIL:
        raise ValueError(f"filter_signal needs at least {STENCIL} samples, got {len(u)}")
    if chain.phase:
        u = _rotate_phase(u, chain.phase)
    m = modal_chain(chain)
    out = m.direct * u
    if len(m.poles) == 0:
        return np.asarray(out)
    # a conjugate pair's modes are conjugate: run the upper one, count it twice
    keep = m.poles.imag >= -1e-12 * np.abs(m.poles)
    poles, weight = m.poles[keep], np.where(np.abs(m.poles[keep].imag) > 1e-12 * np.abs(m.poles[keep]), 2, 1)
    lam, w = stencil_weights(poles, 1.0 / rate)
    ext = _padded(u)
    n = len(u)
    g = np.zeros((n, len(poles)), dtype=complex)
    for i in range(STENCIL):  # g_{n+1}: the interval from sample n to n + 1
        g[1:] += ext[i : i + n - 1, None] * w[:, i]
    z = modal_recursion(lam, g, -u[0] / poles)  # at rest under u[0]: p z + u = 0
    return np.asarray(out + np.real(z @ (weight * m.residues[keep])))


def _fast_length(n: int) -> int:
    """The smallest ``2^a 3^b 5^c >= n`` (a fast FFT length)."""
    best = 1 << max(0, (n - 1).bit_length())
    p5 = 1
    while p5 < best:
        p35 = p5
        while p35 < best:
            p = p35
            while p < n:
                p *= 2
            best = min(best, p)
            p35 *= 3
        p5 *= 5
    return best


def _power_response(analog: AnalogChain, f: NDArray) -> NDArray:
    """``|H(f)|^2`` of the analog chain (AC coupling and low-pass) [-], in real arithmetic."""
    w = 2.0 * np.pi * f
    out = np.ones(f.shape)
    tau = analog.iepe_tau
    if tau > 0:
        out *= (w * tau) ** 2 / (1.0 + (w * tau) ** 2)
    zeros, poles, k = analog.zpk()
    out *= k * k
    for z in np.asarray(zeros, complex):
        out *= (w - z.imag) ** 2 + z.real**2
    for p in np.asarray(poles, complex):
        out /= (w - p.imag) ** 2 + p.real**2
    return out


@functools.lru_cache(maxsize=4)
def _folded_spectrum(analog: AnalogChain, n: int, rate: float, m: int, corner: float) -> NDArray:
    """Sum over the ``m`` aliases of each output bin of ``(1 + corner / |f|) |H(f)|^2``, shared by every
    channel of a record (read-only)."""
    big = n * m
    j = np.arange(n // 2 + 1)[None, :] + n * np.arange(m)[:, None]  # the aliases of each output bin
    f = np.minimum(j, big - j) * (rate / n)
    psd = _power_response(analog, f)
    if corner > 0:
        psd *= np.where(f > 0, 1.0 + corner / np.where(f > 0, f, 1.0), 0.0)
    out = psd.sum(axis=0)
    out.flags.writeable = False
    return out


def folded_noise(
    rng: np.random.Generator,
    n_samples: int,
    rate: float,
    chain: ChannelChain,
    *,
    density: float,
    corner: float = 0.0,
    oversample: int = 20,
) -> NDArray:
    """The noise of :func:`bench.daq.chain.noise` generated at the record's rate [V], shape (n_samples,).

    :func:`~bench.daq.chain.noise` draws white noise at ``oversample x`` the rate, shapes it by the
    chain in the frequency domain and keeps every ``oversample``-th value: a stationary Gaussian
    sequence whose spectrum at output bin ``f`` is the sum over its ``oversample`` aliases ``f + k rate``
    of ``density^2 / 2 (1 + corner / |f|) |H|^2``. This draws the same distribution directly: white
    noise at the rate, shaped by the square root of that folded spectrum, on a fast FFT length and
    cut to ``n_samples`` (for a long run-up the internal-rate FFT of ``noise`` costs seconds).

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator (one per channel).
    n_samples : int
        Samples.
    rate : float
        Sample rate [Hz].
    chain : ChannelChain
        The channel's chain (its phase error does not change the noise's distribution).
    density : float
        One-sided white density of the sensor, acceleration-equivalent [m/s^2/sqrt(Hz)].
    corner : float, optional
        1/f corner [Hz] (0: white only).
    oversample : int, optional
        Internal rate factor of :func:`bench.daq.chain.noise`: the aliases summed.
    """
    if density == 0:
        return np.zeros(n_samples)
    n = _fast_length(n_samples)
    folded = _folded_spectrum(chain.analog, n, float(rate), int(oversample), float(corner))
    amplitude = chain.sensitivity * chain.gain * np.sqrt(0.5 * density**2 * rate * folded)
    spec = np.fft.rfft(rng.standard_normal(n)) * amplitude
    return np.fft.irfft(spec, n)[:n_samples]
