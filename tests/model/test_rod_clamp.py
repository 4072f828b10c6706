"""Eq. (26'), the rod with a compliant clamp, against an independent finite-element beam.

The closed form (``bench.cases.rod_stiffness`` with ``k_clamp``, ``bench.model.absorber.rod_end_moments``
and ``rod_bending_stress``; derivation in docs/model.md, "Rod clamp compliance") is checked against an
Euler-Bernoulli beam of Hermite elements assembled here with numpy: rotational spring ``k_r`` at the basket
node (deflection fixed), guided ring node (rotation fixed), unit lateral load at the ring.
"""

import itertools
import math

import numpy as np
import pytest

from bench.cases import clamp_ratio, rod_length, rod_second_moment, rod_stiffness
from bench.model.absorber import rod_bending_stress, rod_end_moments

E, D, L95 = 210e9, 2.5e-3, 0.095
EI = E * rod_second_moment(D)
#: k_r / (E I / l) spanning a nearly pinned joint to a nearly perfect clamp
RATIOS = np.geomspace(1e-2, 1e3, 11)


def _element(ei: float, h: float) -> np.ndarray:
    """Stiffness of one Euler-Bernoulli (Hermite cubic) element, dofs (w1, theta1, w2, theta2)."""
    return (ei / h**3) * np.array(
        [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h**2, -6.0 * h, 2.0 * h**2],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h**2, -6.0 * h, 4.0 * h**2],
        ]
    )


def fe_rod(length: float, k_r: float, *, n_elements: int = 40, load: float = 1.0) -> dict[str, float]:
    """FE rod: spring k_r [N m/rad] at the basket node 0 (w = 0), ring node guided (theta = 0), load [N].

    Returns the tip stiffness [N/m], the tip deflection [m], the end moments [N m] (basket: the spring's,
    ring: the guide's reaction) and the largest bending moment at any element end [N m].
    """
    n_dof = 2 * (n_elements + 1)
    h = length / n_elements
    k = np.zeros((n_dof, n_dof))
    ke = _element(EI, h)
    for e in range(n_elements):
        k[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += ke
    k_full = k.copy()
    k[1, 1] += k_r  # the clamp: a rotational spring to ground at the basket node
    free = [i for i in range(n_dof) if i not in (0, n_dof - 1)]  # w(basket) = 0, theta(ring) = 0
    f = np.zeros(n_dof)
    f[n_dof - 2] = load
    u = np.zeros(n_dof)
    u[free] = np.linalg.solve(k[np.ix_(free, free)], f[free])
    reaction = k_full @ u - f  # the beam's reactions (the spring's moment is k_r theta at dof 1)
    moments = []
    for e in range(n_elements):
        fe = ke @ u[2 * e : 2 * e + 4]
        moments += [abs(fe[1]), abs(fe[3])]
    tip = u[n_dof - 2]
    return {
        "stiffness": load / tip,
        "deflection": tip,
        "basket_moment": abs(k_r * u[1]),
        "ring_moment": abs(reaction[n_dof - 1]),
        "max_moment": max(moments),
    }


@pytest.mark.parametrize("ratio", RATIOS)
def test_stiffness_matches_the_finite_element_beam(ratio):
    k_r = ratio * EI / L95
    fe = fe_rod(L95, k_r)
    assert rod_stiffness(E, D, L95, k_r) == pytest.approx(fe["stiffness"], rel=1e-6)
    # the series form of docs/model.md: bending in series with the joint seen through the rod
    series = 1.0 / (L95**3 / (12.0 * EI) + L95**2 / (4.0 * (k_r + EI / L95)))
    assert rod_stiffness(E, D, L95, k_r) == pytest.approx(series, rel=1e-12)


@pytest.mark.parametrize("ratio", RATIOS)
def test_end_moments_and_stress_match_the_finite_element_beam(ratio):
    k_r = ratio * EI / L95
    fe = fe_rod(L95, k_r)
    basket, ring = rod_end_moments(E, D, L95, fe["deflection"], k_r)
    assert basket == pytest.approx(fe["basket_moment"], rel=1e-6)
    assert ring == pytest.approx(fe["ring_moment"], rel=1e-6)
    assert basket + ring == pytest.approx(1.0 * L95, rel=1e-9)  # moment balance: load x length
    assert ring >= basket  # the peak moment moves to the guided ring end
    peak_stress = fe["max_moment"] * (D / 2.0) / rod_second_moment(D)
    assert rod_bending_stress(E, D, L95, fe["deflection"], k_r) == pytest.approx(peak_stress, rel=1e-6)


def test_a_finer_mesh_changes_nothing():
    """Hermite cubics are exact for a beam loaded at its nodes: the FE route is not a discretization."""
    k_r = 5.0 * EI / L95
    coarse, fine = fe_rod(L95, k_r, n_elements=2), fe_rod(L95, k_r, n_elements=50)
    assert coarse["stiffness"] == pytest.approx(fine["stiffness"], rel=1e-9)  # rounding only


def test_perfect_clamp_is_eq_26_exactly():
    perfect = 12.0 * E * (math.pi * D**4 / 64.0) / L95**3  # Eq. (26)
    assert rod_stiffness(E, D, L95) == perfect
    assert rod_stiffness(E, D, L95, None) == perfect
    assert rod_stiffness(E, D, L95, math.inf) == perfect
    assert clamp_ratio(E, D, L95, math.inf) == 0.0
    assert rod_stiffness(E, D, L95) == pytest.approx(5635.8, abs=0.06)  # Sect. 8, per rod
    assert 8 * rod_stiffness(E, D, L95) == pytest.approx(45086.8, abs=0.05)  # Table 2, eight rods
    assert rod_stiffness(E, D, L95, 1e12) == pytest.approx(perfect, rel=1e-10)  # k_r -> inf
    assert fe_rod(L95, 1e12)["stiffness"] == pytest.approx(perfect, rel=1e-9)
    assert rod_bending_stress(E, D, L95, 1e-3) == 3.0 * E * D * 1e-3 / L95**2
    basket, ring = rod_end_moments(E, D, L95, 1e-3)
    assert basket == ring == 6.0 * EI * 1e-3 / L95**2


def test_pinned_limit_is_the_guided_pinned_beam():
    pinned = 3.0 * EI / L95**3
    assert rod_stiffness(E, D, L95, 1e-12) == pytest.approx(pinned, rel=1e-9)
    assert fe_rod(L95, 1e-9)["stiffness"] == pytest.approx(pinned, rel=1e-6)
    basket, ring = rod_end_moments(E, D, L95, 1e-3, 1e-12)
    assert basket == pytest.approx(0.0, abs=1e-9)
    assert ring == pytest.approx(3.0 * EI * 1e-3 / L95**2, rel=1e-9)  # the cantilever's P l


def test_stiffness_falls_monotonically_between_the_limits():
    k = [rod_stiffness(E, D, L95, r * EI / L95) for r in np.geomspace(1e-4, 1e6, 41)]
    assert all(a < b for a, b in itertools.pairwise(k))
    assert 3.0 * EI / L95**3 < k[0] < k[-1] < 12.0 * EI / L95**3


@pytest.mark.parametrize("ratio", [*RATIOS, 1e-6, 1e8])
def test_rod_length_inverts_the_compliant_stiffness(ratio):
    k_r = ratio * EI / L95
    k = rod_stiffness(E, D, L95, k_r)
    assert rod_length(E, D, k, k_r) == pytest.approx(L95, rel=1e-12)


def test_rod_length_of_a_perfect_clamp_is_unchanged():
    assert rod_length(E, D, 4169.9) == (12.0 * EI / 4169.9) ** (1.0 / 3.0)  # Eq. (26) inverted
    assert rod_length(E, D, 4169.9, math.inf) == rod_length(E, D, 4169.9)
    assert rod_length(E, D, 4169.9, 30.0) < rod_length(E, D, 4169.9)  # a compliant clamp needs shorter rods


def test_case_rod_stress_design_and_tuning_use_the_clamp():
    from bench.cases import load_case
    from bench.design import evaluate, rod_set_frequency_hz, tuning_rod_length
    from bench.model.absorber import rod_stress

    p = load_case("tuned").with_overrides(k_clamp=30.0)
    assert rod_stress(p, 1e-3).stress == rod_bending_stress(E, D, L95, 1e-3, 30.0)
    assert rod_stress(p, 1e-3).stress < rod_stress(load_case("tuned"), 1e-3).stress  # same deflection
    e = evaluate([p])
    assert e.rod_stress[0] == pytest.approx(rod_stress(p, float(e.radius_absorber[0])).stress, rel=1e-12)
    length = tuning_rod_length(5.0, 13.0, n_rods=8, diameter=D, E=E, k_clamp=30.0)
    assert rod_set_frequency_hz(5.0, n_rods=8, diameter=D, length=length, E=E, k_clamp=30.0) == pytest.approx(
        13.0, rel=1e-12
    )
    assert length < tuning_rod_length(5.0, 13.0, n_rods=8, diameter=D, E=E)  # 105 mm with a perfect clamp
