"""``bench info``: what a record holds, or what a lab export holds once imported."""

from __future__ import annotations

from typing import Any

import click

from bench.cli.helpers import echo, echo_json, format_table, start_clock
from bench.cli.options import channels_option, json_option, verbosity_option
from bench.units import G_N


@click.command("info")
@click.argument("path", type=click.Path(dir_okay=False))
@channels_option
@json_option
@verbosity_option
def info_command(path: str, channel_map: str | None, as_json: bool) -> None:
    """Summarize a record or an export: channels, rate, samples, duration, case, source, clipping."""
    from bench.inputs import open_input
    from bench.replay.importer import NoTimeAxisError

    try:
        rec = open_input(path, channels=channel_map)
    except NoTimeAxisError as err:  # still described: what is there, and what is missing
        _describe_export(path, str(err), as_json)
        return
    if as_json:
        echo_json({**rec.describe(), "warnings": list(rec.warnings)})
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
    echo(f"chain: {'unknown (nothing undone)' if rec.chain is None else rec.chain.describe()}")
    if rec.spin_hz is not None or rec.unbalance is not None:
        spin = "?" if rec.spin_hz is None else f"{rec.spin_hz:g} Hz"
        unb = "?" if rec.unbalance is None else f"{rec.unbalance * 1e3:g} g"
        echo(f"run: spin {spin}, unbalance {unb}")
    imported = meta.get("import")
    if isinstance(imported, dict):
        _import_lines(rec, imported)
    rows = [
        [ch.name, ch.unit or "?", "-" if ch.range_v is None else f"+-{ch.range_v:g} V",
         "-" if ch.sensitivity is None else f"{ch.sensitivity * 1e3 * G_N:.1f} mV/g", str(ch.clipped)]
        for ch in rec.channels
    ]  # fmt: skip
    for line in format_table(["channel", "unit", "range", "sensitivity", "clipped"], rows):
        echo(line)
    for warning in rec.warnings:
        echo(f"warning: {warning}")


def _describe_export(path: str, missing: str, as_json: bool) -> None:
    """An export without a time axis: its segments, channels and rows, and that --rate is needed."""
    from bench.replay.importer import describe_export

    facts = describe_export(path, missing=missing)
    if as_json:
        echo_json(facts)
        return
    echo(f"{path}: {facts['format']} export, not importable as it is: {missing.split(': ', 2)[-1]}")
    for seg in facts["segments"]:
        names = ", ".join(f"{c['name']} ({c['unit'] or '?'})" for c in seg["channels"])
        echo(f"{seg['label']}: {seg['rows']} rows, {len(seg['channels'])} channels: {names}")
    for warning in facts["warnings"]:
        echo(f"warning: {warning}")


def _from_line(line: int) -> str:
    """`` from line N`` for a text export; nothing for a binary one (line 0)."""
    return f" from line {line}" if line else ""


def _import_lines(rec: Any, imported: dict[str, Any]) -> None:
    """The facts of an import: file, format, segments, rate derivation, start, notes (-v)."""
    rate = imported.get("rate", {}) if isinstance(imported.get("rate"), dict) else {}
    echo(f"file      {imported.get('file', '')} ({imported.get('size_bytes', 0)} bytes)")
    echo(f"format    {imported.get('format', '')}: {imported.get('format_description', '')}")
    echo(
        f"segment   {imported.get('segment', '')} ({imported.get('segments_in_file', 1)} in the file, "
        f"{imported.get('rows', rec.n_samples)} rows{_from_line(imported.get('first_line', 0))})"
    )
    echo(f"rate      {rec.sample_rate:.10g} Hz from {rate.get('derived_from', '?')}: {rate.get('rule', '')}")
    start = f"start     t = {rec.start_time:.10g} s"
    if rec.start_datetime:
        start += f", {rec.start_datetime} ({start_clock(imported.get('format', ''))})"
    echo(start)
    units = ", ".join(f"{ch.name} [{ch.unit or '?'}]" for ch in rec.channels)
    echo(f"units     {units}")
    for note in imported.get("notes", []) or []:
        echo(f"note: {note}", level=1)
