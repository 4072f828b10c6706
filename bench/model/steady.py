"""Periodic steady state of the nonlinear model at constant spin: harmonic balance or shooting.

At constant spin ``phi'`` the unbalance force is periodic with ``T = 2 pi / phi'``, and so is the steady
response. Integrating from rest would need about a minute of simulated time for the slow backward rocking
mode (decay ~0.23 1/s) to die out, so the periodic orbit is solved for directly:

``"harmonic-balance"`` (default)
    trigonometric collocation: ``q(t)`` is a Fourier series with ``n_points / 2 - 1`` harmonics whose
    coefficients make the nonlinear residual of :func:`bench.model.eom.residual` vanish at ``n_points``
    instants of one period (all evaluated in one vectorized call). Newton's method with the Jacobian of the
    linearized residual, which is block diagonal over the harmonics; the linear response is the first guess.
``"shooting"``
    the initial state ``y0`` with ``phi_T(y0) = y0``, where ``phi_T`` integrates one period with
    ``solve_ivp``; Newton matrix ``exp(A T) - I`` of the linearized system, replaced by a finite-difference
    monodromy along the orbit when the iteration contracts slowly. Slower; kept as the independent check.

Both return the orbit as a Fourier series (:mod:`bench.model.fourier`), so the motion can be evaluated at
any instant exactly (the record's sample times), with derivatives taken analytically; its stability is
checked by its Floquet multipliers (:mod:`bench.model.floquet`). Both are re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from bench.cases import Params
from bench.errors import ParameterError, SimulationError, StabilityError
from bench.model.eom import Formulation, check_formulation, residual, state_derivative
from bench.model.floquet import floquet_multipliers
from bench.model.fourier import SteadyMotion, fourier_coefficients, harmonic_phasors, synthesize
from bench.model.linear import complex_response, linear_system

__all__ = [
    "NEUTRAL_MULTIPLIER",
    "STEADY_METHODS",
    "SteadyMethod",
    "SteadyMotion",
    "SteadyState",
    "floquet_multipliers",
    "fourier_coefficients",
    "harmonic_phasors",
    "periodic_steady_state",
]

SteadyMethod = Literal["harmonic-balance", "shooting"]
STEADY_METHODS: tuple[str, ...] = get_args(SteadyMethod)
#: a largest Floquet multiplier within this of 1 is on the unit circle (an undamped mode: 2e-8 from the
#: RK4 monodromy of the paper's machine without damping), not a growing one [1]
NEUTRAL_MULTIPLIER = 1e-6


@dataclass(frozen=True)
class SteadyState:
    """The periodic steady state of one case, with the solver's record of how it was found.

    The orbit is ``q(t) = Re(sum_h coefficients[h] e^{j h phi' t})``, ``h = 0 ... n_harmonics``.
    """

    params: Params
    formulation: Formulation
    #: period of the forcing and the response [s]
    period: float
    #: complex Fourier coefficients of q [m, rad], shape (n_harmonics + 1, n_dof); row 0 is the mean
    coefficients: NDArray
    #: "harmonic-balance" or "shooting"
    method: str
    #: collocation points per period (harmonic balance) or samples taken of the shooting orbit
    n_points: int
    #: integrator tolerances (shooting) or None
    rtol: float | None
    atol: float | None
    #: Newton iterations taken
    iterations: int
    #: final error: largest residual of the equations over the period, relative to the unbalance force
    residual: float
    #: convergence tolerance asked for (relative residual, or periodicity error for shooting)
    tol: float
    #: what the solver said
    message: str
    #: Floquet multipliers of the orbit (eigenvalues of its monodromy matrix), shape (2 n_dof,),
    #: largest magnitude first; the orbit is stable when every one lies inside the unit circle
    floquet_multipliers: NDArray | None = None

    @property
    def stable(self) -> bool | None:
        """True when every Floquet multiplier has magnitude below 1 (None: not computed)."""
        if self.floquet_multipliers is None:
            return None
        return bool(np.max(np.abs(self.floquet_multipliers)) < 1.0)

    def __post_init__(self) -> None:
        if self.coefficients.ndim != 2 or self.coefficients.shape[1] != self.params.n_dof:
            raise ValueError(f"coefficients must have shape (n_harmonics + 1, {self.params.n_dof})")

    @property
    def state0(self) -> NDArray:
        """State ``(q, q')`` at ``t = 0``, shape (2 n,)."""
        m = self.evaluate(0.0)
        return np.concatenate([m.q[0], m.qd[0]])

    def evaluate(self, t: ArrayLike) -> SteadyMotion:
        """Steady motion at the instants ``t`` [s] (any values: the orbit repeats every period)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return synthesize(self.coefficients, self.params.spin, t)

    def harmonics(self, n_harmonics: int = 3) -> NDArray:
        """Complex amplitudes ``Q_h``, ``h = 0 ... n_harmonics``, shape ``(n_harmonics + 1, n_dof)``."""
        return self.coefficients[: n_harmonics + 1]

    def to_dict(self) -> dict[str, Any]:
        """Solver metadata (JSON-safe)."""
        return {
            "formulation": self.formulation,
            "period_s": self.period,
            "method": self.method,
            "n_points": self.n_points,
            "rtol": self.rtol,
            "atol": self.atol,
            "iterations": self.iterations,
            "residual": self.residual,
            "tol": self.tol,
            "message": self.message,
            **(
                {}
                if self.floquet_multipliers is None
                else {
                    "floquet_multipliers_re": self.floquet_multipliers.real.tolist(),
                    "floquet_multipliers_im": self.floquet_multipliers.imag.tolist(),
                    "floquet_max_abs": float(np.max(np.abs(self.floquet_multipliers))),
                    "stable": self.stable,
                }
            ),
        }


def _integrate_period(
    params: Params,
    formulation: Formulation,
    y0: NDArray,
    period: float,
    *,
    method: str,
    rtol: float,
    atol: float,
    dense: bool = False,
) -> Any:
    import scipy.integrate  # shooting only: harmonic balance (bench record) does not pay for it

    shape = y0.shape

    def fun(t: float, y: NDArray) -> NDArray:
        return state_derivative(params, t, y.reshape(shape), formulation=formulation).ravel()

    sol = scipy.integrate.solve_ivp(
        fun, (0.0, period), y0.ravel(), method=method, rtol=rtol, atol=atol, dense_output=dense
    )
    if not sol.success:
        raise SimulationError(f"case {params.name!r}: {method} failed over one period: {sol.message}")
    return sol


def _residual_scale(params: Params) -> NDArray:
    """Unbalance force [N] for force rows and force x 1 m for moment rows, to make residuals relative."""
    return np.full(params.n_dof, params.m_D * params.e_D * params.spin**2)


def _linear_guess(params: Params, formulation: Formulation) -> NDArray:
    return complex_response(params, params.spin_hz, formulation=formulation)[0] * (params.m_D * params.e_D)


def _residual_jacobians(params: Params, formulation: Formulation) -> tuple[NDArray, ...]:
    """Jacobians of the residual with respect to q, q', q'' at equilibrium (central differences)."""
    n = params.n_dof
    h = 1e-6
    eye = np.eye(n) * h
    zeros = np.zeros((2 * n, n))
    out = []
    step = np.concatenate([eye, -eye])
    for dq, dqd, dqdd in ((step, zeros, zeros), (zeros, step, zeros), (zeros, zeros, step)):
        r = residual(params, dq, dqd, dqdd, 0.0, formulation=formulation, unbalance=False)
        out.append(((r[:n] - r[n:]) / (2 * h)).T)
    return tuple(out)


def _harmonic_balance(
    params: Params, formulation: Formulation, *, n_points: int, tol: float, max_iterations: int
) -> tuple[NDArray, int, float]:
    w = params.spin
    n_harm = n_points // 2 - 1
    t = np.arange(n_points) * (1.0 / params.spin_hz) / n_points
    jq, jqd, jqdd = _residual_jacobians(params, formulation)
    hw = w * np.arange(n_harm + 1)[:, None, None]
    z = jq[None] + 1j * hw * jqd[None] - hw**2 * jqdd[None]  # (n_harm + 1, n, n)
    coeff = np.zeros((n_harm + 1, params.n_dof), dtype=complex)
    coeff[1] = _linear_guess(params, formulation)
    scale = _residual_scale(params)
    err = np.inf
    for iteration in range(1, max_iterations + 1):
        m = synthesize(coeff, w, t)
        r = residual(params, m.q, m.qd, m.qdd, t, formulation=formulation)
        err = float(np.max(np.abs(r) / scale))
        if err < tol:
            return coeff, iteration, err
        big_r = fourier_coefficients(r)[: n_harm + 1]
        coeff = coeff - np.linalg.solve(z, big_r[..., None])[..., 0]
        coeff[0] = coeff[0].real
    raise SimulationError(
        f"case {params.name!r}: harmonic balance did not converge in {max_iterations} iterations "
        f"(residual {err:.2e} of the unbalance force): the response may not be periodic at this spin "
        "and unbalance (a jump or a resonance of the nonlinear model); try another spin or unbalance"
    )


def _shooting(
    params: Params,
    formulation: Formulation,
    *,
    n_points: int,
    rtol: float,
    atol: float,
    tol: float,
    max_iterations: int,
    integrator: str,
) -> tuple[NDArray, int]:
    n = params.n_dof
    period = 1.0 / params.spin_hz
    w = params.spin
    q_lin = _linear_guess(params, formulation)
    y = np.concatenate([q_lin.real, (1.0j * w * q_lin).real])
    scale = np.concatenate([np.abs(q_lin), w * np.abs(q_lin)])
    scale = np.maximum(scale, 1e-6 * scale.max())
    a_lin = linear_system(params, formulation=formulation).state_matrix(w)
    lu = scipy.linalg.lu_factor(scipy.linalg.expm(a_lin * period) - np.eye(2 * n))
    kw: dict[str, Any] = {"method": integrator, "rtol": rtol, "atol": atol}
    err_prev = err = np.inf
    iteration = 0
    while iteration < max_iterations:
        iteration += 1
        end = _integrate_period(params, formulation, y, period, **kw).y[:, -1]
        f = end - y
        err = float(np.max(np.abs(f) / scale))
        if err < tol:
            break
        if err > 0.3 * err_prev:  # slow contraction: monodromy by finite differences on the orbit
            h = 1e-7 * scale
            ends = _integrate_period(params, formulation, y[None, :] + np.diag(h), period, **kw)
            phi = (ends.y[:, -1].reshape(2 * n, 2 * n) - end[None, :]).T / h[None, :]
            lu = scipy.linalg.lu_factor(phi - np.eye(2 * n))
        y = y - scipy.linalg.lu_solve(lu, f)
        err_prev = err
    else:
        raise SimulationError(
            f"case {params.name!r}: shooting did not converge in {max_iterations} Newton iterations "
            f"(periodicity error {err:.2e}); the response may not be periodic"
        )
    final = _integrate_period(params, formulation, y, period, dense=True, **kw)
    t = np.arange(n_points) * period / n_points
    return fourier_coefficients(final.sol(t).T[:, :n]), iteration


def periodic_steady_state(
    params: Params,
    *,
    formulation: Formulation = "paper",
    method: SteadyMethod = "harmonic-balance",
    n_points: int = 64,
    tol: float = 1e-11,
    max_iterations: int = 30,
    rtol: float = 1e-11,
    atol: float = 1e-14,
    integrator: str = "DOP853",
    allow_unstable: bool = False,
) -> SteadyState:
    """Solve the periodic orbit of the nonlinear model at ``params.spin_hz``.

    Parameters
    ----------
    params : Params
        The case, with its unbalance ``m_D`` and spin.
    formulation : {"paper", "consistent"}
        Equations of motion, see :mod:`bench.model.eom`.
    method : {"harmonic-balance", "shooting"}
        See the module docstring.
    n_points : int
        Collocation points per period (even, >= 8); the series keeps ``n_points / 2 - 1`` harmonics.
    tol : float
        Convergence: largest residual over the period relative to the unbalance force (harmonic
        balance) or periodicity error relative to the orbit size (shooting).
    max_iterations : int
        Newton iterations before giving up with :class:`SimulationError`.
    rtol, atol, integrator
        ``scipy.integrate.solve_ivp`` settings for shooting.
    allow_unstable : bool, optional
        Return an orbit whose largest Floquet multiplier lies outside the unit circle (its
        :attr:`SteadyState.stable` is False) instead of refusing it.

    Returns
    -------
    SteadyState
        With its Floquet multipliers (:func:`floquet_multipliers`).

    Raises
    ------
    StabilityError
        If the orbit found is unstable (largest Floquet multiplier beyond 1) and ``allow_unstable``
        is false: Newton's method converges to unstable orbits too, which the machine never settles
        on.
    SimulationError
        If the solver does not converge.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1.
    """
    check_formulation(formulation)
    if method not in STEADY_METHODS:
        raise ParameterError(f"method must be one of {', '.join(STEADY_METHODS)}; got {method!r}")
    if n_points < 8 or n_points % 2:
        raise ParameterError(f"n_points must be an even number >= 8, got {n_points}")
    if method == "harmonic-balance":
        coeff, iterations, err = _harmonic_balance(
            params, formulation, n_points=n_points, tol=tol, max_iterations=max_iterations
        )
        used_rtol: float | None = None
        used_atol: float | None = None
    else:
        coeff, iterations = _shooting(
            params,
            formulation,
            n_points=n_points,
            rtol=rtol,
            atol=atol,
            tol=tol,
            max_iterations=max_iterations,
            integrator=integrator,
        )
        t = np.arange(n_points) / params.spin_hz / n_points
        m = synthesize(coeff, params.spin, t)
        r = residual(params, m.q, m.qd, m.qdd, t, formulation=formulation)
        err = float(np.max(np.abs(r) / _residual_scale(params)))
        used_rtol, used_atol = rtol, atol
    mu = floquet_multipliers(params, coeff, formulation=formulation)
    largest = float(np.max(np.abs(mu)))
    if largest >= 1.0 and not allow_unstable:
        where = (
            f"case {params.name!r}: the periodic orbit found at {params.spin_hz:g} Hz, unbalance "
            f"{params.m_D:g} kg"
        )
        if largest - 1.0 < NEUTRAL_MULTIPLIER:  # on the unit circle within the integration's accuracy
            raise StabilityError(
                f"{where} is neutrally stable (largest Floquet multiplier 1 within {largest - 1.0:.1e}: a "
                "mode without damping): the machine never settles on it; give it some damping (d, d_t, d_a)"
            )
        shown = f"{largest:.4f}" if largest >= 1.0001 else f"{largest:.7f}"  # never "1.0000 > 1"
        raise StabilityError(
            f"{where} is unstable (largest Floquet multiplier {shown} > 1): the machine does not settle on it"
        )
    return SteadyState(
        floquet_multipliers=mu,
        params=params,
        formulation=formulation,
        period=1.0 / params.spin_hz,
        coefficients=coeff,
        method=method,
        n_points=n_points,
        tol=tol,
        rtol=used_rtol,
        atol=used_atol,
        iterations=iterations,
        residual=err,
        message=(
            f"{method} converged in {iterations} iteration(s), residual {err:.1e}, "
            f"largest Floquet multiplier {largest:.4f} ({'stable' if largest < 1 else 'UNSTABLE'})"
        ),
    )
