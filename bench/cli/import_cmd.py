"""``bench import``: read a LabVIEW/SignalExpress/NI CSV/TDMS/delimited export into an HDF5 record."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import click

from bench.cli.helpers import echo, echo_json, format_table, start_clock
from bench.cli.options import (
    Quantity,
    json_option,
    output_option,
    overwrite_option,
    verbosity,
    verbosity_option,
)
from bench.replay.detect import FORMATS

#: files this large get a progress bar (read whole, then parsed)
PROGRESS_BYTES = 8 * 1024 * 1024


@click.command("import")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@output_option("Record to write [default: INPUT's stem + .h5 in the current directory].", metavar="FILE.h5")
@click.option(
    "--channels",
    "channel_map",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="MAP.toml",
    help="Channel map: which column is which sensor, sensitivities, plane heights.",
)
@click.option("--format", "fmt", type=click.Choice(list(FORMATS)), default=None, help="Skip detection.")
@click.option(
    "--rate",
    type=Quantity("frequency", positive=True),
    default=None,
    help="Sample rate, e.g. 1kHz (required when the file has no time axis; overrides it otherwise).",
)
@click.option(
    "--segment", type=click.IntRange(min=1), default=None, metavar="N", help="Import segment N only."
)
@overwrite_option
@json_option
@verbosity_option
def import_command(
    input_path: str,
    output: str | None,
    channel_map: str | None,
    fmt: str | None,
    rate: float | None,
    segment: int | None,
    overwrite: bool,
    as_json: bool,
) -> None:
    """Read a lab export (LVM, SignalExpress, NI CSV, TDMS, UFF, bench's .mat) into a record, unchanged."""
    from bench.export import read_bench_file
    from bench.export.notes import restore
    from bench.records import check_record_output, write_record
    from bench.replay import import_file

    source = Path(input_path)
    target = Path(output) if output is not None else Path(source.stem + ".h5")
    if target.resolve() == source.resolve():
        raise click.BadParameter(f"{target} is the input itself; give another -o FILE.h5", param_hint="-o")
    check_record_output(target, overwrite=overwrite)
    size = source.stat().st_size if source.is_file() else 0
    # bench's .mat and UFF 58 are read by bench.export
    own = (
        read_bench_file(source, channels=channel_map, rate=rate) if fmt is None and source.is_file() else None
    )
    if own is not None:
        record = own
    elif size >= PROGRESS_BYTES and not as_json and verbosity() >= 0 and sys.stderr.isatty():
        with click.progressbar(length=size, label=f"reading {source.name}", file=sys.stderr) as bar:

            def progress(done: int, total: int) -> None:
                bar.update(done - bar.pos)

            record = import_file(
                source, channel_map=channel_map, fmt=fmt, rate=rate, segment=segment, progress=progress
            )
    else:
        record = import_file(source, channel_map=channel_map, fmt=fmt, rate=rate, segment=segment)
    record = restore(record)  # bench's own notes in an LVM it exported
    write_record(record, target, overwrite=overwrite)
    meta = record.metadata["import"]
    channels = [
        {
            "name": ch.name,
            "column": ch.extra.get("column", ch.name),
            "unit": ch.unit,
            "sensitivity_v_per_m_s2": ch.sensitivity,
            "sign": ch.extra.get("sign"),
            "nan_samples": ch.extra.get("nan_samples", 0),
            "clipped_samples": ch.clipped,
        }
        for ch in record.channels
    ]
    if as_json:
        document: dict[str, Any] = {
            "input": str(source),
            "output": str(target),
            "format": meta["format"],
            "segment": meta["segment"],
            "segments_in_file": meta["segments_in_file"],
            "sample_rate_hz": record.sample_rate,
            "rate": meta["rate"],
            "n_samples": record.n_samples,
            "duration_s": record.duration,
            "start_time_s": record.start_time,
            "start_datetime": record.start_datetime,
            "channels": channels,
            "geometry": None if record.geometry is None else record.geometry.to_dict(),
            "notes": meta["notes"],
            "warnings": meta["warnings"],
        }
        echo_json(document)
        return
    _print_summary(source, target, record, meta, channels)


def _print_summary(
    source: Path, target: Path, record: Any, meta: dict[str, Any], channels: list[dict[str, Any]]
) -> None:
    rate = meta["rate"]
    echo(f"input     {source}")
    echo(f"format    {meta['format']}: {meta['format_description']}")
    echo(f"segment   {meta['segment']} ({meta['segments_in_file']} in the file)")
    echo(f"rate      {record.sample_rate:.10g} Hz ({rate['derived_from']}: {rate['rule']})")
    echo(
        f"samples   {record.n_samples} per channel, {record.duration:.6g} s "
        f"from t = {record.start_time:.6g} s"
    )
    if record.start_datetime:
        echo(f"start     {record.start_datetime} ({start_clock(meta['format'])})")
    echo()
    rows = [
        [
            c["name"],
            c["column"],
            c["unit"] or "?",
            "" if c["sensitivity_v_per_m_s2"] is None else f"{c['sensitivity_v_per_m_s2']:.6g}",
            "" if c["sign"] is None else f"{c['sign']:+d}",
            str(c["nan_samples"]),
        ]
        for c in channels
    ]
    for line in format_table(
        ["channel", "column", "unit", "sens. [V/(m/s^2)]", "sign", "NaN"], rows, align="lllrrr"
    ):
        echo(line)
    for note in meta["notes"]:
        echo(f"note: {note}", level=1)
    for warning in meta["warnings"]:
        echo(f"warning: {warning}", level=-1)
    echo(f"\nwrote {target}")
