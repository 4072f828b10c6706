"""Frames and point kinematics against independent routes (orthogonality, finite differences)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.model.kinematics import cross, frame_rates, i1_in_b2, point_motion, rotation, t_beta, t_gamma


def test_rotation_is_proper_orthogonal():
    rng = np.random.default_rng(1)
    b, g = rng.uniform(-0.5, 0.5, (2, 7))
    r = rotation(b, g)
    assert_allclose(r @ np.swapaxes(r, -1, -2), np.broadcast_to(np.eye(3), r.shape), atol=1e-15)
    assert_allclose(np.linalg.det(r), 1.0, rtol=1e-14)


def test_tank_axis_tilts_as_the_paper_defines():
    # beta about X moves the top towards -y; gamma about Y1 moves it towards +x
    b, g = 0.1, 0.2
    k2 = rotation(b, g)[:, 2]
    assert_allclose(k2, [np.sin(g), -np.sin(b) * np.cos(g), np.cos(b) * np.cos(g)], rtol=1e-15)
    assert_allclose(t_gamma(g) @ t_beta(b) @ k2, [0, 0, 1], atol=1e-15)


def test_i1_is_inertial_x_in_b2():
    b, g = 0.3, -0.4
    assert_allclose(rotation(b, g).T @ [1.0, 0.0, 0.0], i1_in_b2(g), atol=1e-15)


def test_cross_matches_numpy():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(2, 5, 3))
    assert_allclose(cross(a, b), np.cross(a, b), rtol=1e-14)


def test_omega_is_the_rotation_rate():
    # Omega_2 (Eq. 10) against the skew part of R^T dR/dt by finite differences
    t, h = 0.3, 1e-6

    def angles(tt):
        return 0.2 * np.sin(3 * tt), 0.1 * np.cos(2 * tt)

    r0 = rotation(*angles(t))
    rdot = (rotation(*angles(t + h)) - rotation(*angles(t - h))) / (2 * h)
    w = r0.T @ rdot
    omega_fd = np.array([w[2, 1], w[0, 2], w[1, 0]])
    bd, gd = 0.6 * np.cos(3 * t), -0.2 * np.sin(2 * t)
    omega, _ = frame_rates(bd, angles(t)[1], gd, 0.0, 0.0)
    assert_allclose(omega, omega_fd, rtol=1e-8)


@pytest.mark.parametrize("moving", [False, True])
def test_point_acceleration_equals_second_difference_of_position(moving):
    def traj(t):
        q = np.array([1e-3 * np.sin(5 * t), 2e-3 * np.cos(4 * t), 0.05 * np.sin(3 * t), 0.04 * np.cos(6 * t)])
        r = (
            np.array([0.01 * np.sin(7 * t), 0.02 * np.cos(7 * t), 0.56])
            if moving
            else np.array([0.1, 0, 0.46])
        )
        return q, r

    t, h = 0.7, 1e-4
    q0, r0 = traj(t)
    qp, rp = traj(t + h)
    qm, rm = traj(t - h)
    qd, rd = (qp - qm) / (2 * h), (rp - rm) / (2 * h)
    qdd, rdd = (qp - 2 * q0 + qm) / h**2, (rp - 2 * r0 + rm) / h**2
    pm = point_motion(q0, qd, qdd, r0, rd, rdd)
    pos = [point_motion(q, q * 0, q * 0, r).position for q, r in (traj(t - h), traj(t), traj(t + h))]
    assert_allclose(pm.position, pos[1], rtol=1e-14)
    assert_allclose(pm.velocity, (pos[2] - pos[0]) / (2 * h), rtol=1e-6, atol=1e-10)
    assert_allclose(pm.acceleration, (pos[2] - 2 * pos[1] + pos[0]) / h**2, rtol=1e-5, atol=1e-7)
