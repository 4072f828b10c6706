"""Two runs' orbits overlaid per plane (the paper's Fig. 8 against Fig. 11), in mm with equal aspect.

matplotlib is imported inside the function; the figure is returned, never shown.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from bench.plots.canvas import finish_orbit_axes, panels
from bench.plots.orbits import PLANE_TITLES
from bench.signal.orbits import Orbits

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_comparison"]


def plot_comparison(
    baseline: Orbits,
    candidate: Orbits,
    *,
    labels: tuple[str, str] = ("baseline", "candidate"),
    axes: Sequence[Axes] | None = None,
    revolutions: float = 3.0,
    title: str | None = None,
) -> Figure:
    """Per plane, the baseline and candidate orbits overlaid: 1X ellipses thick and light, direct orbits
    thin and dashed over them (on clean records the two coincide), the 1X semi-majors in the title.

    Parameters
    ----------
    baseline, candidate : Orbits
        From :func:`bench.signal.pipeline.record_orbits`.
    labels : (str, str)
        Legend names of the two runs.
    axes : sequence of Axes, optional
        One per shared plane; default a new figure with the planes side by side.
    revolutions : float
        Revolutions of each direct orbit drawn [-].
    title : str, optional
        Figure title.
    """
    planes = [p for p in ("bottom", "top") if p in baseline.planes and p in candidate.planes]
    fig, axes = panels(axes, len(planes), (5.0 * len(planes) + 3.2, 5.2))
    limit = 0.0
    for ax, plane in zip(axes, planes, strict=True):
        for orbits, label, color in ((baseline, labels[0], "C3"), (candidate, labels[1], "C0")):
            orbit = orbits.planes[plane]
            n = min(len(orbits.time), int(revolutions * len(orbits.time) / max(1e-9, _revs(orbits))))
            direct = 1e3 * orbit.direct[: max(n, 2)]
            direct = direct - direct.mean(axis=0)
            path = 1e3 * orbit.ellipse.path()
            ax.plot(
                path[:, 0], path[:, 1], color=color, linewidth=2.4, alpha=0.45, label=f"{label}: 1X ellipse"
            )
            ax.plot(direct[:, 0], direct[:, 1], color=color, linewidth=0.9, linestyle="--",
                    label=f"{label}: direct orbit")  # fmt: skip
            limit = max(limit, float(np.max(np.abs(path))), float(np.max(np.abs(direct))))
        b, c = baseline.planes[plane].semi_major, candidate.planes[plane].semi_major
        red = 100.0 * (1.0 - c / b)
        ax.set_title(
            f"{PLANE_TITLES.get(plane, plane)}\n1X {1e3 * b:.2f} -> {1e3 * c:.2f} mm, reduction {red:.0f} %",
            fontsize="medium",
        )
    finish_orbit_axes(axes, limit)
    if title is not None:
        fig.suptitle(title)
    return fig


def _revs(orbits: Orbits) -> float:
    """Revolutions in the kept window [-]."""
    if orbits.time.size < 2:
        return 1.0
    return float((orbits.time[-1] - orbits.time[0]) * orbits.speed_hz)
