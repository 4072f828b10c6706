"""Nonlinear equations of motion of the washer, ``B(q) q'' = p(q, q', t)`` (paper Eqs. 14 and 24).

The equations are written once, in the vector form of the paper, as a residual
``residual(q, q', q'', t) = 0``:

* translation of the tank+basket (Eqs. 1, 22) in inertial components,
* the angular-momentum law about the moving point A (Eqs. 2, 23) in B2 components, with the transport term
  ``m v_A x v_CG`` that printed Eq. (2) omits, so that it reads
  ``I_A Omega_2' + Omega_2 x I_A omega + m r_CG/A x a_A = M_A``,
* the absorber's centre of gravity CGa (Eq. 15) in B2 components (6-DOF cases only).

Because every acceleration is linear in ``q''``, ``B`` and ``p`` follow exactly from the residual at
``q'' = 0`` and at the unit vectors: ``p = -residual(q, q', 0)``, ``B e_j = residual(q, q', e_j) + p``.
Nothing is transcribed from the printed scalar Eqs. (9), (13) and (21), which carry typos
(see ``docs/errata.md``).

Two formulations (``formulation=``):

``"paper"``
    as published: suspension moment of Eq. (12), moment law projected on i2 and j2 as in Eq. (13), the
    absorber reaction ``-f_a`` (spring and damper only) applied at B (Eqs. 22-23).
``"consistent"``
    rigid body + point mass + spring in B2: the gimbal moments act about the rotation axes i1 and j2
    (potential ``k_t (beta^2 + gamma^2) / 2``), the moment law is projected on the same axes (the partial
    angular velocities, as in Kane's or Lagrange's method), and the full rod force (spring, damper and the
    axial force that holds CGa in its plane) acts on the basket through CGa. With damping and unbalance off
    it conserves the energy returned by :func:`energy`. With the absorber locked its rows are Lagrange's
    equations; with it free, the body rows are the basket's own Newton-Euler equations, which equal
    Lagrange's rows recombined by a unit triangular matrix (same accelerations; checked symbolically by
    ``tools/derive_eom.py`` and ``tests/model/test_derivation.py``).

Coordinates: ``q = (x, y, beta, gamma)`` (4-DOF, absorber locked) or ``(x, y, beta, gamma, x_a, y_a)``
(6-DOF) [m, m, rad, rad, m, m]; arrays broadcast over leading axes, shape ``(..., n)``.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1, sections 4-6.
"""

from __future__ import annotations

from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.cases import Params
from bench.errors import ParameterError
from bench.model.kinematics import (
    cross,
    frame_rates,
    i1_in_b2,
    mtv,
    mv,
    point_motion,
    rotation,
)
from bench.units import G_N

#: standard gravity [m/s^2] (the paper does not state the value it used); :data:`bench.units.G_N`
G = G_N

Formulation = Literal["paper", "consistent"]
FORMULATIONS: tuple[str, ...] = get_args(Formulation)


def check_formulation(formulation: str) -> Formulation:
    """Return ``formulation`` if it is one of :data:`FORMULATIONS`, else raise ``ParameterError``."""
    if formulation not in FORMULATIONS:
        raise ParameterError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {formulation!r}")
    return formulation  # type: ignore[return-value]


def absorber_values(params: Params) -> tuple[float, float, float, float]:
    """``(m_a, L_C, k_a, d_a)`` of a case with a free absorber [kg, m, N/m, N s/m].

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).

    Raises
    ------
    ParameterError
        If the case has no free absorber (any of the four is None).
    """
    m_a, l_c, k_a, d_a = params.m_a, params.L_C, params.k_a, params.d_a
    if m_a is None or l_c is None or k_a is None or d_a is None:
        raise ParameterError(f"case {params.name!r} has no free absorber (m_a, L_C, k_a, d_a)")
    return m_a, l_c, k_a, d_a


def unbalance_force_b2(params: Params, t: ArrayLike, *, phase: float = 0.0) -> NDArray:
    """Rotating unbalance force in B2 components, ``m_D e_D phi'^2 (cos phi't, sin phi't, 0)`` [N].

    The unbalance sits on the basket, which spins about k2 at ``phi'`` = ``params.spin`` [rad/s]
    (Eq. 8, ``_B2 f_D``). ``phase`` [rad] shifts its angular position at ``t = 0``.
    """
    t = np.asarray(t, dtype=float)
    angle = params.spin * t + phase
    amplitude = params.m_D * params.e_D * params.spin**2  # Eq. (8)
    return amplitude * np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=-1)


def unbalance_force_spin(params: Params, angle: ArrayLike, rate: ArrayLike, accel: ArrayLike) -> NDArray:
    """Unbalance force at a varying spin, B2 components [N], shape (..., 3) (docs/model.md, Eq. 8').

    ``m_D e_D (phi'^2 r_hat - phi'' t_hat)`` with ``r_hat = (cos phi, sin phi, 0)`` and ``t_hat =
    (-sin phi, cos phi, 0)``: the inertial reaction of the unbalance mass to its acceleration relative to
    the tank axis; the tangential term is what Eq. (8) omits (``phi'' = 0``).

    Parameters
    ----------
    params : Params
        The case; ``m_D`` [kg] and ``e_D`` [m] are used.
    angle, rate, accel : array_like
        Basket angle ``phi`` [rad], spin ``phi'`` [rad/s] and angular acceleration ``phi''`` [rad/s^2].

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        The force on the basket [N].

    References
    ----------
    Eq. (8) of DOI 10.1007/s40430-014-0161-1 and Eq. (8') in docs/model.md.
    """
    phi, rate, accel = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (angle, rate, accel)))
    c, s = np.cos(phi), np.sin(phi)
    md = params.m_D * params.e_D
    radial, tangential = md * rate**2, -md * accel  # Eq. (8')
    return np.stack([radial * c - tangential * s, radial * s + tangential * c, np.zeros_like(phi)], axis=-1)


def _vec(x: ArrayLike, y: ArrayLike, z: ArrayLike) -> NDArray:
    x, y, z = np.broadcast_arrays(np.asarray(x), np.asarray(y), np.asarray(z))
    return np.stack([x, y, z], axis=-1)


def residual(
    params: Params,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    t: ArrayLike = 0.0,
    *,
    formulation: Formulation = "paper",
    unbalance: bool = True,
    spin: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
) -> NDArray:
    """Residual of the equations of motion, zero along every solution.

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).
    q, qd, qdd : array_like, shape (..., n)
        Coordinates, velocities and accelerations, ``n = params.n_dof``.
    t : array_like, shape (...)
        Time [s]; only the unbalance force depends on it.
    formulation : {"paper", "consistent"}
        See the module docstring.
    unbalance : bool
        Apply the unbalance force (set False for free motion and energy checks).
    spin : (phi, phi', phi''), optional
        A varying spin: basket angle [rad], speed [rad/s] and angular acceleration [rad/s^2] at ``t``
        (:mod:`bench.model.transient`; docs/model.md, Eq. 8'). None: the constant ``params.spin``.

    Returns
    -------
    numpy.ndarray, shape (..., n)
        Rows: x and y translation [N]; beta and gamma moments [N m]; absorber x_a and y_a [N].

    References
    ----------
    Eqs. (1)-(8), (10)-(12), (15)-(20), (22)-(23).
    """
    check_formulation(formulation)
    q, qd, qdd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float), np.asarray(qdd)
    p = params
    beta, gamma = q[..., 2], q[..., 3]
    zero = np.zeros_like(beta)
    rot = rotation(beta, gamma)
    omega2, omega2_dot = frame_rates(qd[..., 2], gamma, qd[..., 3], qdd[..., 2], qdd[..., 3])
    frame = (rot, omega2, omega2_dot)
    cg = point_motion(q, qd, qdd, _vec(zero, zero, zero + p.L), frame=frame)  # Eqs. (4)-(5)
    v_a = _vec(qd[..., 0], qd[..., 1], zero)  # point A (Eq. 3)
    a_a = _vec(qdd[..., 0], qdd[..., 1], zero)
    inertia = np.array([p.I_T, p.I_T, p.I_P])  # _B2 I_A, principal axes (section 4)
    rate = p.spin if spin is None else np.asarray(spin[1], dtype=float)
    spin_axis = _vec(zero, zero, zero + rate)
    omega = omega2 + spin_axis  # Eq. (11): basket angular velocity, B2 components

    # Forces on the tank+basket, inertial components (Eqs. 6-8)
    w_i = _vec(zero, zero, zero - p.m * G)  # Eq. (6)
    f_s = -_vec(q[..., 0], q[..., 1], zero) * p.k - v_a * p.d  # Eq. (7), d kept in translation
    if spin is None:
        f_d_b2 = unbalance_force_b2(p, np.broadcast_to(t, beta.shape)) * (1.0 if unbalance else 0.0)
    else:
        f_d_b2 = unbalance_force_spin(p, *(np.broadcast_to(v, beta.shape) for v in spin)) * (
            1.0 if unbalance else 0.0
        )  # Eq. (8')
    f_d = mv(rot, f_d_b2)  # Eq. (8)

    # Suspension moment (Eq. 12), inertial components then B2
    bd, gd = qd[..., 2], qd[..., 3]
    m_beta = -(p.k_t * beta + p.d_t * bd)
    m_gamma = -(p.k_t * gamma + p.d_t * gd)
    if formulation == "paper":
        m_s_i = _vec(m_beta, m_gamma * np.cos(beta), zero)  # Eq. (12) as printed
    else:
        j1 = _vec(zero, np.cos(beta), np.sin(beta))  # gimbal axis of gamma, j1 = j2
        m_s_i = _vec(m_beta, zero, zero) + m_gamma[..., None] * j1
    m_s = mtv(rot, m_s_i)  # Eq. (12): _B2 m_S = T_gamma T_beta _I m_S

    r_cg = _vec(zero, zero, zero + p.L)
    r_d = _vec(zero, zero, zero + p.L_D)
    w_b2 = mtv(rot, w_i)
    moment_ext = cross(r_cg, w_b2) + m_s + cross(r_d, f_d_b2)  # right side of Eq. (2)

    force_reaction = np.zeros_like(f_d)  # on the basket, inertial
    moment_reaction = np.zeros_like(m_s)  # about A, B2
    absorber_rows: list[NDArray] = []
    if p.absorber:
        m_a, l_c, k_a, d_a = absorber_values(p)
        r_rel = _vec(q[..., 4], q[..., 5], zero)  # _B2 r_CGa/C (Eq. 16)
        v_rel = _vec(qd[..., 4], qd[..., 5], zero)
        a_rel = _vec(qdd[..., 4], qdd[..., 5], zero)
        r_cga = _vec(q[..., 4], q[..., 5], zero + l_c)  # _B2 r_C/A + _B2 r_CGa/C
        cga = point_motion(q, qd, qdd, r_cga, v_rel, a_rel, frame=frame)  # Eqs. (16)-(18)
        a_cga = mtv(rot, cga.acceleration)  # _B2 a_CGa
        w_a = mtv(rot, _vec(zero, zero, zero - m_a * G))  # Eq. (19)
        f_a = -k_a * r_rel - d_a * v_rel  # Eq. (20), in the X2Y2 plane
        inertia_a = m_a * a_cga - w_a - f_a  # Eq. (15) as a residual
        absorber_rows = [inertia_a[..., 0], inertia_a[..., 1]]
        if formulation == "paper":
            force_on_basket = -f_a  # Eq. (22)
            arm = _vec(zero, zero, zero + p.L_B)  # Eq. (23): r_B/A x (-f_a)
        else:
            axial = inertia_a[..., 2:3] * np.array([0.0, 0.0, 1.0])  # rod force holding CGa in plane
            force_on_basket = -(f_a + axial)
            arm = r_cga
        force_reaction = mv(rot, force_on_basket)
        moment_reaction = cross(arm, force_on_basket)

    # Eqs. (1)/(22): m a_CG = w + f_S + f_D - f_a
    trans = p.m * cg.acceleration - (w_i + f_s + f_d + force_reaction)
    # Eqs. (2)/(23) with the transport term: I Omega' + Omega x I omega + m r x a_A = M_A
    lhs = inertia * omega2_dot + cross(omega2, inertia * omega) + p.m * cross(r_cg, mtv(rot, a_a))
    if spin is not None:  # I_A phi'' k2, the spin's own angular acceleration (docs/model.md, Eq. 23')
        lhs = lhs + _vec(zero, zero, zero + p.I_P * np.asarray(spin[2], dtype=float))
    moment = lhs - (moment_ext + moment_reaction)
    if formulation == "paper":
        rot_rows = [moment[..., 0], moment[..., 1]]  # x2 and y2 components, as Eq. (13)
    else:
        rot_rows = [np.sum(moment * i1_in_b2(gamma), axis=-1), moment[..., 1]]  # on i1 and j2
    return np.stack([trans[..., 0], trans[..., 1], *rot_rows, *absorber_rows], axis=-1)


def mass_matrix_and_rhs(
    params: Params,
    q: ArrayLike,
    qd: ArrayLike,
    t: ArrayLike = 0.0,
    *,
    formulation: Formulation = "paper",
    unbalance: bool = True,
    spin: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
) -> tuple[NDArray, NDArray]:
    """Mass matrix ``B(q)`` and right-hand side ``p(q, q', t)`` of Eqs. (14)/(24).

    Built from :func:`residual` at ``q'' = 0`` and at each unit acceleration, so it holds whatever the
    residual holds.

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).
    q, qd : array_like, shape (..., n)
        Coordinates [m, rad] and velocities [m/s, rad/s], ``n = params.n_dof``.
    t : array_like, optional
        Time [s]; only the unbalance force depends on it.
    formulation : {"paper", "consistent"}, optional
        See the module docstring.
    unbalance : bool, optional
        Apply the unbalance force (set False for free motion and energy checks).
    spin : (phi, phi', phi''), optional
        A varying spin [rad, rad/s, rad/s^2] at ``t``, as in :func:`residual`.

    Returns
    -------
    B : numpy.ndarray, shape (..., n, n)
        [kg, kg m, kg m^2] by row and column.
    p : numpy.ndarray, shape (..., n)
        [N, N m].
    """
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    n = q.shape[-1]
    basis = np.concatenate([np.zeros((1, n)), np.eye(n)])  # q'' = 0, e_1, ..., e_n
    shape = (n + 1, *q.shape)
    qdd = np.broadcast_to(basis.reshape((n + 1,) + (1,) * (q.ndim - 1) + (n,)), shape)
    res = residual(
        params,
        np.broadcast_to(q, shape),
        np.broadcast_to(qd, shape),
        qdd,
        t,
        formulation=formulation,
        unbalance=unbalance,
        spin=spin,
    )
    rhs = -res[0]
    b = np.moveaxis(res[1:] + rhs, 0, -1)  # column j is residual(e_j) - residual(0)
    return b, rhs


def state_derivative(
    params: Params,
    t: ArrayLike,
    state: ArrayLike,
    *,
    formulation: Formulation = "paper",
    unbalance: bool = True,
    spin: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
) -> NDArray:
    """First-order form ``d/dt (q, q') = (q', B^-1 p)`` for the integrators; ``state`` shape (..., 2n).

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).
    t : array_like
        Time [s].
    state : array_like, shape (..., 2n)
        Coordinates [m, rad] followed by velocities [m/s, rad/s], ``n = params.n_dof``.
    formulation : {"paper", "consistent"}, optional
        See the module docstring.
    unbalance : bool, optional
        Apply the unbalance force.
    spin : (phi, phi', phi''), optional
        A varying spin [rad, rad/s, rad/s^2] at ``t``, as in :func:`residual`.

    Returns
    -------
    numpy.ndarray, shape (..., 2n)
        Velocities [m/s, rad/s] followed by accelerations [m/s^2, rad/s^2].
    """
    state = np.asarray(state, dtype=float)
    n = state.shape[-1] // 2
    q, qd = state[..., :n], state[..., n:]
    b, rhs = mass_matrix_and_rhs(params, q, qd, t, formulation=formulation, unbalance=unbalance, spin=spin)
    qdd = np.linalg.solve(b, rhs[..., None])[..., 0]
    return np.concatenate([qd, qdd], axis=-1)


def energy(params: Params, q: ArrayLike, qd: ArrayLike) -> NDArray:
    """Jacobi energy ``T2 + V`` of the consistent model [J], conserved without damping and unbalance.

    ``T2`` is the kinetic energy with the spin contribution removed (the spin is held constant by the
    motor, so ``T2 - T0 + V`` is the conserved Jacobi integral and ``T0`` is constant);
    ``V = k |r_A|^2 / 2 + k_t (beta^2 + gamma^2) / 2 + m g z_CG + m_a g z_CGa + k_a |r_CGa/C|^2 / 2``.
    Computed from scalar energies, independently of :func:`residual`.

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).
    q, qd : array_like, shape (..., n)
        Coordinates [m, rad] and velocities [m/s, rad/s], ``n = params.n_dof``.

    Returns
    -------
    numpy.ndarray, shape (...)
        Energy [J].
    """
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    p = params
    zero = np.zeros_like(q[..., 0])
    cg = point_motion(q, qd, np.zeros_like(q), _vec(zero, zero, zero + p.L))
    a = point_motion(q, qd, np.zeros_like(q), _vec(zero, zero, zero))
    omega2, _ = frame_rates(qd[..., 2], q[..., 3], qd[..., 3], zero, zero)
    inertia = np.array([p.I_T, p.I_T, p.I_P])
    # T about the moving point A: m|v_A|^2/2 + m v_A . (Omega x r_CG/A) + Omega . I_A Omega / 2
    t_body = (
        0.5 * p.m * np.sum(a.velocity**2, axis=-1)
        + p.m * np.sum(a.velocity * (cg.velocity - a.velocity), axis=-1)
        + 0.5 * np.sum(inertia * omega2**2, axis=-1)
    )
    v_pot = (
        0.5 * p.k * (q[..., 0] ** 2 + q[..., 1] ** 2)
        + 0.5 * p.k_t * (q[..., 2] ** 2 + q[..., 3] ** 2)
        + p.m * G * cg.position[..., 2]
    )
    if p.absorber:
        m_a, l_c, k_a, _ = absorber_values(p)
        r_cga = _vec(q[..., 4], q[..., 5], zero + l_c)
        v_rel = _vec(qd[..., 4], qd[..., 5], zero)
        cga = point_motion(q, qd, np.zeros_like(q), r_cga, v_rel)
        t_body = t_body + 0.5 * m_a * np.sum(cga.velocity**2, axis=-1)
        v_pot = v_pot + m_a * G * cga.position[..., 2] + 0.5 * k_a * (q[..., 4] ** 2 + q[..., 5] ** 2)
    return t_body + v_pot
