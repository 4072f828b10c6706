"""Linear matrices: structure, analytic limits, the rigid-absorber limit, stability."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case
from bench.errors import StabilityError
from bench.model.eom import G
from bench.model.linear import check_stability, complex_response, linear_system, output_rows


def test_consistent_matrices_are_lagrangian(case):
    s = linear_system(case, formulation="consistent")
    assert_allclose(s.M, s.M.T, atol=1e-14)
    assert_allclose(s.K, s.K.T, atol=1e-12)
    assert_allclose(s.G1, -s.G1.T, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(s.M) > 0)


def test_locked_cases_do_not_depend_on_the_formulation():
    p = load_case("mistuned")
    a, b = (linear_system(p, formulation=f) for f in ("paper", "consistent"))
    for name in ("M", "C", "G1", "K"):
        assert_allclose(getattr(a, name), getattr(b, name), atol=0)


def test_decoupled_translation_matches_the_single_dof_formula():
    # L = 0 decouples translation from tilt: x / (m_D e_D) = w^2 / (k - m w^2 + j w d)
    p = load_case("mistuned").with_overrides(L=0.0)
    f = np.array([0.5, 1.33, 13.0])
    w = 2 * np.pi * f
    q = complex_response(p, f)
    assert_allclose(q[:, 0], w**2 / (p.k - p.m * w**2 + 1j * w * p.d), rtol=1e-12)


def test_stiff_absorber_tends_to_the_locked_machine():
    # consistent 6-DOF with rigid rods = one 4-DOF body with the ring lumped in (independent route)
    tuned = load_case("tuned").with_overrides(k_a=1e11, L_C=0.46)
    m = tuned.m + tuned.m_a
    lumped = load_case("mistuned").with_overrides(
        m=m,
        L=(tuned.m * tuned.L + tuned.m_a * tuned.L_C) / m,
        I_T=tuned.I_T + tuned.m_a * tuned.L_C**2,
    )
    f = np.array([1.0, 5.0, 13.0, 20.0])
    six = complex_response(tuned, f, formulation="consistent")
    four = complex_response(lumped, f)
    for point in ("A", "B"):
        assert_allclose(six @ output_rows(tuned)[point], four @ output_rows(lumped)[point], rtol=1e-6)


def test_table1_combines_table2_with_the_ring_at_the_basket_top():
    # Table 1's m and L are Table 2's body plus the 5 kg ring at ~L_B (section 7, Fig. 7)
    t1, t2 = load_case("mistuned"), load_case("tuned")
    ring_height = (t1.m * t1.L - t2.m * t2.L) / t2.m_a
    assert t1.m == pytest.approx(t2.m + t2.m_a)
    assert ring_height == pytest.approx(t2.L_B, abs=0.005)


def test_gravity_softens_the_tilt_stiffness():
    p = load_case("mistuned")
    s = linear_system(p)
    assert s.K[2, 2] == pytest.approx(p.k_t - p.m * G * p.L)


def test_built_in_cases_are_stable(case, formulation):
    assert check_stability(case, formulation=formulation) < 0


def test_a_top_heavy_machine_is_reported_unstable():
    p = load_case("tuned").with_overrides(L=0.5)  # CG 0.5 m above A: m g L > k_t
    with pytest.raises(StabilityError, match=r"case 'tuned' is unstable at 13 Hz spin"):
        check_stability(p)
