"""Frames and point kinematics of the tilting tank (paper Eqs. 3-5, 10-11, 16-18).

Frames (paper section 4, Fig. 5): the inertial frame I (X, Y, Z) with origin O; B1, translated with point A
and rotated by ``beta`` about X; B2, rotated from B1 by ``gamma`` about Y1 and fixed to the tank. The basket
spins about Z2 at the constant rate ``phi'`` but the tank (and every sensor on it) does not.

All functions broadcast over leading axes: angles of shape ``(...)`` give matrices ``(..., 3, 3)`` and
vectors ``(..., 3)``. Vectors are inertial components (``_I``) or B2 components (``_B2``) as named.

References
----------
Campos, R. O., Nicoletti, R. (2014). Vibration reduction in vertical washing machine using a rotating
dynamic absorber. J. Braz. Soc. Mech. Sci. Eng. 37, 341-349. DOI 10.1007/s40430-014-0161-1
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.floating]


def t_beta(beta: ArrayLike) -> NDArray:
    """Transformation ``T_beta`` from inertial to B1 components (rotation ``beta`` about X) [-].

    ``v_B1 = T_beta @ v_I``; broadcasts over the shape of ``beta`` [rad].
    """
    b = np.asarray(beta)
    c, s = np.cos(b), np.sin(b)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([one, zero, zero], axis=-1),
            np.stack([zero, c, s], axis=-1),
            np.stack([zero, -s, c], axis=-1),
        ],
        axis=-2,
    )


def t_gamma(gamma: ArrayLike) -> NDArray:
    """Transformation ``T_gamma`` from B1 to B2 components (rotation ``gamma`` about Y1) [-]."""
    g = np.asarray(gamma)
    c, s = np.cos(g), np.sin(g)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([c, zero, -s], axis=-1),
            np.stack([zero, one, zero], axis=-1),
            np.stack([s, zero, c], axis=-1),
        ],
        axis=-2,
    )


def rotation(beta: ArrayLike, gamma: ArrayLike) -> NDArray:
    """Matrix ``R = T_beta^T T_gamma^T`` taking B2 components to inertial components [-].

    Its columns are the tank axes i2, j2, k2 written in the inertial frame (Eqs. 4, 8, 22).

    Parameters
    ----------
    beta : array_like
        Tilt about X [rad].
    gamma : array_like
        Tilt about Y1 [rad]; broadcasts with ``beta``.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        Rotation matrix [-].
    """
    return np.swapaxes(t_beta(beta), -1, -2) @ np.swapaxes(t_gamma(gamma), -1, -2)


def mv(matrix: NDArray, vector: NDArray) -> NDArray:
    """Matrix-vector product over leading axes: ``(..., 3, 3) x (..., 3) -> (..., 3)``.

    Parameters
    ----------
    matrix : numpy.ndarray, shape (..., 3, 3)
        Matrices (e.g. :func:`rotation`, [-]).
    vector : numpy.ndarray, shape (..., 3)
        Vectors (any unit); leading axes broadcast with ``matrix``'s.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``matrix @ vector``, in the vector's unit times the matrix's.
    """
    return np.einsum("...ij,...j->...i", matrix, vector)


def mtv(matrix: NDArray, vector: NDArray) -> NDArray:
    """Transposed product ``matrix^T @ vector`` over leading axes (inertial -> B2 with ``R``)."""
    return np.einsum("...ji,...j->...i", matrix, vector)


def cross(a: NDArray, b: NDArray) -> NDArray:
    """Cross product over the last axis (a lean ``numpy.cross`` for length-3 vectors).

    Parameters
    ----------
    a, b : numpy.ndarray, shape (..., 3)
        The factors, in the same components (any unit); leading axes broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``a x b``, in the product of their units.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def i1_in_b2(gamma: ArrayLike) -> NDArray:
    """The axis of the ``beta`` rotation, i1 (= i), in B2 components [-].

    Parameters
    ----------
    gamma : array_like
        Tilt about Y1 [rad].

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Unit vector [-].
    """
    g = np.asarray(gamma)
    return np.stack([np.cos(g), np.zeros_like(g), np.sin(g)], axis=-1)


def frame_rates(
    beta_dot: ArrayLike,
    gamma: ArrayLike,
    gamma_dot: ArrayLike,
    beta_ddot: ArrayLike,
    gamma_ddot: ArrayLike,
) -> tuple[NDArray, NDArray]:
    """Angular velocity of B2 and its rate, both in B2 components (Eq. 10).

    ``Omega_2 = T_gamma (beta' i1) + gamma' j2`` [rad/s]; the rate returned is the time derivative of
    those B2 components [rad/s^2] (the derivative of a vector's components in the frame that turns with
    ``Omega_2`` itself, so it equals the absolute angular acceleration).

    Parameters
    ----------
    beta_dot : array_like
        Rate of the tilt ``beta`` about X [rad/s].
    gamma : array_like
        Tilt ``gamma`` about Y1 [rad] (``beta`` itself does not enter).
    gamma_dot : array_like
        Rate of ``gamma`` [rad/s].
    beta_ddot, gamma_ddot : array_like
        Angular accelerations of the tilts [rad/s^2].

    Returns
    -------
    omega : numpy.ndarray, shape (..., 3)
        ``Omega_2`` in B2 components [rad/s].
    omega_dot : numpy.ndarray, shape (..., 3)
        Its rate [rad/s^2].
    """
    g = np.asarray(gamma)
    bd, gd = np.asarray(beta_dot), np.asarray(gamma_dot)
    c, s = np.cos(g), np.sin(g)
    omega = np.stack([bd * c, gd * np.ones_like(c), bd * s], axis=-1)  # Eq. (10)
    bdd, gdd = np.asarray(beta_ddot), np.asarray(gamma_ddot)
    omega_dot = np.stack([bdd * c - bd * gd * s, gdd * np.ones_like(c), bdd * s + bd * gd * c], axis=-1)
    return omega, omega_dot


@dataclass(frozen=True)
class PointMotion:
    """Position, velocity and acceleration of one point of (or moving on) the tank.

    All arrays are inertial components with shape ``(..., 3)``.
    """

    #: position [m]
    position: NDArray
    #: absolute velocity [m/s]
    velocity: NDArray
    #: absolute acceleration [m/s^2]
    acceleration: NDArray


def point_motion(
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    r_b2: ArrayLike,
    r_b2_dot: ArrayLike | None = None,
    r_b2_ddot: ArrayLike | None = None,
    *,
    frame: tuple[NDArray, NDArray, NDArray] | None = None,
) -> PointMotion:
    """Kinematics of a point given by its B2 components relative to A (Eqs. 3-5, 16-18).

    Parameters
    ----------
    q, qd, qdd : array_like, shape (..., n >= 4)
        Generalized coordinates ``x, y, beta, gamma, ...`` [m, rad] and their first and second time
        derivatives.
    r_b2 : array_like, shape (..., 3)
        Position of the point relative to A in B2 components [m] (``L k2`` for the centre of gravity).
    r_b2_dot, r_b2_ddot : array_like, shape (..., 3), optional
        Rates of those components for a point that moves relative to the tank (the absorber, Eq. 16)
        [m/s, m/s^2]. Zero for a point fixed to the tank.
    frame : tuple of numpy.ndarray, optional
        Precomputed ``(R, Omega_2, Omega_2')`` of :func:`rotation` and :func:`frame_rates` [-, rad/s,
        rad/s^2] for these ``q, qd, qdd``, to share them between points; None computes them here. They are
        not checked against ``q``.

    Returns
    -------
    PointMotion
        ``r = r_A + R r_b2``, ``v = v_A + R (r' + Omega x r)``,
        ``a = a_A + R (r'' + 2 Omega x r' + Omega' x r + Omega x (Omega x r))``.
    """
    q, qd, qdd = np.asarray(q), np.asarray(qd), np.asarray(qdd)
    r = np.asarray(r_b2, dtype=np.result_type(q, float))
    rd = np.zeros_like(r) if r_b2_dot is None else np.asarray(r_b2_dot)
    rdd = np.zeros_like(r) if r_b2_ddot is None else np.asarray(r_b2_ddot)
    zero = np.zeros_like(q[..., 0])
    r_a = np.stack([q[..., 0], q[..., 1], zero], axis=-1)  # Eq. (3)
    v_a = np.stack([qd[..., 0], qd[..., 1], zero], axis=-1)
    a_a = np.stack([qdd[..., 0], qdd[..., 1], zero], axis=-1)
    if frame is None:
        rot = rotation(q[..., 2], q[..., 3])
        omega, omega_dot = frame_rates(qd[..., 2], q[..., 3], qd[..., 3], qdd[..., 2], qdd[..., 3])
    else:
        rot, omega, omega_dot = frame
    w_x_r = cross(omega, r)
    position = r_a + mv(rot, r)  # Eqs. (4), (16)
    velocity = v_a + mv(rot, rd + w_x_r)  # Eq. (17)
    acceleration = a_a + mv(  # Eqs. (5), (18)
        rot, rdd + 2.0 * cross(omega, rd) + cross(omega_dot, r) + cross(omega, w_x_r)
    )
    return PointMotion(position=position, velocity=velocity, acceleration=acceleration)
