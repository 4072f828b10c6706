"""Order-tracking figures from :class:`~bench.signal.track.Track`: Bode, polar, cascade.

What machinery engineers expect of a run-up or coast-down (ADRE/System 1 style): the 1X semi-major axis
and phase of each plane versus speed (Bode), the forward 1X as a polar (Nyquist) plot, and a cascade of
the spectrum versus speed with the 1X and 2X order lines. The model's steady-state curve can be overlaid
on the Bode plot. Every function takes ``ax=None`` (or ``axes``), returns the figure and never shows it;
matplotlib is imported lazily.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1. Bently & Hatch, *Fundamentals of Rotating
Machinery Diagnostics* (2002), ch. 6 (Bode and polar plots). ``docs/orbits.md`` ("Order tracking").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bench.plots.canvas import figure_of, new_figure, panels
from bench.signal.track import Track

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_bode", "plot_cascade", "plot_polar", "plot_track"]

PLANE_LABELS = {"bottom": "bottom (A)", "top": "top (B)"}


def plot_bode(
    track: Track,
    *,
    axes: Sequence[Axes] | None = None,
    model: Mapping[str, tuple[NDArray, NDArray]] | None = None,
) -> Figure:
    """Bode plot: 1X semi-major axis [mm] and phase [deg] of each plane versus speed [Hz].

    Parameters
    ----------
    track : Track
        From :func:`bench.signal.track.track_record`.
    axes : sequence of two Axes, optional
        Amplitude and phase axes; None for a new figure.
    model : mapping, optional
        Plane -> (speed [Hz], semi-major [m]) of a steady-state model curve, drawn dashed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (amp, pha) = panels(axes, 2, (7.0, 5.5), rows=2, sharex=True)
    for plane, p in track.planes.items():
        (line,) = amp.plot(
            track.speed_hz, 1e3 * p.semi_major, label=f"{PLANE_LABELS.get(plane, plane)} tracked"
        )
        if model is not None and plane in model:
            f, a = model[plane]
            amp.plot(
                f, 1e3 * np.asarray(a), "--", color=line.get_color(), label=f"{plane} model steady state"
            )
        pha.plot(track.speed_hz, p.phase_deg, color=line.get_color(), label=PLANE_LABELS.get(plane, plane))
    amp.set_ylabel("1X semi-major axis [mm]")
    amp.legend(loc="best", fontsize="small")
    amp.grid(True, alpha=0.3)
    pha.set_xlabel("speed [Hz]")
    pha.set_ylabel("forward 1X phase vs bottom-x [deg]")
    pha.grid(True, alpha=0.3)
    return fig


def plot_polar(track: Track, *, ax: Axes | None = None) -> Figure:
    """Polar (Nyquist) plot of each plane's forward 1X component [mm], relative to the bottom-x 1X phase.

    Parameters
    ----------
    track : Track
        From :func:`bench.signal.track.track_record`.
    ax : Axes, optional
        Cartesian axes to draw in; None for a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (axis,) = panels(None if ax is None else [ax], 1, (5.5, 5.0))
    for plane, p in track.planes.items():
        z = np.abs(p.forward) * np.exp(1j * np.radians(p.phase_deg))
        axis.plot(1e3 * z.real, 1e3 * z.imag, label=PLANE_LABELS.get(plane, plane))
        axis.plot(1e3 * z.real[:1], 1e3 * z.imag[:1], "o", color=axis.lines[-1].get_color())
    axis.set_aspect("equal", adjustable="datalim")
    axis.axhline(0.0, color="0.7", linewidth=0.8)
    axis.axvline(0.0, color="0.7", linewidth=0.8)
    axis.set_xlabel("forward 1X, in phase [mm]")
    axis.set_ylabel("forward 1X, quadrature [mm]")
    axis.set_title("polar (dot: first tracked speed)")
    axis.legend(loc="best", fontsize="small")
    return fig


def plot_cascade(
    acc: NDArray, sample_rate: float, track: Track, *, ax: Axes | None = None, f_max: float | None = None
) -> Figure:
    """Cascade (waterfall seen from above): the acceleration spectrum versus speed, 1X and 2X order lines.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2] (the power of all channels is summed).
    sample_rate : float
        [Hz].
    track : Track
        Gives the speed of each frame and the order lines.
    ax : Axes, optional
        Axes to draw in; None for a new figure.
    f_max : float, optional
        Highest frequency shown [Hz]; default 3.5 times the top speed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (axis,) = panels(None if ax is None else [ax], 1, (7.0, 5.0))
    n = acc.shape[0]
    nper = min(n, int(2 * sample_rate))
    hop = max(1, nper // 4)
    starts = np.arange(0, n - nper + 1, hop)
    speed_at = track.speed.sample_speed_hz[starts + nper // 2]
    tracked = np.isfinite(speed_at)
    starts, speed_at = starts[tracked], speed_at[tracked]
    if starts.size == 0:
        raise ValueError("no frame of the cascade lies in the tracked span")
    freqs = np.fft.rfftfreq(4 * nper, 1.0 / sample_rate)  # x4 zero padding: a smooth picture
    top = 3.5 * float(np.max(track.speed_hz)) if f_max is None else f_max
    keep = freqs <= top
    window = np.hanning(nper)
    scale = 2.0 / window.sum()  # amplitude of a sine [m/s^2]
    spec = np.empty((starts.size, int(keep.sum())))
    for i, s in enumerate(starts):
        seg = acc[s : s + nper] - acc[s : s + nper].mean(axis=0)
        amp = scale * np.abs(np.fft.rfft(seg * window[:, None], 4 * nper, axis=0))
        spec[i] = np.sqrt(np.sum(amp**2, axis=1))[keep]  # all channels together
    level = 20 * np.log10(np.maximum(spec, 1e-12))
    vmax = float(level.max())
    mesh = axis.pcolormesh(
        freqs[keep],
        np.arange(len(starts)),
        level,
        shading="nearest",
        cmap="viridis",
        vmin=vmax - 80.0,
        vmax=vmax,
    )
    figure_of(axis).colorbar(mesh, ax=axis, label="acceleration amplitude [dB re 1 m/s^2]")
    rows = np.arange(len(starts))
    for order in (1, 2):
        axis.plot(order * speed_at, rows, "w--", linewidth=0.8)
        axis.annotate(f"{order}X", (order * speed_at[-1], rows[-1]), color="w", fontsize="small")
    ticks = rows[:: max(1, len(rows) // 6)]
    axis.set_yticks(ticks, [f"{speed_at[i]:.1f}" for i in ticks])
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel("speed [Hz] (frames in time order)")
    axis.set_title("cascade")
    return fig


def plot_track(
    track: Track,
    *,
    acc: NDArray | None = None,
    sample_rate: float | None = None,
    model: Mapping[str, tuple[NDArray, NDArray]] | None = None,
    title: str | None = None,
) -> Figure:
    """The ``bench track --plot`` figure: Bode (amplitude, phase), polar and, given the samples, a cascade.

    Parameters
    ----------
    track : Track
        From :func:`bench.signal.track.track_record`.
    acc : numpy.ndarray, shape (n_samples, n_channels), optional
        Calibrated acceleration [m/s^2] for the cascade; None leaves it out.
    sample_rate : float, optional
        [Hz], with ``acc``.
    model : mapping, optional
        Plane -> (speed [Hz], semi-major [m]) of the model's steady state, overlaid on the Bode plot.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((13.0, 8.5))
    grid = fig.add_gridspec(2, 2)
    amp = fig.add_subplot(grid[0, 0])
    pha = fig.add_subplot(grid[1, 0], sharex=amp)
    plot_bode(track, axes=[amp, pha], model=model)
    plot_polar(track, ax=fig.add_subplot(grid[0, 1]))
    if acc is not None and sample_rate is not None:
        plot_cascade(acc, sample_rate, track, ax=fig.add_subplot(grid[1, 1]))
    if title:
        fig.suptitle(title)
    return fig
