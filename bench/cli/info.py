"""``bench info``: what a record holds."""

from __future__ import annotations

import click

from bench.cli.helpers import echo, echo_json, format_table
from bench.cli.options import json_option, verbosity_option


@click.command("info")
@click.argument("path", type=click.Path(dir_okay=False))
@json_option
@verbosity_option
def info_command(path: str, as_json: bool) -> None:
    """Summarize a record: channels, rate, samples, duration, case, source, clipping."""
    from bench.inputs import open_input

    rec = open_input(path)
    info = rec.info()
    if as_json:
        echo_json(info)
        return
    meta = rec.metadata
    echo(
        f"{path}: {rec.source} record, {rec.n_samples} samples at {rec.sample_rate:g} Hz ({rec.duration:g} s)"
    )
    case = meta.get("case")
    if isinstance(case, dict):
        echo(f"case {case.get('name')}, unbalance {float(case.get('m_D', 0)) * 1e3:g} g, "
             f"spin {case.get('spin_hz')} Hz, {case.get('formulation', '')} formulation")  # fmt: skip
    if "seed" in meta:
        echo(f"seed {meta['seed']}; truth {'stored' if rec.truth is not None else 'absent'}")
    rows = [
        [ch.name, ch.unit, "-" if ch.range_v is None else f"+-{ch.range_v:g} V",
         "-" if ch.sensitivity is None else f"{ch.sensitivity * 1e3 * 9.80665:.1f} mV/g", str(ch.clipped)]
        for ch in rec.channels
    ]  # fmt: skip
    for line in format_table(["channel", "unit", "range", "sensitivity", "clipped"], rows):
        echo(line)
    for warning in meta.get("warnings", []) or []:
        echo(f"warning: {warning}")
