"""``bench compare``: score a candidate run against a baseline (percent reduction per plane, whirl mode)."""

from __future__ import annotations

import click

from bench.cli.helpers import check_plot_path, echo, echo_json, format_table, save_figure
from bench.cli.options import channels_option, json_option, overwrite_option, plot_option, verbosity_option


@click.command("compare")
@click.argument("baseline_path", metavar="BASELINE")
@click.argument("candidate_path", metavar="CANDIDATE")
@channels_option
@click.option("--force", is_flag=True, help="Score runs whose speeds differ by more than 2 %.")
@json_option
@plot_option
@overwrite_option
@verbosity_option
def compare_command(
    baseline_path: str,
    candidate_path: str,
    channel_map: str | None,
    force: bool,
    as_json: bool,
    plot_path: str | None,
    overwrite: bool,
) -> None:
    """Score CANDIDATE against BASELINE: orbit size per plane, reduction, whirl mode of each run.

    Each input is a bench record or a lab export (with --channels); both are processed by the same orbit
    pipeline with the same settings. Refuses runs whose speeds differ by more than 2 % unless --force;
    warns when unbalance, sample rate or sensor layout differ. With one simulated and one measured run it
    also reports the model-versus-measurement error per plane.
    """
    from bench.compare import compare_runs
    from bench.inputs import open_input
    from bench.signal.pipeline import record_orbits

    check_plot_path(plot_path, overwrite=overwrite)
    _refuse_same_file(baseline_path, candidate_path)
    runs = []
    for path in (baseline_path, candidate_path):
        rec = open_input(path, channels=channel_map)
        runs.append((record_orbits(rec, source=path), rec, path))
    comp = compare_runs(runs[0], runs[1], force=force)
    for warning in comp.warnings:
        click.echo(f"Warning: {warning}", err=True)
    if plot_path is not None:
        from bench.plots.compare import plot_comparison

        fig = plot_comparison(runs[0][0], runs[1][0], labels=(baseline_path, candidate_path))
        save_figure(fig, plot_path, overwrite=overwrite)
    if as_json:
        echo_json(comp.to_dict())
        return
    b, c = comp.baseline, comp.candidate
    for label, run in (("baseline", b), ("candidate", c)):
        unbalance = "unknown" if run.unbalance_kg is None else f"{run.unbalance_kg * 1e3:g} g"
        echo(f"{label:9s}  {run.label} ({run.source}, {run.speed_hz:.3f} Hz, unbalance {unbalance})")
    rows = []
    for name, s in comp.planes.items():
        sizes = [f"{1e3 * s.baseline:.3f}", f"{1e3 * s.candidate:.3f}", f"{s.reduction_pct:.1f}"]
        smax = [
            f"{1e3 * s.baseline_smax:.3f}",
            f"{1e3 * s.candidate_smax:.3f}",
            f"{s.reduction_smax_pct:.1f}",
        ]
        rows.append([name, *sizes, *smax])
    echo()
    headers = ["plane", "1X base [mm]", "1X cand [mm]", "reduction [%]", "Smax base [mm]", "Smax cand [mm]",
               "reduction [%]"]  # fmt: skip
    for line in format_table(headers, rows):
        echo(line)
    echo()
    echo(f"whirl mode: {b.whirl_mode} -> {c.whirl_mode}")
    if comp.model_error is not None:
        errs = ", ".join(f"{k} {100 * v:+.1f} %" for k, v in comp.model_error.items())
        echo(f"model vs measurement (1X semi-major, simulated/measured - 1): {errs}")


def _refuse_same_file(baseline: str, candidate: str) -> None:
    """One file as both runs scores 0 % whatever it holds: a slip of the arguments."""
    from pathlib import Path

    from bench.errors import ParameterError

    try:
        same = Path(baseline).samefile(candidate)
    except OSError:
        return  # a missing file is named when it is opened
    if same:
        raise ParameterError(
            f"BASELINE {baseline} and CANDIDATE {candidate} are the same file: give the run to score "
            "against it"
        )
