"""Stability of a periodic orbit: its Floquet multipliers (eigenvalues of the monodromy matrix).

A periodic steady state (:mod:`bench.model.steady`) solves the equations of motion, but the machine
settles to it only when every multiplier lies inside the unit circle. The variational equation along the
orbit is integrated over one period with classical Runge-Kutta (numpy only).

References
----------
Nayfeh & Balachandran, *Applied Nonlinear Dynamics* (1995), sec. 3.3.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bench.cases import Params
from bench.model.eom import Formulation, state_derivative
from bench.model.fourier import synthesize
from bench.model.linear import linear_system

__all__ = ["JACOBIAN_SAMPLES", "floquet_multipliers"]


#: instants per period at which the Jacobian along the orbit is evaluated (harmonics up to 15 of it;
#: it is trigonometrically interpolated to the Runge-Kutta stages in between) [-]
JACOBIAN_SAMPLES = 32


def _periodic_jacobian(
    params: Params, coefficients: NDArray, formulation: Formulation, tt: NDArray, m: int
) -> NDArray:
    """``dF/dy`` along the orbit at the instants ``tt``, shape (len(tt), 2n, 2n), by forward differences
    at ``m`` equally spaced instants of the period and trigonometric interpolation in between."""
    period = 1.0 / params.spin_hz
    tj = np.arange(m) * period / m
    mo = synthesize(coefficients, params.spin, tj)
    y = np.concatenate([mo.q, mo.qd], axis=1)  # (m, 2n) along the orbit
    eps = 1e-7 * np.maximum(np.abs(y).max(axis=0), 1e-9)  # per-state perturbation
    states = np.concatenate([y[:, None, :], y[:, None, :] + np.diag(eps)[None]], axis=1)
    f = state_derivative(params, tj[:, None], states, formulation=formulation)
    aj = np.swapaxes((f[:, 1:] - f[:, :1]) / eps[None, :, None], 1, 2)  # (m, 2n, 2n)
    spec = np.fft.fft(aj, axis=0) / m
    k = np.fft.fftfreq(m, 1.0 / m)  # harmonic numbers, the Nyquist one split evenly below
    if m % 2 == 0:
        spec[m // 2] /= 2.0
        spec = np.concatenate([spec, spec[m // 2 : m // 2 + 1]])
        k = np.concatenate([k, [m // 2]])
    phase = np.exp(2j * np.pi * np.outer(tt / period, k))  # (len(tt), harmonics)
    return np.real(np.tensordot(phase, spec, axes=(1, 0)))


def floquet_multipliers(
    params: Params, coefficients: NDArray, *, formulation: Formulation = "paper", n_steps: int | None = None
) -> NDArray:
    """Floquet multipliers of a periodic orbit: eigenvalues of its monodromy matrix.

    The variational equation ``Phi' = A(t) Phi`` along the orbit, ``A`` the Jacobian of
    :func:`bench.model.eom.state_derivative` (forward differences at :data:`JACOBIAN_SAMPLES` instants,
    trigonometrically interpolated: ``A`` is periodic and smooth), is integrated over one period
    with classical Runge-Kutta at fixed steps (numpy only). The orbit is asymptotically stable when
    every multiplier lies inside the unit circle; one outside means the periodic orbit, although it
    solves the equations, is not what the machine settles to.

    Parameters
    ----------
    params : Params
        The case (its spin sets the period).
    coefficients : numpy.ndarray, shape (n_harmonics + 1, n_dof)
        Complex Fourier coefficients of the orbit [m, rad] (:attr:`SteadyState.coefficients`).
    formulation : {"paper", "consistent"}, optional
        Equations of motion.
    n_steps : int, optional
        Runge-Kutta steps per period [1]; by default enough for the fastest linear mode
        (``|lambda| h <= 0.5``, at least 64).

    Returns
    -------
    numpy.ndarray, shape (2 n_dof,)
        The multipliers [1] (complex), largest magnitude first.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1; Floquet theory as in
    Nayfeh & Balachandran, *Applied Nonlinear Dynamics* (1995), sec. 3.3.
    """
    n2 = 2 * params.n_dof
    period = 1.0 / params.spin_hz
    if n_steps is None:  # |lambda h| <= 0.5 for the fastest linear mode: RK4 accurate and stable
        fastest = float(np.max(np.abs(np.linalg.eigvals(linear_system(params, formulation=formulation)
                                                         .state_matrix(params.spin)))))  # fmt: skip
        n_steps = max(64, int(np.ceil(2.0 * fastest * period)))
    step = period / n_steps
    tt = np.arange(2 * n_steps + 1) * (step / 2)
    a = _periodic_jacobian(params, coefficients, formulation, tt, min(JACOBIAN_SAMPLES, 2 * n_steps))
    phi = np.eye(n2)
    for i in range(n_steps):  # classical RK4 on Phi' = A(t) Phi
        a0, a1, a2 = a[2 * i], a[2 * i + 1], a[2 * i + 2]
        k1 = a0 @ phi
        k2 = a1 @ (phi + step / 2 * k1)
        k3 = a1 @ (phi + step / 2 * k2)
        k4 = a2 @ (phi + step * k3)
        phi = phi + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    mu = np.linalg.eigvals(phi)
    return mu[np.argsort(-np.abs(mu), kind="stable")]
