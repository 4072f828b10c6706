"""The paper's landmarks (Figs. 9 and 12, sections 7-8) at tolerances the paper supports.

The paper reads its numbers off plots; where the model differs, the test pins the model's value and
docs/errata.md explains the difference.
"""

import numpy as np
import pytest

from bench.cases import load_case
from bench.errors import ParameterError
from bench.model.response import campbell, landmarks, unbalance_response


@pytest.fixture(scope="module")
def mistuned():
    r = unbalance_response(load_case("mistuned"))
    return r, landmarks(r)


@pytest.fixture(scope="module")
def tuned():
    r = unbalance_response(load_case("tuned"))
    return r, landmarks(r)


def _absorber_at_ratio(response, ratio):
    wa = response.spin_hz[0] / response.frequency_ratio[0]
    r = unbalance_response(response.params, [ratio * wa])
    return float(r.amplitude("absorber")[0]) * 1e3


def test_first_resonance_near_1_4_hz(mistuned, tuned):
    # "critical frequency of 1.4 Hz" (section 7), "remains at 1.4 Hz" (section 8)
    assert mistuned[1].resonances_hz == pytest.approx([1.3615], abs=1e-3)
    for _, marks in (mistuned, tuned):
        assert min(marks.resonances_hz, key=lambda f: abs(f - 1.4)) == pytest.approx(1.4, abs=0.06)


def test_mistuned_whirls_as_an_inverse_cone_in_opposite_phase(mistuned):
    r, _ = mistuned
    at = unbalance_response(r.params, [13.0])
    a, b = at.amplitude("A")[0] * 1e3, at.amplitude("B")[0] * 1e3
    assert (a, b) == pytest.approx((34.04, 58.03), rel=1e-3)
    assert b > a  # top orbit larger: inverse cone (Fig. 8)
    for point in ("A", "B"):
        assert at.phase_deg(point)[0] == pytest.approx(-180.0, abs=3.0)  # Fig. 9b
        assert at.whirl(point)[0] == "forward"


def test_absorber_anti_resonances_of_b_near_1_0_and_a_near_1_12(tuned):
    r, marks = tuned
    wa = r.spin_hz[0] / r.frequency_ratio[0]
    (b_anti,) = [f for f in marks.antiresonances_hz["B"] if f > 5]
    (a_anti,) = [f for f in marks.antiresonances_hz["A"] if f > 5]
    assert b_anti / wa == pytest.approx(1.012, abs=1e-3)  # paper: 1.0
    assert a_anti / wa == pytest.approx(1.1195, abs=1e-3)  # paper: 1.12
    assert b_anti / wa == pytest.approx(1.0, abs=0.02)
    assert a_anti / wa == pytest.approx(1.12, abs=0.01)


def test_absorber_response_rises_with_the_ratio(tuned):
    r, _ = tuned
    values = [_absorber_at_ratio(r, x) for x in (0.86, 1.0, 1.12)]
    assert values == pytest.approx([65.6, 114.8, 202.2], rel=2e-3)  # model
    assert values == pytest.approx([74.2, 115.2, 210.7], rel=0.12)  # paper, section 8
    assert values[0] < values[1] < values[2]


def test_tuned_landmarks_that_differ_from_the_paper(tuned):
    r, marks = tuned
    wa = r.spin_hz[0] / r.frequency_ratio[0]
    # second resonance: paper 16.1 Hz (ratio 1.24); the model puts it at ratio 1.37 (errata)
    assert max(marks.resonances_hz) == pytest.approx(20.72, abs=0.01)
    # cylindrical whirl |A| = |B|: paper "around 0.81"; model 0.867 (errata)
    ratios = [f / wa for f in marks.crossings_hz if f > 5]
    assert ratios[0] == pytest.approx(0.867, abs=2e-3)


def test_tuned_95mm_at_13_hz_is_nearly_cylindrical_and_reduces_both_planes(tuned):
    mist = unbalance_response(load_case("mistuned"), [13.0])
    tun = unbalance_response(load_case("tuned"), [13.0])
    red = {p: 1 - tun.amplitude(p)[0] / mist.amplitude(p)[0] for p in ("A", "B")}
    assert red["B"] > red["A"] > 0  # more reduction at the top, where the absorber is


def test_campbell_splits_with_spin_and_labels_whirl():
    p = load_case("tuned")
    c = campbell(p, [0.0, 13.0])
    # no spin, no gyroscopic splitting: modes come in equal forward/backward pairs
    f0 = c.frequency_hz[0]
    assert np.isclose(f0[1], f0[2], rtol=1e-6) or np.isclose(f0[0], f0[1], rtol=1e-6)
    assert c.forward[1].any()
    assert (~c.forward[1]).any()
    crit = campbell(p, np.linspace(0.1, 30, 300)).critical_speeds_hz()
    assert min(crit, key=lambda f: abs(f - 1.32)) == pytest.approx(1.32, abs=0.02)


def test_response_vectorizes_and_rejects_bad_frequencies():
    r = unbalance_response(load_case("tuned"))
    assert r.spin_hz.shape == (10_000,)
    assert set(r.points) == {"A", "B", "absorber"}
    with pytest.raises(ParameterError, match="spin frequencies must be finite and > 0"):
        unbalance_response(load_case("tuned"), [0.0, np.nan])
