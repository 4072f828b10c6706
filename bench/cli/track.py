"""``bench track``: order tracking of a record whose speed changes (run-up, coast-down)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from bench.cli.helpers import (
    check_distinct_outputs,
    check_plot_path,
    echo,
    echo_json,
    emit_warnings,
    format_table,
    result_line,
    save_figure,
)
from bench.cli.options import channels_option, json_option, overwrite_option, plot_option, verbosity_option
from bench.outputs import check_output, write_atomic

#: columns of ``--csv``, per tracked instant
CSV_COLUMNS = (
    "time_s",
    "speed_hz",
    "speed_stderr_hz",
    *(
        f"{plane}_{key}"
        for plane in ("bottom", "top")
        for key in ("semi_major_mm", "semi_minor_mm", "phase_deg", "forward_mm", "backward_mm")
    ),
)


@click.command("track")
@click.argument("input_path", metavar="INPUT")
@channels_option
@click.option("--format", "fmt", default=None, metavar="FMT", help="Export format, instead of detecting it.")
@click.option(
    "--revolutions",
    type=click.IntRange(min=1),
    default=8,
    show_default=True,
    help="Revolutions per tracking window (Hann: bandwidth 1.5/N orders); >= 2 without a tachometer.",
)
@click.option(
    "--tachometer/--no-tachometer",
    "tachometer",
    default=None,
    help="Speed and angle from the 'tachometer' channel (default: when the record has one).",
)
@click.option(
    "--case",
    "case",
    default=None,
    metavar="NAME|FILE",
    help="Overlay this case's steady-state response on the Bode plot (unbalance from the record).",
)
@click.option(
    "--snapshots",
    default=None,
    metavar="SPEEDS",
    help="Orbit snapshots at these speeds on the --plot figure, comma-separated (5Hz,13Hz).",
)
@click.option(
    "--csv",
    "csv_path",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="FILE",
    help="Write one row per tracked instant (speed [Hz], semi-axes [mm], phase [deg]) to FILE.",
)
@json_option
@plot_option
@overwrite_option
@verbosity_option
def track_command(
    input_path: str,
    channel_map: str | None,
    fmt: str | None,
    revolutions: int,
    tachometer: bool | None,
    case: str | None,
    snapshots: str | None,
    csv_path: str | None,
    as_json: bool,
    plot_path: str | None,
    overwrite: bool,
) -> None:
    """Order tracking of a run-up or coast-down: speed, 1X orbit of each plane versus speed.

    INPUT is a bench record (``bench record --profile``) or a lab export that ``bench import`` reads. The
    speed comes from a tachometer channel's pulse edges when the record has one (channel map:
    sensor = "tachometer"; the phase is then absolute), else from the data: the ridge of a short-time
    spectrum refined by a local phase fit. Per window of whole revolutions, the 1X and 2X of each channel
    are fitted by least squares in the angle domain; each plane gets its forward/backward 1X, semi-axes,
    phase and whirl mode versus speed.
    """
    from bench.inputs import open_input
    from bench.signal.track import track_record

    check_distinct_outputs([input_path], {"--plot": plot_path, "--csv": csv_path})
    check_plot_path(plot_path, overwrite=overwrite)
    speeds = _snapshot_speeds(snapshots, plot_path)
    if csv_path is not None:
        check_output(csv_path, overwrite=overwrite)
    record = open_input(input_path, channels=channel_map, fmt=fmt)
    track = track_record(record, revolutions=revolutions, tachometer=tachometer, source=str(input_path))
    warnings = list(track.settings.get("warnings", []))
    if plot_path is not None:
        _plot(track, record, case, input_path, plot_path, speeds, overwrite=overwrite)
    if csv_path is not None:
        _write_csv(track, csv_path, overwrite=overwrite)
    emit_warnings(warnings)  # after the outputs: a refused --snapshots or output is the only line
    if as_json:
        echo_json(
            {
                **track.to_dict(),
                "input": str(input_path),
                "plot": plot_path,
                "csv": csv_path,
                "warnings": warnings,
            }
        )
        return
    _print(track, record, input_path)
    for label, path in (("plot", plot_path), ("csv", csv_path)):
        if path is not None:
            echo(f"wrote {path} ({label})")


def _snapshot_speeds(text: str | None, plot_path: str | None) -> list[float]:
    """The ``--snapshots`` speeds [Hz] (refused without ``--plot``)."""
    from bench.errors import ParameterError
    from bench.units import parse_quantity

    if text is None:
        return []
    if plot_path is None:
        raise ParameterError("--snapshots draws on the --plot figure: give --plot FILE too")
    from bench.errors import UnitError

    try:
        speeds = [parse_quantity(part.strip(), "frequency") for part in text.split(",") if part.strip()]
    except UnitError as err:
        raise UnitError(f"--snapshots: {err}") from None
    if not speeds or any(not f > 0 for f in speeds):
        raise ParameterError(f"--snapshots: expected speeds > 0 such as 5Hz,13Hz, got {text!r}")
    return speeds


def _plot(
    track: Any,
    record: Any,
    case: str | None,
    input_path: str,
    plot_path: str,
    speeds: list[float],
    *,
    overwrite: bool,
) -> None:
    import numpy as np

    from bench.errors import ParameterError
    from bench.plots.track import plot_track
    from bench.signal.pipeline import calibrated_acceleration, select_planes

    model = None
    if case is not None:
        from bench.cases import load_case, with_unbalance
        from bench.model.response import unbalance_response

        if record.unbalance is None:
            raise ParameterError(f"{input_path}: the record states no unbalance; the model overlay needs it")
        params = with_unbalance(load_case(case), record.unbalance)
        f = np.linspace(max(float(track.speed_hz.min()), 0.1), float(track.speed_hz.max()), 400)
        r = unbalance_response(params, f)
        scale = params.m_D * params.e_D
        model = {"bottom": (f, scale * r.amplitude("A")), "top": (f, scale * r.amplitude("B"))}
    selection = select_planes(record, str(input_path))
    acc = calibrated_acceleration(record, selection, str(input_path))
    try:
        fig = plot_track(
            track,
            acc=acc,
            sample_rate=record.sample_rate,
            model=model,
            snapshots=speeds,
            title=Path(input_path).name,
        )
    except ValueError as err:  # a snapshot speed outside the tracked range
        raise ParameterError(f"--snapshots: {err}") from err
    save_figure(fig, plot_path, overwrite=overwrite)


def _write_csv(track: Any, path: str, *, overwrite: bool) -> None:
    import numpy as np

    n = track.time.shape[0]
    table = np.full((n, len(CSV_COLUMNS)), np.nan)
    table[:, 0], table[:, 1], table[:, 2] = track.time, track.speed_hz, track.speed.speed_stderr_hz
    for i, plane in enumerate(("bottom", "top")):
        if plane in track.planes:
            p = track.planes[plane]
            cols = (
                1e3 * p.semi_major,
                1e3 * p.semi_minor,
                p.phase_deg,
                1e3 * np.abs(p.forward),
                1e3 * np.abs(p.backward),
            )
            for k, values in enumerate(cols):
                table[:, 3 + 5 * i + k] = values
    write_atomic(
        path,
        lambda tmp: np.savetxt(
            tmp, table, fmt="%.9g", delimiter=",", header=",".join(CSV_COLUMNS), comments=""
        ),
        overwrite=overwrite,
    )


def _print(track: Any, record: Any, input_path: str) -> None:
    st = track.settings
    echo(
        f"input       {input_path} ({record.source}, {record.data.shape[1]} channels, "
        f"{record.duration:.3f} s at {record.sample_rate:g} Hz)"
    )
    echo(
        f"tracking    {len(track.time)} instants, {track.time[0]:.2f}-{track.time[-1]:.2f} s, "
        f"speed {track.speed_hz.min():.3f}-{track.speed_hz.max():.3f} Hz; windows of {st['revolutions']} "
        f"revolutions ({st['window']}), bandwidth {st['bandwidth_orders']:.3g} orders"
    )
    echo(f"speed from  {st['speed']}; phase relative to the {st['phase_reference']}")
    rows = []
    for plane in track.planes:
        pk = track.peak(plane)
        rows.append([plane, f"{pk['semi_major_mm']:.4f}", f"{pk['speed_hz']:.3f}", f"{pk['time_s']:.2f}"])
    for line in format_table(
        ["plane", "peak 1X semi-major [mm]", "at speed [Hz]", "at time [s]"], rows, align="lrrr"
    ):
        result_line(line)
    if track.passage:
        rows = [
            [
                plane,
                f"{pk.radius * 1e3:.4f}",
                f"{pk.time:.2f}",
                "not tracked" if pk.speed_hz is None else f"{pk.speed_hz:.3f}",
            ]
            for plane, pk in track.passage.items()
        ]
        for line in format_table(
            ["plane", "largest excursion, direct orbit [mm]", "at time [s]", "at speed [Hz]"],
            rows,
            align="lrrr",
        ):
            result_line(line)
