"""``bench sweep``: every combination of ``--vary`` axes, in-process or on Dask, written as it runs."""

import contextlib
import sys
import time
from collections.abc import Callable
from typing import Any

import click

from bench.cases import UNITS, load_case, parse_override
from bench.cli.helpers import echo, echo_json, emit_warnings, format_table, load_params, result_line
from bench.cli.options import (
    Quantity,
    case_option,
    check_grid_size,
    formulation_option,
    json_option,
    output_option,
    overwrite_option,
    reference_option,
    set_option,
    verbosity,
    verbosity_option,
    yes_option,
    yield_option,
)
from bench.errors import ParameterError
from bench.model.eom import Formulation
from bench.sweep import (
    DEFAULT_CHUNK,
    OUTPUT_SUFFIXES,
    SweepSpec,
    axis_column,
    best_rows,
    edge_axes,
    parse_vary,
    run_sweep,
)

#: rows of each best-points table
BEST_ROWS = 3


@click.command("sweep")
@case_option
@set_option
@click.option(
    "--vary",
    "axes",
    multiple=True,
    required=True,
    metavar="KEY=START:STOP:COUNT",
    help="A parameter axis (repeatable); values take units (rod_length=90mm:110mm:21) "
    "or a list (m_D=250g,500g).",
)
@click.option(
    "--unbalance",
    type=Quantity("mass", positive=True),
    default=None,
    help="Unbalance mass m_D for every point, e.g. 500g (default: the case's).",
)
@click.option(
    "--nonlinear", is_flag=True, help="Nonlinear periodic steady state instead of the linear response."
)
@output_option(
    f"Write the rows to FILE ({', '.join(OUTPUT_SUFFIXES)}); finished chunks are kept in FILE.parts."
)
@click.option("--resume", is_flag=True, help="Continue an interrupted sweep from FILE.parts.")
@click.option(
    "--workers",
    type=click.IntRange(min=0),
    default=None,
    help="Dask LocalCluster of N worker processes; 0: in-process [default: in-process for small grids; "
    "one worker per core from 50,000 linear or 10,000 nonlinear points, where a cluster pays for its "
    "start, when Dask is installed].",
)
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT", help="Run on an existing Dask cluster.")
@click.option(
    "--include-infeasible",
    is_flag=True,
    help="Rank points whose rod stress is above yield too (marked YIELDS); by default they are excluded.",
)
@click.option(
    "--chunk-size",
    type=click.IntRange(min=1),
    default=None,
    help=f"Points per task [default: {DEFAULT_CHUNK['linear']} linear, "
    f"{DEFAULT_CHUNK['nonlinear']} nonlinear].",
)
@yield_option("Yield strength of the rods, for the safety-factor column.")
@reference_option
@formulation_option
@json_option
@overwrite_option
@yes_option
@verbosity_option
def sweep_command(
    case: str,
    overrides: tuple[str, ...],
    axes: tuple[str, ...],
    unbalance: float | None,
    nonlinear: bool,
    output: str | None,
    resume: bool,
    workers: int | None,
    scheduler: str | None,
    chunk_size: int | None,
    include_infeasible: bool,
    yield_strength: float,
    reference: str,
    formulation: Formulation,
    as_json: bool,
    overwrite: bool,
    yes: bool,
) -> None:
    """Evaluate every combination of the --vary axes: orbit radii at A and B, ring orbit, rod stress and
    reductions against the mistuned machine, one row per point (k_a and the rods tied by Eq. 26).
    """
    if workers is not None and scheduler is not None:
        raise click.BadParameter("give --workers or --scheduler, not both")
    params = load_params(case, overrides, unbalance=unbalance)
    parsed = tuple(parse_vary(text) for text in axes)
    _refuse_fixed_and_varied(overrides, [key for key, _ in parsed], unbalance)
    spec = SweepSpec(
        params=params,
        axes=parsed,
        nonlinear=nonlinear,
        formulation=formulation,
        yield_strength=yield_strength,
        reference=load_case(reference),
    )
    check_grid_size(  # before any computation (issue 16)
        spec.n_points,
        seconds_per_point=1 / 300 if nonlinear else 1e-5,
        bytes_per_point=8.0 * (len(spec.axes) + 16),
        yes=yes,
    )
    interactive = not as_json and verbosity() >= 0 and sys.stderr.isatty()
    started = time.perf_counter()
    with contextlib.ExitStack() as stack:
        progress: Callable[[int, int], None] | None = None
        if interactive:
            bar = stack.enter_context(
                click.progressbar(
                    length=spec.n_points, label=f"{spec.method} sweep", file=sys.stderr, show_pos=True
                )
            )

            def progress(done: int, total: int) -> None:
                bar.update(done - bar.pos)

        try:
            result = run_sweep(
                spec,
                output=output,
                chunk_size=chunk_size,
                workers=workers,
                scheduler=scheduler,
                resume=resume,
                overwrite=overwrite,
                progress=progress,
            )
        except KeyboardInterrupt:
            kept = (
                f"finished chunks are kept in {output}.parts; rerun with --resume" if output else "no output"
            )
            click.echo(f"\nInterrupted: {kept}", err=True)
            sys.exit(130)
    elapsed = time.perf_counter() - started
    best = best_rows(result.table, BEST_ROWS, feasible_only=not include_infeasible)
    warnings = _warnings(result.table, best, spec)
    emit_warnings(warnings)
    if as_json:
        document = {**result.to_dict(rows=output is None), "elapsed_s": elapsed}
        document["best"] = {name: rows.to_dict(orient="records") for name, rows in best.items()}
        echo_json({**document, "warnings": warnings})
        return
    echo(f"case         {params.name}: {params.description}")
    shape = " x ".join(f"{key} ({len(values)})" for key, values in spec.axes)
    echo(f"grid         {shape} = {spec.n_points} points, {spec.method} ({formulation} formulation)")
    backend = result.backend + (f" ({result.note})" if result.note else "")
    echo(f"backend      {backend}")
    resumed = f", {result.resumed} resumed from parts" if result.resumed else ""
    rate = result.computed / elapsed if elapsed > 0 else float("inf")
    echo(f"points       {result.computed} computed in {elapsed:.2f} s ({rate:,.0f} points/s){resumed}")
    table = result.table
    bad = int((table["status"] != "ok").sum())
    if bad:
        echo(f"             {bad} point(s) without a steady state (status column)")
    infeasible = int(((table["status"] == "ok") & ~table["feasible"].astype(bool)).sum())
    if infeasible:
        how = "ranked too, marked YIELDS" if include_infeasible else "excluded from the best points"
        echo(
            f"             {infeasible} point(s) with the rod stress above the "
            f"{spec.yield_strength / 1e6:.0f} MPa yield ({how})"
        )
    for name, rows in best.items():
        result_line()
        result_line(f"best for {'the top plane (B)' if name == 'top' else 'both planes'}:")
        for line in _rows_table(rows, spec) if len(rows) else ["  no feasible point"]:
            result_line(line)
    if result.output is not None:
        echo(f"\nwrote {result.output}")


def _warnings(table: Any, best: dict[str, Any], spec: SweepSpec) -> list[str]:
    """Best points on the grid's edge (widen the range) and a grid without a feasible point."""
    warnings = []
    for name, rows in best.items():
        if not len(rows):
            warnings.append(
                f"no point of the grid keeps the rod stress below the {spec.yield_strength / 1e6:.0f} MPa "
                "yield; widen the range toward shorter, thicker or more rods"
            )
            continue
        edges = edge_axes(spec, int(rows.iloc[0]["point"]))
        if edges:
            where = ", ".join(f"{key} = {rows.iloc[0][axis_column(key)]:.6g}" for key in edges)
            plane = "the top plane (B)" if name == "top" else "both planes"
            warnings.append(
                f"the best point for {plane} lies on the edge of the grid ({where}): the optimum may be "
                f"outside it; widen the range of {', '.join(edges)}"
            )
    return warnings


def _rows_table(rows: Any, spec: SweepSpec) -> list[str]:
    keys = spec.keys
    headers = [
        *(f"{k} [{UNITS[k]}]" if UNITS[k] != "1" else k for k in keys),
        "A [mm]",
        "B [mm]",
        "ring [mm]",
        "red. A [%]",
        "red. B [%]",
        "stress [MPa]",
        "rods",
    ]
    body = [
        [
            *(f"{r[axis_column(k)]:.6g}" for k in keys),
            f"{1e3 * r['radius_A_m']:.3f}",
            f"{1e3 * r['radius_B_m']:.3f}",
            f"{1e3 * r['radius_absorber_m']:.3f}",
            f"{r['reduction_A_pct']:.1f}",
            f"{r['reduction_B_pct']:.1f}",
            f"{r['rod_stress_pa'] / 1e6:.0f}",
            "ok" if r["feasible"] else "YIELDS",
        ]
        for _, r in rows.iterrows()
    ]
    return format_table(headers, body)


def _refuse_fixed_and_varied(overrides: tuple[str, ...], varied: list[str], unbalance: float | None) -> None:
    """Refuse a key both fixed (``--set``, ``--unbalance``) and varied: every point would undo it,
    directly or through the tie of ``k_a`` and ``rod_length`` (Eq. 26)."""
    fixed = {parse_override(text)[0]: f"--set {parse_override(text)[0]}" for text in overrides}
    if unbalance is not None:
        fixed["m_D"] = "--unbalance"
    tied = {"k_a": "rod_length", "rod_length": "k_a"}
    for key in varied:
        for other in (key, tied.get(key)):
            if other in fixed:
                why = "" if other == key else " (Eq. 26 ties k_a and rod_length)"
                raise ParameterError(
                    f"{fixed[other]} and --vary {key}: every point's {key} undoes {fixed[other]}{why}; "
                    "give one of them"
                )
