"""``bench orbits``: acceleration records to the paper's orbits (section 3, Figs. 8 and 11)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, get_args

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
from bench.cli.options import (
    Quantity,
    channels_option,
    json_option,
    overwrite_option,
    plot_option,
    verbosity_option,
)
from bench.outputs import check_output, write_atomic
from bench.signal.integrate import Method

CSV_COLUMNS = ("time_s", "bottom_x_mm", "bottom_y_mm", "top_x_mm", "top_y_mm")


@click.command("orbits")
@click.argument("input_path", metavar="INPUT")
@click.option(
    "--highpass",
    type=Quantity("frequency", positive=True),
    default=None,
    help="Zero-phase high-pass corner, e.g. 2.6Hz [default: the 1X frequency / 5].",
)
@click.option(
    "--method",
    type=click.Choice(get_args(Method)),
    default="frequency",
    show_default=True,
    help="Double integration: omega arithmetic, or cumulative trapezoids with a high-pass per stage.",
)
@click.option(
    "--speed",
    type=Quantity("frequency", positive=True),
    default=None,
    help="Running speed, e.g. 13Hz or 780rpm [default: estimated from the data].",
)
@channels_option
@click.option("--format", "fmt", default=None, metavar="FMT", help="Export format, instead of detecting it.")
@click.option(
    "--csv",
    "csv_path",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="FILE",
    help="Write the direct orbits on the kept window to FILE (time [s], displacement [mm]).",
)
@click.option(
    "--no-tilt-correction",
    "no_tilt",
    is_flag=True,
    help="Keep the gravity component of the tank's tilt (for data that carry no gravity term).",
)
@json_option
@plot_option
@overwrite_option
@verbosity_option
def orbits_command(
    input_path: str,
    highpass: float | None,
    method: Method,
    speed: float | None,
    channel_map: str | None,
    fmt: str | None,
    csv_path: str | None,
    no_tilt: bool,
    as_json: bool,
    plot_path: str | None,
    overwrite: bool,
) -> None:
    """Orbits of the bottom and top planes from a record of accelerations.

    INPUT is a bench record (``bench record``) or a lab export that ``bench import`` reads. Integrates the
    accelerations twice (detrend, taper, pads, zero-phase high-pass), fits the 1X/2X/3X components at the
    running speed, and reports per plane the 1X ellipse, precession, Smax(pk) and phase, and the whirl mode.
    """
    from bench.inputs import open_input
    from bench.signal.pipeline import record_orbits
    from bench.signal.planes import clipping_warnings, select_planes
    from bench.signal.quality import check_clear_one_times, orbit_checks

    check_distinct_outputs([input_path], {"--plot": plot_path, "--csv": csv_path})
    check_plot_path(plot_path, overwrite=overwrite)
    if csv_path is not None:
        check_output(csv_path, overwrite=overwrite)
    record = open_input(input_path, channels=channel_map, fmt=fmt)
    if "profile" in record.metadata and record.spin_hz is None:  # a bench record --profile run
        from bench.errors import ParameterError

        text = record.metadata["profile"].get("text", "")
        raise ParameterError(
            f"{input_path}: the speed changes in this record (profile {text!r}); bench orbits needs a "
            "constant speed; order-track it with `bench track`"
        )
    orbits = record_orbits(
        record,
        method=method,
        highpass=highpass,
        speed=speed,
        correct_tilt=not no_tilt,
        source=str(input_path),
    )
    if speed is None:  # a given speed is checked against the spectral peak below instead
        check_clear_one_times(orbits, str(input_path), spin_hz=record.spin_hz)
    warnings = [
        *orbits.settings.get("warnings", []),
        *orbit_checks(orbits, record, speed_given=speed is not None),
        *clipping_warnings(record, select_planes(record, str(input_path))),
    ]
    emit_warnings(warnings)
    if plot_path is not None:
        from bench.plots.orbits import plot_orbits

        save_figure(plot_orbits(orbits, title=f"{Path(input_path).name}"), plot_path, overwrite=overwrite)
    if csv_path is not None:
        _write_csv(orbits, csv_path, overwrite=overwrite)
    if as_json:
        document = {**orbits.to_dict(), "input": str(input_path), "plot": plot_path, "csv": csv_path}
        echo_json({**document, "warnings": warnings})
        return
    _print(orbits, record, input_path)
    for label, path in (("plot", plot_path), ("csv", csv_path)):
        if path is not None:
            echo(f"wrote {path} ({label})")


def _write_csv(orbits: Any, path: str, *, overwrite: bool) -> None:
    import numpy as np

    n = orbits.time.shape[0]
    table = np.full((n, len(CSV_COLUMNS)), np.nan)
    table[:, 0] = orbits.time
    for i, plane in enumerate(("bottom", "top")):
        if plane in orbits.planes:
            table[:, 1 + 2 * i : 3 + 2 * i] = 1e3 * orbits.planes[plane].direct
    write_atomic(
        path,
        lambda tmp: np.savetxt(
            tmp, table, fmt="%.9g", delimiter=",", header=",".join(CSV_COLUMNS), comments=""
        ),
        overwrite=overwrite,
    )


def _se(value: float | None) -> str:
    """A standard error in mm for the table (two significant digits), or "-"."""
    return "-" if value is None else f"{value:.2g}"


def _print(orbits: Any, record: Any, input_path: str) -> None:
    st = orbits.settings
    sp = st["speed"]
    echo(
        f"input       {input_path} ({record.source}, {record.data.shape[1]} channels, "
        f"{record.duration:.3f} s at {record.sample_rate:g} Hz)"
    )
    how = "given" if sp["method"] == "given" else f"estimated, FFT peak {sp['fft_peak_hz']:.4f} Hz"
    result_line(f"speed       {orbits.speed_hz:.4f} Hz ({how})")
    echo(
        f"processing  {st['method']} route, high-pass {st['highpass_hz']:.2f} Hz "
        f"(order {st['highpass_order']}, zero phase), kept {orbits.time[0]:.3f} to {orbits.time[-1]:.3f} s"
    )
    corrections = [
        name
        for name, on in (
            ("analog chain", st["response_correction"] is not None),
            ("multiplexer delay", bool(st["delay_correction_s"] and any(st["delay_correction_s"]))),
            ("gravity tilt", st["gravity_tilt_correction"]),
        )
        if on
    ]
    echo(f"corrected   {', '.join(corrections) or 'nothing'}", level=1)
    echo("errors      +- is one standard error of the 1X fit (noise only; docs/orbits.md)", level=1)
    headers = [
        "plane",
        "1X semi-major [mm]",
        "+-",
        "semi-minor [mm]",
        "+-",
        "angle [deg]",
        "precession",
        "Smax(pk) [mm]",
        "p-p x [mm]",
        "p-p y [mm]",
        "phase [deg]",
    ]
    rows = []
    for plane, o in orbits.planes.items():
        d = o.to_dict()
        rows.append(
            [
                plane,
                f"{d['semi_major_mm']:.4f}",
                _se(d["semi_major_stderr_mm"]),
                f"{d['semi_minor_mm']:.4f}",
                _se(d["semi_minor_stderr_mm"]),
                f"{d['major_axis_angle_deg']:.1f}",
                d["precession"],
                f"{d['smax_mm']:.4f}",
                f"{d['pp_x_mm']:.4f}",
                f"{d['pp_y_mm']:.4f}",
                f"{d['phase_deg']:.2f}",
            ]
        )
    result_line()
    for line in format_table(headers, rows, align="lrrrrrlrrrr"):
        result_line(line)
    if orbits.whirl_mode is not None:
        node = "" if orbits.node_height is None else f", node at z = {orbits.node_height:.3f} m"
        result_line(
            f"\nwhirl mode: {orbits.whirl_mode}; top/bottom forward 1X ratio {orbits.ratio:.3f}, "
            f"phase {orbits.phase_difference_deg:+.1f} deg{node}"
        )
