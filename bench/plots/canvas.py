"""Figures outside pyplot (no GUI backend, nothing to close; ``savefig`` uses Agg), shared by the plots."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["figure_of", "finish_orbit_axes", "new_figure", "panels"]


def new_figure(size: tuple[float, float]) -> Figure:
    """A new constrained-layout figure of ``size`` inches."""
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def figure_of(ax: Axes) -> Figure:
    """The root figure the axes belong to.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes placed in a figure (possibly in a subfigure).

    Raises
    ------
    ValueError
        If the axes belong to no figure.
    """
    fig = ax.get_figure(root=True)
    if fig is None:
        raise ValueError("the axes belong to no figure")
    return fig


def panels(
    axes: Sequence[Axes] | None, n: int, size: tuple[float, float], *, rows: int = 1, sharex: bool = False
) -> tuple[Figure, list[Axes]]:
    """The caller's ``n`` axes and their figure, or a new figure with ``n`` panels in ``rows`` rows.

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes or None
        The caller's axes, exactly ``n`` of them; None to make a new figure.
    n : int
        Number of panels.
    size : tuple of float
        ``(width, height)`` of a new figure [in].
    rows : int, optional
        Rows of a new figure's grid (``n // rows`` columns).
    sharex : bool, optional
        Whether a new figure's panels share the x axis.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : list of matplotlib.axes.Axes

    Raises
    ------
    ValueError
        If ``axes`` is not None and does not hold ``n`` axes.
    """
    if axes is None:
        fig = new_figure(size)
        return fig, list(np.atleast_1d(fig.subplots(rows, n // rows, sharex=sharex)).ravel())
    axes = list(axes)
    if len(axes) != n:
        raise ValueError(f"need {n} axes, got {len(axes)}")
    return figure_of(axes[0]), axes


def finish_orbit_axes(axes: Sequence[Axes], limit: float) -> None:
    """Orbit panels: x/y in mm, grid, the same limits ``+-1.15 limit`` [mm], equal aspect, one legend.

    The legend (the last panel's entries, the same in every panel) stands outside the panels, at the right
    of the last one, so that it covers no orbit (and the layout keeps every label on the canvas).

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes
        The orbit panels, already drawn in mm.
    limit : float
        The largest excursion shown over all panels [mm].
    """
    for ax in axes:
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.grid(True, alpha=0.4)
        ax.set_xlim(-1.15 * limit, 1.15 * limit)
        ax.set_ylim(-1.15 * limit, 1.15 * limit)
        ax.set_aspect("equal", adjustable="box")
    if axes:
        axes[-1].legend(loc="center left", bbox_to_anchor=(1.03, 0.5), fontsize="small", frameon=False)
