"""Angle-domain order tracking: displacement harmonics of every channel per window of whole revolutions.

The second stage of ``bench track`` (:mod:`bench.signal.track`): per window of ``revolutions``
revolutions, stepped by ``step`` revolutions, a least-squares fit on each channel's calibrated
acceleration of a constant, a trend and the displacement harmonics
``Re(D_h (j h theta'' - h^2 theta'^2) e^{j h theta})`` (the second derivative of a displacement
``Re(D_h e^{j h theta})`` at the varying speed: this divides the acceleration harmonic by
``-(h omega(t))^2`` sample by sample, as :func:`~bench.signal.pipeline.harmonic_displacement` does at
constant speed, and keeps the tangential ``theta''`` term), the 1X with a linear trend of its envelope.
All windows at once from per-revolution sums (:func:`bench.signal.revfit.fit_windows`). The analog
chain and each channel's delay are divided out at ``h f`` of the window, the gravity tilt removed per
harmonic. The regressors are functions of the shaft angle at each sample (the exact samples, no
interpolation onto an angle grid), over a whole number of revolutions, so the orders and the mean are
orthogonal.

Bandwidth: Hann weights in the shaft angle by default: an order's envelope passes with an equivalent
noise bandwidth of ``1.5/N`` orders (0.19 order at N = 8), side lobes at -31 dB; the rectangular
window has ``1/N`` orders and side lobes at -13 dB (``docs/orbits.md``, "Order tracking").

References
----------
Fyfe, K. R. & Munck, E. D. S. (1997), "Analysis of computed order tracking", MSSP 11(2):187-205.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError, ParameterError
from bench.signal.pipeline import ChainCorrection
from bench.signal.revfit import fit_windows
from bench.signal.speed_track import SpeedTrack
from bench.units import G_N

__all__ = ["DEFAULT_HARMONICS", "DEFAULT_REVOLUTIONS", "ENBW", "Window", "order_track"]

Window = Literal["hann", "rectangular"]

#: equivalent noise bandwidth of the window's weights, times 1/revolutions orders [-]
ENBW = {"hann": 1.5, "rectangular": 1.0}
#: revolutions per tracking window (Hann: equivalent noise bandwidth 1.5/8 = 0.19 order) [-]
DEFAULT_REVOLUTIONS = 8
#: harmonics tracked: 1X and 2X [-]
DEFAULT_HARMONICS = 2


def _tilt(amps: NDArray, var: NDArray, f: NDArray, spacing: float) -> None:
    """Remove the gravity tilt per harmonic in place (as ``pipeline.harmonic_displacement``).

    ``amps``, ``var``: shape (..., harmonics, 4) (columns bottom-x, bottom-y, top-x, top-y); ``f``: the
    harmonics' frequencies [Hz], shape (..., harmonics).
    """
    k = -G_N / (spacing * (2.0 * np.pi * f) ** 2)
    for axis in (0, 1):
        b, t = amps[..., axis].copy(), amps[..., 2 + axis].copy()
        vb, vt = var[..., axis].copy(), var[..., 2 + axis].copy()
        amps[..., axis], amps[..., 2 + axis] = b + k * (t - b), t + k * (t - b)
        var[..., axis] = (1 - k) ** 2 * vb + k**2 * vt
        var[..., 2 + axis] = k**2 * vb + (1 + k) ** 2 * vt


def order_track(
    acc: NDArray,
    sample_rate: float,
    speed: SpeedTrack,
    *,
    revolutions: int = DEFAULT_REVOLUTIONS,
    step: float = 1,
    harmonics: int = DEFAULT_HARMONICS,
    correction: ChainCorrection | None = None,
    tilt_spacing: float | None = None,
    window: Window = "hann",
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Order tracking: displacement harmonics of every channel per window of whole revolutions.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2].
    sample_rate : float
        [Hz].
    speed : SpeedTrack
        The speed and angle, from :func:`track_speed`.
    revolutions : int, optional
        Revolutions per window [-] (equivalent noise bandwidth ``1/revolutions`` orders).
    step : int or float, optional
        Revolutions between windows [-]: an integer, or ``1/m`` (windows every ``1/m`` revolution).
    harmonics : int, optional
        Orders ``h = 1 ... harmonics`` fitted [-].
    correction : ChainCorrection, optional
        The chain response and channel delays to divide out at ``h f``.
    tilt_spacing : float, optional
        Vertical distance between the bottom and top planes [m] (columns bottom-x, bottom-y, top-x,
        top-y); None skips the gravity-tilt correction.
    window : {"hann", "rectangular"}, optional
        Least-squares weights over each window.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray, numpy.ndarray)
        Window centres [s from the first sample], shape (n,); speed there [Hz], shape (n,); complex
        displacement amplitudes [m], shape (n, harmonics, n_channels); their standard errors [m].
    """
    if window not in ENBW:
        raise ParameterError(f"window must be one of {', '.join(ENBW)}, got {window!r}")
    sub = round(1.0 / step) if 0 < step < 1 else 1
    if not (step >= 1 and int(step) == step) and not (0 < step < 1 and abs(sub * step - 1.0) < 1e-9):
        raise ParameterError(f"step must be an integer >= 1 or 1/m revolution, got {step!r}")
    if int(harmonics) != harmonics or harmonics < 1:
        raise ParameterError(f"harmonics must be an integer >= 1, got {harmonics!r}")
    ok = np.isfinite(speed.angle)
    idx = np.flatnonzero(ok)
    theta, f_s = speed.angle[idx], speed.sample_speed_hz[idx]
    ts = idx / sample_rate
    dfdt = np.gradient(f_s, ts) if ts.size > 1 else np.zeros_like(ts)
    hs = np.arange(1, harmonics + 1)
    w, wdot = 2.0 * np.pi * f_s, 2.0 * np.pi * dfdt

    def basis(lo: int, hi: int) -> NDArray:
        cols = [np.ones(hi - lo)]
        for h in hs:  # d^2/dt^2 of e^{j h theta}
            g = (1j * h * wdot[lo:hi] - (h * w[lo:hi]) ** 2) * np.exp(1j * h * theta[lo:hi])
            cols += [g.real, -g.imag]
        return np.stack(cols, axis=1)

    # a step of 1/m revolution: windows laid on m times the angle (the regressors keep the true angle)
    fits = fit_windows(
        ts,
        sub * theta,
        basis,
        1 + 2 * harmonics,
        3,
        acc[idx],
        revolutions=revolutions * sub,
        step=1 if sub > 1 else int(step),
        window=window,
    )
    keep = (fits.time >= speed.time[0]) & (fits.time <= speed.time[-1])
    if not keep.any():  # only where the speed settled
        raise InputFormatError(f"the record is too short to track: fewer than {revolutions} revolutions")
    tc = fits.time[keep]
    fc = np.interp(tc, ts, f_s)
    coef, var, diag = fits.coef[keep], fits.var[keep], np.diagonal(fits.cov[keep], axis1=1, axis2=2)
    last = 1 + 2 * harmonics
    d = (
        coef[:, 1:last:2] + 1j * coef[:, 2:last:2]
    )  # (K, harmonics, n_ch), phase relative to the angle's origin
    v = var[:, None, :] * (0.5 * (diag[:, 1:last:2] + diag[:, 2:last:2]))[:, :, None]
    fh = hs[None, :] * fc[:, None]  # (K, harmonics) [Hz]
    per = _chain_factor(fh, acc.shape[1], correction)
    d = d * per
    v = v * np.abs(per) ** 2
    if tilt_spacing is not None and acc.shape[1] == 4:
        _tilt(d, v, fh, tilt_spacing)
    return tc, fc, d, np.sqrt(v)


def _chain_factor(fh: NDArray, n_ch: int, correction: ChainCorrection | None) -> NDArray:
    """What divides out the chain's response and each channel's delay at ``h f``: (K, harmonics, n_ch)."""
    response = None if correction is None else correction.response
    delays = None if correction is None else correction.delays
    factor = np.ones(fh.shape, dtype=complex) if response is None else response(fh.ravel()).reshape(fh.shape)
    per = np.repeat(factor[:, :, None], n_ch, axis=2)
    if delays is not None:
        for c, delay in enumerate(delays):
            if delay:
                per[:, :, c] *= np.exp(-2j * np.pi * fh * delay)  # calibrate.delay_correction
    return per
