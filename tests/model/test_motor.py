"""A motor with a torque-speed curve (Eq. M1): its own curve, and the power balance with the structure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.cases import load_case, with_unbalance
from bench.errors import ParameterError
from bench.model.kinematics import mv, rotation
from bench.model.motor import Motor, _point, simulate_motor, steady_drag, unbalance_power
from bench.units import G_N


def test_a_free_rotor_follows_the_motor_curve() -> None:
    """Without unbalance ``I w' = T_s (1 - w / w_0)``, so ``w = w_0 (1 - exp(-T_s t / (I w_0)))``."""
    p = with_unbalance(load_case("tuned"), 1e-6)  # 1 mg: the least a case takes
    motor = Motor(stall_torque=4.0, no_load_hz=13.0)
    t = np.linspace(0.0, 1.0, 11)
    run = simulate_motor(p, motor, t, rtol=1e-10)
    w0 = 2 * math.pi * 13.0
    inertia = p.I_P + p.m_D * p.e_D**2
    want = w0 * (1 - np.exp(-4.0 * t / (inertia * w0)))
    np.testing.assert_allclose(run.rate, want, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(run.accel, 4.0 * (1 - run.rate / w0) / inertia, rtol=1e-6)
    assert np.max(np.abs(run.q[:, :4])) < 1e-6  # the structure stays (nearly) at rest


def test_the_rotor_gives_the_structure_what_the_unbalance_force_takes() -> None:
    """Power balance: ``int tau_D phi' = int f_D . v + [m_D v_rel . v] - int m_D v_rel . g`` (docs/model.md).

    The rotor side (the torque of Eq. M1 times the spin) and the structure side (the power of the
    unbalance force of Eq. 8' at its point) agree within 1e-4 of the work (3.7e-6 measured) over a start
    through 0-0.9 Hz at 500 g; without the gravity and exchange terms they differ by 45 %.
    """
    p = with_unbalance(load_case("tuned"), 0.5)
    t = np.linspace(0.0, 0.8, 1601)
    run = simulate_motor(p, Motor(stall_torque=5.0, no_load_hz=13.0), t, rtol=1e-9)
    rotor = run.unbalance_torque * run.rate
    structure = unbalance_power(p, run.q, run.qd, run.angle, run.rate, run.accel)
    velocity, _, _ = _point(p, run.q, run.qd, run.qdd)
    t_hat = np.stack([-np.sin(run.angle), np.cos(run.angle), 0 * run.angle], axis=1)
    v_rel = mv(rotation(run.q[:, 2], run.q[:, 3]), p.e_D * run.rate[:, None] * t_hat)
    cross = p.m_D * np.sum(v_rel * velocity, axis=1)
    gravity = p.m_D * G_N * v_rel[:, 2]  # -m_D v_rel . (0, 0, -g)

    def work(power: np.ndarray) -> float:
        return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))

    scale = work(np.abs(structure))
    balance = work(rotor) - (work(structure) + cross[-1] - cross[0] + work(gravity))
    assert abs(balance) < 1e-4 * scale
    assert abs(work(rotor) - work(structure)) > 0.2 * scale  # the extra terms matter: the test can fail


def test_steady_drag_peaks_at_the_suspension_resonance_and_scales_with_the_unbalance_squared() -> None:
    """What the unbalance takes from the rotor in a steady state: largest at the 1.4 Hz suspension
    resonance, and (linear machine) four times larger for twice the unbalance."""
    p = with_unbalance(load_case("tuned"), 0.1)
    drag = {f: steady_drag(p, f) for f in (0.8, 1.4, 3.0)}
    assert drag[1.4] > 3 * max(drag[0.8], drag[3.0]) > 0
    assert steady_drag(with_unbalance(p, 0.2), 3.0) == pytest.approx(4 * drag[3.0], rel=0.01)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"stall_torque": 0.0, "no_load_hz": 13.0}, "stall torque"),
        ({"stall_torque": 1.0, "no_load_hz": float("nan")}, "no-load speed"),
        ({"stall_torque": 1.0, "no_load_hz": 13.0, "friction": -1.0}, "friction"),
    ],
)
def test_bad_motor(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        Motor(**kwargs)
