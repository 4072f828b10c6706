"""Independent symbolic derivation of the washer's equations of motion (Campos & Nicoletti 2014, Sects. 4-6).

Three sets of residuals (``LHS - RHS``, one per coordinate ``x, y, beta, gamma[, x_a, y_a]``):

* :func:`lagrange_consistent` -- Lagrange's equations of rigid body + point mass + rod springs
  (the ``"consistent"`` model of :mod:`bench.model.eom`);
* :func:`newton_euler_paper` -- the paper's vector statements, Eqs. (1), (2) with the transport term,
  (12) as printed, (15), (22), (23), projected as in Eqs. (9), (13), (21);
* :func:`printed_equations` -- the printed scalar Eqs. (9), (13), (21), transcribed line by line.

Every acceleration is obtained here by differentiating positions twice with the chain rule
(:func:`ddt`), never from the kinematic formulas of :mod:`bench.model.kinematics`, so the comparison in
``tests/model/test_derivation.py`` is independent of the numerical code.

``python tools/derive_eom.py > docs/errata-derivation.md`` regenerates the term-by-term report.
sympy is a development dependency only (the ``test`` extra).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

# --- symbols -------------------------------------------------------------------------------------------

DOF_NAMES = ("x", "y", "beta", "gamma", "x_a", "y_a")
Q = sp.symbols("x y beta gamma x_a y_a", real=True)
QD = tuple(sp.Symbol(f"{n}'", real=True) for n in DOF_NAMES)
QDD = tuple(sp.Symbol(f"{n}''", real=True) for n in DOF_NAMES)
T_SYM = sp.Symbol("t", real=True)

#: model parameters by their ``bench.cases.Params`` names (``spin`` is the constant rate phi' [rad/s])
PARAMS = {
    name: sp.Symbol(label, real=True)
    for name, label in {
        "m": "m",
        "I_T": "I_T",
        "I_P": "I_P",
        "L": "L",
        "L_B": "L_B",
        "L_C": "L_C",
        "L_D": "L_D",
        "k": "k",
        "k_t": "k_t",
        "d": "d",
        "d_t": "d_t",
        "m_a": "m_a",
        "k_a": "k_a",
        "d_a": "d_a",
        "m_D": "m_D",
        "e_D": "e_D",
        "spin": "phi'",
        "g": "g",
    }.items()
}
#: unbalance force components in B2 (Eq. 8), kept symbolic as in the printed equations
F_DX, F_DY = sp.symbols("F_Dx F_Dy", real=True)

x, y, beta, gamma, x_a, y_a = Q
xd, yd, bd, gd, x_ad, y_ad = QD
xdd, ydd, bdd, gdd, x_add, y_add = QDD
m, I_T, I_P, L, L_B, L_C, L_D = (PARAMS[n] for n in ("m", "I_T", "I_P", "L", "L_B", "L_C", "L_D"))
k, k_t, d, d_t, m_a, k_a, d_a = (PARAMS[n] for n in ("k", "k_t", "d", "d_t", "m_a", "k_a", "d_a"))
phi, g = PARAMS["spin"], PARAMS["g"]
sb, cb, sg, cg = sp.sin(beta), sp.cos(beta), sp.sin(gamma), sp.cos(gamma)
K2 = sp.Matrix([0, 0, 1])


def _check(n_dof: int) -> int:
    if n_dof not in (4, 6):
        raise ValueError(f"n_dof must be 4 or 6, got {n_dof!r}")
    return n_dof


def ddt(expr: sp.Expr | sp.Matrix, n_dof: int = 6) -> sp.Expr | sp.Matrix:
    """Total time derivative by the chain rule over ``q`` and ``q'`` (``phi'``, F_D held as given)."""
    out = 0 * expr
    for i in range(n_dof):
        out = out + expr.diff(Q[i]) * QD[i] + expr.diff(QD[i]) * QDD[i]
    return out


def rotation() -> sp.Matrix:
    """``R = T_beta^T T_gamma^T`` (B2 components -> inertial)."""
    t_beta = sp.Matrix([[1, 0, 0], [0, cb, sb], [0, -sb, cb]])
    t_gamma = sp.Matrix([[cg, 0, -sg], [0, 1, 0], [sg, 0, cg]])
    return t_beta.T * t_gamma.T


def omega2() -> sp.Matrix:
    """``Omega_2`` in B2 components (Eq. 10): ``beta' T_gamma i1 + gamma' j2``."""
    return sp.Matrix([bd * cg, gd, bd * sg])


def _kinematics(n_dof: int) -> dict[str, sp.Matrix]:
    rot = rotation()
    r_a = sp.Matrix([x, y, 0])
    kin = {
        "R": rot,
        "r_A": r_a,
        "v_A": sp.Matrix([xd, yd, 0]),
        "a_A": sp.Matrix([xdd, ydd, 0]),
        "Omega": omega2(),
        "omega": omega2() + phi * K2,
        "I": sp.diag(I_T, I_T, I_P),
        "r_CG": r_a + rot * (L * K2),
    }
    if n_dof == 6:
        kin["r_CGa/A"] = sp.Matrix([x_a, y_a, L_C])
        kin["r_CGa"] = r_a + rot * kin["r_CGa/A"]
        kin["f_a"] = sp.Matrix([-k_a * x_a - d_a * x_ad, -k_a * y_a - d_a * y_ad, 0])  # Eq. (20), B2
    return kin


# --- (a) Lagrange, consistent model ----------------------------------------------------------------------


def lagrange_consistent(n_dof: int) -> list[sp.Expr]:
    """Residuals ``d/dt dL/dq' - dL/dq + dR/dq' - Q`` of the consistent model, rows in ``q`` order."""
    n = _check(n_dof)
    kin = _kinematics(n)
    rot, v_a, om, omega, inertia = kin["R"], kin["v_A"], kin["Omega"], kin["omega"], kin["I"]
    kinetic = (
        m / 2 * v_a.dot(v_a) + m * v_a.dot(rot * om.cross(L * K2)) + (omega.T * inertia * omega)[0, 0] / 2
    )
    potential = k / 2 * (x**2 + y**2) + k_t / 2 * (beta**2 + gamma**2) + m * g * kin["r_CG"][2]
    rayleigh = d / 2 * (xd**2 + yd**2) + d_t / 2 * (bd**2 + gd**2)
    if n == 6:
        v_cga = ddt(kin["r_CGa"], n)
        kinetic += m_a / 2 * v_cga.dot(v_cga)
        potential += m_a * g * kin["r_CGa"][2] + k_a / 2 * (x_a**2 + y_a**2)
        rayleigh += d_a / 2 * (x_ad**2 + y_ad**2)
    lagrangian = kinetic - potential
    f_d = rot * sp.Matrix([F_DX, F_DY, 0])
    v_d = v_a + rot * om.cross(L_D * K2)
    rows = []
    for i in range(n):
        q_gen = f_d.dot(v_d.diff(QD[i]))
        rows.append(ddt(lagrangian.diff(QD[i]), n) - lagrangian.diff(Q[i]) + rayleigh.diff(QD[i]) - q_gen)
    return rows


def consistent_row_map() -> sp.Matrix:
    """``E(q)`` (6 x 6) with ``eom consistent rows = E @ lagrange_consistent(6)``.

    eom.py's consistent body rows are the Newton-Euler laws of the basket alone, loaded by the full rod
    force; the absorber rows are Eq. (15) on i2 and j2. Kane's full-system rows for x, y, beta, gamma
    add the absorber's inertia and weight projected on its partial velocities, so
    ``body_i(eom) = lagrange_i - sum_a (dv_CGa/dq'_i . R e_a) absorber_a(eom)`` and the absorber rows
    coincide. ``E`` is unit upper triangular, so both give the same ``q''``.
    """
    kin = _kinematics(6)
    v_cga = ddt(kin["r_CGa"], 6)
    rot = kin["R"]
    e = sp.eye(6)
    for i in range(4):
        for a in range(2):
            e[i, 4 + a] = -v_cga.diff(QD[i]).dot(rot[:, a])
    return e


# --- (b) Newton-Euler, the paper's vector statements -----------------------------------------------------


def newton_euler_paper(n_dof: int, *, transport: bool = True) -> list[sp.Expr]:
    """Residuals of Eqs. (1)/(22), (2)/(23) and (15) as stated in the paper, rows in ``q`` order.

    ``transport=True`` writes the moment law about the moving point A with the transport term,
    ``I_A Omega_2' + Omega_2 x I_A omega + m r_CG/A x (R^T a_A)``; ``transport=False`` takes printed
    Eq. (2) literally, ``d/dt h_A + Omega_2 x h_A`` with ``h_A = I_A omega + m r_CG/A x (R^T v_A)``
    (which lacks ``m v_A x v_CG``). Suspension moment: Eq. (12) as printed. Moment rows are the x2 and
    y2 components (as Eq. 13); absorber rows the x2 and y2 components of Eq. (15).
    """
    n = _check(n_dof)
    kin = _kinematics(n)
    rot, om, omega, inertia = kin["R"], kin["Omega"], kin["omega"], kin["I"]
    r_cg = L * K2
    a_cg = ddt(ddt(kin["r_CG"], n), n)
    w = sp.Matrix([0, 0, -m * g])  # Eq. (6)
    f_s = -k * kin["r_A"] - d * kin["v_A"]  # Eq. (7)
    f_d_b2 = sp.Matrix([F_DX, F_DY, 0])
    f_a = kin["f_a"] if n == 6 else sp.zeros(3, 1)
    trans = m * a_cg - (w + f_s + rot * f_d_b2 - rot * f_a)  # Eq. (1) / (22)
    m_s_i = sp.Matrix([-(k_t * beta + d_t * bd), -(k_t * gamma + d_t * gd) * cb, 0])  # Eq. (12) printed
    if transport:
        lhs = inertia * ddt(om, n) + om.cross(inertia * omega) + m * r_cg.cross(rot.T * kin["a_A"])
    else:
        h_a = inertia * omega + m * r_cg.cross(rot.T * kin["v_A"])
        lhs = ddt(h_a, n) + om.cross(h_a)
    rhs = r_cg.cross(rot.T * w) + rot.T * m_s_i + (L_D * K2).cross(f_d_b2) + (L_B * K2).cross(-f_a)
    moment = lhs - rhs  # Eq. (2) / (23)
    rows = [trans[0], trans[1], moment[0], moment[1]]
    if n == 6:
        a_cga = rot.T * ddt(ddt(kin["r_CGa"], n), n)
        w_a = rot.T * sp.Matrix([0, 0, -m_a * g])  # Eq. (19), read as T_gamma T_beta _I w_a
        absorber = m_a * a_cga - w_a - f_a  # Eq. (15)
        rows += [absorber[0], absorber[1]]
    return rows


# --- (c) the printed scalar equations --------------------------------------------------------------------


@dataclass(frozen=True)
class PrintedLine:
    """One display line of a printed equation: its terms as printed, on one side of ``=``."""

    eq: str  # "9", "13", "21" or "22"/"23" (the Sect. 6 additions)
    row: int  # 0..5, the coordinate of the row
    line: int  # display line within the equation (1-based), or 0 for the Sect. 6 additions
    side: str  # "lhs" or "rhs"
    text: str  # the source text of the line (paper text file)
    expr: sp.Expr

    @property
    def residual(self) -> sp.Expr:
        return self.expr if self.side == "lhs" else -self.expr


#: lines of the paper text file holding Eqs. (9), (13), (21)
SOURCE_LINES = {"9": 169, "13": 188, "21": 239}


def printed_lines(n_dof: int) -> list[PrintedLine]:
    """Eqs. (9), (13) and (21) as printed, one entry per display line (split at ``=``).

    Reading decisions (see the report): Eq. (13) line 1 prints ``I_T beta' cos(gamma)``, taken as
    ``I_T beta'' cos(gamma)`` (the printed form is dimensionally wrong, N m s instead of N m); the
    ``y`` in Eq. (21) lines 2 and 6 is transcribed as printed (the coordinate y, not y_a). For 6 DOF the
    body rows get the Sect. 6 additions: ``-_I f_a`` in Eq. (9) and ``L_B k2 x (-f_a)`` in Eq. (13)
    (the paper only says "adding the terms related to the restoring forces"), built from Eq. (20).
    """
    n = _check(n_dof)
    pl = PrintedLine
    lines = [
        # Eq. (9)
        pl("9", 0, 1, "lhs", r"m\ddot{x} + mL\ddot{\gamma}\cos\gamma", m * xdd + m * L * gdd * cg),
        pl(
            "9", 0, 1, "rhs", r"mL\dot{\gamma}^{2}\sin\gamma - kx + F_{Dx}\cos\gamma",
            m * L * gd**2 * sg - k * x + F_DX * cg,
        ),
        pl(
            "9", 1, 2, "lhs",
            r"m\ddot{y} - mL\ddot{\beta}\cos\beta\cos\gamma + mL\ddot{\gamma}\sin\beta\sin\gamma",
            m * ydd - m * L * bdd * cb * cg + m * L * gdd * sb * sg,
        ),
        pl(
            "9", 1, 3, "rhs",
            r"-mL\dot{\beta}^{2}\sin\beta\cos\gamma - 2mL\dot{\beta}\dot{\gamma}\cos\beta\sin\gamma",
            -m * L * bd**2 * sb * cg - 2 * m * L * bd * gd * cb * sg,
        ),
        pl(
            "9", 1, 4, "rhs",
            r"-mL\dot{\gamma}^{2}\sin\beta\cos\gamma - ky + F_{Dy}\cos\beta "
            r"+ F_{Dx}\sin\beta\sin\gamma",
            -m * L * gd**2 * sb * cg - k * y + F_DY * cb + F_DX * sb * sg,
        ),
        # Eq. (13); line 1 prints \dot{\beta}, read as \ddot{\beta}
        pl(
            "13", 2, 1, "lhs", r"I_T \dot{\beta} \cos \gamma - mL \ddot{y} \cos \beta",
            I_T * bdd * cg - m * L * ydd * cb,
        ),
        pl(
            "13", 2, 1, "rhs", r"(2I_T - I_P) \dot{\beta} \dot{\gamma} \sin \gamma",
            (2 * I_T - I_P) * bd * gd * sg,
        ),
        pl(
            "13", 2, 2, "rhs",
            r"- mL \dot{y} \dot{\beta} \sin \beta \cos^2 \gamma - I_P \dot{\phi} \dot{\gamma} "
            r"+ mL \dot{x} \dot{\beta} \sin \gamma \cos \gamma",
            -m * L * yd * bd * sb * cg**2 - I_P * phi * gd + m * L * xd * bd * sg * cg,
        ),
        pl(
            "13", 2, 3, "rhs",
            r"+ mgL \sin \beta - k_t \beta \cos \gamma - k_t \gamma \sin \beta \cos \beta \sin \gamma",
            m * g * L * sb - k_t * beta * cg - k_t * gamma * sb * cb * sg,
        ),
        pl(
            "13", 2, 4, "rhs",
            r"- d_t \dot{\beta} \cos \gamma - d_t \dot{\gamma} \sin \beta \cos \beta \sin \gamma "
            r"- L_D F_{Dy}",
            -d_t * bd * cg - d_t * gd * sb * cb * sg - L_D * F_DY,
        ),
        pl(
            "13", 3, 5, "lhs",
            r"I_T \ddot{\gamma} + mL \ddot{x} \cos \gamma + mL \ddot{y} \sin \beta \sin \gamma",
            I_T * gdd + m * L * xdd * cg + m * L * ydd * sb * sg,
        ),
        pl("13", 3, 5, "rhs", r"mL \dot{x} \dot{\gamma} \sin \gamma", m * L * xd * gd * sg),
        pl(
            "13", 3, 6, "rhs",
            r"- mL \dot{y} \dot{\gamma} \sin \beta \cos \gamma "
            r"+ (I_P - I_T) \dot{\beta}^2 \sin \gamma \cos \gamma",
            -m * L * yd * gd * sb * cg + (I_P - I_T) * bd**2 * sg * cg,
        ),
        pl(
            "13", 3, 7, "rhs",
            r"+ I_P \dot{\phi} \dot{\beta} \cos \gamma + mgL \cos \beta \sin \gamma "
            r"+ k_t \gamma \cos^2 \beta",
            I_P * phi * bd * cg + m * g * L * cb * sg + k_t * gamma * cb**2,
        ),
        pl(
            "13", 3, 8, "rhs", r"- d_t \dot{\gamma} \cos^2 \beta + L_D F_{Dx}",
            -d_t * gd * cb**2 + L_D * F_DX,
        ),
    ]  # fmt: skip
    if n == 6:
        f_ax, f_ay = -k_a * x_a - d_a * x_ad, -k_a * y_a - d_a * y_ad  # Eq. (20), B2
        f_a_i = rotation() * sp.Matrix([f_ax, f_ay, 0])
        moment = (L_B * K2).cross(-sp.Matrix([f_ax, f_ay, 0]))
        lines += [
            pl("22", 0, 0, "rhs", r"-{}_I f_a (x component), added per Sect. 6", -f_a_i[0]),
            pl("22", 1, 0, "rhs", r"-{}_I f_a (y component), added per Sect. 6", -f_a_i[1]),
            pl("23", 2, 0, "rhs", r"r_B/A x (-f_a) (x2 component), added per Sect. 6", moment[0]),
            pl("23", 3, 0, "rhs", r"r_B/A x (-f_a) (y2 component), added per Sect. 6", moment[1]),
        ]
        ma = m_a
        lines += [
            pl(
                "21", 4, 1, "lhs",
                r"m_a \ddot{x} \cos \gamma + m_a \ddot{y} \sin \beta \sin \gamma + m_a \ddot{x}_a "
                r"+ m_a L_B \ddot{\gamma}",
                ma * xdd * cg + ma * ydd * sb * sg + ma * x_add + ma * L_B * gdd,
            ),
            pl("21", 4, 2, "lhs", r"- m_a y_a \ddot{\beta} \sin \gamma", -ma * y_a * bdd * sg),
            pl(
                "21", 4, 2, "rhs",
                r"m_a y \dot{\gamma} \left(\dot{\gamma} - \dot{\beta} \right) \sin \beta \sin \gamma",
                ma * y * gd * (gd - bd) * sb * sg,
            ),
            pl(
                "21", 4, 3, "rhs",
                r"+ m_a x_a \left(\dot{\gamma}^2 + \dot{\beta}^2 \sin^2 \gamma \right) "
                r"- m_a L_C \dot{\beta}^2 \sin \gamma \cos \gamma - k_a x_a",
                ma * x_a * (gd**2 + bd**2 * sg**2) - ma * L_C * bd**2 * sg * cg - k_a * x_a,
            ),
            pl(
                "21", 4, 4, "rhs",
                r"+ 2m_a \dot{y}_a \dot{\beta} \sin \gamma - d_a \dot{x}_a + m_a g \cos \beta \sin \gamma",
                2 * ma * y_ad * bd * sg - d_a * x_ad + ma * g * cb * sg,
            ),
            pl(
                "21", 5, 5, "lhs",
                r"m_a \ddot{y} \cos \beta + m_a x_a \ddot{\beta} \sin \gamma "
                r"- m_a L_B \ddot{\beta} \cos \gamma + m_a \ddot{y}_a",
                ma * ydd * cb + ma * x_a * bdd * sg - ma * L_B * bdd * cg + ma * y_add,
            ),
            pl(
                "21", 5, 6, "rhs",
                r"- 2m_a x_a \dot{\beta} \dot{\gamma} \cos \gamma + m_a y \dot{\beta} "
                r"\left(\dot{\beta} - \dot{\gamma} \right) \sin \beta \sin \gamma \cos \gamma",
                -2 * ma * x_a * bd * gd * cg + ma * y * bd * (bd - gd) * sb * sg * cg,
            ),
            pl(
                "21", 5, 7, "rhs",
                r"- 2m_a \dot{\beta} (\dot{x}_a + L_C \dot{\gamma}) \sin \gamma + m_a y_a \dot{\beta}^2 "
                r"- k_a y_a",
                -2 * ma * bd * (x_ad + L_C * gd) * sg + ma * y_a * bd**2 - k_a * y_a,
            ),
            pl("21", 5, 8, "rhs", r"- d_a \dot{y}_a - m_a g \sin \beta", -d_a * y_ad - ma * g * sb),
        ]  # fmt: skip
    return lines


def printed_equations(n_dof: int) -> list[sp.Expr]:
    """Printed Eqs. (9), (13) [and (21)] as residuals ``LHS - RHS``, rows in ``q`` order."""
    n = _check(n_dof)
    rows: list[sp.Expr] = [sp.Integer(0)] * n
    for entry in printed_lines(n):
        rows[entry.row] += entry.residual
    return rows


# --- term-by-term comparison -----------------------------------------------------------------------------

_S_B, _C_B, _S_G, _C_G = sp.symbols("S_b C_b S_g C_g")
_TRIG = {sb: _S_B, cb: _C_B, sg: _S_G, cg: _C_G}
_UNTRIG = {v: key for key, v in _TRIG.items()}
_IDEAL = [_S_B**2 + _C_B**2 - 1, _S_G**2 + _C_G**2 - 1]  # a Groebner basis (coprime leading terms)


def _terms(expr: sp.Expr) -> dict[sp.Expr, sp.Expr]:
    """``{non-trig monomial: trig coefficient}`` of an expanded polynomial expression."""
    e = sp.expand(sp.expand(expr).subs(_TRIG))
    gens = sorted(e.free_symbols - set(_UNTRIG), key=str)
    if not gens:
        return {sp.Integer(1): e} if e != 0 else {}
    out = {}
    for monom, coeff in sp.Poly(e, *gens).terms():
        out[sp.Mul(*(s**p for s, p in zip(gens, monom, strict=True)))] = coeff
    return out


def _canonical(trig_poly: sp.Expr) -> sp.Expr:
    """Normal form modulo ``sin^2 + cos^2 = 1`` (zero iff the trig polynomial vanishes identically)."""
    if trig_poly == 0:
        return sp.Integer(0)
    return sp.expand(sp.reduced(trig_poly, _IDEAL, _S_B, _C_B, _S_G, _C_G)[1])


def _readable(trig_poly: sp.Expr) -> str:
    if trig_poly == 0:
        return "0"
    candidates = (sp.factor(trig_poly), sp.factor(_canonical(trig_poly)))  # e.g. sin^2 + cos^2 -> 1
    return sp.sstr(min(candidates, key=sp.count_ops).subs(_UNTRIG))


@dataclass(frozen=True)
class TermDifference:
    """One non-trig monomial whose trig coefficient differs between print and derivation."""

    monomial: sp.Expr
    printed: sp.Expr  # coefficient in the printed residual (trig symbols)
    derived: sp.Expr
    where: tuple[str, ...]


def compare(printed: sp.Expr, derived: sp.Expr, lines: Sequence[PrintedLine] = ()) -> list[TermDifference]:
    """Monomials whose coefficients differ (modulo trig identities), with the printed lines they are on."""
    tp, td = _terms(printed), _terms(derived)
    line_terms = [(entry, _terms(entry.expr)) for entry in lines]
    out = []
    for mono in sorted(set(tp) | set(td), key=sp.default_sort_key):
        cp, cd = tp.get(mono, sp.Integer(0)), td.get(mono, sp.Integer(0))
        if _canonical(cp - cd) != 0:
            where = tuple(
                f"Eq. ({e.eq}) line {e.line} {e.side.upper()}" if e.line else f"Eq. ({e.eq}) Sect. 6 addition"
                for e, terms in line_terms
                if mono in terms
            )
            out.append(TermDifference(mono, cp, cd, where))
    return out


def equivalent(a: sp.Expr, b: sp.Expr) -> bool:
    """Whether two polynomial trig expressions are identical modulo ``sin^2 + cos^2 = 1``."""
    return not compare(a, b)


# --- report ----------------------------------------------------------------------------------------------

ROW_TITLES = (
    "x (Eq. 9, first row)",
    "y (Eq. 9, second row)",
    "beta (Eq. 13, first row, x2 component)",
    "gamma (Eq. 13, second row, y2 component)",
    "x_a (Eq. 21, first row, x2 component)",
    "y_a (Eq. 21, second row, y2 component)",
)


def _table(diffs: Sequence[TermDifference]) -> list[str]:
    if not diffs:
        return ["No differences: the two agree term by term (modulo sin^2 + cos^2 = 1).", ""]
    out = [
        "| monomial | coefficient in print | coefficient in derivation | print - derivation | in print on |",
        "|---|---|---|---|---|",
    ]
    for t in diffs:
        where = "; ".join(t.where) if t.where else "(absent)"
        out.append(
            f"| `{sp.sstr(t.monomial)}` | `{_readable(t.printed)}` | `{_readable(t.derived)}` "
            f"| `{_readable(t.printed - t.derived)}` | {where} |"
        )
    return [*out, ""]


def _section(
    title: str, n_dof: int, printed: list[sp.Expr], derived: list[sp.Expr], with_lines: bool
) -> list[str]:
    lines = printed_lines(n_dof) if with_lines else []
    out = [f"### {title}", ""]
    for i in range(n_dof):
        out += [f"**Row {ROW_TITLES[i]}**", ""]
        out += _table(compare(printed[i], derived[i], [e for e in lines if e.row == i]))
    return out


def _transport_term(n_dof: int) -> list[sp.Expr]:
    """``m (Omega_2 x r_CG/A) x (R^T v_A)``, what printed Eq. (2) adds to the moment law with transport."""
    kin = _kinematics(n_dof)
    u = kin["R"].T * kin["v_A"]
    term = m * kin["Omega"].cross(L * K2).cross(u)
    return [term[0], term[1]]


def _checks() -> list[tuple[str, bool]]:
    """The statements of the summary, each verified symbolically."""
    ne4, ne6 = newton_euler_paper(4), newton_euler_paper(6)
    lit4 = newton_euler_paper(4, transport=False)
    pr4, pr6 = printed_equations(4), printed_equations(6)
    tr = _transport_term(4)
    lit4_minus_ne4 = [lit4[2] - ne4[2], lit4[3] - ne4[3]]
    return [
        ("Eq. (9) x row: print - derivation = -d x'", equivalent(pr4[0] - ne4[0], -d * xd)),
        ("Eq. (9) y row: print - derivation = -d y'", equivalent(pr4[1] - ne4[1], -d * yd)),
        (
            "Eq. (2) literal minus Eq. (2) with transport = m (Omega_2 x r_CG/A) x (R^T v_A), x2 and y2",
            equivalent(lit4_minus_ne4[0], tr[0]) and equivalent(lit4_minus_ne4[1], tr[1]),
        ),
        ("Eq. (13) beta row (beta'' read): print = Eq. (2) literal", equivalent(pr4[2], lit4[2])),
        (
            "Eq. (13) gamma row: print - Eq. (2) literal = -2 k_t gamma cos(beta)^2",
            equivalent(pr4[3] - lit4[3], -2 * k_t * gamma * cb**2),
        ),
        (
            "Eq. (21) x_a row: print - derivation = m_a (L_B - L_C) gamma'' - m_a y gamma' (gamma' - beta') "
            "sin(beta) sin(gamma)",
            equivalent(pr6[4] - ne6[4], m_a * (L_B - L_C) * gdd - m_a * y * gd * (gd - bd) * sb * sg),
        ),
        (
            "Eq. (21) y_a row: print - derivation = -m_a (L_B - L_C) beta'' cos(gamma) - m_a y beta' "
            "(beta' - gamma') sin(beta) sin(gamma) cos(gamma)",
            equivalent(
                pr6[5] - ne6[5],
                -m_a * (L_B - L_C) * bdd * cg - m_a * y * bd * (bd - gd) * sb * sg * cg,
            ),
        ),
        (
            "Eq. (21): the derived absorber rows have no term in y, y_a gamma'^2 or y_a beta' gamma'",
            not any(
                mono.has(y) or mono in (y_a * gd**2, y_a * bd * gd) for i in (4, 5) for mono in _terms(ne6[i])
            ),
        ),
        (
            "6-DOF body rows: print (Eqs. 9, 13 + Sect. 6 additions) - derivation = the 4-DOF differences",
            all(equivalent(pr6[i] - ne6[i], pr4[i] - ne4[i]) for i in (0, 1))
            and all(equivalent(pr6[i] - ne6[i], pr4[i] - ne4[i]) for i in (2, 3)),
        ),
    ]


SUMMARY = """\
## Summary: how the printed equations differ from the derivation

Convention: every equation is a residual LHS - RHS; "print - derivation" is the residual of the printed
equation minus that of the derivation (so a term printed on the right with sign + shows with sign -).
The reference is the paper's own vector formulation (Eqs. 1-2, 12, 15, 20, 22-23) with the moment law
about the moving point A written correctly (with the transport term `m v_A x v_CG`), taking the x2 and
y2 components as Eq. (13) does, Eq. (12) as printed, the absorber reaction `-f_a` applied at B.

1. **Eq. (9), both rows**: the translational damping `-d x'` / `-d y'` of the suspension force, Eq. (7)
   (`-d v_A`), is missing from the right-hand sides (lines 1 and 4). Everything else matches.
2. **Eq. (13), line 1**: `I_T \\dot{\\beta} \\cos\\gamma` must be `I_T \\ddot{\\beta} \\cos\\gamma` (print
   typo; the printed term has units N m s). It is transcribed as beta'' here; with beta'' the row's
   inertia terms match.
3. **Eq. (13), velocity-product terms** `- mL y' beta' sin(beta) cos(gamma)^2 + mL x' beta' sin(gamma)
   cos(gamma)` (line 2) and `mL x' gamma' sin(gamma) - mL y' gamma' sin(beta) cos(gamma)` (lines 5-6)
   are absent from the derivation. They are exactly `-m (Omega_2 x r_CG/A) x v_A` (x2 and y2
   components), the consequence of printed Eq. (2) omitting the transport term `m v_A x v_CG` of the
   moment law about a moving point: the printed Eq. (13) beta row equals Eq. (2) taken literally. These
   terms are quadratic in the velocities, so the linearized model is unaffected.
4. **Eq. (13), line 7**: `+ k_t gamma cos(beta)^2` has the wrong sign; Eq. (12) gives
   `- k_t gamma cos(beta)^2` (the damping term on line 8, `- d_t gamma' cos(beta)^2`, has the right
   sign). As printed the tilt spring would destabilize gamma.
5. **Eq. (21), lines 1 and 5**: `m_a L_B gamma''` and `- m_a L_B beta'' cos(gamma)` must have `L_C`
   (the absorber's plane is at C, `r_C/A = L_C k2`, Eq. 16; the other L-terms of Eq. 21 already use L_C).
6. **Eq. (21), lines 2 and 6**: `m_a y gamma' (gamma' - beta') sin(beta) sin(gamma)` and
   `m_a y beta' (beta' - gamma') sin(beta) sin(gamma) cos(gamma)` have no counterpart in the derivation,
   neither with y nor with y_a: the derived absorber rows contain no term in y at all, and no
   `y_a gamma'^2` or `y_a beta' gamma'` term (in the x2 row the `y_a beta' gamma' cos(gamma)` terms of
   `Omega_2' x r` and `Omega_2 x (Omega_2 x r)` cancel). They are spurious.
7. **Eqs. (22)-(23)**: with the Sect. 6 additions (`-f_a` in translation, `L_B k2 x (-f_a)` in the
   moment law) the 6-DOF body rows differ from the derivation only by items 1-4.

Other print issues met while transcribing (not term differences): Eq. (19) reads
`T_gamma T_beta {}_{B2} w_a` for `T_gamma T_beta {}_I w_a`; Eq. (22)'s `T_nu` is `T_gamma`; the text of
Eq. (11) reads `T_gamma {}_{B1} beta` for `T_gamma {}_{B1} beta'` (possibly an extraction artefact).
Modelling note (not a typo): the suspension moment of Eq. (12), `-(k_t gamma + d_t gamma') cos(beta) j`,
does not derive from the potential `k_t (beta^2 + gamma^2) / 2`; the consistent model of
`bench.model.eom` applies the gamma moment about j1 instead (`docs/errata.md`).

Symbolic checks of these statements (computed by this script):
"""


def main() -> int:
    out = [
        "# Errata derivation: printed Eqs. (9), (13), (21) vs a symbolic derivation",
        "",
        "<!-- generated file: regenerate with `python tools/derive_eom.py > docs/errata-derivation.md` -->",
        "",
        "Generated by `tools/derive_eom.py` (sympy) from Campos & Nicoletti (2014),",
        "DOI 10.1007/s40430-014-0161-1.",
        "Source of the transcription: the paper text file, lines "
        + ", ".join(f"{v} (Eq. {key})" for key, v in SOURCE_LINES.items())
        + "; display lines are numbered within each equation as in the print (split at `\\\\`).",
        "",
        "Symbols: `x'`, `x''` are time derivatives; `phi'` the constant spin; `F_Dx`, `F_Dy` the B2",
        "unbalance components of Eq. (8). Each table lists the non-trigonometric monomials whose",
        "trigonometric coefficients differ after expansion and reduction modulo `sin^2 + cos^2 = 1`.",
        "",
        SUMMARY,
    ]
    for statement, ok in _checks():
        out.append(f"- [{'x' if ok else ' '}] {statement}{'' if ok else '  **(FAILED)**'}")
    out.append("")
    out += [
        "## 1. Printed equations vs the paper's vector formulation (with transport term)",
        "",
        "4 DOF: Eqs. (9), (13) vs Eqs. (1), (2), (12). 6 DOF: Eqs. (9), (13) with the Sect. 6 additions,",
        "and (21), vs Eqs. (22), (23), (15).",
        "",
    ]
    for n in (4, 6):
        out += _section(f"{n} DOF", n, printed_equations(n), newton_euler_paper(n), True)
    out += [
        "## 2. Printed Eq. (13) vs printed Eq. (2) taken literally (no transport term), 4 DOF",
        "",
        "Attribution of the velocity-product terms of section 1: with `h_A` differentiated as printed",
        "(Eq. 13 line 1 read with beta''), only the k_t sign of line 7 remains.",
        "",
    ]
    lit, pr = newton_euler_paper(4, transport=False), printed_equations(4)
    lines4 = printed_lines(4)
    for i in (2, 3):
        out += [f"**Row {ROW_TITLES[i]}**", ""]
        out += _table(compare(pr[i], lit[i], [e for e in lines4 if e.row == i]))
    out += [
        "## 3. Transcription of the printed equations used above",
        "",
        "Source text of each display line (LaTeX of the text extraction) and the sympy expression it was",
        "transcribed to, on its side of `=`. Line 0: the Sect. 6 additions for 6 DOF, built from Eq. (20).",
        "",
        "| Eq. | row | line | side | source text | transcribed |",
        "|---|---|---|---|---|---|",
    ]
    for e in printed_lines(6):
        cells = (
            f"({e.eq})",
            DOF_NAMES[e.row],
            str(e.line),
            e.side.upper(),
            f"`{e.text}`",
            f"`{sp.sstr(e.expr)}`",
        )
        out.append("| " + " | ".join(cells) + " |")
    sys.stdout.write("\n".join(out).rstrip() + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
