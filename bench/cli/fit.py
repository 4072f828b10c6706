"""``bench fit``: identify case parameters from measured runs (records, exports, lab-notebook TOML)."""

from __future__ import annotations

import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from bench.cli.helpers import (
    check_distinct_outputs,
    check_plot_path,
    echo,
    echo_json,
    format_table,
    load_params,
    save_figure,
)
from bench.cli.options import (
    Quantity,
    case_option,
    channels_option,
    formulation_option,
    json_option,
    output_option,
    overwrite_option,
    plot_option,
    set_option,
    verbosity,
    verbosity_option,
)
from bench.errors import ParameterError

if TYPE_CHECKING:
    from bench.fit import FitResult, Observation
    from bench.fit.records import MeasuredRun
    from bench.model.eom import Formulation

#: display unit and factor from SI per quantity kind (bench.cases.KINDS); the others print in SI
DISPLAY: dict[str, tuple[str, float]] = {"length": ("mm", 1e3), "stress": ("GPa", 1e-9)}


def parse_free(values: Sequence[str]) -> list[str]:
    """``--free k_a,d_a --free L_D`` -> ``["k_a", "d_a", "L_D"]`` (blanks dropped).

    Parameters
    ----------
    values : sequence of str
        The ``--free`` option's values, each one key or a comma-separated list of keys.

    Returns
    -------
    list of str
        The keys in the order given.

    Examples
    --------
    >>> parse_free(["k_a, d_a", "L_D"])
    ['k_a', 'd_a', 'L_D']
    """
    return [key.strip() for value in values for key in value.split(",") if key.strip()]


@contextmanager
def _progress(paths: Sequence[str], *, show: bool) -> Iterator[Any]:
    """A progress bar over the runs on stderr when asked (a terminal, not --json), else the paths."""
    if not show:
        yield paths
        return
    with click.progressbar(paths, label="processing runs", file=sys.stderr) as bar:
        yield bar


def _measure(
    paths: Sequence[str],
    *,
    channel_map: str | None,
    fmt: str | None,
    spin: float | None,
    unbalance: float | None,
    show_progress: bool,
) -> list[MeasuredRun]:
    from bench.fit.records import check_same_machine, measure_file

    runs = []
    with _progress(paths, show=show_progress) as items:
        for path in items:
            runs.append(measure_file(path, channels=channel_map, fmt=fmt, spin_hz=spin, unbalance=unbalance))
    check_same_machine(runs)
    return runs


@click.command("fit")
@click.argument("runs", nargs=-1, metavar="[RUN]...")
@case_option
@click.option(
    "--free",
    "free_values",
    multiple=True,
    required=True,
    metavar="KEYS",
    help="Parameters to fit, comma-separated and repeatable (paper symbols), e.g. --free k_a,d_a.",
)
@set_option
@channels_option
@click.option("--format", "fmt", default=None, metavar="FMT", help="Export format, instead of detecting it.")
@click.option(
    "--unbalance",
    type=Quantity("mass", positive=True),
    default=None,
    help="Unbalance mass of the runs whose record states none, e.g. 250g [default: unknown, ratios only].",
)
@click.option(
    "--spin",
    type=Quantity("frequency", positive=True),
    default=None,
    help="Spin of the runs whose record states none, e.g. 13Hz (checked against the 1X estimate).",
)
@click.option(
    "--runs",
    "notebooks",
    multiple=True,
    type=click.Path(dir_okay=False),
    metavar="TOML",
    help="Lab-notebook TOML of measured runs (semi-major axes or reductions), repeatable.",
)
@formulation_option
@json_option
@plot_option
@output_option("Write the fitted case TOML to FILE (load it with --case FILE).")
@overwrite_option
@verbosity_option
def fit_command(
    runs: tuple[str, ...],
    case: str,
    free_values: tuple[str, ...],
    overrides: tuple[str, ...],
    channel_map: str | None,
    fmt: str | None,
    unbalance: float | None,
    spin: float | None,
    notebooks: tuple[str, ...],
    formulation: Formulation,
    as_json: bool,
    plot_path: str | None,
    output: str | None,
    overwrite: bool,
) -> None:
    """Fit free case parameters to measured 1X data of runs of one machine.

    RUN is a bench record or a lab export (with --channels); the 1X of x and y at both planes and its
    standard errors come from the orbit pipeline; each run's spin and unbalance from the record, else
    --spin/--unbalance (the spin is checked against the 1X estimated from the data). Without a known
    unbalance only phase-free ratios are fitted. Prints estimates, standard errors, 95 % profile
    intervals and identifiability; -o writes the fitted case, loadable by every command with --case.
    """
    from bench.fit import check_free, fit, read_observations
    from bench.outputs import check_output

    if not runs and not notebooks:
        raise ParameterError("no runs: give record or export files, and/or --runs NOTEBOOK.toml")
    check_distinct_outputs([*runs, *notebooks], {"--plot": plot_path, "-o": output})
    check_plot_path(plot_path, overwrite=overwrite)
    if output is not None:
        check_output(output, overwrite=overwrite)
    params = load_params(case, overrides)
    free = check_free(params, parse_free(free_values))
    measured = _measure(
        runs,
        channel_map=channel_map,
        fmt=fmt,
        spin=spin,
        unbalance=unbalance,
        show_progress=sys.stderr.isatty() and not as_json,
    )
    observations = [run.observation for run in measured]
    for notebook in notebooks:
        observations += read_observations(notebook)
    result = fit(params, observations, free, formulation=formulation)
    warnings = [*(w for run in measured for w in run.warnings), *result.warnings]
    if output is not None and not result.converged:
        warnings.append(f"the fit did not converge: {output} holds the best point found, not an estimate")
    for warning in warnings:
        click.echo(f"Warning: {warning}", err=True)
    _write_outputs(result, observations, plot_path=plot_path, output=output, overwrite=overwrite)
    if as_json:
        files = {
            "runs": [run.to_dict() for run in measured],
            "notebooks": list(notebooks),
            "case": output,
            "plot": plot_path,
        }
        echo_json({**result.to_dict(), "files": files, "warnings": warnings})
        return
    _print(result, measured, notebooks)
    for label, path in (("fitted case", output), ("plot", plot_path)):
        if path is not None:
            echo(f"wrote {path} ({label})")


def _write_outputs(
    result: FitResult,
    observations: Sequence[Observation],
    *,
    plot_path: str | None,
    output: str | None,
    overwrite: bool,
) -> None:
    from bench.fit import write_fitted_case

    if output is not None:
        write_fitted_case(result, output, overwrite=overwrite)
    if plot_path is not None:
        from bench.fit.overlay import orbit_overlays
        from bench.plots.fit import plot_fit

        figure = plot_fit(result, orbit_overlays(result, observations))
        save_figure(figure, plot_path, overwrite=overwrite)


def display(key: str, value: float) -> tuple[str, float]:
    """Display unit of a parameter key and the value in it (lengths in mm, moduli in GPa).

    Examples
    --------
    >>> display("rod_length", 0.095)
    ('mm', 95.0)
    """
    from bench.cases import KINDS, UNITS

    unit, factor = DISPLAY.get(KINDS.get(key, ""), (UNITS.get(key, ""), 1.0))
    return unit, value * factor


#: keys whose fit gives omega_a (Eq. 25): its row follows the first of them
_OMEGA_DRIVERS = ("k_a", "m_a", "rod_diameter", "rod_length", "E_rod")


def _row(
    name: str, unit: str, factor: float, estimate: float, stderr: float | None, ci: Sequence[float] | None
) -> list[str]:
    """One table row in display units; no number for a parameter that is not identifiable."""
    if ci is None:
        return [name, unit, "not identifiable", "-", "-", "no"]
    se = "-" if stderr is None else f"{stderr * factor:.3g}"
    interval = f"[{ci[0] * factor:.6g}, {ci[1] * factor:.6g}]"
    return [name, unit, f"{estimate * factor:.6g}", se, interval, "yes"]


def _parameter_rows(result: FitResult) -> list[list[str]]:
    rows, omega = [], result.omega_a_hz
    for key, est in result.parameters.items():
        unit, factor = display(key, 1.0)
        rows.append(_row(key, unit, factor, est.estimate, est.stderr, est.ci95 if est.identifiable else None))
        if key in _OMEGA_DRIVERS and omega is not None:
            rows.append(_row("omega_a", "Hz", 1.0, omega["estimate"], None, omega["ci95"]))
            omega = None
    return rows


def _run_line(run: MeasuredRun) -> str:
    obs = run.observation
    m_D = "unknown" if obs.m_D is None else f"{1e3 * obs.m_D:g} g ({run.unbalance_source})"
    return f"{run.file}: spin {obs.spin_hz:.4f} Hz ({run.spin_source}), unbalance {m_D}"


def _print(result: FitResult, measured: Sequence[MeasuredRun], notebooks: Sequence[str]) -> None:
    echo(
        f"case         {result.start.name} ({result.start.source}), formulation {result.formulation}, "
        f"free {', '.join(result.free)}"
    )
    lines = [_run_line(run) for run in measured] + [f"{path}: lab notebook" for path in notebooks]
    for i, line in enumerate(lines):
        echo(f"{'runs' if i == 0 else '':<12} {line}")
    echo(f"observables  {', '.join(result.observables)}")
    echo()
    headers = ["parameter", "unit", "estimate", "stderr", "95 % CI (profile)", "identifiable"]
    for line in format_table(headers, _parameter_rows(result), align="llrrrl"):
        echo(line)
    for key, est in result.parameters.items():
        if not est.identifiable:
            unit, value = display(key, est.estimate)
            echo(f"{key}: not identifiable: {est.reason}")
            echo(f"{key}: best point {value:.6g} {unit} (not determined by the data)", level=1)
    echo()
    echo(f"chi2_reduced {result.chi2_reduced:.4g} (chi2 {result.chi2:.4g}, dof {result.dof})")
    if result.converged:
        echo("converged    yes" + (f" ({result.message})" if verbosity() >= 1 else ""))
    else:
        echo(f"converged    NO: {result.message}; the table shows the best point found, not an estimate")
    if result.nonlinear is not None:
        echo(
            f"nonlinear    1X of the steady state within {result.nonlinear.max_relative_difference:.2g} "
            "of the linear response at the fitted point",
            level=1,
        )
    _print_residuals(result)


def _print_residuals(result: FitResult) -> None:
    if verbosity() < 1:
        return
    headers = ["run", "observable", "measured", "fitted", "stderr", "normalized"]
    rows = []
    for run in result.runs:
        values = zip(run.names, run.measured, run.predicted, run.stderr, run.normalized, strict=True)
        for name, m, p, s, r in values:
            factor = 1e3 if name in ("amplitude_rms", "semi_major_bottom", "semi_major_top") else 1.0
            factor = 100.0 if name.startswith("reduction") else factor
            rows.append([Path(run.source).name, name, f"{m * factor:.6g}", f"{p * factor:.6g}",
                         f"{s * factor:.3g}", f"{r:+.2f}"])  # fmt: skip
    echo("\nresiduals (amplitudes in mm, reductions in %, ratios in 1)")
    for line in format_table(headers, rows, align="llrrrr"):
        echo(line)
