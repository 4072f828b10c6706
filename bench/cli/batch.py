"""``bench batch``: every run in a folder through the orbit pipeline, into a summary table and pairs."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import click

from bench.cli.helpers import echo, echo_json, emit_warnings, format_table
from bench.cli.options import channels_option, json_option, overwrite_option, verbosity, verbosity_option
from bench.errors import InputFormatError
from bench.outputs import check_output

#: the summary formats, by the suffix of -o
SUFFIXES = (".csv", ".parquet")


@click.command("batch")
@click.argument("directory", metavar="DIR", type=click.Path(file_okay=False))
@channels_option
@click.option(
    "--pairs",
    "pairs_path",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="PAIRS.toml",
    help='[[pair]] tables naming baseline = "..." and candidate = "..." files [default: the [runs] '
    "tables of the channel map, else the case metadata].",
)
@click.option(
    "-o",
    "--output",
    required=True,
    type=click.Path(dir_okay=False),
    metavar="FILE.csv|FILE.parquet",
    help="Summary table, one row per run; the pairs go beside it (FILE.pairs.csv|.parquet).",
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    metavar="N",
    help="Run on a local Dask cluster of N workers [default: in-process].",
)
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT", help="Run on an existing Dask cluster.")
@click.option(
    "--resume", is_flag=True, help="Continue an interrupted batch from FILE.parts.jsonl (finished runs kept)."
)
@overwrite_option
@json_option
@verbosity_option
def batch_command(
    directory: str,
    channel_map: str | None,
    pairs_path: str | None,
    output: str,
    workers: int | None,
    scheduler: str | None,
    resume: bool,
    overwrite: bool,
    as_json: bool,
) -> None:
    """Every record or export in DIR (recursive, by content) through the orbit pipeline; pairs scored.

    One row per run (file, format, speed, 1X semi-axes of each plane with standard errors, Smax, whirl
    mode, warnings); a file that fails is listed with its reason and the batch goes on. Pairs (--pairs;
    else the channel map's [runs."FILE"] tables, state = baseline|candidate and a group; else a
    locked-absorber run against each free-absorber run of the same unbalance) are scored like bench
    compare.
    """
    from bench.batch import is_run, run_batch

    target = Path(output)
    if target.suffix.lower() not in SUFFIXES:
        raise click.BadParameter(f"{output}: give FILE.csv or FILE.parquet", param_hint="-o")
    if workers is not None and scheduler is not None:
        raise click.BadParameter("give --workers or --scheduler, not both")
    pairs_target = target.with_name(f"{target.stem}.pairs{target.suffix}")
    for out in (target, pairs_target):  # --overwrite replaces a summary, never one of the runs
        if out.resolve().is_relative_to(Path(directory).resolve()) and is_run(out):
            raise click.BadParameter(
                f"{out} is one of the runs in {directory} (a record or an export), not a table bench wrote; "
                "give another -o",
                param_hint="-o",
            )
    journal = target.with_name(f"{target.name}.parts.jsonl")
    check_output(target, overwrite=overwrite)
    check_output(pairs_target, overwrite=overwrite)
    if resume and not journal.is_file():
        raise click.BadParameter(f"no {journal} to resume from; run without --resume", param_hint="--resume")
    if journal.is_file() and not resume:
        journal.unlink()  # a batch that was not resumed starts afresh
    show = not as_json and verbosity() >= 0 and sys.stderr.isatty()
    bar: Any = click.progressbar(length=1, label="batch", file=sys.stderr) if show else None

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.length = total
            bar.update(done - bar.pos)

    try:
        result = run_batch(
            directory,
            channels=channel_map,
            pairs=pairs_path,
            exclude=[target, pairs_target],
            n_workers=workers or 0,
            scheduler=scheduler,
            progress=progress,
            journal=journal,
        )
    finally:
        if bar is not None:
            bar.render_finish()
    if not result.runs:  # a wrong folder, or runs of a suffix bench does not read: no empty tables
        why = f"; {result.warnings[0]}" if result.warnings else ""
        raise InputFormatError(f"{directory}: no record or export found (searched recursively){why}")
    _write(result.runs_frame(), target, overwrite)
    _write(result.pairs_frame(), pairs_target, overwrite)
    journal.unlink(missing_ok=True)
    failed = [r for r in result.runs if r.status == "failed"]
    warnings = [f"{r.file}: {r.reason}" for r in failed] + list(result.warnings)
    if as_json:
        echo_json({**result.to_dict(), "warnings": warnings})
        return
    _print(result)
    emit_warnings(warnings)
    resumed = f", {result.resumed} resumed" if result.resumed else ""
    echo(
        f"wrote {target} ({len(result.runs)} runs, {len(failed)} failed{resumed}) and {pairs_target} "
        f"({result.backend})"
    )


def _write(frame: Any, path: Path, overwrite: bool) -> None:
    from bench.outputs import write_atomic

    if path.suffix.lower() == ".parquet":
        write_atomic(
            path, lambda tmp: frame.to_parquet(tmp, engine="pyarrow", index=False), overwrite=overwrite
        )
    else:
        write_atomic(path, lambda tmp: frame.to_csv(tmp, index=False), overwrite=overwrite)


def _mm(value: Any) -> str:
    return "" if value is None else f"{value:.3f}"


def _print(result: Any) -> None:
    rows = []
    for r in result.runs:
        top, bottom = r.planes.get("top", {}), r.planes.get("bottom", {})
        rows.append(
            [
                r.file,
                r.status,
                "" if r.speed_hz is None else f"{r.speed_hz:.3f}",
                _mm(bottom.get("semi_major_mm")),
                _mm(top.get("semi_major_mm")),
                r.whirl_mode or "",
            ]
        )
    for line in format_table(["file", "status", "speed [Hz]", "A 1X [mm]", "B 1X [mm]", "whirl"], rows):
        echo(line)
    if result.pairs:
        echo()
        pairs = [
            [
                p.baseline,
                p.candidate,
                p.status,
                *(
                    ""
                    if p.planes.get(k, {}).get("reduction_pct") is None
                    else f"{p.planes[k]['reduction_pct']:.1f}"
                    for k in ("bottom", "top")
                ),
            ]
            for p in result.pairs
        ]
        for line in format_table(["baseline", "candidate", "status", "A red. [%]", "B red. [%]"], pairs):
            echo(line)
