"""``bench export``: write a record as a plain CSV, a LabVIEW ``.lvm``, a MATLAB ``.mat`` or a TDMS file."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, get_args

import click

from bench.cli.helpers import echo, echo_json
from bench.cli.options import (
    Quantity,
    json_option,
    output_option,
    overwrite_option,
    verbosity,
    verbosity_option,
)
from bench.export.writers import ExportFormat
from bench.outputs import check_output

#: rows above which a progress bar is shown (about 8 MB of text for four channels)
PROGRESS_ROWS = 100_000


@click.command("export")
@click.argument("record_path", metavar="RECORD", type=click.Path(dir_okay=False))
@click.option(
    "--format",
    "fmt",
    type=click.Choice(get_args(ExportFormat)),
    default=None,
    help="csv: time + one column per channel; lvm: LabVIEW Measurement File; mat: MATLAB (scipy.io.savemat); "
    "tdms: NI TDMS with waveform properties; uff: UFF dataset 58 (.uff, .unv) [default: from the suffix "
    "of -o, like --plot].",
)
@output_option("File to write [default: RECORD's stem + the format's suffix in the current directory].")
@click.option(
    "--rate",
    type=Quantity("frequency", positive=True),
    default=None,
    help="Sample rate of an export without a time axis, e.g. 1kHz (as bench import --rate).",
)
@overwrite_option
@json_option
@verbosity_option
def export_command(
    record_path: str,
    fmt: ExportFormat | None,
    output: str | None,
    rate: float | None,
    overwrite: bool,
    as_json: bool,
) -> None:
    """Write a record (or any input bench reads) as CSV, LVM, MATLAB .mat, TDMS or UFF 58, samples exact.

    The format is --format, else the suffix of -o (m.lvm: LVM).
    """
    from bench.export.writers import export_record
    from bench.inputs import open_input
    from bench.replay.timeaxis import analyse_time, print_resolution

    source = Path(record_path)
    fmt = _format(fmt, output)
    target = Path(output) if output is not None else Path(f"{source.stem}.{fmt}")
    if source.exists() and target.resolve() == source.resolve():
        raise click.BadParameter(f"{target} is the input itself; give another -o FILE", param_hint="-o")
    check_output(target, overwrite=overwrite)
    record = open_input(source, rate=rate, takes_rate=True)
    for ch in record.channels:  # what the text formats cannot carry would not import back (issue 16)
        for what, text in (("name", ch.name), ("unit", ch.unit)):
            if any(ord(c) < 32 or ord(c) == 127 for c in text) or text != text.strip():
                raise click.BadParameter(
                    f"channel {ch.name!r}: its {what} {text!r} holds a control character or edge blanks, "
                    f"which a {fmt} file cannot carry (it would not import back unchanged)",
                    param_hint="RECORD",
                )
    from bench.inputs import is_hdf5

    # an export read on the way (not a record) keeps what its import saw: segments left out, gaps, NaN
    warnings = [] if is_hdf5(source) else list(record.warnings)
    if fmt == "uff":
        from bench.export.uff import uff_losses

        warnings += uff_losses(record)
    if fmt == "csv":
        warnings += _csv_losses(record)
    # the import derives the rate from the time column; say so when it will not give this one back
    time = record.time[: min(record.n_samples, 1_000_000)]
    texts = [f"{t:#.17g}" for t in time[:100].tolist()]
    textual = fmt in ("csv", "lvm")  # the binary formats carry the rate exactly
    report = analyse_time(time, None, print_resolution(texts)) if textual and record.n_samples > 1 else None
    if fmt == "csv" and record.n_samples < 2:  # no step in the time column, no other timing in a CSV
        warnings.append(
            f"a CSV of one sample has no time step; importing it needs --rate {record.sample_rate!r}Hz"
        )
    if fmt == "csv" and record.n_samples > 1 and (report is None or report.rate is None):
        warnings.append(  # far from 0 the doubles of the time column are farther apart than a step
            f"the time column (from {record.start_time!r} s) cannot resolve steps of "
            f"1/{record.sample_rate!r} s; importing this file needs --rate {record.sample_rate!r}Hz"
        )
    if report is not None and report.rate is not None and report.rate.rate_hz != record.sample_rate:
        warnings.append(
            f"the rate {record.sample_rate!r} Hz is not a round rate; importing this file will give "
            f"{report.rate.rate_hz!r} Hz (relative difference "
            f"{abs(report.rate.rate_hz / record.sample_rate - 1):.1e}); give --rate to restore it"
        )
    if record.n_samples >= PROGRESS_ROWS and not as_json and verbosity() >= 0 and sys.stderr.isatty():
        with click.progressbar(length=record.n_samples, label=f"writing {target}", file=sys.stderr) as bar:

            def progress(done: int, total: int) -> None:
                bar.update(done - bar.pos)

            export_record(record, target, fmt=fmt, overwrite=overwrite, progress=progress)
    else:
        export_record(record, target, fmt=fmt, overwrite=overwrite)
    if as_json:
        echo_json(
            {
                "input": str(source),
                "output": str(target),
                "format": fmt,
                "n_samples": record.n_samples,
                "sample_rate_hz": record.sample_rate,
                "start_time_s": record.start_time,
                "channels": [{"name": ch.name, "unit": ch.unit} for ch in record.channels],
                "size_bytes": target.stat().st_size,
                "warnings": warnings,
            }
        )
        return
    for warning in warnings:
        echo(f"warning: {warning}", level=-1)
    echo(
        f"wrote {target}: {fmt}, {len(record.channels)} channels x {record.n_samples} samples at "
        f"{record.sample_rate:.10g} Hz ({target.stat().st_size / 1e6:.3g} MB)"
    )


def _format(fmt: ExportFormat | None, output: str | None) -> ExportFormat:
    """The export format: ``--format``, else the suffix of ``-o``; the two must agree when both are given."""
    formats: tuple[ExportFormat, ...] = get_args(ExportFormat)
    suffix = "" if output is None else Path(output).suffix.lower().lstrip(".")
    suffix = "uff" if suffix == "unv" else suffix  # I-DEAS' name for a universal file
    if fmt is None:
        if suffix in formats:
            return suffix
        where = f"the suffix of -o {output}" if output is not None else "a missing -o"
        raise click.BadParameter(
            f"cannot tell the format from {where}; give -o FILE.csv, .lvm, .mat, .tdms or .uff, or --format "
            f"{'|'.join(formats)}",
            param_hint="--format",
        )
    if suffix in formats and suffix != fmt:
        raise click.BadParameter(f"--format {fmt} but -o {output} says {suffix}", param_hint="--format")
    return fmt


def _csv_losses(record: Any) -> list[str]:
    """What a CSV (time and samples only) leaves out that the orbits use, as one warning."""
    chans = record.channels
    lost = [
        what
        for what, has in (
            ("the plane heights", record.geometry is not None),
            ("the analog chain", record.chain is not None),
            ("the channels' delays", any(ch.delay for ch in chans)),
            ("sensitivities", any(ch.sensitivity is not None for ch in chans)),
            (
                "sensor axes and positions",
                any(ch.axis is not None or ch.position is not None for ch in chans),
            ),
        )
        if has
    ]
    if not lost:
        return []
    return [
        f"a CSV holds the time and the samples only: {', '.join(lost)} are not in it, so its orbits differ "
        "from the record's (an LVM, TDMS or .mat keeps them; a channel map on import gives some back)"
    ]
