"""Operating point of a case: orbit sizes, phases, whirl mode, rod stress, linear vs nonlinear.

What the paper reads off its figures at the operating spin (13 Hz): the orbit radius at the bottom
(A) and top (B) planes of the basket and of the absorber ring for the case's unbalance, the phase
against the unbalance force, the conical whirl mode of the basket (section 8: "inverse cone" with
the mistuned absorber, "upside cone" with the 95 mm rods) and whether the rods stay below yield.

References
----------
Campos & Nicoletti (2014), sections 7-8, Figs. 8-12, Eq. (26), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.cases import Params
from bench.model.absorber import DEFAULT_YIELD, RodStress, rod_stress
from bench.model.eom import Formulation
from bench.model.linear import output_rows, output_rows_y
from bench.model.response import unbalance_response
from bench.model.steady import SteadyState, periodic_steady_state
from bench.signal.orbits import ellipse, whirl_mode, wrap_deg

__all__ = [
    "NonlinearCheck",
    "OperatingPoint",
    "PointOrbit",
    "nonlinear_check",
    "operating_point",
]


@dataclass(frozen=True)
class PointOrbit:
    """Linear steady orbit of one point at the operating spin."""

    #: "A" (basket bottom), "B" (basket top) or "absorber" (ring relative to the basket)
    point: str
    #: orbit semi-major axis per unit unbalance [m/(kg m)]
    amplitude: float
    #: orbit semi-major axis for the case's unbalance ``m_D e_D`` [m]
    radius: float
    #: phase of the x motion relative to the x unbalance force [deg], in (-180, 180]
    phase_deg: float
    #: "forward" or "backward" whirl
    whirl: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict in the paper's display units (mm/(kg m), mm, deg)."""
        return {
            "amplitude_mm_per_kg_m": 1e3 * self.amplitude,
            "radius_mm": 1e3 * self.radius,
            "phase_deg": self.phase_deg,
            "whirl": self.whirl,
        }


@dataclass(frozen=True)
class OperatingPoint:
    """Linear response of a case at its spin ``params.spin_hz``."""

    params: Params
    formulation: Formulation
    #: orbits by point ("A", "B", and "absorber" with a free absorber)
    orbits: dict[str, PointOrbit]
    #: whirl mode of the basket, see :func:`bench.signal.orbits.whirl_mode`
    mode: str
    #: ``phi' / omega_a`` [-] with a free absorber, else None
    frequency_ratio: float | None
    #: rod stress for the absorber's relative orbit; None without a free absorber
    rod_stress: RodStress | None

    @property
    def spin_hz(self) -> float:
        """Operating spin [Hz]."""
        return self.params.spin_hz

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (orbits in mm, stress in Pa)."""
        return {
            "spin_hz": self.spin_hz,
            "frequency_ratio": self.frequency_ratio,
            "points": {name: orbit.to_dict() for name, orbit in self.orbits.items()},
            "whirl_mode": self.mode,
            "rod_stress": None if self.rod_stress is None else self.rod_stress.to_dict(),
        }


def operating_point(
    params: Params, *, formulation: Formulation = "paper", yield_strength: float = DEFAULT_YIELD
) -> OperatingPoint:
    """Orbits, whirl mode and rod stress of the linear model at the case's spin.

    Parameters
    ----------
    params : Params
        The case (its ``spin_hz``, ``m_D`` and ``e_D`` are used).
    formulation : {"paper", "consistent"}
        Equations of motion.
    yield_strength : float
        Yield strength of the rod material [Pa] for the stress check (Eq. 26 rods).

    Returns
    -------
    OperatingPoint

    Examples
    --------
    >>> from bench.cases import load_case
    >>> operating_point(load_case("mistuned")).mode
    'inverse-cone'
    """
    response = unbalance_response(params, [params.spin_hz], formulation=formulation)
    unbalance = params.m_D * params.e_D
    orbits = {
        name: PointOrbit(
            point=name,
            amplitude=float(response.amplitude(name)[0]),
            radius=float(response.amplitude(name)[0]) * unbalance,
            phase_deg=wrap_deg(float(response.phase_deg(name)[0])),
            whirl=str(response.whirl(name)[0]),
        )
        for name in response.points
    }
    forward = {p: complex(ellipse(response.x[p][0], response.y[p][0]).forward) for p in ("A", "B")}
    mode = whirl_mode(forward["A"], forward["B"])  # the orbit pipeline's words and thresholds
    ratio = response.frequency_ratio
    stress = None
    if "absorber" in orbits:
        stress = rod_stress(params, orbits["absorber"].radius, yield_strength=yield_strength)
    return OperatingPoint(
        params=params,
        formulation=formulation,
        orbits=orbits,
        mode=mode,
        frequency_ratio=None if ratio is None else float(ratio[0]),
        rod_stress=stress,
    )


@dataclass(frozen=True)
class NonlinearCheck:
    """1X orbit radii of the nonlinear periodic steady state next to the linear ones."""

    #: the solved periodic orbit (solver metadata in ``steady.to_dict()``)
    steady: SteadyState
    #: linear orbit radius by point [m]
    linear_radius: dict[str, float]
    #: nonlinear 1X orbit radius by point [m]
    nonlinear_radius: dict[str, float]
    #: rod stress for the nonlinear absorber orbit; None without a free absorber
    rod_stress: RodStress | None

    def relative_difference(self) -> dict[str, float]:
        """``(nonlinear - linear) / linear`` by point [-]."""
        return {
            p: (self.nonlinear_radius[p] - lin) / lin if lin else math.nan
            for p, lin in self.linear_radius.items()
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (radii in mm)."""
        diff = self.relative_difference()
        return {
            "points": {
                p: {
                    "linear_radius_mm": 1e3 * self.linear_radius[p],
                    "nonlinear_1x_radius_mm": 1e3 * self.nonlinear_radius[p],
                    "relative_difference": diff[p],
                }
                for p in self.linear_radius
            },
            "rod_stress": None if self.rod_stress is None else self.rod_stress.to_dict(),
            "solver": self.steady.to_dict(),
        }


def nonlinear_check(
    params: Params, *, formulation: Formulation = "paper", yield_strength: float = DEFAULT_YIELD
) -> NonlinearCheck:
    """Solve the nonlinear periodic steady state and compare its 1X orbits with the linear ones.

    Parameters
    ----------
    params : Params
        The case, with its unbalance and spin.
    formulation : {"paper", "consistent"}
        Equations of motion.
    yield_strength : float
        Rod yield strength [Pa].

    Returns
    -------
    NonlinearCheck

    Raises
    ------
    SimulationError
        If the periodic steady state does not converge.

    References
    ----------
    Campos & Nicoletti (2014), Eqs. (14), (24), DOI 10.1007/s40430-014-0161-1.
    """
    linear = operating_point(params, formulation=formulation, yield_strength=yield_strength)
    steady = periodic_steady_state(params, formulation=formulation)
    first = steady.harmonics(1)[1]  # 1X complex amplitudes of q
    rx, ry = output_rows(params), output_rows_y(params)
    nonlinear = {
        p: ellipse(complex(np.dot(first, rx[p])), complex(np.dot(first, ry[p]))).semi_major for p in rx
    }
    stress = None
    if "absorber" in nonlinear:
        stress = rod_stress(params, nonlinear["absorber"], yield_strength=yield_strength)
    return NonlinearCheck(
        steady=steady,
        linear_radius={p: o.radius for p, o in linear.orbits.items()},
        nonlinear_radius=nonlinear,
        rod_stress=stress,
    )
