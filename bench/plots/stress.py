"""Rod bending stress of absorbers against the yield strength (the collapse of the paper's Fig. 10).

matplotlib is imported inside the function; the figure is returned, never shown.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bench.plots.canvas import panels

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_rod_stress"]


def plot_rod_stress(
    curves: Mapping[str, tuple[NDArray, NDArray]],
    yield_strength: float,
    *,
    spin_hz: float | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """Rod stress versus spin, one line per absorber and unbalance, with the yield strength.

    Parameters
    ----------
    curves : mapping
        Label -> ``(spin_hz, stress)`` arrays [Hz], [Pa].
    yield_strength : float
        Drawn as a horizontal line [Pa].
    spin_hz : float, optional
        Operating spin marked by a dotted vertical line [Hz].
    ax : Axes, optional
    title : str, optional
    """
    fig, (ax,) = panels(None if ax is None else [ax], 1, (7.5, 4.8))
    styles = ["-", "--", "-.", ":"]
    for i, (label, (f, s)) in enumerate(curves.items()):
        ax.plot(f, np.asarray(s) * 1e-6, linestyle=styles[i % len(styles)], color=f"C{i // 2}", label=label)
    ax.axhline(
        yield_strength * 1e-6, color="k", linewidth=1.5, label=f"yield {yield_strength * 1e-6:.0f} MPa"
    )
    if spin_hz is not None:
        ax.axvline(spin_hz, color="0.3", linestyle=":", label=f"spin {spin_hz:g} Hz")
    ax.set_xlabel("spin frequency [Hz]")
    ax.set_ylabel("rod bending stress [MPa]")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(title if title is not None else "Absorber rod stress (steady state, linear model)")
    return fig
