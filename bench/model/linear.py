"""Linearized model about the upright equilibrium: M, C, G, K and the unbalance forcing.

Derived by hand from the vector equations (section 4-6 of the paper), independently of
:mod:`bench.model.eom`; the tests check them against the numerical Jacobian of the nonlinear model.
The linear equations are ``M q'' + (C + phi' G1) q' + K q = Re(f e^{j phi' t})`` with the rotating
unbalance ``f = m_D e_D phi'^2 f1``.

``"paper"`` rows follow the published Newton-Euler form (absorber reaction ``-f_a`` at B, Eqs. 22-23), so
``K`` is not symmetric; ``"consistent"`` rows are Lagrange's equations of rigid body + point mass, with
symmetric ``M``, ``K`` and skew ``G1``. Both give the same 4-DOF (absorber locked) system.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1, Eqs. (9), (13), (21), (24).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.cases import Params
from bench.errors import StabilityError
from bench.model.eom import Formulation, G, absorber_values, check_formulation

DOF_NAMES_4 = ("x", "y", "beta", "gamma")
DOF_NAMES_6 = (*DOF_NAMES_4, "x_a", "y_a")


@dataclass(frozen=True)
class LinearSystem:
    """Linear matrices of one case and formulation (rows and columns in ``dofs`` order)."""

    #: coordinate names, ``x y beta gamma [x_a y_a]``
    dofs: tuple[str, ...]
    #: mass matrix [kg, kg m, kg m^2], shape (n, n)
    M: NDArray
    #: damping matrix [N s/m, N m s/rad], shape (n, n)
    C: NDArray
    #: gyroscopic matrix per unit spin [kg m^2] (multiply by phi' in rad/s), skew, shape (n, n)
    G1: NDArray
    #: stiffness matrix [N/m, N/rad, N m/rad], shape (n, n)
    K: NDArray
    #: complex unbalance forcing per unit ``m_D e_D phi'^2`` [-, m], shape (n,)
    f1: NDArray

    def __post_init__(self) -> None:
        n = len(self.dofs)
        for name in ("M", "C", "G1", "K"):
            if getattr(self, name).shape != (n, n):
                raise ValueError(f"{name} must have shape ({n}, {n})")
        if self.f1.shape != (n,):
            raise ValueError(f"f1 must have shape ({n},)")

    def state_matrix(self, spin: float) -> NDArray:
        """First-order matrix ``A`` with ``d/dt (q, q') = A (q, q')`` at spin ``phi'`` [rad/s]."""
        n = len(self.dofs)
        minv = np.linalg.inv(self.M)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -minv @ self.K
        a[n:, n:] = -minv @ (self.C + spin * self.G1)
        return a


def linear_system(params: Params, *, formulation: Formulation = "paper") -> LinearSystem:
    """Linear matrices about ``q = 0`` (Eqs. 9, 13, 21 linearized; see ``docs/model.md``).

    Parameters
    ----------
    params : Params
        The case.
    formulation : {"paper", "consistent"}
        Row form of the absorber coupling (identical for locked-absorber cases).
    """
    check_formulation(formulation)
    p = params
    m, mL = p.m, p.m * p.L
    kt_eff = p.k_t - p.m * G * p.L  # suspension tilt stiffness minus the gravity moment m g L
    n = p.n_dof
    M, C, G1, K = (np.zeros((n, n)) for _ in range(4))
    # body: translation (Eq. 9) and moments about A (Eq. 13, with the transport term)
    M[0, [0, 3]] = m, mL
    M[1, [1, 2]] = m, -mL
    M[2, [1, 2]] = -mL, p.I_T
    M[3, [0, 3]] = mL, p.I_T
    C[[0, 1, 2, 3], [0, 1, 2, 3]] = p.d, p.d, p.d_t, p.d_t
    G1[2, 3], G1[3, 2] = p.I_P, -p.I_P  # gyroscopic I_P phi'
    K[[0, 1, 2, 3], [0, 1, 2, 3]] = p.k, p.k, kt_eff, kt_eff
    f1 = np.zeros(n, dtype=complex)
    # F_Dx = Re(F e^{jwt}), F_Dy = Re(-j F e^{jwt}); moments -L_D F_Dy (beta), +L_D F_Dx (gamma)
    f1[:4] = [1.0, -1.0j, 1.0j * p.L_D, p.L_D]
    if p.absorber:
        ma, LC, ka, da = absorber_values(p)
        # absorber rows (Eq. 21 linearized, with L_C where the print has L_B)
        M[4, [0, 3, 4]] = ma, ma * LC, ma
        M[5, [1, 2, 5]] = ma, -ma * LC, ma
        C[4, 4] = C[5, 5] = da
        K[4, [3, 4]] = -ma * G, ka
        K[5, [2, 5]] = ma * G, ka
        if formulation == "paper":
            # -f_a on the basket at B (Eqs. 22-23): translation -k_a x_a, moment L_B k2 x (-f_a)
            C[0, 4] = C[1, 5] = -da
            K[0, 4] = K[1, 5] = -ka
            C[2, 5], K[2, 5] = p.L_B * da, p.L_B * ka
            C[3, 4], K[3, 4] = -p.L_B * da, -p.L_B * ka
        else:
            # Lagrange: T = T_body + m_a |v_CGa|^2 / 2, V adds m_a g z_CGa + k_a |r|^2 / 2
            M[0, [0, 3, 4]] = m + ma, mL + ma * LC, ma
            M[1, [1, 2, 5]] = m + ma, -(mL + ma * LC), ma
            M[2, [1, 2, 5]] = -(mL + ma * LC), p.I_T + ma * LC**2, -ma * LC
            M[3, [0, 3, 4]] = mL + ma * LC, p.I_T + ma * LC**2, ma * LC
            K[2, [2, 5]] = kt_eff - ma * G * LC, ma * G
            K[3, [3, 4]] = kt_eff - ma * G * LC, -ma * G
    dofs = DOF_NAMES_6 if p.absorber else DOF_NAMES_4
    return LinearSystem(dofs=dofs, M=M, C=C, G1=G1, K=K, f1=f1)


def output_rows(params: Params, axis: Literal["x", "y"] = "x") -> dict[str, NDArray]:
    """Linear maps from ``q`` to the displacement of A, B and the absorber (relative) along one axis.

    ``x_A = x``, ``x_B = x + L_B gamma`` (Eq. 4 with ``L_B k2``), ``x_a``; ``y_A = y``,
    ``y_B = y - L_B beta``, ``y_a``. Shape (n,) each [-, m].

    Parameters
    ----------
    params : Params
        The case; ``L_B`` [m] and whether it has an absorber are used.
    axis : {"x", "y"}, optional
        The displacement component.

    Returns
    -------
    dict of str to numpy.ndarray
        ``"A"``, ``"B"`` and, with an absorber, ``"absorber"`` -> row of shape (n,), ``n = params.n_dof``.
    """
    n, y = params.n_dof, axis == "y"
    rows = {"A": np.zeros(n), "B": np.zeros(n)}
    rows["A"][int(y)] = 1.0
    rows["B"][[int(y), 2 if y else 3]] = 1.0, (-params.L_B if y else params.L_B)  # Eq. (4)
    if params.absorber:
        rows["absorber"] = np.zeros(n)
        rows["absorber"][5 if y else 4] = 1.0
    return rows


def output_rows_y(params: Params) -> dict[str, NDArray]:
    """:func:`output_rows` for the y-displacements (``y_B = y - L_B beta``).

    Parameters
    ----------
    params : Params
        The case.
    """
    return output_rows(params, "y")


def complex_response(params: Params, spin_hz: ArrayLike, *, formulation: Formulation = "paper") -> NDArray:
    """Complex synchronous amplitudes of ``q`` per unit unbalance ``m_D e_D``, spin = excitation.

    Solves ``(K - w^2 M + j w (C + w G1)) Q = w^2 f1`` for every ``w = 2 pi spin_hz`` at once.

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI); its own ``spin_hz`` is not used.
    spin_hz : array_like
        Spin (= excitation) frequencies [Hz]; a scalar counts as one.
    formulation : {"paper", "consistent"}, optional
        See the module docstring.

    Returns
    -------
    numpy.ndarray, shape (n_freq, n), complex
        ``q(t) = Re(Q e^{j w t}) m_D e_D`` [m/(kg m), rad/(kg m)].
    """
    sys = linear_system(params, formulation=formulation)
    w = 2.0 * np.pi * np.atleast_1d(np.asarray(spin_hz, dtype=float))
    j = 1.0j
    z = (
        sys.K[None]
        - (w**2)[:, None, None] * sys.M[None]
        + j * w[:, None, None] * (sys.C[None] + w[:, None, None] * sys.G1[None])
    )
    rhs = (w**2)[:, None] * sys.f1[None, :]
    return np.linalg.solve(z, rhs[..., None])[..., 0]


def check_stability(
    params: Params, *, formulation: Formulation = "paper", spin_hz: float | None = None
) -> float:
    """Raise :class:`StabilityError` when the linearized system grows at the spin.

    Returns the largest real part of the eigenvalues [1/s] (negative when stable).

    Parameters
    ----------
    params : Params
        The case (paper symbols, SI).
    formulation : {"paper", "consistent"}, optional
        See the module docstring.
    spin_hz : float or None, optional
        Spin to check at [Hz]; None for the case's ``spin_hz``.

    Returns
    -------
    float
        Largest real part of the eigenvalues of the state matrix [1/s].

    Raises
    ------
    StabilityError
        If that real part exceeds 1e-9 1/s.
    """
    spin_hz = params.spin_hz if spin_hz is None else spin_hz
    sys = linear_system(params, formulation=formulation)
    lam = np.linalg.eigvals(sys.state_matrix(2.0 * np.pi * spin_hz))
    worst = lam[np.argmax(lam.real)]
    if worst.real > 1e-9:
        raise StabilityError(
            f"case {params.name!r} is unstable at {spin_hz:g} Hz spin ({formulation} formulation): "
            f"mode at {abs(worst.imag) / (2 * np.pi):.3g} Hz grows at {worst.real:.3g} 1/s"
        )
    return float(worst.real)
