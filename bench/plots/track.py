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

__all__ = [
    "plot_bode",
    "plot_cascade",
    "plot_full_cascade",
    "plot_polar",
    "plot_snapshots",
    "plot_track",
    "snapshot_instants",
]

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
    if track.passage:  # the whole motion's largest excursion (it may lie before the first tracked speed)
        text = "largest excursion (direct orbit): " + ", ".join(
            f"{PLANE_LABELS.get(name, name)} {1e3 * pk.radius:.2f} mm at {pk.time:.2f} s"
            + ("" if pk.speed_hz is None else f", {pk.speed_hz:.2f} Hz")
            for name, pk in track.passage.items()
        )
        amp.set_title(text, fontsize="small")
    pha.set_xlabel("speed [Hz]")
    keyphasor = str(track.settings.get("phase_reference", "")).startswith("keyphasor")
    pha.set_ylabel("forward 1X phase vs " + ("keyphasor" if keyphasor else "bottom-x") + " [deg]")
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


#: at most this many frames in a cascade (the hop grows on long records) [-]
CASCADE_FRAMES = 400
#: dynamic range of the cascades' colour scale [dB]
CASCADE_RANGE_DB = 60.0


def _frames(acc: NDArray, sample_rate: float, track: Track) -> tuple[NDArray, NDArray, int]:
    """Starts of the 2 s cascade frames inside the tracked span, the speed at their centres, their length."""
    n = acc.shape[0]
    nper = min(n, int(2 * sample_rate))
    hop = max(1, nper // 8, (n - nper) // CASCADE_FRAMES)
    starts = np.arange(0, n - nper + 1, hop)
    speed_at = track.speed.sample_speed_hz[starts + nper // 2]
    tracked = np.isfinite(speed_at)
    if not tracked.any():
        raise ValueError("no frame of the cascade lies in the tracked span")
    return starts[tracked], speed_at[tracked], nper


def _spectra(x: NDArray, starts: NDArray, nper: int, nfft: int, two_sided: bool) -> NDArray:
    """Amplitude spectrum [unit of x] of each frame of ``x`` (complex: two-sided, shifted)."""
    window = np.hanning(nper)
    scale = 2.0 / window.sum()  # amplitude of a sine (of a rotating vector when two-sided)
    out = []
    for s in starts:
        seg = x[s : s + nper] - x[s : s + nper].mean(axis=0)
        seg = seg * (window[:, None] if seg.ndim == 2 else window)
        if two_sided:
            out.append(np.fft.fftshift(np.abs(np.fft.fft(seg, nfft)) * scale / 2.0))
        else:
            amp = scale * np.abs(np.fft.rfft(seg, nfft, axis=0))
            out.append(np.sqrt(np.sum(amp**2, axis=1)))  # all channels together
    return np.array(out)


def _mesh(axis: Axes, freqs: NDArray, level: NDArray, speed_at: NDArray, label: str) -> None:
    """The cascade picture: frames in time order, labelled by their speed."""
    vmax = float(level.max())
    rows = np.arange(level.shape[0])
    mesh = axis.pcolormesh(
        freqs, rows, level, shading="nearest", cmap="magma", vmin=vmax - CASCADE_RANGE_DB, vmax=vmax
    )
    figure_of(axis).colorbar(mesh, ax=axis, label=label, pad=0.01)
    ticks = rows[:: max(1, len(rows) // 6)]
    axis.set_yticks(ticks, [f"{speed_at[i]:.1f}" for i in ticks])
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel("speed [Hz] (frames in time order)")


def _order_lines(axis: Axes, speed_at: NDArray, orders: Sequence[int]) -> None:
    rows = np.arange(speed_at.size)
    for order in orders:
        axis.plot(order * speed_at, rows, color="w", linestyle=(0, (4, 3)), linewidth=0.7, alpha=0.8)
        axis.annotate(
            f"{order}X",
            (order * speed_at[-1], rows[-1]),
            xytext=(2, -10),
            textcoords="offset points",
            color="w",
            fontsize="small",
        )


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
    starts, speed_at, nper = _frames(acc, sample_rate, track)
    freqs = np.fft.rfftfreq(4 * nper, 1.0 / sample_rate)  # x4 zero padding: a smooth picture
    top = 3.5 * float(np.max(track.speed_hz)) if f_max is None else f_max
    keep = freqs <= top
    spec = _spectra(acc, starts, nper, 4 * nper, two_sided=False)[:, keep]
    level = 20 * np.log10(np.maximum(spec, 1e-12))
    _mesh(axis, freqs[keep], level, speed_at, "acceleration [dB re 1 m/s^2]")
    _order_lines(axis, speed_at, (1, 2))
    axis.set_title("cascade (all channels)")
    return fig


def plot_full_cascade(
    acc: NDArray,
    sample_rate: float,
    track: Track,
    plane: str,
    *,
    ax: Axes | None = None,
    f_max: float | None = None,
) -> Figure:
    """Full-spectrum cascade of one plane: the spectrum of ``x + j y`` versus speed, forward and backward.

    Positive frequencies are forward whirl (with the rotation), negative ones backward: a forward
    circular orbit shows only at +1X, a line (a flat ellipse) equally at +1X and -1X.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, n_channels)
        Calibrated acceleration [m/s^2], columns x, y of each plane in the order of ``track.planes``.
    sample_rate : float
        [Hz].
    track : Track
        Gives the speed of each frame and the order lines.
    plane : str
        ``bottom`` or ``top``.
    ax : Axes, optional
        Axes to draw in; None for a new figure.
    f_max : float, optional
        Highest frequency shown either side [Hz]; default 2.5 times the top speed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (axis,) = panels(None if ax is None else [ax], 1, (7.0, 5.0))
    i = list(track.planes).index(plane)
    z = acc[:, 2 * i] + 1j * acc[:, 2 * i + 1]
    starts, speed_at, nper = _frames(acc, sample_rate, track)
    freqs = np.fft.fftshift(np.fft.fftfreq(4 * nper, 1.0 / sample_rate))
    top = 2.5 * float(np.max(track.speed_hz)) if f_max is None else f_max
    keep = np.abs(freqs) <= top
    spec = _spectra(z, starts, nper, 4 * nper, two_sided=True)[:, keep]
    level = 20 * np.log10(np.maximum(spec, 1e-12))
    _mesh(axis, freqs[keep], level, speed_at, "acceleration [dB re 1 m/s^2]")
    _order_lines(axis, speed_at, (1, -1, 2, -2))
    axis.axvline(0.0, color="0.6", linewidth=0.6)
    axis.set_xlabel("frequency [Hz]   (< 0: backward, > 0: forward)")
    axis.set_title(f"full-spectrum cascade, {PLANE_LABELS.get(plane, plane)}")
    return fig


def snapshot_instants(track: Track, speeds: Sequence[float]) -> list[int]:
    """The tracked instant nearest each speed (the first time it is reached) [index].

    Parameters
    ----------
    track : Track
        From :func:`bench.signal.track.track_record`.
    speeds : sequence of float
        [Hz].

    Returns
    -------
    list of int

    Raises
    ------
    ValueError
        If a speed lies outside the tracked range (by more than 2 %).
    """
    f = track.speed_hz
    out = []
    for target in speeds:
        if not (0.98 * f.min() <= target <= 1.02 * f.max()):
            raise ValueError(
                f"snapshot speed {target:g} Hz is outside the tracked {f.min():.3g}-{f.max():.3g} Hz"
            )
        out.append(int(np.argmin(np.abs(f - target))))
    return out


def plot_snapshots(track: Track, speeds: Sequence[float], *, axes: Sequence[Axes] | None = None) -> Figure:
    """Orbit snapshots: each plane's 1X orbit at chosen speeds (each panel its own scale), whirl direction.

    With a tachometer the dot marks the keyphasor instant (angle 0); without, the instant the bottom-x 1X
    peaks.

    Parameters
    ----------
    track : Track
        From :func:`bench.signal.track.track_record`.
    speeds : sequence of float
        Speeds [Hz]; the tracked instant nearest each (:func:`snapshot_instants`).
    axes : sequence of Axes, optional
        One per speed; None for a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    index = snapshot_instants(track, speeds)
    fig, row = panels(axes, len(index), (3.2 * len(index), 3.4))
    theta = np.linspace(0.0, 2.0 * np.pi, 181)
    absolute = track.settings.get("phase_reference", "").startswith("keyphasor")
    ref = np.ones(len(track.time), dtype=complex)
    if not absolute and "bottom" in track.planes:
        cx0 = track.planes["bottom"].cx
        ref = np.where(cx0 != 0, np.exp(-1j * np.angle(cx0)), 1.0)
    for axis, i in zip(row, index, strict=True):
        for k, (plane, p) in enumerate(track.planes.items()):
            x = 1e3 * np.real(p.cx[i] * ref[i] * np.exp(1j * theta))
            y = 1e3 * np.real(p.cy[i] * ref[i] * np.exp(1j * theta))
            (line,) = axis.plot(x, y, color=f"C{k}", label=PLANE_LABELS.get(plane, plane))
            axis.plot(x[0], y[0], "o", color=line.get_color(), markersize=4)
            axis.annotate(
                "",
                xy=(x[12], y[12]),
                xytext=(x[6], y[6]),
                arrowprops={"arrowstyle": "->", "color": line.get_color()},
            )
        reach = 1.15e3 * max(float(track.planes[plane].semi_major[i]) for plane in track.planes)
        axis.set_xlim(-reach, reach)
        axis.set_ylim(-reach, reach)
        axis.set_aspect("equal")
        axis.axhline(0.0, color="0.85", linewidth=0.6)
        axis.axvline(0.0, color="0.85", linewidth=0.6)
        axis.set_title(f"{track.speed_hz[i]:.2f} Hz (t = {track.time[i]:.1f} s)", fontsize="medium")
        axis.set_xlabel("x [mm]")
    row[0].set_ylabel("y [mm]")
    row[-1].legend(loc="upper left", bbox_to_anchor=(1.04, 1.0), borderaxespad=0.0, fontsize="small")
    return fig


def plot_track(
    track: Track,
    *,
    acc: NDArray | None = None,
    sample_rate: float | None = None,
    model: Mapping[str, tuple[NDArray, NDArray]] | None = None,
    snapshots: Sequence[float] = (),
    title: str | None = None,
) -> Figure:
    """The ``bench track --plot`` figure: Bode, polar, cascades, and orbit snapshots if asked.

    Rows: Bode amplitude and polar; Bode phase and the cascade of all channels; the full-spectrum cascade
    of each plane (given the samples); the orbit snapshots (given speeds).

    Parameters
    ----------
    track : Track
        From :func:`bench.signal.track.track_record`.
    acc : numpy.ndarray, shape (n_samples, n_channels), optional
        Calibrated acceleration [m/s^2] for the cascades; None leaves them out.
    sample_rate : float, optional
        [Hz], with ``acc``.
    model : mapping, optional
        Plane -> (speed [Hz], semi-major [m]) of the model's steady state, overlaid on the Bode plot.
    snapshots : sequence of float, optional
        Speeds [Hz] of the orbit snapshots.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    cascades = acc is not None and sample_rate is not None
    heights = [1.0, 1.0] + ([1.0] if cascades else []) + ([0.75] if snapshots else [])
    fig = new_figure((13.0, 4.3 * sum(heights)))
    grid = fig.add_gridspec(len(heights), 2, height_ratios=heights)
    amp = fig.add_subplot(grid[0, 0])
    pha = fig.add_subplot(grid[1, 0], sharex=amp)
    plot_bode(track, axes=[amp, pha], model=model)
    plot_polar(track, ax=fig.add_subplot(grid[0, 1]))
    if acc is not None and sample_rate is not None:
        plot_cascade(acc, sample_rate, track, ax=fig.add_subplot(grid[1, 1]))
        for k, plane in enumerate(list(track.planes)[:2]):
            plot_full_cascade(acc, sample_rate, track, plane, ax=fig.add_subplot(grid[2, k]))
    if snapshots:
        sub = fig.add_subfigure(grid[len(heights) - 1, :])
        plot_snapshots(
            track,
            snapshots,
            axes=list(sub.subplots(1, len(snapshots))) if len(snapshots) > 1 else [sub.subplots()],
        )
        sub.suptitle(
            "1X orbit snapshots (dot: "
            + (
                "keyphasor"
                if track.settings.get("phase_reference", "").startswith("keyphasor")
                else "bottom-x 1X peak"
            )
            + ")",
            fontsize="medium",
        )
    if title:
        fig.suptitle(title)
    return fig
