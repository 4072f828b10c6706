"""The transient EOM (Eqs. 8', 23', 27') and its integrator against solve_ivp."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case, with_unbalance
from bench.errors import ParameterError
from bench.model.eom import residual, unbalance_force_b2, unbalance_force_spin
from bench.model.profile import parse_profile
from bench.model.transient import (
    _jacobian_model,
    gravity_equilibrium,
    integrate_reference,
    linear_recursion,
    simulate_transient,
    step_matrices,
)


def test_constant_spin_reduces_to_eq8() -> None:
    p = with_unbalance(load_case("tuned"), 0.5)
    t = np.linspace(0, 0.3, 7)
    f8 = unbalance_force_b2(p, t)
    f8p = unbalance_force_spin(p, p.spin * t, np.full_like(t, p.spin), np.zeros_like(t))
    assert_allclose(f8p, f8, rtol=1e-12, atol=1e-12)
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.normal(scale=1e-3, size=(7, 6)) for _ in range(3))
    for formulation in ("paper", "consistent"):
        a = residual(p, q, qd, qdd, t, formulation=formulation)
        b = residual(p, q, qd, qdd, t, formulation=formulation, spin=(p.spin * t, p.spin + 0 * t, 0 * t))
        assert_allclose(b, a, rtol=1e-12, atol=1e-12)


def test_tangential_force_direction() -> None:
    """Speeding up, the mass lags: its reaction on the basket points backwards, -m_D e_D phi'' t_hat."""
    p = with_unbalance(load_case("tuned"), 0.5)
    f = unbalance_force_spin(p, 0.0, 0.0, 10.0)
    assert_allclose(f, [0.0, -p.m_D * p.e_D * 10.0, 0.0])


def test_gravity_equilibrium_is_rest() -> None:
    for name in ("mistuned", "tuned"):
        q = gravity_equilibrium(load_case(name))
        zero = np.zeros_like(q)
        r = residual(load_case(name), q, zero, zero, unbalance=False, spin=(0.0, 0.0, 0.0))
        assert_allclose(r, 0.0, atol=1e-9)


def test_linear_recursion_matches_loop() -> None:
    rng = np.random.default_rng(1)
    phi = 0.3 * rng.normal(size=(103, 4, 4))
    g = rng.normal(size=(103, 4))
    y, want = np.zeros(4), []
    for k in range(103):
        y = phi[k] @ y + g[k]
        want.append(y)
    assert_allclose(linear_recursion(phi, g), want, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("formulation", ["paper", "consistent"])
def test_runup_matches_tight_reference(formulation: str) -> None:
    """1.2 s of a fast run-up (10 Hz/s): the 4th-order trapezoid at 1 ms agrees with DOP853 at rtol 1e-10."""
    p = with_unbalance(load_case("tuned"), 0.5)
    prof = parse_profile("ramp:0Hz:6Hz:0.6s,hold:6s")
    tr = simulate_transient(p, prof, formulation=formulation, t_end=1.2, dt=1e-3)
    ref = integrate_reference(p, prof, tr.t, formulation=formulation, method="DOP853", rtol=1e-10, atol=1e-14)
    x = np.hstack([tr.q, tr.qd])
    scale = np.max(np.abs(ref), axis=0)
    off_break = np.abs(tr.t - 0.6) > 1e-9  # at the breakpoint node the trapezoid is O(dt), next node not
    assert np.max(np.abs(x - ref)[off_break] / scale) < 2e-4
    # the accelerations satisfy the EOM and interpolation reproduces the nodes
    mid = tr.evaluate(tr.t[10:20] + 0.5 * tr.dt)
    assert_allclose(mid.q, 0.5 * (tr.q[10:20] + tr.q[11:21]), rtol=0.05, atol=1e-9)
    node = tr.evaluate(tr.t[5:9])
    assert_allclose(node.qdd, tr.qdd[5:9], rtol=1e-9, atol=1e-12)


def test_bad_step() -> None:
    p = load_case("tuned")
    with pytest.raises(ParameterError, match="step"):
        simulate_transient(p, parse_profile("ramp:0Hz:1Hz:1s"), dt=0.1)


def test_step_matrices_interpolate_the_exact_inverses() -> None:
    """Chebyshev in the spin, within 1e-11 of the per-step inversion over 0-30 Hz."""
    p = with_unbalance(load_case("tuned"), 0.5)
    coef = np.stack(_jacobian_model(p, "paper", np.zeros(12), 2 * np.pi * 30))
    rate = 2 * np.pi * np.linspace(0.0, 30.0, 301)
    h = 2e-3
    left, phi = step_matrices(coef, h, rate)
    jac = coef[0] + rate[:, None, None] * coef[1] + (rate**2)[:, None, None] * coef[2]
    eye = np.eye(12)
    want_left = np.linalg.inv(eye - 0.5 * h * jac)
    assert_allclose(left, want_left, atol=1e-11)
    assert_allclose(phi, want_left @ (eye + 0.5 * h * jac), atol=1e-11)
    const_left, _ = step_matrices(coef, h, np.full(5, rate[100]))  # a hold: one spin
    assert_allclose(const_left, np.broadcast_to(want_left[100], (5, 12, 12)), atol=1e-13)


def test_quasi_newton_converges_in_a_few_iterations() -> None:
    """The accelerations follow each state correction: at most 4 iterations a window (5-7 without)."""
    p = with_unbalance(load_case("tuned"), 0.5)
    tr = simulate_transient(p, parse_profile("ramp:0Hz:13Hz:10s"), t_end=9.0)
    assert tr.info["newton_iterations"] <= 4


def test_a_transient_of_too_many_steps_is_refused_up_front() -> None:
    """20,000 s at 2 ms (a 40 Hz record of a long hold) ran out of memory after a while; now one line."""
    from bench.model.transient import simulate_transient

    params = with_unbalance(load_case("mistuned"), 0.25)
    with pytest.raises(ParameterError, match="at most 1e\\+06"):
        simulate_transient(params, parse_profile("ramp:0Hz:13Hz:60s,hold:20000s"))
