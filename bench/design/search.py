"""Absorber design: Eqs. 25-26 both ways, many-point evaluation, and the search under a rod-stress limit.

The paper ends with an open design problem (sections 8-9): the absorber tuned to the 13 Hz spin on 105 mm
rods collapsed because its rods yielded, the slightly mistuned 95 mm one worked, and "the design of the
absorber must be improved regarding geometry of the elastic elements and damping". This module holds

* Eqs. (25)-(26) both ways: the rod length that tunes the ring to a frequency, and the frequency of a rod
  set (:func:`tuning_rod_length`, :func:`rod_set_frequency_hz`); :func:`apply_design` keeps ``k_a`` and the
  rods consistent (``k_a = n_rods * 12 E I / l^3``) whenever either changes;
* :func:`evaluate`: orbit radii at A, B and of the ring, rod stress and the reductions against a reference
  machine (the mistuned one, at the same unbalance and spin) for many parameter points at once: the linear
  response in one batched solve, or the nonlinear periodic steady state point by point;
* :func:`design_absorber`: the search over rod length (and, where allowed, diameter, number of rods, ring
  mass and damping ``d_a``) for the smallest top orbit (``target="top"``) or the best trade-off of both
  planes (``target="both"``), subject to ``stress <= yield / safety_factor`` at the worst unbalance; linear
  for the search, confirmed with the nonlinear periodic steady state.

References
----------
Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from bench.cases import Params, load_case
from bench.errors import ParameterError, SimulationError
from bench.model.absorber import (
    DEFAULT_YIELD,
    absorber_frequency_hz,
    rod_bending_stress,
    rod_length,
    rod_stiffness,
    tuning_stiffness,
)
from bench.model.eom import Formulation, absorber_values, check_formulation
from bench.model.linear import linear_system, output_rows, output_rows_y
from bench.model.response import landmarks, unbalance_response
from bench.model.steady import periodic_steady_state
from bench.units import Kind, parse_quantity

__all__ = [
    "DEFAULT_SAFETY_FACTOR",
    "PAPER_WINDOW_HZ",
    "ROD_GEOMETRY_KEYS",
    "TARGETS",
    "Design",
    "DesignCurve",
    "DesignMetrics",
    "DesignSpace",
    "Evaluation",
    "apply_design",
    "design_absorber",
    "evaluate",
    "parse_values",
    "rod_set_frequency_hz",
    "tuning_rod_length",
]

Target = Literal["top", "both"]
TARGETS: Final[tuple[str, ...]] = get_args(Target)
#: default safety factor on the rod yield strength [-]
DEFAULT_SAFETY_FACTOR: Final = 1.25
#: the paper's trade-off window for both planes, omega_a between 11.6 and 13 Hz (ratios 1.0-1.12) [Hz]
PAPER_WINDOW_HZ: Final = (11.6, 13.0)
#: rod keys that set k_a through Eq. (26)
ROD_GEOMETRY_KEYS: Final = ("n_rods", "rod_diameter", "rod_length", "E_rod")
#: status of an evaluated point
STATUS_OK: Final = "ok"
STATUS_UNSTABLE: Final = "unstable"
STATUS_FAILED: Final = "not converged"
_POINTS: Final = ("A", "B", "absorber")


# -- Eqs. (25)-(26) both ways -------------------------------------------------------------------------


def tuning_rod_length(m_a: float, frequency_hz: float, *, n_rods: int, diameter: float, E: float) -> float:
    """Rod length that tunes a ring of mass ``m_a`` [kg] to ``frequency_hz`` [Hz] (Eqs. 25-26).

    Parameters
    ----------
    m_a : float
        Ring mass [kg].
    frequency_hz : float
        Target absorber frequency [Hz].
    n_rods : int
        Number of rods sharing the stiffness [1].
    diameter, E : float
        Rod diameter [m] and Young modulus [Pa].

    Returns
    -------
    float
        Free rod length [m].

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> round(1e3 * tuning_rod_length(5.0, 13.0, n_rods=8, diameter=2.5e-3, E=210e9), 1)  # 105 mm
    105.0
    """
    k_a = tuning_stiffness(m_a, frequency_hz)  # Eq. (25)
    return rod_length(E, diameter, k_a / n_rods)  # Eq. (26) inverted


def rod_set_frequency_hz(m_a: float, *, n_rods: int, diameter: float, length: float, E: float) -> float:
    """Natural frequency of a ring of mass ``m_a`` [kg] on ``n_rods`` rods [Hz] (Eq. 26, then Eq. 25).

    Examples
    --------
    >>> round(rod_set_frequency_hz(5.0, n_rods=8, diameter=2.5e-3, length=0.095, E=210e9), 2)
    15.11
    """
    return absorber_frequency_hz(n_rods * rod_stiffness(E, diameter, length), m_a)  # Eqs. (25)-(26)


def apply_design(params: Params, values: Mapping[str, float]) -> Params:
    """Override parameters, keeping ``k_a`` and the rods consistent through Eq. (26).

    Parameters
    ----------
    params : Params
        The case.
    values : mapping of str to float
        New values, SI, keyed by :data:`bench.cases.PARAMETER_KEYS`.

    Returns
    -------
    Params
        The modified copy. With a free absorber: when ``k_a`` is given, ``rod_length`` follows from
        Eq. (26) inverted (the rods that give this stiffness, so that the stress is theirs); when a rod key
        (``n_rods``, ``rod_diameter``, ``rod_length``, ``E_rod``) is given, ``k_a = n_rods 12 E I / l^3``.

    Raises
    ------
    ParameterError
        If both ``k_a`` and ``rod_length`` are given (Eq. 26 ties them), or a value is invalid.

    Examples
    --------
    >>> p = apply_design(load_case("tuned"), {"rod_length": 0.105})
    >>> round(p.k_a, 1)
    33392.8
    >>> round(1e3 * apply_design(load_case("tuned"), {"k_a": 33359.3}).rod_length, 2)
    105.04
    """
    if "k_a" in values and "rod_length" in values:
        raise ParameterError(
            "k_a and rod_length are tied by Eq. 26 (k_a = n_rods 12 E I / l^3): give one of them, not both"
        )
    if not params.absorber:
        return params.with_overrides(**values)
    merged = {key: values.get(key, getattr(params, key)) for key in ROD_GEOMETRY_KEYS}
    E, diameter, n_rods = float(merged["E_rod"]), float(merged["rod_diameter"]), merged["n_rods"]
    derived: dict[str, float] = {}
    if "k_a" in values:
        derived["rod_length"] = rod_length(E, diameter, float(values["k_a"]) / n_rods)  # Eq. (26) inverted
    elif any(key in values for key in ROD_GEOMETRY_KEYS):
        derived["k_a"] = n_rods * rod_stiffness(E, diameter, float(merged["rod_length"]))  # Eq. (26)
    return params.with_overrides(**values, **derived)


# -- evaluation of many points --------------------------------------------------------------------------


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
            stress[i] = rod_bending_stress(p.E_rod, p.rod_diameter, p.rod_length, radii[i, 2])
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


# -- option values --------------------------------------------------------------------------------------


def parse_values(text: str, kind: Kind, *, count: int, integer: bool = False) -> tuple[float, ...]:
    """Parse a value set: one value, a comma list, or a range ``START:STOP[:COUNT]`` (units allowed).

    Parameters
    ----------
    text : str
        ``"2.5mm"``, ``"6,8,10"`` or ``"80mm:130mm:101"``.
    kind : str
        Quantity kind of the values (:data:`bench.units.SI_UNITS`).
    count : int
        Number of points of a range given without ``COUNT``.
    integer : bool
        Values must be whole numbers (rod counts); a range then steps by one.

    Returns
    -------
    tuple of float
        The values, SI, ascending for a range.

    Raises
    ------
    UnitError
        If a value does not parse.
    ParameterError
        If a range is empty or a count is not an integer >= 2, or an integer value is not whole.

    Examples
    --------
    >>> parse_values("80mm:130mm:6", "length", count=11)
    (0.08, 0.09, 0.1, 0.11, 0.12, 0.13)
    >>> parse_values("6:10", "dimensionless", count=5, integer=True)
    (6.0, 7.0, 8.0, 9.0, 10.0)
    >>> parse_values("2.5mm, 3mm", "length", count=2)
    (0.0025, 0.003)
    """
    parts = [part.strip() for part in text.split(":")]
    if len(parts) == 1:
        values = tuple(parse_quantity(item.strip(), kind) for item in text.split(","))
    elif len(parts) in (2, 3):
        start, stop = parse_quantity(parts[0], kind), parse_quantity(parts[1], kind)
        if not start < stop:
            raise ParameterError(f"bad range {text!r}: START must be less than STOP")
        if integer and len(parts) == 2:
            values = tuple(float(v) for v in range(round(start), round(stop) + 1))
        else:
            try:
                n = int(parts[2]) if len(parts) == 3 else count
            except ValueError:
                n = 0
            if n < 2:
                raise ParameterError(f"bad range {text!r}: COUNT must be an integer >= 2")
            values = tuple(float(v) for v in np.linspace(start, stop, n))
    else:
        raise ParameterError(f"bad value set {text!r}: expected VALUE, V1,V2,... or START:STOP[:COUNT]")
    if integer and any(not float(v).is_integer() for v in values):
        raise ParameterError(f"bad value set {text!r}: whole numbers expected")
    return values


# -- the design search ----------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class DesignSpace:
    """Candidate absorbers: every combination of the allowed values (SI)."""

    #: rod lengths [m]
    rod_length: tuple[float, ...]
    #: rod diameters [m]
    rod_diameter: tuple[float, ...]
    #: numbers of rods [1]
    n_rods: tuple[int, ...]
    #: ring masses [kg]
    m_a: tuple[float, ...]
    #: absorber damping coefficients [N s/m]
    d_a: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a"):
            values = getattr(self, name)
            if not values:
                raise ParameterError(f"design space: {name} needs at least one value")

    @classmethod
    def around(cls, params: Params, **allowed: Sequence[float]) -> DesignSpace:
        """The space with the case's own value for every variable not given in ``allowed``.

        Raises
        ------
        ParameterError
            If the case has no free absorber or a variable name is unknown.
        """
        if not params.absorber:
            raise ParameterError(
                f"case {params.name!r} has a locked absorber; the design needs a free one (e.g. tuned)"
            )
        m_a, _, _, d_a = absorber_values(params)
        own: dict[str, tuple[float, ...]] = {
            "rod_length": (params.rod_length,),
            "rod_diameter": (params.rod_diameter,),
            "n_rods": (params.n_rods,),
            "m_a": (m_a,),
            "d_a": (d_a,),
        }
        unknown = sorted(set(allowed) - set(own))
        if unknown:
            raise ParameterError(
                f"unknown design variable(s) {', '.join(unknown)}; allowed: {', '.join(own)}"
            )
        chosen = {key: tuple(allowed.get(key, value)) for key, value in own.items()}
        n_rods = tuple(round(v) for v in chosen.pop("n_rods"))
        return cls(n_rods=n_rods, **chosen)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (lengths, diameters, rod counts, ring masses, dampings)."""
        return tuple(len(getattr(self, k)) for k in ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a"))

    def candidates(self) -> list[dict[str, float]]:
        """Every combination as override values, in grid (C) order."""
        keys = ("rod_length", "rod_diameter", "n_rods", "m_a", "d_a")
        return [
            dict(zip(keys, combo, strict=True))
            for combo in itertools.product(
                self.rod_length, self.rod_diameter, self.n_rods, self.m_a, self.d_a
            )
        ]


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
        """JSON-safe dict (radii in mm, stress in Pa)."""
        return {
            "method": self.method,
            "radius_A_mm": 1e3 * self.radius_A,
            "radius_B_mm": 1e3 * self.radius_B,
            "radius_absorber_mm": 1e3 * self.radius_absorber,
            "reduction_A": self.reduction_A,
            "reduction_B": self.reduction_B,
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
    points = [apply_design(base, v) for v in values]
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
    )
