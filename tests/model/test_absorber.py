"""Eqs. (25)-(26) against the paper's numbers; rod stress against an independent beam route."""

import math

import pytest

from bench.cases import load_case, with_unbalance
from bench.errors import ParameterError
from bench.model import absorber
from bench.model.response import unbalance_response


def test_eq26_reproduces_the_paper_rod_stiffnesses():
    k95 = absorber.rod_stiffness(210e9, 2.5e-3, 0.095)
    assert k95 == pytest.approx(5635.8, abs=0.1)
    assert 8 * k95 == pytest.approx(45086.8, abs=0.5)
    assert absorber.absorber_frequency_hz(8 * k95, 5.0) == pytest.approx(15.1, abs=0.05)
    assert absorber.rod_length(210e9, 2.5e-3, 4169.9) == pytest.approx(0.105, abs=1e-4)


def test_eq25_reproduces_the_tuning_stiffness():
    assert absorber.tuning_stiffness(5.0, 13.0) == pytest.approx(33359.3, abs=0.1)


def test_bending_stress_matches_shear_and_moment_route():
    # guided beam: shear V = k delta, end moment M = V l / 2, sigma = M (d/2) / I
    E, d, length, delta = 210e9, 2.5e-3, 0.1, 3e-3
    moment = absorber.rod_stiffness(E, d, length) * delta * length / 2
    sigma = moment * (d / 2) / absorber.rod_second_moment(d)
    assert absorber.rod_bending_stress(E, d, length, delta) == pytest.approx(sigma, rel=1e-12)


def _stress(name, m_D):
    p = with_unbalance(load_case(name), m_D)
    r = unbalance_response(p, [p.spin_hz])
    return absorber.rod_stress(p, float(r.amplitude("absorber")[0]) * p.m_D * p.e_D)


def test_the_105mm_rods_yield_at_500g_and_the_95mm_rods_hold():
    short, long_ = _stress("tuned", 0.5), _stress("tuned-105mm", 0.5)
    assert long_.yields  # the collapse of Fig. 10
    assert not short.yields
    assert long_.stress == pytest.approx(1.886e9, rel=5e-3)
    assert short.stress == pytest.approx(1.318e9, rel=5e-3)
    assert short.safety_factor == pytest.approx(absorber.DEFAULT_YIELD / short.stress)


def test_stress_scales_with_the_unbalance():
    assert _stress("tuned", 0.5).stress == pytest.approx(2 * _stress("tuned", 0.25).stress, rel=1e-9)


def test_bad_yield_and_deflection_are_rejected():
    p = load_case("tuned")
    with pytest.raises(ParameterError, match="yield strength must be > 0 Pa"):
        absorber.rod_stress(p, 1e-3, yield_strength=-1.0)
    with pytest.raises(ParameterError, match="rod deflection must be >= 0 m"):
        absorber.rod_stress(p, math.nan)
