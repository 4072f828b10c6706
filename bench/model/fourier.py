"""Periodic motion as a Fourier series: the coefficients of samples, the motion and its derivatives.

:class:`SteadyMotion` holds coordinates with their first two time derivatives at given instants (the
steady state's and the run-up's); :func:`synthesize` evaluates ``q(t) = Re(sum_h c_h e^{j h omega t})``
with the derivatives taken analytically; :func:`fourier_coefficients` is the inverse on one period's
samples; :func:`harmonic_phasors` the ``e^{j h omega t}`` both need.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["SteadyMotion", "fourier_coefficients", "harmonic_phasors", "synthesize"]


@dataclass(frozen=True)
class SteadyMotion:
    """Coordinates of the steady motion at given instants, shape ``(n_times, n_dof)`` each."""

    #: time [s], shape (n_times,)
    t: NDArray
    #: coordinates x, y [m], beta, gamma [rad], x_a, y_a [m]
    q: NDArray
    #: first time derivatives
    qd: NDArray
    #: second time derivatives
    qdd: NDArray


def harmonic_phasors(omega: float, t: NDArray, n: int) -> NDArray:
    """``exp(j h omega t)`` for ``h = 0 ... n - 1``, shape (len(t), n) [-].

    Powers of ``exp(j omega t)`` by repeated multiplication (one complex exponential per instant instead
    of ``n``; the rounding grows as ``h`` times the machine epsilon, 1e-14 at ``h = 64``).

    Parameters
    ----------
    omega : float
        Fundamental angular frequency [rad/s].
    t : numpy.ndarray, shape (n_times,)
        Instants [s].
    n : int
        Number of harmonics including the constant term [-].
    """
    out = np.empty((t.size, n), dtype=complex)
    out[:, 0] = 1.0
    if n > 1:
        out[:, 1:] = np.exp(1j * omega * t)[:, None]
        np.cumprod(out[:, 1:], axis=1, out=out[:, 1:])
    return out


def synthesize(coefficients: NDArray, spin: float, t: NDArray) -> SteadyMotion:
    """The motion of a Fourier series ``q(t) = Re(sum_h c_h e^{j h spin t})`` and its derivatives at ``t``.

    Parameters
    ----------
    coefficients : numpy.ndarray, shape (n_harmonics + 1, n_dof)
        Complex coefficients ``c_h`` [m, rad]; row 0 is the mean.
    spin : float
        Fundamental angular frequency [rad/s].
    t : numpy.ndarray, shape (n_times,)
        Instants [s].
    """
    h = np.arange(coefficients.shape[0])
    phase = harmonic_phasors(spin, t, coefficients.shape[0])  # (n_times, n_harmonics + 1)
    jw = 1j * spin * h[:, None]
    q = (phase @ coefficients).real
    qd = (phase @ (jw * coefficients)).real
    qdd = (phase @ (jw**2 * coefficients)).real
    return SteadyMotion(t=t, q=q, qd=qd, qdd=qdd)


def fourier_coefficients(samples: NDArray) -> NDArray:
    """Coefficients ``c_h`` (h = 0 ... N/2 - 1) of real samples on a uniform grid over one period.

    ``x(t) = Re(sum_h c_h exp(j h omega t))`` along axis 0; ``c_0`` is the mean.

    Parameters
    ----------
    samples : numpy.ndarray, shape (N, ...)
        Values at ``N`` equally spaced instants of one period, starting at ``t = 0``.
    """
    n = samples.shape[0]
    spec = np.fft.rfft(samples, axis=0) / n
    spec[1:] *= 2.0
    return spec[: n // 2]  # the Nyquist term is dropped: its derivative is not defined
