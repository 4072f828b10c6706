"""A motor with a torque-speed curve instead of a prescribed speed: the spin becomes a coordinate.

The basket is driven by a motor whose torque falls linearly with speed, ``T(w) = T_s (1 - w / w_0)``
(stall torque ``T_s``, no-load speed ``w_0``; a DC motor, or an induction motor in its working range),
against a viscous bearing loss ``c w`` and the torque the unbalance mass asks of it. The spin equation
(docs/model.md, "Motor-driven spin", Eq. M1):

    (I_P + m_D e_D^2) phi'' = T(phi') - c phi' - tau_D - I_P Omega_2z',
    tau_D = m_D e_D t_hat . f(L_D k2),

``f(L_D k2)`` the specific force (acceleration minus gravity, B2 components) of the unbalance's point on
the spin axis, ``t_hat = (-sin phi, cos phi, 0)`` and ``Omega_2z'`` the k2 component of the tank
frame's angular acceleration (the spin is relative to the tilting tank). ``tau_D`` is the power
counterpart of the unbalance force of Eq. (8'), ``f_D = m_D e_D (phi'^2 r_hat - phi'' t_hat)``: what the
structure takes from the rotor, ``tau_D phi'``, is on average what ``f_D`` delivers to it,
``f_D . v(L_D k2)`` (their difference is the time derivative of ``m_D v_rel . v``; checked in
``tests/model/test_motor.py``). Near a resonance the structure takes most of a weak motor's torque and
the speed hangs there (the Sommerfeld effect).

The coupled equations (structure and spin) are integrated by ``scipy.integrate.solve_ivp`` (DOP853);
``phi''`` and the structure's accelerations depend on each other through the tangential force and
``tau_D`` (by ``m_D^2 e_D^2 / (m I_P)``, tiny), solved by three fixed-point passes per evaluation.
This is a model-level study tool: ``bench record --profile`` still prescribes the speed.

References
----------
Sommerfeld (1902); Kononenko, "Vibrating systems with a limited power supply" (1969); Campos &
Nicoletti (2014), DOI 10.1007/s40430-014-0161-1, Eq. (8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.cases import Params
from bench.errors import ParameterError, SimulationError
from bench.model.eom import (
    Formulation,
    G,
    check_formulation,
    mass_matrix_and_rhs,
    residual,
    unbalance_force_spin,
)
from bench.model.kinematics import frame_rates, mtv, mv, point_motion, rotation
from bench.model.transient import gravity_equilibrium

__all__ = ["Motor", "MotorRun", "simulate_motor", "steady_drag", "unbalance_power", "unbalance_torque"]

#: fixed-point passes for the structure's and the spin's accelerations per evaluation
COUPLING_PASSES = 3


@dataclass(frozen=True)
class Motor:
    """A linear torque-speed curve and a viscous bearing loss (SI units)."""

    #: torque at standstill [N m], > 0
    stall_torque: float
    #: speed where the torque vanishes [Hz], > 0
    no_load_hz: float
    #: bearing loss [N m s], >= 0
    friction: float = 0.0

    def __post_init__(self) -> None:
        for name, value, ok in (
            ("stall torque", self.stall_torque, self.stall_torque > 0),
            ("no-load speed", self.no_load_hz, self.no_load_hz > 0),
            ("friction", self.friction, self.friction >= 0),
        ):
            if not (math.isfinite(value) and ok):
                raise ParameterError(f"motor {name} must be finite and positive, got {value!r}")

    def torque(self, rate: ArrayLike) -> NDArray:
        """Drive torque minus the bearing loss at the spin ``rate`` [rad/s] [N m].

        Parameters
        ----------
        rate : array_like
            Spin [rad/s].
        """
        w = np.asarray(rate, dtype=float)
        return self.stall_torque * (1.0 - w / (2.0 * math.pi * self.no_load_hz)) - self.friction * w


def _point(params: Params, q: NDArray, qd: NDArray, qdd: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Inertial velocity and B2 specific force of the unbalance's point on the axis, and ``Omega_2z'``."""
    r = np.broadcast_to(np.array([0.0, 0.0, params.L_D]), (*q.shape[:-1], 3))
    pm = point_motion(q, qd, qdd, r)
    force = mtv(rotation(q[..., 2], q[..., 3]), pm.acceleration + np.array([0.0, 0.0, G]))
    _, omega_dot = frame_rates(qd[..., 2], q[..., 3], qd[..., 3], qdd[..., 2], qdd[..., 3])
    return pm.velocity, force, omega_dot[..., 2]


def unbalance_torque(
    params: Params, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, angle: ArrayLike
) -> NDArray:
    """``tau_D = m_D e_D t_hat . f(L_D k2)``, the torque the unbalance asks of the rotor [N m] (Eq. M1).

    Parameters
    ----------
    params : Params
        The case with its unbalance.
    q, qd, qdd : array_like, shape (..., n)
        Coordinates, velocities, accelerations of the structure.
    angle : array_like, shape (...)
        Basket angle ``phi`` [rad].
    """
    q, qd, qdd = (np.asarray(v, dtype=float) for v in (q, qd, qdd))
    phi = np.asarray(angle, dtype=float)
    _, force, _ = _point(params, q, qd, qdd)
    return params.m_D * params.e_D * (-np.sin(phi) * force[..., 0] + np.cos(phi) * force[..., 1])


def unbalance_power(
    params: Params, q: ArrayLike, qd: ArrayLike, angle: ArrayLike, rate: ArrayLike, accel: ArrayLike
) -> NDArray:
    """Power of the unbalance force (Eq. 8') on the structure, ``f_D . v(L_D k2)`` [W].

    Parameters
    ----------
    params : Params
        The case with its unbalance.
    q, qd : array_like, shape (..., n)
        Coordinates and velocities.
    angle, rate, accel : array_like, shape (...)
        ``phi`` [rad], ``phi'`` [rad/s], ``phi''`` [rad/s^2].
    """
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    velocity, _, _ = _point(params, q, qd, np.zeros_like(q))
    f_b2 = unbalance_force_spin(params, angle, rate, accel)
    return np.sum(mv(rotation(q[..., 2], q[..., 3]), f_b2) * velocity, axis=-1)


def steady_drag(params: Params, spin_hz: float, *, formulation: Formulation = "paper") -> float:
    """Mean of ``tau_D`` over a turn of the periodic steady state at ``spin_hz`` [N m].

    Where a motor's curve ``T(w)`` (net of its bearing loss) meets this drag curve with ``T`` falling
    faster, a motor-driven machine settles (below a resonance: the Sommerfeld capture).

    Parameters
    ----------
    params : Params
        The case with its unbalance.
    spin_hz : float
        Constant spin [Hz].
    formulation : {"paper", "consistent"}, optional
        Equations of motion.
    """
    from bench.model.steady import periodic_steady_state

    p = params.with_overrides(spin_hz=float(spin_hz))
    ss = periodic_steady_state(p, formulation=formulation)
    t = np.linspace(0.0, ss.period, 128, endpoint=False)
    m = ss.evaluate(t)
    return float(np.mean(unbalance_torque(p, m.q, m.qd, m.qdd, 2.0 * math.pi * spin_hz * t)))


@dataclass(frozen=True)
class MotorRun:
    """A motor-driven run: the structure's motion and the spin, at the output instants."""

    #: time [s], shape (n,)
    t: NDArray
    #: coordinates, velocities, accelerations of the structure, shape (n, n_dof)
    q: NDArray
    qd: NDArray
    qdd: NDArray
    #: basket angle [rad], speed [rad/s], angular acceleration [rad/s^2], shape (n,)
    angle: NDArray
    rate: NDArray
    accel: NDArray
    #: motor torque net of the bearing loss, and the unbalance's torque tau_D [N m], shape (n,)
    motor_torque: NDArray
    unbalance_torque: NDArray

    @property
    def speed_hz(self) -> NDArray:
        """Spin [Hz]."""
        return self.rate / (2.0 * math.pi)


def _accelerations(
    params: Params, motor: Motor, formulation: Formulation, b0_inv: NDArray, t: float, y: NDArray
) -> tuple[NDArray, float]:
    """Structure accelerations and ``phi''`` of the state ``(q, q', phi, phi')`` (Eq. M1).

    Fixed-point passes ``q'' <- q'' - B_0^-1 residual`` (``B(q)`` is within 1e-5 of the mass matrix at
    rest ``B_0``) alternating with the spin equation.
    """
    n = params.n_dof
    q, qd, phi, rate = y[:n], y[n : 2 * n], float(y[2 * n]), float(y[2 * n + 1])
    inertia = params.I_P + params.m_D * params.e_D**2
    drive = float(motor.torque(rate))
    accel = drive / inertia
    qdd = np.zeros(n)
    for _ in range(COUPLING_PASSES):
        res = residual(params, q, qd, qdd, t, formulation=formulation, spin=(phi, rate, accel))
        qdd = qdd - b0_inv @ res
        _, force, omega_z_dot = _point(params, q, qd, qdd)
        tau = params.m_D * params.e_D * (-math.sin(phi) * force[0] + math.cos(phi) * force[1])
        accel = (drive - tau - params.I_P * float(omega_z_dot)) / inertia
    return qdd, accel


def simulate_motor(
    params: Params,
    motor: Motor,
    t_eval: ArrayLike,
    *,
    formulation: Formulation = "paper",
    start_hz: float = 0.0,
    rtol: float = 1e-8,
) -> MotorRun:
    """Integrate the machine driven by ``motor`` from rest in its gravity equilibrium (Eq. M1).

    Parameters
    ----------
    params : Params
        The case with its unbalance; ``spin_hz`` is ignored.
    motor : Motor
        Torque-speed curve and bearing loss.
    t_eval : array_like, shape (n,)
        Output instants [s], increasing, from 0.
    formulation : {"paper", "consistent"}, optional
        Equations of motion.
    start_hz : float, optional
        Spin at t = 0 [Hz] (the structure at rest regardless).
    rtol : float, optional
        Relative tolerance of DOP853 [-].

    Returns
    -------
    MotorRun

    Raises
    ------
    SimulationError
        If the solver fails.
    """
    from scipy.integrate import solve_ivp

    formulation = check_formulation(formulation)
    t_eval = np.asarray(t_eval, dtype=float)
    n = params.n_dof
    y0 = np.concatenate([gravity_equilibrium(params, formulation=formulation), np.zeros(n)])
    y0 = np.concatenate([y0, [0.0, 2.0 * math.pi * start_hz]])

    b0, _ = mass_matrix_and_rhs(params, y0[:n], np.zeros(n), formulation=formulation, spin=(0.0, 0.0, 0.0))
    b0_inv = np.linalg.inv(b0)

    def fun(t: float, y: NDArray) -> NDArray:
        qdd, accel = _accelerations(params, motor, formulation, b0_inv, t, y)
        return np.concatenate([y[n : 2 * n], qdd, [y[2 * n + 1], accel]])

    sol = solve_ivp(
        fun, (0.0, float(t_eval[-1])), y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=rtol * 1e-3
    )
    if not sol.success:
        raise SimulationError(f"motor-driven run: solve_ivp failed: {sol.message}")
    y = sol.y.T
    acc = [
        _accelerations(params, motor, formulation, b0_inv, float(t), yk)
        for t, yk in zip(sol.t, y, strict=True)
    ]
    qdd = np.array([a[0] for a in acc])
    accel = np.array([a[1] for a in acc])
    q, qd, angle, rate = y[:, :n], y[:, n : 2 * n], y[:, 2 * n], y[:, 2 * n + 1]
    return MotorRun(
        t=sol.t,
        q=q,
        qd=qd,
        qdd=qdd,
        angle=angle,
        rate=rate,
        accel=accel,
        motor_torque=motor.torque(rate),
        unbalance_torque=unbalance_torque(params, q, qd, qdd, angle),
    )
