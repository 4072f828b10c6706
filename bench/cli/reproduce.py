"""``bench reproduce``: the paper from scratch with the virtual bench (what ``make demo`` runs)."""

from __future__ import annotations

import sys

import click

from bench.cli.helpers import echo, echo_json
from bench.cli.options import json_option, overwrite_option, verbosity, verbosity_option


@click.command("reproduce")
@click.option(
    "-o",
    "--output",
    "directory",
    type=click.Path(file_okay=False),
    default="reproduction",
    show_default=True,
    help="Output directory.",
)
@click.option(
    "--seed",
    type=click.IntRange(0, 2**63 - 100),
    default=2014,
    show_default=True,
    help="Base seed of the records' noise.",
)
@overwrite_option
@json_option
@verbosity_option
def reproduce_command(directory: str, seed: int, overwrite: bool, as_json: bool) -> None:
    """The paper from scratch: record, process, compare, draw the figures, tabulate its numbers.

    Records mistuned and tuned (95 mm) at 250 g and 500 g through the virtual DAQ, processes them with the
    orbit pipeline, compares them, and writes the records, the paper's Figs. 8, 9, 11 and 12, an overlay,
    the rod stress of the 105 mm absorber, and summary.md/summary.json with every number the paper states.
    """
    from bench.reproduce import N_STEPS, preflight, reproduce

    preflight(directory, overwrite=overwrite)

    if verbosity() < 0 or not sys.stderr.isatty():  # -q, or not a terminal: no progress words
        result = reproduce(directory, overwrite=overwrite, seed=seed)
    else:
        bar = click.progressbar(length=N_STEPS, label="reproducing", file=sys.stderr)
        with bar:

            def step(text: str) -> None:
                bar.label = text
                bar.update(1)

            result = reproduce(directory, overwrite=overwrite, seed=seed, progress=step)
    if as_json:
        echo_json(
            {
                "directory": str(result.directory),
                "files": [str(f) for f in result.files],
                **result.summary,
                "warnings": [],
            }
        )
        return
    echo(f"wrote {len(result.files)} files to {result.directory}/")
    for row in result.summary["rows"]:
        if row["key"].startswith("reduction_"):
            echo(f"  {row['description']}: paper {row['paper']:.0f} %, bench {row['bench']:.1f} %")
    echo(f"see {result.directory}/summary.md")
