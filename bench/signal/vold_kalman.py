"""The second-generation Vold-Kalman filter: the reference :mod:`bench.signal.ordertrack` is checked with.

``bench track`` does not use it; ``tests/signal/test_track.py`` compares the two on a chirp
(``docs/orbits.md``, "Order tracking").
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bench.errors import ParameterError

__all__ = ["vold_kalman"]


def vold_kalman(signal: NDArray, angle: NDArray, sample_rate: float, bandwidth_hz: float) -> NDArray:
    """Second-generation Vold-Kalman filter: the complex envelope of one order, given the shaft angle.

    Solves ``min sum (y - Re(x e^{j theta}))^2 + r^2 sum |x_i - 2 x_{i+1} + x_{i+2}|^2`` for the
    envelope ``x`` of every sample at once (one sparse linear system per channel): the data equation plus a
    second-order structural equation (a smooth envelope). Used to check the angle-domain least squares of
    :func:`~bench.signal.ordertrack.order_track` (``tests/signal/test_track.py``).

    Parameters
    ----------
    signal : numpy.ndarray, shape (n_samples,) or (n_samples, n_channels)
        The signal [any unit].
    angle : numpy.ndarray, shape (n_samples,)
        The order's angle ``h theta`` at each sample [rad].
    sample_rate : float
        [Hz].
    bandwidth_hz : float
        Half-width of the envelope filter at -3 dB [Hz]: ``r^2 (2 - 2 cos(2 pi B / fs))^2 = sqrt(2) - 1``.

    Returns
    -------
    numpy.ndarray, complex, shape of ``signal``
        Envelope ``x`` with ``signal ~ Re(x e^{j angle})`` [unit of signal].

    References
    ----------
    Vold, H. & Leuridan, J. (1993), SAE 931288; Tuma, J. (2005), "Setting the passband width in the
    Vold-Kalman order tracking filter", ICSV12.
    """
    import scipy.sparse
    import scipy.sparse.linalg

    y = np.asarray(signal, dtype=float)
    single = y.ndim == 1
    y2 = y[:, None] if single else y
    n = y2.shape[0]
    if angle.shape != (n,):
        raise ParameterError(f"angle must have shape ({n},), got {angle.shape}")
    if not (0 < bandwidth_hz < sample_rate / 4):
        raise ParameterError(f"bandwidth must be between 0 and {sample_rate / 4:g} Hz, got {bandwidth_hz!r}")
    r = np.sqrt(np.sqrt(2.0) - 1.0) / (2.0 - 2.0 * np.cos(2.0 * np.pi * bandwidth_hz / sample_rate))
    c, s = np.cos(angle), np.sin(angle)
    d2 = scipy.sparse.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(n - 2, n))
    smooth = (r**2) * (d2.T @ d2)
    normal = scipy.sparse.bmat(
        [
            [scipy.sparse.diags(c * c) + smooth, scipy.sparse.diags(-c * s)],
            [scipy.sparse.diags(-c * s), scipy.sparse.diags(s * s) + smooth],
        ],
        format="csc",
    )
    solve = scipy.sparse.linalg.factorized(normal)
    out = np.empty(y2.shape, dtype=complex)
    for k in range(y2.shape[1]):
        uv = solve(np.concatenate([c * y2[:, k], -s * y2[:, k]]))
        out[:, k] = uv[:n] + 1j * uv[n:]
    return out[:, 0] if single else out
