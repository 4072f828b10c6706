"""The fit figure: measured vs fitted 1X orbits per run and plane, and the profile of each free parameter.

Orbit panels (one column per run, the bottom plane above the top one) in mm with equal aspect: the
measured 1X ellipse (solid) and the fitted case's (dashed), each with a dot at the phase origin so the
phase between the planes shows; the fitted ellipse is in the measurement's phase reference
(:mod:`bench.fit.overlay`). Profile panels: the rise of the chi-square above its minimum against the
parameter, the 3.84 line and the 95 % interval. Legends sit outside the panels. matplotlib is imported
lazily; the figure is returned, never shown.

References
----------
Campos & Nicoletti (2014), Figs. 8 and 11, DOI 10.1007/s40430-014-0161-1. Venzon & Moolgavkar (1988),
Appl. Statist. 37:87-94 (profile likelihood).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bench.plots.canvas import figure_of, new_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from bench.fit.overlay import OrbitOverlay
    from bench.fit.result import FitResult

__all__ = ["plot_fit", "plot_fit_orbits", "plot_profiles"]

#: display unit and factor from SI of the parameter kinds shown in another unit than SI
_DISPLAY = {"length": ("mm", 1e3), "stress": ("GPa", 1e-9)}
_PLANE_NAMES = {"bottom": "bottom (A)", "top": "top (B)"}


def _unit(key: str) -> tuple[str, float]:
    from bench.cases import KINDS, UNITS

    return _DISPLAY.get(KINDS.get(key, ""), (UNITS.get(key, ""), 1.0))


def _path(x: complex, y: complex, n: int = 181) -> np.ndarray:
    """Points of the 1X ellipse ``Re((x, y) e^{j theta})`` [mm], shape (n, 2)."""
    e = np.exp(1j * np.linspace(0.0, 2.0 * np.pi, n))
    return 1e3 * np.stack([(x * e).real, (y * e).real], axis=1)


def plot_fit_orbits(overlays: Sequence[OrbitOverlay], *, axes: Sequence[Axes] | None = None) -> Figure:
    """Measured vs fitted 1X ellipses [mm], one column per run, bottom plane above top.

    Parameters
    ----------
    overlays : sequence of OrbitOverlay
        From :func:`bench.fit.overlay.orbit_overlays`.
    axes : sequence of matplotlib Axes, optional
        ``2 * len(overlays)`` axes, ordered run by run (bottom, top); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(overlays)
    if axes is None:
        fig = new_figure((max(3.0 * n, 4.0), 6.4))
        grid = fig.subplots(2, n, squeeze=False)
        axes = [grid[row, col] for col in range(n) for row in range(2)]
    else:
        fig = figure_of(axes[0])
    _orbits_into(list(axes), overlays)
    return fig


def _orbits_into(axes: list[Axes], overlays: Sequence[OrbitOverlay]) -> None:
    if len(axes) != 2 * len(overlays):
        raise ValueError(f"need {2 * len(overlays)} axes, got {len(axes)}")
    for col, ov in enumerate(overlays):
        pair = axes[2 * col : 2 * col + 2]
        limit = 0.0
        for ax, plane in zip(pair, ("bottom", "top"), strict=True):
            for data, style, label in ((ov.measured, "-", "measured 1X"), (ov.fitted, "--", "fitted case")):
                pts = _path(*data[plane])
                color = "C0" if style == "-" else "C3"
                ax.plot(pts[:, 0], pts[:, 1], linestyle=style, color=color, linewidth=1.8, label=label)
                ax.plot(pts[0, 0], pts[0, 1], marker="o", color=color, markersize=4, linestyle="none")
                limit = max(limit, float(np.max(np.abs(pts))))
            title = f"{Path(ov.source).name}\n{ov.spin_hz:.2f} Hz, {_PLANE_NAMES[plane]}"
            ax.set_title(title, fontsize="small")
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("y [mm]")
            ax.grid(True, alpha=0.4)
        for ax in pair:
            ax.set_xlim(-1.15 * limit, 1.15 * limit)
            ax.set_ylim(-1.15 * limit, 1.15 * limit)
            ax.set_aspect("equal", adjustable="box")
            ax.tick_params(labelsize="small")


def plot_profiles(result: FitResult, *, axes: Sequence[Axes] | None = None) -> Figure:
    """Profile of each free parameter: chi-square rise vs value, the threshold and the 95 % interval.

    Parameters
    ----------
    result : FitResult
        A fit with profiles (``fit(..., profiles=True)``).
    axes : sequence of matplotlib Axes, optional
        One per profiled parameter; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    keys = list(result.profiles)
    if axes is None:
        fig = new_figure((max(3.6 * len(keys), 4.0), 3.4))
        axes = list(np.atleast_1d(fig.subplots(1, max(len(keys), 1))).ravel())
    axes = list(axes)
    if len(axes) < len(keys):
        raise ValueError(f"need {len(keys)} axes, got {len(axes)}")
    for ax, key in zip(axes, keys, strict=False):
        _profile_into(ax, result, key)
    return figure_of(axes[0])


def _profile_into(ax: Axes, result: FitResult, key: str) -> None:
    prof, est = result.profiles[key], result.parameters[key]
    unit, factor = _unit(key)
    x = factor * prof.values
    rise = prof.chi2 - result.chi2
    ax.plot(x, rise, marker=".", color="C0", linewidth=1.4, label="profile (points visited)")
    ax.axhline(
        prof.threshold, color="0.3", linestyle=":", linewidth=1.2, label=f"{prof.threshold:.2f} (95 %)"
    )
    if est.identifiable and prof.ci95 is not None:
        lo, hi = (factor * v for v in prof.ci95)
        ax.axvspan(lo, hi, color="C2", alpha=0.15, label="95 % interval")
        status = f"[{lo:.6g}, {hi:.6g}] {unit}"
    else:
        status = "not identifiable"
    ax.axvline(factor * est.estimate, color="C3", linewidth=1.0, label="estimate")
    ax.set_xlabel(f"{key} [{unit}]")
    ax.set_ylabel("chi-square rise [1]")
    ax.set_title(f"{key}: {status}", fontsize="small")
    ax.set_ylim(bottom=min(0.0, float(np.min(rise))) - 0.2, top=max(2.0 * prof.threshold, 1.0))
    ax.grid(True, alpha=0.4)
    ax.tick_params(labelsize="small")
    ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 5), useOffset=False)


def _legend(target: Figure | SubFigure, ax: Axes) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        target.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize="small")


def plot_fit(result: FitResult, overlays: Sequence[OrbitOverlay] = (), *, title: str | None = None) -> Figure:
    """The whole fit figure: orbit panels of the runs with records, then the profiles.

    Parameters
    ----------
    result : FitResult
        The fit.
    overlays : sequence of OrbitOverlay
        Measured vs fitted amplitudes (:func:`bench.fit.overlay.orbit_overlays`); none for notebook
        runs, whose figure then holds the profiles only.
    title : str, optional
        Figure title; default the free parameters and the reduced chi-square.

    Returns
    -------
    matplotlib.figure.Figure

    References
    ----------
    Campos & Nicoletti (2014), Figs. 8 and 11, DOI 10.1007/s40430-014-0161-1.
    """
    n, n_prof = len(overlays), max(len(result.profiles), 1)
    width = max(3.0 * n, 3.6 * n_prof, 6.0)
    height = (6.6 if n else 0.0) + 3.6
    fig = new_figure((width, height))
    target: Figure | SubFigure = fig
    if n:
        top, target = np.asarray(fig.subfigures(2, 1, height_ratios=[6.6, 3.6])).ravel()
        grid = top.subplots(2, n, squeeze=False)
        orbit_axes = [grid[row, col] for col in range(n) for row in range(2)]
        _orbits_into(orbit_axes, overlays)
        _legend(top, orbit_axes[0])
    prof_axes = list(np.atleast_1d(target.subplots(1, n_prof)).ravel())
    for ax, key in zip(prof_axes, result.profiles, strict=False):
        _profile_into(ax, result, key)
    if result.profiles:
        _legend(target, prof_axes[0])
    state = "" if result.converged else ", NOT CONVERGED"
    fig.suptitle(
        title if title is not None
        else f"fit of {', '.join(result.free)}: chi2_reduced {result.chi2_reduced:.3g}{state}"
    )  # fmt: skip
    return fig
