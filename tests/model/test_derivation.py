"""The numerical equations of motion against an independent sympy derivation (``tools/derive_eom.py``).

(i) Lagrange's equations of the consistent model vs ``formulation="consistent"``: row for row with the
absorber locked; with the absorber free, eom.py's body rows are the basket's own Newton-Euler laws loaded
by the rod force, which equal Lagrange's rows plus a combination of the absorber rows
(:func:`consistent_row_map`), and the accelerations ``B^-1 p`` coincide.
(ii) The paper's vector statements in sympy vs ``formulation="paper"``, row for row.
"""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

sp = pytest.importorskip("sympy")

from bench.cases import load_case  # noqa: E402
from bench.model import eom  # noqa: E402

# tools/ is not installed: pytest puts the checkout on sys.path (pythonpath in pyproject.toml)
from tools import derive_eom as derive  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

CASES = ("mistuned", "tuned")
N_STATES = 20
RTOL = 1e-9


def _lambdify(exprs, n_dof):
    """``f(params, q, qd, qdd, t) -> array`` of the sympy rows, with F_D of Eq. (8) substituted."""
    p = derive.PARAMS
    amp = p["m_D"] * p["e_D"] * p["spin"] ** 2
    unbalance = {
        derive.F_DX: amp * sp.cos(p["spin"] * derive.T_SYM),
        derive.F_DY: amp * sp.sin(p["spin"] * derive.T_SYM),
    }
    names = tuple(p)
    args = (derive.Q[:n_dof], derive.QD[:n_dof], derive.QDD[:n_dof], derive.T_SYM, [p[k] for k in names])
    fn = sp.lambdify(args, [sp.sympify(e).subs(unbalance) for e in exprs], "numpy")

    def call(params, q, qd, qdd, t):
        values = [eom.G if k == "g" else getattr(params, k) for k in names]
        values = [0.0 if v is None else v for v in values]
        return np.array(fn(q, qd, qdd, t, values), dtype=float)

    return call


@pytest.fixture(scope="module")
def sym():
    """Lambdified sympy residuals, built once per module and kind."""
    cache = {}

    def get(kind, n_dof):
        if (kind, n_dof) not in cache:
            if kind == "row_map":
                cache[kind, n_dof] = _lambdify(list(derive.consistent_row_map()), 6)
            else:
                build = {"lagrange": derive.lagrange_consistent, "paper": derive.newton_euler_paper}[kind]
                cache[kind, n_dof] = _lambdify(build(n_dof), n_dof)
        return cache[kind, n_dof]

    return get


def _states(n_dof, seed):
    rng = np.random.default_rng(seed)
    for _ in range(N_STATES):
        q = np.concatenate(
            [rng.uniform(-0.02, 0.02, 2), rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.01, 0.01, 2)]
        )
        yield q[:n_dof], rng.normal(size=n_dof), rng.normal(size=n_dof), rng.uniform(0.0, 1.0)


def _close(actual, desired):
    assert_allclose(actual, desired, rtol=RTOL, atol=RTOL * np.abs(desired).max())


@pytest.mark.parametrize("name", CASES)
def test_paper_newton_euler_matches_eom_paper_row_for_row(sym, name):
    params = load_case(name)
    n = params.n_dof
    residual = sym("paper", n)
    for q, qd, qdd, t in _states(n, 1):
        _close(eom.residual(params, q, qd, qdd, t, formulation="paper"), residual(params, q, qd, qdd, t))


def test_lagrange_matches_eom_consistent_row_for_row_with_locked_absorber(sym):
    params = load_case("mistuned")
    residual = sym("lagrange", 4)
    for q, qd, qdd, t in _states(4, 2):
        _close(eom.residual(params, q, qd, qdd, t, formulation="consistent"), residual(params, q, qd, qdd, t))


def test_lagrange_and_eom_consistent_rows_differ_by_the_absorber_row_map(sym):
    params = load_case("tuned")
    residual, row_map = sym("lagrange", 6), sym("row_map", 6)
    for q, qd, qdd, t in _states(6, 3):
        lag = residual(params, q, qd, qdd, t)
        num = eom.residual(params, q, qd, qdd, t, formulation="consistent")
        _close(num[4:], lag[4:])  # absorber rows: identical
        _close(num, row_map(params, q, qd, qdd, t).reshape(6, 6) @ lag)  # body rows: E @ Lagrange
        assert np.abs(num[:4] - lag[:4]).max() > 1e-3 * np.abs(lag).max()  # ... and not row for row


def test_lagrange_accelerations_match_eom_consistent(sym):
    params = load_case("tuned")
    residual = sym("lagrange", 6)
    basis = np.vstack([np.zeros(6), np.eye(6)])
    for q, qd, _, t in _states(6, 4):
        res = np.array([residual(params, q, qd, e, t) for e in basis])
        qdd_sym = np.linalg.solve((res[1:] - res[0]).T, -res[0])
        state = eom.state_derivative(params, t, np.concatenate([q, qd]), formulation="consistent")
        _close(state[6:], qdd_sym)


def test_errata_statements_hold():
    # every statement of the report's summary is verified symbolically by the tool
    failed = [statement for statement, ok in derive._checks() if not ok]
    assert not failed


def test_generated_report_is_up_to_date(capsys):
    derive.main()
    report = ROOT / "docs" / "errata-derivation.md"
    assert report.read_text(encoding="utf-8") == capsys.readouterr().out, (
        "regenerate: python tools/derive_eom.py > docs/errata-derivation.md"
    )
