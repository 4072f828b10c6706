"""The absorber design search under a rod-stress limit, and its results (:class:`Design`).

The paper ends with an open design problem (sections 8-9): the absorber tuned to the 13 Hz spin on 105 mm
rods collapsed because its rods yielded, the slightly mistuned 95 mm one worked, and "the design of the
absorber must be improved regarding geometry of the elastic elements and damping". :func:`design_absorber`
searches a :class:`~bench.design.space.DesignSpace` (rod length and, where allowed, diameter, number of
rods, ring mass and damping ``d_a``) for the smallest top orbit (``target="top"``) or the best trade-off of
both planes (``target="both"``), subject to ``stress <= yield / safety_factor`` at the worst unbalance;
linear for the search, confirmed with the nonlinear periodic steady state. The result holds the chosen
machine, its :class:`DesignMetrics` by each method, and the :class:`DesignCurve` along the rod length.

References
----------
Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Final, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from bench.cases import Params
from bench.design.evaluation import STATUS_OK, Evaluation, evaluate
from bench.design.space import DesignSpace
from bench.errors import ParameterError, SimulationError
from bench.model.absorber import DEFAULT_YIELD, absorber_frequency_hz
from bench.model.eom import Formulation, absorber_values, check_formulation
from bench.model.response import landmarks, unbalance_response

__all__ = [
    "DEFAULT_SAFETY_FACTOR",
    "PAPER_WINDOW_HZ",
    "TARGETS",
    "Design",
    "DesignCurve",
    "DesignMetrics",
    "design_absorber",
]

Target = Literal["top", "both"]
TARGETS: Final[tuple[str, ...]] = get_args(Target)
#: default safety factor on the rod yield strength [-]
DEFAULT_SAFETY_FACTOR: Final = 1.25
#: the paper's trade-off window for both planes, omega_a between 11.6 and 13 Hz (ratios 1.0-1.12) [Hz]
PAPER_WINDOW_HZ: Final = (11.6, 13.0)


@dataclass(frozen=True)
class DesignMetrics:
    """Orbits of one design against the reference, by one method ("linear" or "nonlinear")."""

    method: str
    #: orbit radii at A, B and of the ring [m]
    radius_A: float
    radius_B: float
    radius_absorber: float
    #: reductions against the reference per plane [-]
    reduction_A: float
    reduction_B: float
    #: rod stress [Pa]
    rod_stress: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (radii in mm, stress in Pa, reductions in percent as everywhere in files)."""
        return {
            "method": self.method,
            "radius_A_mm": 1e3 * self.radius_A,
            "radius_B_mm": 1e3 * self.radius_B,
            "radius_absorber_mm": 1e3 * self.radius_absorber,
            "reduction_A_pct": 100.0 * self.reduction_A,
            "reduction_B_pct": 100.0 * self.reduction_B,
            "rod_stress_pa": self.rod_stress,
        }


@dataclass(frozen=True)
class DesignCurve:
    """Linear metrics versus rod length with the other design variables at the chosen values."""

    #: rod lengths [m], shape (n,)
    rod_length: NDArray
    #: absorber frequency from Eq. (26) [Hz], shape (n,)
    omega_a_hz: NDArray
    #: reductions at A and B [-], shape (n,)
    reduction_A: NDArray
    reduction_B: NDArray
    #: rod stress [Pa], shape (n,)
    rod_stress: NDArray
    #: stable and below the allowable stress, shape (n,)
    feasible: NDArray


@dataclass(frozen=True)
class Design:
    """The chosen absorber, its linear prediction and nonlinear confirmation, and the search's record."""

    #: the chosen machine at the worst unbalance (k_a from Eq. 26)
    params: Params
    target: str
    formulation: str
    #: yield strength [Pa], safety factor [-] and allowable stress yield / safety factor [Pa]
    yield_strength: float
    safety_factor: float
    allowable_stress: float
    #: reference machine name (the mistuned one by default)
    reference: str
    linear: DesignMetrics
    #: None when the confirmation was not requested
    nonlinear: DesignMetrics | None
    #: second resonance above the spin [Hz] (None if none below 3x the spin)
    second_resonance_hz: float | None
    #: candidates searched, and how many met the stress limit
    n_candidates: int
    n_feasible: int
    curve: DesignCurve = field(repr=False)
    #: the design variables (of three or more values) whose chosen value is the first or last searched:
    #: the optimum may lie outside the space, widen their ranges
    edges: tuple[str, ...] = ()

    @property
    def omega_a_hz(self) -> float:
        """Absorber natural frequency sqrt(k_a/m_a) / 2 pi [Hz]."""
        m_a, _, k_a, _ = absorber_values(self.params)
        return absorber_frequency_hz(k_a, m_a)

    @property
    def frequency_ratio(self) -> float:
        """``phi' / omega_a`` [-]."""
        return self.params.spin_hz / self.omega_a_hz

    @property
    def resonance_margin(self) -> float | None:
        """``(f_2 - spin) / spin`` [-] for the second resonance ``f_2``."""
        f2 = self.second_resonance_hz
        return None if f2 is None else (f2 - self.params.spin_hz) / self.params.spin_hz

    @property
    def nonlinear_difference(self) -> dict[str, float] | None:
        """Relative difference nonlinear / linear - 1 of the radii at A, B and the ring [-]."""
        if self.nonlinear is None:
            return None
        lin, non = self.linear, self.nonlinear
        return {
            "A": non.radius_A / lin.radius_A - 1.0,
            "B": non.radius_B / lin.radius_B - 1.0,
            "absorber": non.radius_absorber / lin.radius_absorber - 1.0,
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (SI, radii in mm)."""
        p = self.params
        m_a, _, k_a, d_a = absorber_values(p)
        return {
            "target": self.target,
            "formulation": self.formulation,
            "reference": self.reference,
            "unbalance_kg": p.m_D,
            "spin_hz": p.spin_hz,
            "design": {
                "rod_length_m": p.rod_length,
                "rod_diameter_m": p.rod_diameter,
                "n_rods": p.n_rods,
                "E_rod_pa": p.E_rod,
                "m_a_kg": m_a,
                "d_a_ns_per_m": d_a,
                "k_a_n_per_m": k_a,
                "rod_stiffness_n_per_m": k_a / p.n_rods,
                "omega_a_hz": self.omega_a_hz,
                "frequency_ratio": self.frequency_ratio,
                "in_paper_window": PAPER_WINDOW_HZ[0] <= self.omega_a_hz <= PAPER_WINDOW_HZ[1],
            },
            "stress_limit": {
                "yield_strength_pa": self.yield_strength,
                "safety_factor": self.safety_factor,
                "allowable_stress_pa": self.allowable_stress,
                "stress_pa": self.linear.rod_stress,
                "margin": self.allowable_stress / self.linear.rod_stress - 1.0,
            },
            "linear": self.linear.to_dict(),
            "nonlinear": None if self.nonlinear is None else self.nonlinear.to_dict(),
            "nonlinear_difference": self.nonlinear_difference,
            "second_resonance_hz": self.second_resonance_hz,
            "resonance_margin": self.resonance_margin,
            "n_candidates": self.n_candidates,
            "n_feasible": self.n_feasible,
            "edges": list(self.edges),
            "params": p.to_dict(),
        }


def _metrics(e: Evaluation, i: int) -> DesignMetrics:
    return DesignMetrics(
        method=e.method,
        radius_A=float(e.radius_A[i]),
        radius_B=float(e.radius_B[i]),
        radius_absorber=float(e.radius_absorber[i]),
        reduction_A=float(e.reduction_A[i]),
        reduction_B=float(e.reduction_B[i]),
        rod_stress=float(e.rod_stress[i]),
    )


def _second_resonance(params: Params, formulation: Formulation) -> float | None:
    spin = params.spin_hz
    response = unbalance_response(params, np.linspace(spin, 3.0 * spin, 2000), formulation=formulation)
    above = [f for f in landmarks(response).resonances_hz if f > spin]
    return min(above) if above else None


def design_absorber(
    params: Params,
    space: DesignSpace,
    *,
    target: Target = "top",
    unbalance: float = 0.5,
    yield_strength: float = DEFAULT_YIELD,
    safety_factor: float = DEFAULT_SAFETY_FACTOR,
    reference: Params | None = None,
    formulation: Formulation = "paper",
    confirm: bool = True,
) -> Design:
    """Search the design space for the best absorber whose rods stay below yield / safety factor.

    Parameters
    ----------
    params : Params
        The machine with a free absorber (its spin, suspension and ring position are kept).
    space : DesignSpace
        Candidate rod lengths, diameters, rod counts, ring masses and dampings; ``k_a`` of each candidate
        follows from Eq. (26), ``n_rods * 12 E I / l^3``.
    target : {"top", "both"}
        ``"top"``: smallest orbit at B, the basket top. ``"both"``: the best trade-off of both planes,
        the largest of the smaller of the two reductions (the paper's 11.6-13 Hz window, section 8).
    unbalance : float
        Worst unbalance mass [kg], at which the stress is checked and the orbits are reported.
    yield_strength : float
        Yield strength of the rod material [Pa]; default the assumed spring-steel wire (docs/model.md).
    safety_factor : float
        Safety factor on the yield strength [-], >= 1.
    reference : Params, optional
        The machine the reductions are measured against; default the ``mistuned`` case.
    formulation : {"paper", "consistent"}
        Equations of motion.
    confirm : bool
        Solve the nonlinear periodic steady state of the chosen design and of the reference.

    Returns
    -------
    Design

    Raises
    ------
    ParameterError
        If the target or a limit is invalid, the case has no free absorber, or no candidate meets the
        stress limit (the message gives the lowest stress found).
    SimulationError
        If the nonlinear confirmation does not converge.

    References
    ----------
    Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
    """
    check_formulation(formulation)
    if target not in TARGETS:
        raise ParameterError(f"target must be one of {', '.join(TARGETS)}; got {target!r}")
    if not (math.isfinite(yield_strength) and yield_strength > 0):
        raise ParameterError(f"yield strength must be > 0 Pa, got {yield_strength!r}")
    if not (math.isfinite(safety_factor) and safety_factor >= 1.0):
        raise ParameterError(f"safety factor must be >= 1, got {safety_factor!r}")
    DesignSpace.around(params)  # refuses a locked absorber
    base = params.with_overrides(m_D=unbalance)
    allowable = yield_strength / safety_factor
    values = space.candidates()
    points = [base.with_overrides(**v) for v in values]
    e = evaluate(points, reference=reference, formulation=formulation)
    ok = e.status == STATUS_OK
    feasible = ok & (e.rod_stress <= allowable)
    if not feasible.any():
        lowest = float(np.nanmin(e.rod_stress)) if ok.any() else math.nan
        raise ParameterError(
            f"no candidate keeps the rod stress below {allowable / 1e6:.0f} MPa "
            f"(yield {yield_strength / 1e6:.0f} MPa / safety factor {safety_factor:g}) at "
            f"{1e3 * unbalance:g} g; the lowest is {lowest / 1e6:.0f} MPa: allow shorter, thicker or more "
            "rods, a heavier ring, more damping, or a lower safety factor"
        )
    score = -e.reduction_B if target == "top" else -np.minimum(e.reduction_A, e.reduction_B)
    best = int(np.argmin(np.where(feasible, score, np.inf)))
    chosen = points[best]
    linear = _metrics(e, best)
    nonlinear = None
    if confirm:
        check = evaluate([chosen], nonlinear=True, reference=reference, formulation=formulation)
        if check.status[0] != STATUS_OK:
            raise SimulationError(f"nonlinear confirmation of the chosen design: {check.status[0]}")
        nonlinear = _metrics(check, 0)
    grid = np.unravel_index(best, space.shape)
    names = ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a")
    edges = tuple(
        name for name, i, n in zip(names, grid, space.shape, strict=True) if n >= 3 and i in (0, n - 1)
    )
    along = np.ravel_multi_index(
        (np.arange(space.shape[0]), *(np.full(space.shape[0], g) for g in grid[1:])), space.shape
    )
    curve = DesignCurve(
        rod_length=np.array(space.rod_length),
        omega_a_hz=np.array(
            [absorber_frequency_hz(points[i].k_a or 0.0, points[i].m_a or 1.0) for i in along]
        ),
        reduction_A=e.reduction_A[along],
        reduction_B=e.reduction_B[along],
        rod_stress=e.rod_stress[along],
        feasible=feasible[along],
    )
    return Design(
        params=chosen,
        target=target,
        formulation=formulation,
        yield_strength=yield_strength,
        safety_factor=safety_factor,
        allowable_stress=allowable,
        reference="mistuned" if reference is None else reference.name,
        linear=linear,
        nonlinear=nonlinear,
        second_resonance_hz=_second_resonance(chosen, formulation),
        n_candidates=len(points),
        n_feasible=int(feasible.sum()),
        curve=curve,
        edges=edges,
    )
