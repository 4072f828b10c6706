"""The analog chain in the time domain, for signals that are not periodic (run-ups, coast-downs).

The chain of :class:`~bench.daq.chain.ChannelChain` (sensitivity and gain, IEPE high-pass
``s / (s + 1/tau)``, the anti-alias low-pass ``k prod(s - z) / prod(s - p)``) is one continuous
linear system. Its partial fractions ``H(s) = D + sum_j r_j / (s - p_j)`` (distinct poles) give a
diagonal state-space form, discretized exactly at the internal rate for an input that is linear between
internal samples (first-order hold; docs/daq.md, Eq. D1): with ``lambda = e^{p h}``,
``z_{n} = lambda z_{n-1} + (g1 - g2) u_{n-1} + g2 u_n``, ``g1 = (lambda - 1) / p``,
``g2 = (lambda - 1 - p h) / (p^2 h)``. Each mode is one first-order recursion run by
``scipy.signal.lfilter``; the output is ``Re(sum_j r_j z_j) + D u``. The chain starts at rest (the
machine starts at rest), so nothing is assumed periodic. A channel's constant phase error (a calibration
tolerance, not a causal filter) is applied through the analytic signal.

At a constant speed the result equals the per-harmonic route (:func:`bench.daq.chain.periodic_output`)
once the IEPE transient has died out (``tests/daq/test_timechain.py``: 0.1 % and 0.1 deg).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.daq.chain import ChannelChain

__all__ = ["ModalChain", "filter_signal", "modal_chain", "white_noise"]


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


def filter_signal(u: NDArray, internal_rate: float, chain: ChannelChain) -> NDArray:
    """Volts out of the chain for an input sampled at the internal rate, starting at rest.

    Parameters
    ----------
    u : numpy.ndarray, shape (n,)
        What the sensor senses [m/s^2] at ``k / internal_rate``; linear between samples.
    internal_rate : float
        Internal rate [Hz] (the record's rate times the oversampling).
    chain : ChannelChain
        Sensitivity, gain, phase error and analog chain of the channel.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Output [V] at the same instants.

    References
    ----------
    docs/daq.md, Eq. (D1) (first-order-hold discretization of each mode).
    """
    from scipy.signal import hilbert, lfilter

    u = np.asarray(u, dtype=float)
    if chain.phase:
        u = np.real(hilbert(u) * np.exp(1j * chain.phase))
    m = modal_chain(chain)
    h = 1.0 / internal_rate
    out = m.direct * u
    for p, r in zip(m.poles, m.residues, strict=True):
        ph = p * h
        lam = np.exp(ph)
        g1 = np.expm1(ph) / p  # Eq. (D1)
        g2 = (np.expm1(ph) - ph) / (p * p * h)
        zmode = lfilter([g2, g1 - g2], [1.0, -lam], u)
        out = out + np.real(r * zmode)
    return np.asarray(out)


def white_noise(
    rng: np.random.Generator, n: int, internal_rate: float, *, density: float, corner: float = 0.0
) -> NDArray:
    """Sensor noise at the internal rate [m/s^2], one-sided density ``density sqrt(1 + corner / f)``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator of the channel.
    n : int
        Samples.
    internal_rate : float
        Internal rate [Hz].
    density : float
        White density, acceleration-equivalent [m/s^2/sqrt(Hz)].
    corner : float, optional
        1/f corner [Hz] (0: white only).
    """
    if density == 0:
        return np.zeros(n)
    white = rng.standard_normal(n) * density * np.sqrt(internal_rate / 2.0)
    if corner <= 0:
        return white
    spec = np.fft.rfft(white)
    f = np.fft.rfftfreq(n, 1.0 / internal_rate)
    shape = np.zeros_like(f)
    shape[1:] = np.sqrt(1.0 + corner / f[1:])
    return np.fft.irfft(spec * shape, n)
