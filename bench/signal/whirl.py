"""The two-plane whirl mode of the basket, and the node of a conical whirl.

From the forward 1X components of the bottom and top planes (:mod:`bench.signal.orbits`):
:func:`whirl_mode` names the mode in the paper's words (cylindrical, inverse cone, upside cone,
bi-conical) with the thresholds of :class:`WhirlThresholds`; :func:`node_height` locates the pivot of a
conical whirl on the rigid line through both planes.

References
----------
Campos & Nicoletti (2014), section 8 (whirl modes "inverse cone", "upside cone", "bi-conical"), DOI
10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from bench.errors import ParameterError

__all__ = ["WhirlMode", "WhirlThresholds", "node_height", "whirl_mode", "wrap_deg"]

WhirlMode = Literal["cylindrical", "inverse-cone", "upside-cone", "bi-conical"]


def wrap_deg(angle_deg: float) -> float:
    """Wrap an angle to (-180, 180] [deg].

    Parameters
    ----------
    angle_deg : float
        Angle [deg].

    Examples
    --------
    >>> wrap_deg(190.0), wrap_deg(-180.0), wrap_deg(540.0)
    (-170.0, 180.0, 180.0)
    """
    w = (angle_deg + 180.0) % 360.0 - 180.0
    return 180.0 if w == -180.0 else float(w)


@dataclass(frozen=True)
class WhirlThresholds:
    """Where the whirl-mode words change (``docs/orbits.md``)."""

    #: top/bottom forward phases further apart than this [deg] are ``bi-conical`` (opposite phase)
    opposite_phase_deg: float = 90.0
    #: sizes within this fraction of the larger are ``cylindrical`` [-] (``bench.operating`` uses the default)
    cylindrical_tolerance: float = 0.05

    def __post_init__(self) -> None:
        if not 0.0 < self.opposite_phase_deg <= 180.0:
            raise ParameterError(f"opposite_phase_deg must be in (0, 180], got {self.opposite_phase_deg!r}")
        if not 0.0 <= self.cylindrical_tolerance < 1.0:
            raise ParameterError(
                f"cylindrical_tolerance must be in [0, 1), got {self.cylindrical_tolerance!r}"
            )

    def to_dict(self) -> dict[str, float]:
        """JSON-safe dict."""
        return {
            "opposite_phase_deg": self.opposite_phase_deg,
            "cylindrical_tolerance": self.cylindrical_tolerance,
        }


def whirl_mode(bottom: complex, top: complex, thresholds: WhirlThresholds | None = None) -> WhirlMode:
    """The basket's whirl mode from the forward 1X components of the bottom and top planes.

    Parameters
    ----------
    bottom, top : complex
        Forward 1X whirl components of the bottom and top planes [m].
    thresholds : WhirlThresholds, optional
        Where the words change; None for the defaults.

    Returns
    -------
    str
        ``"bi-conical"`` if the planes whirl in opposite phase (phase difference beyond
        ``opposite_phase_deg``); else ``"cylindrical"`` if the sizes agree within
        ``cylindrical_tolerance`` of the larger; else ``"inverse-cone"`` (top larger, the mistuned case)
        or ``"upside-cone"`` (bottom larger, the 95 mm absorber).

    References
    ----------
    Campos & Nicoletti (2014), section 8, DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> whirl_mode(1.0, 2.0), whirl_mode(2.0, 1.0), whirl_mode(1.0, 1.02), whirl_mode(1.0, -1.0)
    ('inverse-cone', 'upside-cone', 'cylindrical', 'bi-conical')
    """
    th = WhirlThresholds() if thresholds is None else thresholds
    if bottom == 0 or top == 0:
        return "inverse-cone" if abs(top) > abs(bottom) else "upside-cone"
    if abs(wrap_deg(float(np.degrees(np.angle(top / bottom))))) > th.opposite_phase_deg:
        return "bi-conical"
    small, large = sorted((abs(bottom), abs(top)))
    if large - small <= th.cylindrical_tolerance * large:
        return "cylindrical"
    return "inverse-cone" if abs(top) > abs(bottom) else "upside-cone"


def node_height(bottom: complex, top: complex, z_bottom: float, z_top: float) -> float | None:
    """Height of least forward whirl on the rigid line through both planes [m], None if parallel.

    The forward 1X whirl at height ``z`` of a rigid basket is ``R_b + (R_t - R_b) s`` with
    ``s = (z - z_b) / L``; its magnitude is least at ``s = Re(R_b / (R_b - R_t))``: the node (pivot) of a
    conical whirl, ``z_b + L R_b / (R_b - R_t)`` when the ratio is real.

    Parameters
    ----------
    bottom, top : complex
        Forward 1X whirl components ``R_b``, ``R_t`` of the two planes [m].
    z_bottom, z_top : float
        Heights ``z_b``, ``z_t`` of the planes [m], ``L = z_t - z_b``.

    Examples
    --------
    >>> node_height(1.0, 2.0, 0.0, 0.46)  # top twice the bottom, in phase: node 0.46 m below the bottom
    -0.46
    """
    diff = bottom - top
    if abs(diff) <= 1e-12 * max(abs(bottom), abs(top)):
        return None
    return float(z_bottom + (z_top - z_bottom) * (bottom / diff).real)
