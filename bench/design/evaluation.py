"""Scoring of many candidate points at once: orbit radii, rod stress and reductions against a reference.

:func:`evaluate` takes parameter points (each at its own spin and unbalance ``m_D e_D``) and returns an
:class:`Evaluation`: the orbit radii at A, B and of the ring, the rod stress, and the reductions against a
reference machine (the mistuned one by default, at the same unbalance and spin), with a status per point
(:data:`STATUS_OK`, :data:`STATUS_UNSTABLE`, :data:`STATUS_FAILED`). The linear response is one batched
solve for all points; the nonlinear periodic steady state is solved point by point.

References
----------
Campos & Nicoletti (2014), sections 7-8, Eqs. (14), (24), (26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from bench.cases import Params, load_case
from bench.errors import ParameterError, SimulationError, StabilityError
from bench.model.absorber import rod_bending_stress
from bench.model.eom import Formulation, check_formulation
from bench.model.linear import linear_system, output_rows, output_rows_y
from bench.model.steady import periodic_steady_state

__all__ = ["STATUS_FAILED", "STATUS_OK", "STATUS_UNSTABLE", "Evaluation", "evaluate"]

#: status of an evaluated point
STATUS_OK: Final = "ok"
STATUS_UNSTABLE: Final = "unstable"
STATUS_FAILED: Final = "not converged"
_POINTS: Final = ("A", "B", "absorber")


@dataclass(frozen=True)
class Evaluation:
    """Steady orbits, rod stress and reductions of ``n_points`` parameter points; arrays of shape (n_points,).

    Radii are orbit semi-major axes for each point's unbalance ``m_D e_D`` (1X harmonic of the nonlinear
    orbit with ``nonlinear``); reductions are ``1 - r / r_reference`` per plane, the reference machine at
    the same unbalance and spin. Entries of points whose status is not ``"ok"`` are NaN.
    """

    #: orbit radius at A, the basket bottom [m]
    radius_A: NDArray
    #: orbit radius at B, the basket top [m]
    radius_B: NDArray
    #: orbit radius of the ring relative to the basket [m] (NaN with a locked absorber)
    radius_absorber: NDArray
    #: peak bending stress of the rods [Pa] (NaN with a locked absorber)
    rod_stress: NDArray
    #: reduction of the A orbit against the reference [-] (0.22 = 22 % smaller)
    reduction_A: NDArray
    #: reduction of the B orbit against the reference [-]
    reduction_B: NDArray
    #: "ok", "unstable" (the linearized system grows) or "not converged" (nonlinear solver)
    status: NDArray
    #: "linear" or "nonlinear"
    method: str

    def __post_init__(self) -> None:
        shape = self.status.shape
        for name in ("radius_A", "radius_B", "radius_absorber", "rod_stress", "reduction_A", "reduction_B"):
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name} must have shape {shape}")

    def __len__(self) -> int:
        return int(self.status.shape[0])

    def columns(self) -> dict[str, NDArray]:
        """The arrays by column name (SI), as the sweep writes them."""
        return {
            "radius_A_m": self.radius_A,
            "radius_B_m": self.radius_B,
            "radius_absorber_m": self.radius_absorber,
            "rod_stress_pa": self.rod_stress,
            "reduction_A": self.reduction_A,
            "reduction_B": self.reduction_B,
            "status": self.status,
        }


def _semi_major(x: NDArray, y: NDArray) -> NDArray:
    """Semi-major axis of the ellipse ``(Re(x e^{jwt}), Re(y e^{jwt}))``: ``(|x + jy| + |x - jy|) / 2``."""
    return (np.abs(x + 1j * y) + np.abs(x - 1j * y)) / 2.0


def _radii(q: NDArray, points: Sequence[Params]) -> NDArray:
    """Radii at A, B, absorber (NaN if locked) of complex amplitudes ``q`` (n_points, n) -> (n_points, 3)."""
    out = np.full((len(points), 3), np.nan)
    rows: dict[float, tuple[NDArray, NDArray, list[int]]] = {}
    for p in points:  # the output rows depend on L_B only
        if p.L_B not in rows:
            rx, ry = output_rows(p), output_rows_y(p)
            cols = [j for j, name in enumerate(_POINTS) if name in rx]
            names = [_POINTS[j] for j in cols]
            rows[p.L_B] = (np.stack([rx[n] for n in names], 1), np.stack([ry[n] for n in names], 1), cols)
    for l_b, (rx_m, ry_m, cols) in rows.items():
        sel = np.array([l_b == p.L_B for p in points])
        out[np.ix_(sel, np.array(cols))] = _semi_major(q[sel] @ rx_m, q[sel] @ ry_m)
    return out


def _linear_amplitudes(points: Sequence[Params], formulation: Formulation) -> tuple[NDArray, NDArray]:
    """Complex 1X amplitudes per unit unbalance (n_points, n) and linear stability (n_points,), batched."""
    systems = [linear_system(p, formulation=formulation) for p in points]
    m, c, g1, k = (np.stack([getattr(s, name) for s in systems]) for name in ("M", "C", "G1", "K"))
    f1 = np.stack([s.f1 for s in systems])
    w = 2.0 * np.pi * np.array([p.spin_hz for p in points])[:, None, None]
    z = k - w**2 * m + 1j * w * (c + w * g1)
    q = np.linalg.solve(z, (w[..., 0] ** 2 * f1)[..., None])[..., 0]
    n = m.shape[-1]
    minv = np.linalg.inv(m)
    a = np.zeros((len(points), 2 * n, 2 * n))
    a[:, :n, n:] = np.eye(n)
    a[:, n:, :n] = -minv @ k
    a[:, n:, n:] = -minv @ (c + w * g1)
    stable = np.max(np.linalg.eigvals(a).real, axis=-1) <= 1e-9  # as check_stability
    return q, stable


def _evaluate_radii(
    points: Sequence[Params], *, nonlinear: bool, formulation: Formulation
) -> tuple[NDArray, NDArray]:
    """Radii (n_points, 3) [m] for each point's unbalance, and the status of each point."""
    q, stable = _linear_amplitudes(points, formulation)
    unbalance = np.array([p.m_D * p.e_D for p in points])
    status = np.where(stable, STATUS_OK, STATUS_UNSTABLE).astype("<U16")
    if nonlinear:
        q = np.full_like(q, np.nan)
        for i, p in enumerate(points):
            if not stable[i]:
                continue
            try:
                q[i] = periodic_steady_state(p, formulation=formulation).harmonics(1)[1] / (p.m_D * p.e_D)
            except StabilityError:  # the nonlinear orbit exists but is unstable (Floquet)
                status[i] = STATUS_UNSTABLE
            except SimulationError:
                status[i] = STATUS_FAILED
    radii = _radii(q, points) * unbalance[:, None]
    radii[status != STATUS_OK] = np.nan
    return radii, status


@functools.lru_cache(maxsize=256)
def _reference_radii(reference: Params, nonlinear: bool, formulation: Formulation) -> tuple[float, float]:
    radii, status = _evaluate_radii([reference], nonlinear=nonlinear, formulation=formulation)
    if status[0] != STATUS_OK:
        raise ParameterError(f"reference case {reference.name!r} has no steady state ({status[0]})")
    return float(radii[0, 0]), float(radii[0, 1])


def evaluate(
    points: Sequence[Params],
    *,
    nonlinear: bool = False,
    reference: Params | None = None,
    formulation: Formulation = "paper",
) -> Evaluation:
    """Orbits, rod stress and reductions of many parameter points at each point's spin and unbalance.

    Parameters
    ----------
    points : sequence of Params
        The points, all with the same number of degrees of freedom.
    nonlinear : bool
        Solve the nonlinear periodic steady state (harmonic balance, point by point) instead of the
        linear response (one batched solve for all points).
    reference : Params, optional
        Machine the reductions are measured against, taken at each point's ``m_D``, ``e_D`` and
        ``spin_hz``; default the built-in ``mistuned`` case (Table 1).
    formulation : {"paper", "consistent"}
        Equations of motion.

    Returns
    -------
    Evaluation

    Raises
    ------
    ParameterError
        If the points mix absorber modes, or the reference has no steady state.

    References
    ----------
    Campos & Nicoletti (2014), sections 7-8, Eqs. (14), (24), (26), DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> e = evaluate([load_case("tuned")])
    >>> round(float(e.reduction_B[0]), 2), str(e.status[0])
    (0.6, 'ok')
    """
    check_formulation(formulation)
    if not points:
        raise ParameterError("no points to evaluate")
    if len({p.n_dof for p in points}) > 1:
        raise ParameterError("all points must have the same absorber mode (free or locked)")
    radii, status = _evaluate_radii(points, nonlinear=nonlinear, formulation=formulation)
    base = load_case("mistuned") if reference is None else reference
    cache: dict[tuple[float, float, float], tuple[float, float]] = {}
    for p in points:
        key = (p.m_D, p.e_D, p.spin_hz)
        if key not in cache:
            at = base.with_overrides(m_D=p.m_D, e_D=p.e_D, spin_hz=p.spin_hz)
            cache[key] = _reference_radii(at, nonlinear, formulation)
    ref = np.array([cache[(p.m_D, p.e_D, p.spin_hz)] for p in points])
    stress = np.full(len(points), np.nan)
    for i, p in enumerate(points):
        if p.absorber:
            stress[i] = rod_bending_stress(p.E_rod, p.rod_diameter, p.rod_length, radii[i, 2], p.k_clamp)
    return Evaluation(
        radius_A=radii[:, 0],
        radius_B=radii[:, 1],
        radius_absorber=radii[:, 2],
        rod_stress=stress,
        reduction_A=1.0 - radii[:, 0] / ref[:, 0],
        reduction_B=1.0 - radii[:, 1] / ref[:, 1],
        status=status,
        method="nonlinear" if nonlinear else "linear",
    )
