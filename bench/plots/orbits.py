"""The paper's orbit figure (Figs. 8 and 11) from :class:`~bench.signal.orbits.Orbits`.

Both planes side by side in mm with equal aspect: the direct orbit (thin), the 1X ellipse (thick) with an
arrow giving its precession, and for simulated records the ground truth dashed. matplotlib is imported
inside the function; the figure is returned, never shown.

References
----------
Campos & Nicoletti (2014), Figs. 8 and 11, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from bench.plots.canvas import finish_orbit_axes, panels
from bench.signal.orbits import Orbits, PlaneOrbit

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["PLANE_TITLES", "plot_orbits", "plot_paper_orbits"]

#: panel title per plane, in the paper's point names
PLANE_TITLES = {"bottom": "bottom plane (point A)", "top": "top plane (point B)"}
#: revolutions of the direct orbit drawn at most (long records would draw a solid blot)
DEFAULT_REVOLUTIONS = 10


def _span(orbits: Orbits, revolutions: float) -> slice:
    n = orbits.time.shape[0]
    if orbits.time.size < 2:
        return slice(0, n)
    per_rev = 1.0 / (orbits.speed_hz * (orbits.time[1] - orbits.time[0]))
    return slice(0, min(n, int(np.ceil(revolutions * per_rev)) + 1))


def _arrow(ax: Axes, orbit: PlaneOrbit, color: str) -> None:
    """Arrow along the 1X ellipse in the direction of motion (the precession), at the major axis."""
    e = orbit.ellipse
    theta0 = (np.angle(e.backward) - np.angle(e.forward)) / 2.0  # at the end of the major axis
    z0 = e.forward * np.exp(1j * theta0) + e.backward * np.exp(-1j * theta0)
    z1 = e.forward * np.exp(1j * (theta0 + 0.35)) + e.backward * np.exp(-1j * (theta0 + 0.35))
    ax.annotate(
        "",
        xy=(1e3 * z1.real, 1e3 * z1.imag),
        xytext=(1e3 * z0.real, 1e3 * z0.imag),
        arrowprops={"arrowstyle": "-|>", "color": color, "linewidth": 2.0, "mutation_scale": 16},
    )


def plot_orbits(
    orbits: Orbits,
    *,
    axes: Sequence[Axes] | None = None,
    revolutions: float = DEFAULT_REVOLUTIONS,
    title: str | None = None,
) -> Figure:
    """Orbits of the bottom and top planes side by side, as the paper's Figs. 8 and 11.

    Parameters
    ----------
    orbits : Orbits
        From :func:`bench.signal.pipeline.record_orbits`.
    axes : sequence of matplotlib Axes, optional
        One per plane of ``orbits``; default a new figure with the panels side by side.
    revolutions : float
        The direct orbit (and the truth) is drawn over at most this many revolutions from the start of
        the kept window [-].
    title : str, optional
        Figure title; default the speed and whirl mode.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Direct orbit: thin line; 1X ellipse: thick line, its precession by an arrow; truth (simulated
    records): dashed. Orbits in mm, equal aspect, the same limits in both panels.
    """
    planes = list(orbits.planes)
    fig, axes = panels(axes, len(planes), (5.0 * len(planes) + 2.2, 5.2))
    span = _span(orbits, revolutions)
    limit = 0.0
    for ax, plane in zip(axes, planes, strict=True):
        orbit = orbits.planes[plane]
        direct = 1e3 * orbit.direct[span]
        centre = direct.mean(axis=0)
        ax.plot(
            direct[:, 0] - centre[0],
            direct[:, 1] - centre[1],
            color="0.55",
            linewidth=0.8,
            label="direct orbit",
        )
        path = 1e3 * orbit.ellipse.path()
        ax.plot(
            path[:, 0],
            path[:, 1],
            color="C0",
            linewidth=2.2,
            label=f"1X ellipse ({orbit.ellipse.precession})",
        )
        _arrow(ax, orbit, "C0")
        limit = max(limit, float(np.max(np.abs(path))), float(np.max(np.abs(direct - centre))))
        if orbits.truth is not None and plane in orbits.truth:
            truth = 1e3 * orbits.truth[plane][span]
            truth = truth - truth.mean(axis=0)
            ax.plot(
                truth[:, 0],
                truth[:, 1],
                color="C3",
                linestyle="--",
                linewidth=1.2,
                label="truth (simulation)",
            )
            limit = max(limit, float(np.max(np.abs(truth))))
        ax.plot([0.0], [0.0], marker="+", color="0.2", linestyle="none")
        size = f"{1e3 * orbit.semi_major:.3f} x {1e3 * orbit.semi_minor:.3f} mm"
        ax.set_title(f"{PLANE_TITLES.get(plane, plane)}: {size}", fontsize="medium")
    finish_orbit_axes(axes, limit)
    mode = f", whirl: {orbits.whirl_mode}" if orbits.whirl_mode else ""
    fig.suptitle(title if title is not None else f"Orbits at {orbits.speed_hz:.3f} Hz{mode}")
    return fig


def plot_paper_orbits(
    runs: Mapping[str, Orbits],
    *,
    axes: Sequence[Axes] | None = None,
    title: str | None = None,
    markers_per_revolution: int = 24,
) -> Figure:
    """The paper's layout of Figs. 8 and 11: one panel per run, both planes in it.

    Lines are the model (a simulated record's ground truth; the 1X ellipse when there is none),
    markers the measured orbit over one revolution: point A (bottom) solid line and circles, point B
    (top) dashed line and squares, as in the paper's legends.

    Parameters
    ----------
    runs : mapping
        Panel title (e.g. ``"(a) 250 g unbalance"``) -> orbits.
    axes : sequence of Axes, optional
        One per run; default a new figure with the panels side by side.
    title : str, optional
        Figure title.
    markers_per_revolution : int
        Measured points drawn over the revolution [-].
    """
    fig, axes = panels(axes, len(runs), (5.2 * len(runs) + 2.2, 5.4))
    style = {"bottom": ("C0", "-", "o", "point A"), "top": ("C3", "--", "s", "point B")}
    limit = 0.0
    for ax, (label, orbits) in zip(axes, runs.items(), strict=True):
        span = _span(orbits, 1.0)
        for plane, orbit in orbits.planes.items():
            color, line, marker, name = style.get(plane, ("C2", ":", "^", plane))
            if orbits.truth is not None and plane in orbits.truth:
                model = 1e3 * orbits.truth[plane][span]
                model = model - model.mean(axis=0)
                kind = "model"
            else:
                model = 1e3 * orbit.ellipse.path()
                kind = "1X fit"
            ax.plot(
                model[:, 0], model[:, 1], color=color, linestyle=line, linewidth=1.6, label=f"{name} ({kind})"
            )
            measured = 1e3 * orbit.direct[span]
            measured = measured - measured.mean(axis=0)
            step = max(1, len(measured) // markers_per_revolution)
            ax.plot(
                measured[::step, 0],
                measured[::step, 1],
                linestyle="none",
                marker=marker,
                markerfacecolor="none",
                color=color,
                label=f"{name} (virtual test)" if orbits.truth is not None else f"{name} (measured)",
            )
            limit = max(limit, float(np.max(np.abs(model))), float(np.max(np.abs(measured))))
        ax.set_title(label, fontsize="medium")
    finish_orbit_axes(axes, limit)
    if title is not None:
        fig.suptitle(title)
    return fig
