"""Sensors on the tilting tank: gravity projection, rigid-body specific force, layout."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case
from bench.daq.sensors import Sensor, displacement, paper_layout, sensed, specific_force
from bench.errors import ParameterError
from bench.model.eom import G
from bench.model.steady import SteadyMotion


def _static(beta, gamma):
    q = np.array([[0.0, 0.0, beta, gamma]])
    z = np.zeros_like(q)
    return SteadyMotion(t=np.zeros(1), q=q, qd=z, qdd=z)


@pytest.mark.parametrize("tilt", [0.01, 0.05, -0.1])
def test_static_tilt_projects_gravity_on_the_tilted_axis(tilt):
    p = load_case("mistuned")
    sx, sy = paper_layout(p)[:2]
    # gamma tilts the x axis: the x sensor reads g sin(gamma) (towards -x when the top goes to +x)
    assert sensed(_static(0.0, tilt), sx)[0] == pytest.approx(-G * np.sin(tilt), rel=1e-12)
    assert sensed(_static(0.0, tilt), sy)[0] == pytest.approx(0.0, abs=1e-12)
    assert sensed(_static(tilt, 0.0), sy)[0] == pytest.approx(G * np.sin(tilt), rel=1e-12)


def test_upright_sensor_reads_one_g_upwards():
    s = Sensor("up", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), transverse_axis=(1.0, 0.0, 0.0))
    assert sensed(_static(0.0, 0.0), s)[0] == pytest.approx(G)


def test_translation_only_is_sensed_fully():
    p = load_case("mistuned")
    q = np.zeros((1, 4))
    qdd = np.array([[3.0, -2.0, 0.0, 0.0]])
    m = SteadyMotion(t=np.zeros(1), q=q, qd=q, qdd=qdd)
    f = specific_force(m, paper_layout(p)[2])
    assert_allclose(f[0], [3.0, -2.0, G], rtol=1e-12)


def test_transverse_sensitivity_mixes_the_other_axis():
    p = load_case("mistuned")
    sx = paper_layout(p, transverse=0.03)[0]
    q = np.zeros((1, 4))
    m = SteadyMotion(t=np.zeros(1), q=q, qd=q, qdd=np.array([[1.0, 2.0, 0.0, 0.0]]))
    assert sensed(m, sx)[0] == pytest.approx(1.0 + 0.03 * 2.0)


def test_layout_and_displacement():
    p = load_case("tuned")
    names = [s.name for s in paper_layout(p)]
    assert names == ["bottom-x", "bottom-y", "top-x", "top-y"]
    top_x = paper_layout(p, radius=0.3)[2]
    assert top_x.position == (0.3, 0.0, p.L_B)
    # a small gamma moves the top sensor by L_B gamma along x (first order)
    d = displacement(_static(0.0, 1e-4), top_x)
    assert d[0, 0] == pytest.approx(p.L_B * 1e-4, rel=1e-3)


def test_bad_sensors_are_rejected():
    with pytest.raises(ParameterError, match="axis must be a unit vector"):
        Sensor("s", (0, 0, 0), (1.0, 1.0, 0.0))
    with pytest.raises(ParameterError, match="transverse must be in"):
        Sensor("s", (0, 0, 0), (1.0, 0.0, 0.0), transverse=1.5, transverse_axis=(0.0, 1.0, 0.0))
