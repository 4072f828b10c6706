"""Figures from result objects: unbalance response (paper Figs. 9 and 12) and Campbell diagram.

Plot functions take existing axes (``ax=None`` / ``axes=None``: a new figure is made), return the
:class:`matplotlib.figure.Figure` and never call ``show()``. matplotlib is imported inside the
functions so that importing bench (and ``bench --help``) stays fast. Display units live here only:
responses in mm/(kg m), phases in degrees, frequencies in Hz.

References
----------
Campos & Nicoletti (2014), Figs. 9 and 12, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from bench.model.absorber import absorber_frequency_hz
from bench.model.eom import absorber_values
from bench.model.response import Campbell, UnbalanceResponse
from bench.plots.canvas import figure_of, new_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["LINESTYLES", "POINT_LABELS", "plot_campbell", "plot_unbalance_response"]

#: line style per point, as in the paper: A solid, B dashed, absorber dash-dotted
LINESTYLES = {"A": "-", "B": "--", "absorber": "-."}
#: legend label per point
POINT_LABELS = {"A": "point A (basket bottom)", "B": "point B (basket top)", "absorber": "CGa (relative)"}
_COLORS = {"A": "C0", "B": "C3", "absorber": "C2"}


def plot_unbalance_response(
    response: UnbalanceResponse,
    *,
    spin_hz: float | None = None,
    axes: Sequence[Axes] | None = None,
    title: str | None = None,
    xscale: Literal["linear", "log"] = "linear",
    mark_resonances: bool = True,
) -> Figure:
    """Unbalance response per unit unbalance and phase, the paper's Figs. 9 (4 DOF) and 12 (6 DOF).

    Parameters
    ----------
    response : UnbalanceResponse
        From :func:`bench.model.response.unbalance_response`.
    spin_hz : float, optional
        Operating spin marked by a dotted vertical line [Hz]; default the case's ``spin_hz``.
    axes : sequence of two matplotlib Axes, optional
        Panels (a) response and (b) phase; default a new figure with two stacked panels.
    title : str, optional
        Figure title (e.g. ``"Fig. 9: ..."``); default the case and formulation.
    xscale : {"linear", "log"}
        Abscissa scale; ``"log"`` spreads a low resonance (the 1.36 Hz suspension mode of Fig. 9) away
        from the left edge.
    mark_resonances : bool
        Mark each resonance in the sweep (:func:`bench.model.response.landmarks`) by a circle on the
        largest curve at it, labelled with its spin [Hz].

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    With a free absorber the abscissa is the frequency ratio ``phi'/omega_a`` [-], otherwise the spin
    frequency [Hz]; one abscissa only (no secondary axis). The response axis is logarithmic: the
    landmarks span about three decades.

    References
    ----------
    Campos & Nicoletti (2014), Figs. 9 and 12, DOI 10.1007/s40430-014-0161-1.
    """
    if axes is None:
        fig = new_figure((10.0, 7.0))
        ax_amp, ax_phase = fig.subplots(2, 1, sharex=True)
    else:
        ax_amp, ax_phase = axes
        fig = figure_of(ax_amp)
    params = response.params
    spin = params.spin_hz if spin_hz is None else float(spin_hz)
    ratio = response.frequency_ratio
    if ratio is None:
        x = response.spin_hz
        x_spin = spin
        xlabel = "spin frequency φ' [Hz]"
        spin_label = f"operating spin {spin:g} Hz"
    else:
        m_a, _, k_a, _ = absorber_values(params)
        omega_a = absorber_frequency_hz(k_a, m_a)
        x = ratio
        x_spin = spin / omega_a
        xlabel = "frequency ratio φ'/ω_a [-]"
        spin_label = f"operating spin {spin:g} Hz (φ'/ω_a = {x_spin:.2f}, ω_a = {omega_a:.1f} Hz)"
    for point in response.points:
        style = {"linestyle": LINESTYLES[point], "color": _COLORS[point], "label": POINT_LABELS[point]}
        ax_amp.plot(x, 1e3 * response.amplitude(point), **style)
        ax_phase.plot(x, response.phase_deg(point), **style)
    if mark_resonances:
        _mark_resonances(ax_amp, response, x)
    for ax in (ax_amp, ax_phase):
        ax.axvline(x_spin, color="0.3", linestyle=":", linewidth=1.2, label=spin_label)
        ax.grid(True, which="major", alpha=0.5)
        ax.set_xscale(xscale)
        ax.set_xlim(float(x[0]), float(x[-1]))
    ax_amp.set_yscale("log")
    top = max(float(np.max(1e3 * response.amplitude(point))) for point in response.points)
    ax_amp.set_ylim(bottom=max(ax_amp.get_ylim()[0], top * 1e-4))  # four decades below the peak
    ax_amp.grid(True, which="minor", alpha=0.2)
    ax_amp.set_ylabel("response per unbalance [mm/(kg m)]")
    ax_amp.set_title("(a) response per unbalance unit", loc="left", fontsize="medium")
    # beside the panels, not over the curves (they fill the panel from one resonance to the next)
    ax_amp.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", frameon=False)
    ax_phase.set_ylabel("phase [deg]")
    ax_phase.set_xlabel(xlabel)
    ax_phase.set_title("(b) phase of x relative to the unbalance force", loc="left", fontsize="medium")
    lo, hi = ax_phase.get_ylim()
    ax_phase.set_yticks(np.arange(90.0 * np.ceil(lo / 90.0), hi + 1.0, 90.0))
    fig.suptitle(
        title
        if title is not None
        else f"Unbalance response: case {params.name!r} ({response.formulation} formulation)"
    )
    return fig


def _mark_resonances(ax: Axes, response: UnbalanceResponse, x: NDArray) -> None:
    """A circle at each resonance on the largest response there, labelled with its spin [Hz]."""
    from bench.model.response import landmarks

    resonances = landmarks(response).resonances_hz
    for k, f in enumerate(resonances):
        i = int(np.argmin(np.abs(response.spin_hz - f)))
        peak = max(float(1e3 * response.amplitude(point)[i]) for point in response.points)
        ax.plot(
            [float(x[i])],
            [peak],
            linestyle="none",
            marker="o",
            markersize=9,
            markerfacecolor="none",
            markeredgecolor="k",
            label="resonance" if k == 0 else "_nolegend_",
        )
        ax.annotate(
            f"{f:.2f} Hz",
            (float(x[i]), peak),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize="small",
        )


def plot_campbell(campbell: Campbell, *, ax: Axes | None = None, title: str | None = None) -> Figure:
    """Campbell diagram: damped natural frequencies versus spin, with the 1X line and critical speeds.

    Parameters
    ----------
    campbell : Campbell
        From :func:`bench.model.response.campbell`.
    ax : matplotlib Axes, optional
        Where to draw; default a new figure.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Forward-whirl branches are solid, backward ones dashed; critical speeds (forward modes crossing
    the 1X line) are marked with circles.
    """
    if ax is None:
        fig = new_figure((7.5, 5.5))
        ax = fig.subplots()
    else:
        fig = figure_of(ax)
    s = campbell.spin_hz
    freq = campbell.frequency_hz
    for k in range(freq.shape[1]):
        forward = np.where(campbell.forward[:, k], freq[:, k], np.nan)
        backward = np.where(campbell.forward[:, k], np.nan, freq[:, k])
        first = k == 0
        ax.plot(s, forward, color="C0", linestyle="-", label="forward whirl" if first else "_nolegend_")
        ax.plot(s, backward, color="C3", linestyle="--", label="backward whirl" if first else "_nolegend_")
    ax.plot(s, s, color="k", linestyle=":", label="1X (spin)")
    critical = campbell.critical_speeds_hz()
    if critical:
        ax.plot(
            critical,
            critical,
            linestyle="none",
            marker="o",
            markerfacecolor="none",
            markeredgecolor="k",
            label="critical speeds: " + ", ".join(f"{c:.2f}" for c in critical) + " Hz",
        )
    top = np.nanmax(freq) if np.isfinite(freq).any() else float(s[-1])
    ax.set_xlim(float(s[0]), float(s[-1]))
    ax.set_ylim(0.0, 1.1 * max(float(top), float(s[-1])))
    ax.set_xlabel("spin frequency φ' [Hz]")
    ax.set_ylabel("damped natural frequency [Hz]")
    ax.grid(True, alpha=0.5)
    ax.legend(loc="upper left", fontsize="small")
    if title:
        ax.set_title(title)
    return fig
