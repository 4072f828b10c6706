"""The machine through a whole spin: the nonlinear EOM under a speed program, from rest.

The equations of :mod:`bench.model.eom` (either formulation) with the spin of a
:class:`~bench.model.profile.SpeedProfile`: the basket angle ``phi(t)`` is the integral of the speed
(Eq. 27'), the unbalance force has its tangential part ``-m_D e_D phi'' t_hat`` (Eq. 8') and the
moment law its ``I_P phi'' k2`` term (Eq. 23'); docs/model.md, "Varying spin". The machine starts at
rest in its gravity equilibrium (:func:`gravity_equilibrium`).

Integrator (:func:`simulate_transient`): the trapezoidal rule on the first-order form ``x' = f(t, x)``
over the whole time grid at once, solved by a quasi-Newton iteration whose matrix is the linearized
machine at the instant's spin, ``A(phi') = A_0 + phi' A_1 + phi'^2 A_2`` (the nonlinear remainder is
small: mm orbits, mrad tilts). Each iteration evaluates ``f`` at every node in one vectorized call and
solves the block-bidiagonal Newton system as a linear recursion, chunked so that its sequential part is
``O(sqrt(N))`` numpy calls. Two grids (``h`` and ``h/2``) combined by Richardson extrapolation make it
fourth order. ``benchmarks/runup.py`` measures it against ``scipy.integrate.solve_ivp`` (RK45) at equal
state error against a tight reference (:func:`integrate_reference`).

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1, Eqs. (8), (14), (23), (24); Hairer, Norsett &
Wanner, "Solving ODEs I", sec. II.9 (Richardson extrapolation of the trapezoidal rule).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.cases import Params
from bench.errors import ParameterError, SimulationError
from bench.model.eom import Formulation, check_formulation, mass_matrix_and_rhs, residual, state_derivative
from bench.model.profile import SpeedProfile
from bench.model.steady import SteadyMotion

__all__ = [
    "Transient",
    "gravity_equilibrium",
    "integrate_reference",
    "linear_recursion",
    "simulate_transient",
    "step_matrices",
]

#: nodes per window of the global trapezoidal solve (memory and progress granularity)
WINDOW_NODES = 4096
#: quasi-Newton tolerance on the correction, relative to the window's largest state component [-]
NEWTON_TOL = 1e-9
#: quasi-Newton iterations per window before SimulationError
MAX_NEWTON = 40
#: most steps of one transient [-] (2,000 s at the 2 ms default; about 2 kB of memory a step)
MAX_STEPS = 1_000_000
#: spins at which the quasi-Newton matrices of a window are formed (Chebyshev interpolation between)
CHEBYSHEV_NODES = 6

Progress = Callable[[float], None]


@dataclass(frozen=True)
class Transient:
    """The machine's motion through a speed program, on a uniform time grid."""

    params: Params
    formulation: Formulation
    profile: SpeedProfile
    #: time [s], shape (n_times,)
    t: NDArray
    #: coordinates x, y [m], beta, gamma [rad] (then x_a, y_a [m]), shape (n_times, n_dof)
    q: NDArray
    #: velocities, shape (n_times, n_dof)
    qd: NDArray
    #: accelerations, shape (n_times, n_dof)
    qdd: NDArray
    #: grid step [s]
    dt: float
    #: integrator description (method, step, iterations)
    info: dict[str, Any]

    @property
    def angle(self) -> NDArray:
        """Basket angle ``phi`` [rad] at :attr:`t`."""
        return self.profile.angle(self.t)

    @property
    def speed_hz(self) -> NDArray:
        """Spin [Hz] at :attr:`t`."""
        return self.profile.speed(self.t)

    def evaluate(self, t: ArrayLike) -> SteadyMotion:
        """The motion at arbitrary instants inside the grid, by quintic Hermite interpolation.

        ``q`` from the values, rates and accelerations at the two neighbouring nodes (sixth-order
        accurate); its derivatives give ``q'`` and ``q''``.

        Parameters
        ----------
        t : array_like, shape (n,)
            Instants [s] within ``[t[0], t[-1]]``.

        Returns
        -------
        SteadyMotion
            ``t``, ``q``, ``qd``, ``qdd`` at the instants (the same container as the steady state).
        """
        tq = np.asarray(t, dtype=float)
        h = self.dt
        k = np.clip(((tq - self.t[0]) / h).astype(int), 0, len(self.t) - 2)
        s = ((tq - self.t[k]) / h)[:, None]
        q0, q1 = self.q[k], self.q[k + 1]
        v0, v1 = self.qd[k] * h, self.qd[k + 1] * h
        a0, a1 = self.qdd[k] * h * h, self.qdd[k + 1] * h * h
        # quintic Hermite basis on [0, 1]: values, first and second derivatives at both ends
        c = _quintic(q0, v0, a0, q1, v1, a1)
        pos = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))  # Horner
        vel = (c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))) / h
        acc = (2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))) / (h * h)
        return SteadyMotion(t=tq, q=pos, qd=vel, qdd=acc)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe provenance: method, step, iterations, formulation, profile."""
        return {**self.info, "formulation": self.formulation, "profile": self.profile.to_dict()}


def _quintic(q0: NDArray, v0: NDArray, a0: NDArray, q1: NDArray, v1: NDArray, a1: NDArray) -> list[NDArray]:
    """Monomial coefficients of the quintic with the given end values and scaled derivatives."""
    d = q1 - q0 - v0 - a0 / 2
    e = v1 - v0 - a0
    f = a1 - a0
    c3 = 10 * d - 4 * e + f / 2
    c4 = -15 * d + 7 * e - f
    c5 = 6 * d - 3 * e + f / 2
    return [q0, v0, a0 / 2, c3, c4, c5]


def gravity_equilibrium(params: Params, *, formulation: Formulation = "paper") -> NDArray:
    """Coordinates of the machine at rest under gravity [m, rad], shape (n_dof,).

    Newton on ``residual(q, 0, 0) = 0`` with the unbalance off and the basket at rest (spin 0).

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).
    formulation : {"paper", "consistent"}, optional
        Equations of motion.

    Raises
    ------
    SimulationError
        If Newton does not converge (an unstable machine at rest).
    """
    n = params.n_dof
    q = np.zeros(n)
    zero = np.zeros(n)
    rest = (0.0, 0.0, 0.0)
    for _ in range(50):
        r = residual(params, q, zero, zero, formulation=formulation, unbalance=False, spin=rest)
        eps = 1e-7
        jac = np.stack(
            [
                (
                    residual(
                        params, q + eps * e, zero, zero, formulation=formulation, unbalance=False, spin=rest
                    )
                    - r
                )
                / eps
                for e in np.eye(n)
            ],
            axis=-1,
        )
        dq = np.linalg.solve(jac, -r)
        q = q + dq
        if np.max(np.abs(dq)) < 1e-15:
            return q
    raise SimulationError(f"case {params.name!r}: no gravity equilibrium at rest (Newton did not converge)")


def _spin(profile: SpeedProfile, t: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    return profile.angle(t), 2.0 * math.pi * profile.speed(t), profile.acceleration(t)


def _jacobian_model(params: Params, formulation: Formulation, x_eq: NDArray, max_rate: float) -> NDArray:
    """``(A_0, A_1, A_2)`` with ``df/dx`` at the equilibrium ``= A_0 + w A_1 + w^2 A_2`` [1/s...]."""
    m = len(x_eq)
    rates = np.array([0.0, 0.5, 1.0]) * max(max_rate, 1.0)
    eps = 1e-7
    mats = []
    for w in rates:
        xs = x_eq + eps * np.concatenate([np.eye(m), -np.eye(m)])
        spin = (np.zeros(2 * m), np.full(2 * m, w), np.zeros(2 * m))
        f = state_derivative(params, 0.0, xs, formulation=formulation, unbalance=False, spin=spin)
        mats.append(((f[:m] - f[m:]) / (2 * eps)).T)
    vander = np.vander(rates, 3, increasing=True)
    coef = np.linalg.solve(vander, np.stack(mats).reshape(3, -1))
    return coef.reshape(3, m, m)


@dataclass(frozen=True)
class _Recursion:
    """The chunking of ``y_i = phi_i y_{i-1} + g_i`` with everything that depends on ``phi`` alone."""

    #: transition matrices by chunk, shape (n_chunks, length, m, m)
    phi: NDArray
    #: products ``phi_k ... phi_0`` within each chunk, same shape
    cumulative: NDArray
    #: number of steps (before padding)
    n: int


def _plan(phi: NDArray) -> _Recursion:
    """Chunk ``phi`` into about ``sqrt(N)`` chunks and form the products within each chunk."""
    n, m, _ = phi.shape
    length = max(1, math.isqrt(n))
    n_chunks = -(-n // length)
    pad = n_chunks * length - n
    if pad:
        phi = np.concatenate([phi, np.broadcast_to(np.eye(m), (pad, m, m))])
    phi_c = phi.reshape(n_chunks, length, m, m)
    cumulative = np.empty_like(phi_c)
    cumulative[:, 0] = phi_c[:, 0]
    for k in range(1, length):
        cumulative[:, k] = phi_c[:, k] @ cumulative[:, k - 1]
    return _Recursion(phi=phi_c, cumulative=cumulative, n=n)


def _run(plan: _Recursion, g: NDArray) -> NDArray:
    """Solve the planned recursion for the inputs ``g``, shape (N, m)."""
    n_chunks, length, m, _ = plan.phi.shape
    g_c = np.zeros((n_chunks * length, m))
    g_c[: plan.n] = g
    g_c = g_c.reshape(n_chunks, length, m)
    local = np.empty_like(g_c)
    y = np.zeros((n_chunks, m, 1))
    for k in range(length):  # every chunk from a zero start, all chunks at once
        y = plan.phi[:, k] @ y + g_c[:, k, :, None]
        local[:, k] = y[..., 0]
    ends = plan.cumulative[:, -1]
    starts = np.zeros((n_chunks, m))
    for c in range(1, n_chunks):  # the chunk starts, in order
        starts[c] = ends[c - 1] @ starts[c - 1] + local[c - 1, -1]
    out = local + (plan.cumulative @ starts[:, None, :, None])[..., 0]  # each chunk from its true start
    return out.reshape(-1, m)[: plan.n]


def linear_recursion(phi: NDArray, g: NDArray) -> NDArray:
    """``y_i = phi_i y_{i-1} + g_i``, ``y_{-1} = 0``, for i = 0 ... N-1, with O(sqrt N) numpy calls.

    The sequence is cut into chunks; each chunk's response to its own inputs (and the products of its
    matrices) is computed for all chunks at once, the chunk boundaries are then propagated one after
    another, and each chunk adds the response to its true start. The products depend on ``phi`` alone:
    the integrator forms them once per window and reuses them at every quasi-Newton iteration.

    Parameters
    ----------
    phi : numpy.ndarray, shape (N, m, m)
        Transition matrices [-].
    g : numpy.ndarray, shape (N, m)
        Inputs (any unit; ``y`` has the same).

    Returns
    -------
    numpy.ndarray, shape (N, m)

    Examples
    --------
    >>> phi = np.full((5, 1, 1), 0.5)
    >>> g = np.ones((5, 1))
    >>> linear_recursion(phi, g)[:, 0].tolist()
    [1.0, 1.5, 1.75, 1.875, 1.9375]
    """
    return _run(_plan(phi), g)


def step_matrices(coef: NDArray, h: float, rate: NDArray) -> tuple[NDArray, NDArray]:
    """The quasi-Newton matrices of trapezoidal steps, ``(I - h/2 A)^-1`` and ``(I - h/2 A)^-1 (I + h/2 A)``.

    ``A = A_0 + w A_1 + w^2 A_2`` at each step's spin ``w`` (its end; the step's change of spin moves
    them by ``O(h^2 A_1 phi'')``, which only the iteration's rate feels). Both are smooth in ``w``: they
    are formed at :data:`CHEBYSHEV_NODES` spins spanning ``rate`` and interpolated by Chebyshev
    polynomials (within 1e-13 over 0-30 Hz at 2 ms), instead of one inversion per step.

    Parameters
    ----------
    coef : numpy.ndarray, shape (3, m, m)
        ``A_0, A_1, A_2`` (:func:`_jacobian_model`).
    h : float
        Step [s].
    rate : numpy.ndarray, shape (n,)
        Spin of each step [rad/s].

    Returns
    -------
    left, phi : numpy.ndarray, shape (n, m, m)
    """
    m = coef.shape[-1]
    eye = np.eye(m)

    def exact(w: NDArray) -> tuple[NDArray, NDArray]:
        jac = coef[0] + w[:, None, None] * coef[1] + (w * w)[:, None, None] * coef[2]
        left = np.linalg.inv(eye - 0.5 * h * jac)
        return left, left @ (eye + 0.5 * h * jac)

    lo, hi = float(rate.min()), float(rate.max())
    if hi - lo < 1e-9 * max(1.0, hi):
        left, phi = exact(np.array([0.5 * (lo + hi)]))
        return np.broadcast_to(left, (len(rate), m, m)), np.broadcast_to(phi, (len(rate), m, m))
    k = CHEBYSHEV_NODES
    nodes = np.cos(np.pi * (np.arange(k) + 0.5) / k)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    left_k, phi_k = exact(mid + half * nodes)
    fit = np.linalg.inv(np.polynomial.chebyshev.chebvander(nodes, k - 1))
    basis = np.polynomial.chebyshev.chebvander((rate - mid) / half, k - 1) @ fit
    # einsum, not a BLAS product: a tall thin matmul is 10x slower with OpenBLAS threads on a busy machine
    return np.einsum("nk,kij->nij", basis, left_k), np.einsum("nk,kij->nij", basis, phi_k)


def _window(
    resid: Callable[[NDArray, NDArray, NDArray, NDArray], NDArray],
    model: tuple[NDArray, NDArray, NDArray, NDArray],
    b0_inv: NDArray,
    tt: NDArray,
    xw: NDArray,
    aw: NDArray,
) -> tuple[NDArray, NDArray, int]:
    """Quasi-Newton on one window of the trapezoid from the guesses ``xw``, ``aw`` (``xw[0]`` is known).

    ``model``: the step matrices (:func:`step_matrices`), the Jacobian model ``A_0, A_1, A_2`` and the
    spin at the nodes 1... The accelerations follow each state correction through the model's lower
    rows, ``a += (A_0 + w A_1 + w^2 A_2)_a dx``, so that the next residual sees only what the model
    misses (without it every other iteration is spent catching up: 7 iterations a window, now 3-4).
    """
    n_dof = aw.shape[1]
    h = float(tt[1] - tt[0])
    left, phi, coef, rate = model
    lower = coef[:, n_dof:, :]
    powers = np.stack([np.ones_like(rate), rate, rate * rate])
    plan = _plan(phi)
    previous = math.inf
    for it in range(MAX_NEWTON):
        res = resid(tt, xw[:, :n_dof], xw[:, n_dof:], aw)
        da = -res @ b0_inv.T
        aw = aw + da
        f = np.concatenate([xw[:, n_dof:], aw], axis=1)
        r = xw[1:] - xw[:-1] - 0.5 * h * (f[:-1] + f[1:])
        dx = _run(plan, -np.einsum("nij,nj->ni", left, r))
        xw[1:] += dx
        aw[1:] += np.einsum("kn,nki->ni", powers, np.einsum("kij,nj->nki", lower, dx))
        scale = np.max(np.abs(xw), axis=0) + 1e-300
        a_scale = np.max(np.abs(aw), axis=0) + 1e-300
        step = max(float(np.max(np.abs(dx) / scale)), float(np.max(np.abs(da) / a_scale)))
        rho = step / previous if it else 1.0  # linear convergence: about step rho / (1 - rho) is left
        previous = step
        if step < NEWTON_TOL or (rho < 0.5 and step * rho / (1 - rho) < NEWTON_TOL):
            if not np.all(np.isfinite(xw)):
                break
            return xw, aw, it + 1
    if not np.all(np.isfinite(xw)):
        raise SimulationError(f"transient: the solution is not finite near t = {tt[0]:g} s")
    raise SimulationError(
        f"transient: the trapezoidal quasi-Newton did not converge in {MAX_NEWTON} iterations "
        f"near t = {tt[0]:g} s"
    )


def _trapezoid(
    resid: Callable[[NDArray, NDArray, NDArray, NDArray], NDArray],
    matrices: Callable[[NDArray], tuple[NDArray, NDArray, NDArray, NDArray]],
    b0_inv: NDArray,
    t: NDArray,
    guess: tuple[NDArray, NDArray],
    progress: Progress | None,
    share: tuple[float, float],
) -> tuple[NDArray, NDArray, int]:
    """States and accelerations on the grid ``t`` by the trapezoidal rule, window by window.

    The accelerations are iterated with the states: ``a <- a - B_0^-1 residual(q, q', a)`` (one
    residual per node and iteration instead of the ``n + 1`` that ``B(q)^-1 p`` needs; ``B(q) - B_0`` is
    tiny), then the trapezoid's states by the quasi-Newton step of the module docstring. ``guess``
    (states and accelerations on the grid, ``guess[0][0]`` the initial state) starts the iteration.
    """
    x = guess[0].copy()
    acc = guess[1].copy()
    iterations = 0
    start = 0
    n = len(t) - 1
    while start < n:
        stop = min(start + WINDOW_NODES, n)
        tt = t[start : stop + 1]
        xw, aw, it = _window(
            resid, matrices(tt), b0_inv, tt, x[start : stop + 1].copy(), acc[start : stop + 1].copy()
        )
        iterations = max(iterations, it)
        x[start + 1 : stop + 1] = xw[1:]
        acc[start : stop + 1] = aw
        if stop < n:  # the next window's guess continues from this one's end
            shift = x[stop] - guess[0][stop]
            x[stop + 1 : stop + 1 + WINDOW_NODES] += shift
        start = stop
        if progress is not None:
            progress(share[0] + share[1] * stop / n)
    return x, acc, iterations


def _midpoints(x: NDArray, acc: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """States and accelerations on the grid of half the step: the nodes, and cubic Hermite between."""
    n_dof = acc.shape[1]
    rate = np.concatenate([x[:, n_dof:], acc], axis=1)
    xf = np.empty((2 * len(x) - 1, x.shape[1]))
    af = np.empty((2 * len(x) - 1, n_dof))
    xf[::2], af[::2] = x, acc
    xf[1::2] = 0.5 * (x[1:] + x[:-1]) + h / 8 * (rate[:-1] - rate[1:])
    af[1::2] = 0.5 * (acc[1:] + acc[:-1])
    return xf, af


def simulate_transient(
    params: Params,
    profile: SpeedProfile,
    *,
    formulation: Formulation = "paper",
    dt: float = 2e-3,
    t_end: float | None = None,
    richardson: bool = True,
    progress: Progress | None = None,
) -> Transient:
    """Integrate the nonlinear EOM through a speed program, from rest in the gravity equilibrium.

    Parameters
    ----------
    params : Params
        The case, with its unbalance; ``spin_hz`` is ignored (the profile gives the spin).
    profile : SpeedProfile
        The speed program; the motion starts at ``profile.start``.
    formulation : {"paper", "consistent"}, optional
        Equations of motion.
    dt : float, optional
        Output grid step [s] (the fine grid is ``dt / 2``); at most 5 ms.
    t_end : float, optional
        End time [s] (default: the end of the profile; beyond it the last speed is held).
    richardson : bool, optional
        Combine the ``dt`` and ``dt / 2`` solutions (fourth order); False: the ``dt`` grid alone
        (second order, for checks).
    progress : callable, optional
        Called with the fraction done, 0 to 1.

    Returns
    -------
    Transient
        Coordinates, rates and accelerations on the grid ``profile.start + k dt``.

    Raises
    ------
    ParameterError
        For a bad step or end time.
    SimulationError
        If the quasi-Newton iteration fails or the motion blows up.

    References
    ----------
    Eqs. (14), (24), (8') and (23') (docs/model.md); DOI 10.1007/s40430-014-0161-1.
    """
    formulation = check_formulation(formulation)
    if not (math.isfinite(dt) and 0 < dt <= 5e-3):
        raise ParameterError(f"transient step must be in (0, 5 ms], got {dt!r} s")
    end = profile.time[-1] if t_end is None else float(t_end)
    if not (math.isfinite(end) and end > profile.start + 4 * dt):
        raise ParameterError(
            f"transient end time {end!r} s must lie after the profile's start {profile.start:g} s"
        )
    n_steps = math.ceil(round((end - profile.start) / dt, 9))
    if n_steps > MAX_STEPS:
        raise ParameterError(
            f"transient of {end - profile.start:g} s at a {1e3 * dt:g} ms step is {n_steps:.3g} steps; at "
            f"most {MAX_STEPS:.0e} ({MAX_STEPS * dt:g} s): shorten the profile"
        )
    x_eq = np.concatenate([gravity_equilibrium(params, formulation=formulation), np.zeros(params.n_dof)])
    a0, a1, a2 = _jacobian_model(params, formulation, x_eq, 2 * math.pi * profile.max_speed_hz)

    window: dict[str, Any] = {}  # the spin of the window being iterated (the same ``tt`` every time)

    def resid(tt: NDArray, q: NDArray, qd: NDArray, qdd: NDArray) -> NDArray:
        if window.get("t") is not tt:
            window.update(t=tt, spin=_spin(profile, tt))
        return residual(params, q, qd, qdd, tt, formulation=formulation, spin=window["spin"])

    b0, _ = mass_matrix_and_rhs(params, x_eq[: params.n_dof], x_eq[params.n_dof :], spin=(0.0, 0.0, 0.0))
    b0_inv = np.linalg.inv(b0)

    coef = np.stack([a0, a1, a2])

    def matrices(tt: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        rate = 2 * math.pi * profile.speed(tt[1:])
        return (*step_matrices(coef, float(tt[1] - tt[0]), rate), coef, rate)

    grid = profile.start + dt * np.arange(n_steps + 1)
    rest = (np.repeat(x_eq[None], len(grid), axis=0), np.zeros((len(grid), params.n_dof)))
    if richardson:
        fine = profile.start + 0.5 * dt * np.arange(2 * n_steps + 1)
        xc, ac, it_c = _trapezoid(resid, matrices, b0_inv, grid, rest, progress, (0.0, 1.0 / 3.0))
        guess = _midpoints(xc, ac, dt)  # the coarse solution starts the fine grid's iteration
        xf, af, it_f = _trapezoid(resid, matrices, b0_inv, fine, guess, progress, (1.0 / 3.0, 2.0 / 3.0))
        x = xf[::2] + (xf[::2] - xc) / 3.0  # Richardson: trapezoid error ~ c h^2 + O(h^4)
        acc = af[::2] + (af[::2] - ac) / 3.0
        iterations = max(it_c, it_f)
    else:
        x, acc, iterations = _trapezoid(resid, matrices, b0_inv, grid, rest, progress, (0.0, 1.0))
    n = params.n_dof
    # the accelerations of the extrapolated states, residual(q, q', q'') = 0: one fixed-point pass
    # suffices (it contracts by |I - B_0^-1 B(q)| ~ 1e-5, and the Richardson accelerations are close)
    if richardson:
        acc = (
            acc
            - residual(
                params, x[:, :n], x[:, n:], acc, grid, formulation=formulation, spin=_spin(profile, grid)
            )
            @ b0_inv.T
        )
    info = {
        "method": "trapezoid+richardson" if richardson else "trapezoid",
        "step_s": dt,
        "newton_iterations": iterations,
        "message": "converged",
    }
    return Transient(
        params=params,
        formulation=formulation,
        profile=profile,
        t=grid,
        q=x[:, :n],
        qd=x[:, n:],
        qdd=acc,
        dt=dt,
        info=info,
    )


def integrate_reference(
    params: Params,
    profile: SpeedProfile,
    t_eval: ArrayLike,
    *,
    formulation: Formulation = "paper",
    method: str = "RK45",
    rtol: float = 1e-10,
    atol: float = 1e-13,
) -> NDArray:
    """States ``(q, q')`` by ``scipy.integrate.solve_ivp`` (the baseline and the tight reference).

    Parameters
    ----------
    params : Params
        The case with its unbalance.
    profile : SpeedProfile
        The speed program; integration starts at ``profile.start`` from the gravity equilibrium.
    t_eval : array_like, shape (n,)
        Output instants [s], increasing.
    formulation : {"paper", "consistent"}, optional
        Equations of motion.
    method : str, optional
        ``solve_ivp`` method.
    rtol, atol : float, optional
        Tolerances [-] and [m, rad, m/s, rad/s].

    Returns
    -------
    numpy.ndarray, shape (n, 2 n_dof)

    Raises
    ------
    SimulationError
        With the solver's message, if it fails.
    """
    from scipy.integrate import solve_ivp

    t_eval = np.asarray(t_eval, dtype=float)
    x_eq = np.concatenate([gravity_equilibrium(params, formulation=formulation), np.zeros(params.n_dof)])

    def fun(t: float, x: NDArray) -> NDArray:
        tt = np.array(t)
        spin = (profile.angle(tt), 2 * math.pi * profile.speed(tt), profile.acceleration(tt))
        return state_derivative(params, t, x, formulation=formulation, spin=spin)

    out = np.empty((len(t_eval), len(x_eq)))
    x, t_now = x_eq, profile.start
    breaks = [b for b in profile.time[1:] if t_now < b < t_eval[-1]] + [float(t_eval[-1])]
    for stop in breaks:  # one solve per segment: the angular acceleration jumps at the breakpoints
        inside = (t_eval >= t_now) & (t_eval <= stop)
        want = np.union1d(t_eval[inside], [stop])
        sol = solve_ivp(fun, (t_now, stop), x, method=method, t_eval=want, rtol=rtol, atol=atol)
        if not sol.success:
            raise SimulationError(f"solve_ivp ({method}) failed: {sol.message}")
        out[inside] = sol.y.T[np.searchsorted(want, t_eval[inside])]
        x, t_now = np.asarray(sol.y[:, -1]), stop
    return out
