"""Figures of an absorber design: reductions at both planes and rod stress versus rod length.

The design problem of the paper's sections 8-9 on one page: how much the orbit at the basket top (B) and
bottom (A) shrinks against the mistuned machine, and how hard the rods are bent, as the rod length (and so
the absorber frequency, Eq. 26) changes; lengths whose stress stays below yield / safety factor are shaded,
the paper's 95 mm (worked) and 105 mm (collapsed, Fig. 10) rods are marked, and the chosen design too.
matplotlib is imported lazily; display units (mm, %, MPa) live here only.

References
----------
Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), Fig. 10, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from bench.design import Design
from bench.plots.canvas import panels

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["PAPER_RODS_MM", "plot_design"]

#: the paper's rod lengths [mm] and what happened to them (section 8)
PAPER_RODS_MM = {95.0: "paper: 95 mm (worked)", 105.0: "paper: 105 mm (collapsed, Fig. 10)"}
#: the paper's rod set: number of rods and diameter [m] (section 2); its lengths are marked only for it
PAPER_ROD_SET = (8, 0.0025)
_FEASIBLE: dict[str, Any] = {"color": "C2", "alpha": 0.12}


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges ``[i, j]`` of consecutive True values."""
    runs, start = [], None
    for i, flag in enumerate(mask):
        if flag and start is None:
            start = i
        if not flag and start is not None:
            runs.append((start, i - 1))
            start = None
    if start is not None:
        runs.append((start, len(mask) - 1))
    return runs


def plot_design(design: Design, *, axes: Sequence[Axes] | None = None) -> Figure:
    """Reduction at the top and bottom planes and rod stress versus rod length, feasible region shaded.

    Parameters
    ----------
    design : Design
        From :func:`bench.design.design_absorber`; its ``curve`` holds the linear metrics over the
        searched rod lengths with the other variables at the chosen values.
    axes : sequence of two matplotlib Axes, optional
        Panels (a) reductions and (b) rod stress; default a new figure with two stacked panels.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    A top axis gives the frequency ratio ``phi'/omega_a`` of each length. The reference of the reductions
    is the mistuned machine at the same unbalance and spin (or the design's ``reference``).

    References
    ----------
    Campos & Nicoletti (2014), sections 8-9, DOI 10.1007/s40430-014-0161-1.
    """
    fig, (ax_red, ax_stress) = panels(axes, 2, (7.5, 7.0), rows=2, sharex=True)
    c = design.curve
    length_mm = 1e3 * c.rod_length
    chosen_mm = 1e3 * design.params.rod_length
    ax_red.plot(length_mm, 100.0 * c.reduction_B, color="C3", linestyle="--", label="top plane (B)")
    ax_red.plot(length_mm, 100.0 * c.reduction_A, color="C0", linestyle="-", label="bottom plane (A)")
    ax_stress.plot(length_mm, c.rod_stress / 1e6, color="k", label="rod stress")
    ax_stress.axhline(
        design.allowable_stress / 1e6,
        color="C1",
        linestyle="-.",
        label=f"yield / {design.safety_factor:g} = {design.allowable_stress / 1e6:.0f} MPa",
    )
    ax_stress.axhline(
        design.yield_strength / 1e6,
        color="C1",
        linestyle=":",
        label=f"yield {design.yield_strength / 1e6:.0f} MPa",
    )
    for k, (i, j) in enumerate(_runs(np.asarray(c.feasible, dtype=bool))):
        for ax in (ax_red, ax_stress):
            ax.axvspan(
                length_mm[i], length_mm[j], **_FEASIBLE, label="feasible" if k == 0 and ax is ax_red else None
            )
    lo, hi = float(length_mm[0]), float(length_mm[-1])
    p = design.params
    paper_rods = p.n_rods == PAPER_ROD_SET[0] and abs(p.rod_diameter - PAPER_ROD_SET[1]) < 1e-9
    for mm, label in PAPER_RODS_MM.items():
        if paper_rods and lo <= mm <= hi:  # the paper's lengths mean something only for its rods
            for ax in (ax_red, ax_stress):
                ax.axvline(mm, color="0.4", linestyle=":", linewidth=1.2)
            ax_red.annotate(
                label,
                (mm, 1.0),
                xycoords=("data", "axes fraction"),
                rotation=90,
                va="top",
                ha="right",
                fontsize="small",
            )
    for ax in (ax_red, ax_stress):
        ax.axvline(
            chosen_mm, color="C2", linewidth=1.5, label=f"chosen {chosen_mm:.1f} mm" if ax is ax_red else None
        )
        ax.grid(True, alpha=0.5)
        ax.set_xlim(lo, hi)
    finite = c.rod_stress[np.isfinite(c.rod_stress)]
    if finite.size:  # the stress soars past the second resonance: keep the yield region readable
        top_stress = max(1.15 * design.yield_strength, min(float(finite.max()), 2.0 * design.yield_strength))
        ax_stress.set_ylim(0.0, top_stress / 1e6)
    reduction = np.concatenate([c.reduction_A, c.reduction_B])
    ax_red.set_ylim(max(-100.0, 100.0 * float(np.nanmin(reduction)) - 5.0), 100.0)
    ax_red.set_ylabel("orbit reduction vs mistuned [%]")
    ax_red.set_title("(a) orbit reduction at the basket planes", loc="left", fontsize="medium")
    ax_red.legend(loc="lower left", fontsize="small")
    ax_stress.set_ylabel("rod bending stress [MPa]")
    ax_stress.set_xlabel("rod length [mm]")
    ax_stress.set_title(
        f"(b) rod stress at {1e3 * design.params.m_D:g} g unbalance", loc="left", fontsize="medium"
    )
    ax_stress.legend(loc="upper left", fontsize="small")
    spin = design.params.spin_hz
    ratio = spin / c.omega_a_hz  # phi'/omega_a grows as l^1.5 (Eq. 26)
    if np.all(np.diff(ratio) > 0):

        def to_ratio(mm: Any) -> Any:
            return np.interp(mm, length_mm, ratio)

        def to_length(r: Any) -> Any:
            return np.interp(r, ratio, length_mm)

        top = ax_red.secondary_xaxis("top", functions=(to_ratio, to_length))
        top.set_xlabel("frequency ratio φ'/ω_a [-]")
    p = design.params
    fig.suptitle(
        f"Absorber design ({design.target}): {p.n_rods} rods of {1e3 * p.rod_diameter:g} mm, "
        f"m_a = {p.m_a:g} kg, d_a = {p.d_a:g} N s/m, spin {spin:g} Hz"
    )
    return fig
