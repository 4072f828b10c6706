"""Periodic steady state: nonlinear against linear, harmonic balance against shooting."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case, with_unbalance
from bench.errors import ParameterError, SimulationError
from bench.model.eom import state_derivative
from bench.model.linear import complex_response
from bench.model.steady import periodic_steady_state


@pytest.mark.parametrize("m_D", [0.25, 0.5])
def test_nonlinear_steady_state_equals_linear_prediction(case, formulation, m_D):
    p = with_unbalance(case, m_D)
    ss = periodic_steady_state(p, formulation=formulation)
    lin = complex_response(p, p.spin_hz, formulation=formulation)[0] * p.m_D * p.e_D
    one_x = ss.harmonics(1)[1]
    assert np.max(np.abs(one_x - lin) / np.abs(lin)) < 1e-3
    # and the nonlinearity is there, just small: higher harmonics below 0.1 % of 1X
    assert np.max(np.abs(ss.harmonics(3)[2:]) / np.abs(one_x)) < 1e-3


@pytest.mark.parametrize("name", ["mistuned", "tuned-105mm"])
def test_harmonic_balance_agrees_with_shooting(name):
    p = with_unbalance(load_case(name), 0.5)
    hb = periodic_steady_state(p, formulation="consistent")
    sh = periodic_steady_state(p, formulation="consistent", method="shooting")
    t = np.linspace(0, hb.period, 17)
    scale = np.abs(hb.harmonics(1)[1])
    assert_allclose(hb.evaluate(t).q / scale, sh.evaluate(t).q / scale, atol=1e-8)


def test_steady_motion_satisfies_the_equations_at_any_instant():
    p = with_unbalance(load_case("tuned"), 0.5)
    ss = periodic_steady_state(p)
    t = np.random.default_rng(4).uniform(0, 3.0, 50)  # the record's instants need not be collocation points
    m = ss.evaluate(t)
    acc = state_derivative(p, t, np.concatenate([m.q, m.qd], axis=1))[:, p.n_dof :]
    assert_allclose(m.qdd, acc, rtol=0, atol=1e-9 * np.abs(acc).max())


def test_steady_motion_repeats_every_period():
    ss = periodic_steady_state(load_case("mistuned"))
    a, b = ss.evaluate([0.013]), ss.evaluate([0.013 + 7 * ss.period])
    assert_allclose(a.q, b.q, rtol=1e-12, atol=1e-15)
    assert_allclose(ss.state0[:4], ss.evaluate(0.0).q[0])


def test_non_convergence_is_a_simulation_error():
    with pytest.raises(SimulationError, match="did not converge in 1 iterations"):
        periodic_steady_state(load_case("mistuned"), max_iterations=1)


def test_bad_settings_are_rejected():
    p = load_case("mistuned")
    with pytest.raises(ParameterError, match="method must be one of"):
        periodic_steady_state(p, method="euler")
    with pytest.raises(ParameterError, match="n_points must be an even number"):
        periodic_steady_state(p, n_points=7)


def test_metadata_is_recorded():
    d = periodic_steady_state(load_case("tuned")).to_dict()
    assert d["method"] == "harmonic-balance"
    assert d["residual"] < 1e-11
    assert "converged" in d["message"]
