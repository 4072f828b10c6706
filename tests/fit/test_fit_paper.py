"""The paper's open question: the study's fits against an independent scan, its verdicts, its document."""

import numpy as np
import pytest

from bench.cases import load_case
from bench.fit.paper import PAPER_RANGE_HZ, answer_paper_question, predicted_reductions
from tools.paper_fit import BEGIN, DOC, END


@pytest.fixture(scope="module")
def answer():
    return answer_paper_question()


def _scan(measured, se, omegas):
    """chi2 of omega_a alone on a fine grid, from the model's reductions directly (no bench.fit)."""
    tuned, mistuned = load_case("tuned"), load_case("mistuned")
    chi2 = []
    for f in omegas:
        pred = predicted_reductions(
            tuned.with_overrides(k_a=tuned.m_a * (2 * np.pi * f) ** 2), mistuned, 13.0
        )
        chi2.append(sum(((m[p] - pred[p]) / se) ** 2 for m in measured for p in ("bottom", "top")))
    return np.array(chi2)


def test_the_model_reductions_are_the_papers_model_values(answer):
    # the paper: 60.3 % top / 33.6 % bottom from its model (bench reproduce's linear reductions)
    assert 100 * answer.model["top"] == pytest.approx(60.28, abs=0.05)
    assert 100 * answer.model["bottom"] == pytest.approx(33.58, abs=0.05)
    assert answer.measured["250 g"] == {"bottom": 0.22, "top": 0.69}


@pytest.mark.parametrize(("data", "labels"), [("250 g", ["250 g"]), ("250 g + 500 g", ["250 g", "500 g"])])
def test_omega_a_fit_agrees_with_a_brute_force_scan(answer, data, labels):
    row = next(r for r in answer.rows if r.model == "omega_a" and r.data == data)
    omegas = np.linspace(13.0, 18.0, 2001)
    chi2 = _scan([answer.measured[k] for k in labels], answer.se_pct / 100, omegas)
    assert row.omega_a_hz == pytest.approx(omegas[np.argmin(chi2)], abs=0.005)
    assert row.chi2 == pytest.approx(chi2.min(), rel=1e-3)
    lo, hi = row.omega_a_ci95
    inside = omegas[chi2 <= chi2.min() + 3.84]
    assert lo == pytest.approx(inside.min(), abs=0.01)
    assert hi == pytest.approx(inside.max(), abs=0.01)


def test_no_absorber_frequency_in_the_papers_range_reconciles_both_planes(answer):
    measured = answer.measured["250 g"]
    omegas = np.linspace(*PAPER_RANGE_HZ, 200)
    chi2 = _scan([measured], answer.se_pct / 100, omegas)
    assert chi2.min() > 3.84 * 4  # far outside any 95 % region, at any frequency the paper allows
    row = next(r for r in answer.paper_range if r.data == "250 g")
    assert row.chi2 <= chi2.min() + 1e-6  # d_a free as well: no better
    assert row.chi2 > 3.84 * 4


def test_one_linear_parameter_set_cannot_explain_both_unbalances(answer):
    # the floor: the measured reductions differ between unbalances, the linear model's do not
    assert answer.chi2_floor == pytest.approx((0.09**2 + 0.12**2) / (2 * 0.03**2))
    for row in answer.rows:
        if row.data == "250 g + 500 g":
            assert row.chi2 >= answer.chi2_floor - 1e-6
    shift = next(r for r in answer.rows if r.model == "omega_a, L_D")
    assert shift.chi2 == pytest.approx(answer.chi2_floor, rel=1e-3)  # reaches the average exactly


def test_the_document_holds_the_current_study(answer):
    doc = DOC.read_text(encoding="utf-8")
    assert BEGIN in doc, "docs/fit.md lost its generated section"
    assert doc.split(BEGIN, 1)[1].split(END, 1)[0] == "\n" + answer.markdown() + "\n", (
        "docs/fit.md is out of date: python -m tools.paper_fit"
    )
