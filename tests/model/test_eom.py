"""Nonlinear equations of motion: linearization, energy, structure of B(q) q'' = p."""

import numpy as np
import pytest
import scipy.integrate
from numpy.testing import assert_allclose

from bench.cases import load_case
from bench.errors import ParameterError
from bench.model import eom
from bench.model.linear import linear_system


def _numerical_state_jacobian(params, formulation, h=1e-6):
    n = params.n_dof
    jac = np.zeros((2 * n, 2 * n))
    for i in range(2 * n):
        e = np.zeros(2 * n)
        e[i] = h
        f = [eom.state_derivative(params, 0.0, s, formulation=formulation, unbalance=False) for s in (e, -e)]
        jac[:, i] = (f[0] - f[1]) / (2 * h)
    return jac


def test_jacobian_at_equilibrium_equals_linear_matrices(case, formulation):
    # independent routes: numerical Jacobian of the vector Newton-Euler code vs hand-derived M, C, G, K
    a_lin = linear_system(case, formulation=formulation).state_matrix(case.spin)
    a_num = _numerical_state_jacobian(case, formulation)
    assert_allclose(a_num, a_lin, rtol=1e-8, atol=1e-8 * np.abs(a_lin).max())


def test_equilibrium_is_at_rest(case, formulation):
    n = case.n_dof
    res = eom.residual(
        case, np.zeros(n), np.zeros(n), np.zeros(n), 0.3, formulation=formulation, unbalance=False
    )
    assert_allclose(res, 0.0, atol=1e-12)


def test_mass_matrix_and_rhs_reproduce_the_residual(case, formulation):
    rng = np.random.default_rng(3)
    n = case.n_dof
    q = rng.normal(scale=[5e-3, 5e-3, 0.05, 0.05, 5e-3, 5e-3][:n], size=(4, n))
    qd, qdd = rng.normal(size=(2, 4, n))
    t = rng.uniform(0, 1, 4)
    b, p = eom.mass_matrix_and_rhs(case, q, qd, t, formulation=formulation)
    res = eom.residual(case, q, qd, qdd, t, formulation=formulation)
    assert_allclose(np.einsum("...ij,...j->...i", b, qdd) - p, res, rtol=1e-10, atol=1e-9)


def test_mass_matrix_of_the_locked_machine_is_symmetric_positive_definite():
    p = load_case("mistuned")
    q = np.array([1e-3, -2e-3, 0.03, -0.02])
    b, _ = eom.mass_matrix_and_rhs(p, q, np.zeros(4), formulation="consistent")
    # consistent 4-DOF rows are Lagrange's equations, so B is the kinetic-energy Hessian
    assert_allclose(b, b.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(b) > 0)


def test_unbalance_force_rotates_with_the_spin():
    p = load_case("mistuned")
    t = np.array([0.0, 0.25 / p.spin_hz])
    f = eom.unbalance_force_b2(p, t)
    amp = p.m_D * p.e_D * (2 * np.pi * p.spin_hz) ** 2  # Eq. (8)
    assert_allclose(f, [[amp, 0, 0], [0, amp, 0]], atol=1e-9 * amp)


def _free_motion(params, formulation, t_end, rtol):
    y0 = np.array([4e-3, -3e-3, 0.02, -0.015, 3e-3, 2e-3, 0.01, 0.02, -0.05, 0.04, 0.1, -0.05])
    sol = scipy.integrate.solve_ivp(
        lambda t, y: eom.state_derivative(params, t, y, formulation=formulation, unbalance=False),
        (0.0, t_end),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=1e-14,
        t_eval=np.linspace(0.0, t_end, 26),
    )
    assert sol.success, sol.message
    return eom.energy(params, sol.y[:6].T, sol.y[6:].T)


def test_consistent_formulation_conserves_energy():
    # damping and unbalance off, 5 s at tight tolerance: the Jacobi energy T2 + V is constant to 1e-8
    # of the energy in motion (measured from the equilibrium, not from the arbitrary gravity datum at A)
    p = load_case("tuned").with_overrides(d=0.0, d_t=0.0, d_a=0.0)
    energy = _free_motion(p, "consistent", 5.0, rtol=1e-10)
    at_rest = float(eom.energy(p, np.zeros(6), np.zeros(6)))
    assert np.ptp(energy) / abs(energy[0] - at_rest) < 1e-8


def test_paper_formulation_does_not_conserve_energy():
    # the published coupling (-f_a at B, no axial rod force) is not energy consistent: pinned, see errata
    p = load_case("tuned").with_overrides(d=0.0, d_t=0.0, d_a=0.0)
    energy = _free_motion(p, "paper", 1.0, rtol=1e-9)
    at_rest = float(eom.energy(p, np.zeros(6), np.zeros(6)))
    assert np.ptp(energy) / abs(energy[0] - at_rest) > 1e-3


def test_damping_dissipates_energy():
    p = load_case("tuned")
    energy = _free_motion(p, "consistent", 1.0, rtol=1e-8)
    assert np.all(np.diff(energy) < 0)


def test_unknown_formulation_is_rejected():
    p = load_case("tuned")
    with pytest.raises(ParameterError, match="formulation must be one of paper, consistent"):
        eom.residual(p, np.zeros(6), np.zeros(6), np.zeros(6), formulation="exact")
