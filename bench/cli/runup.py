"""``bench record --profile``: the run-up record and its summary (called by :mod:`bench.cli.record`)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import click

from bench.cli.helpers import echo, echo_json, format_table
from bench.cli.options import verbosity

#: record durations above which a progress bar is shown [s]
PROGRESS_ABOVE_S = 20.0


def record_runup(
    params: Any,
    profile_spec: str,
    config: Any,
    formulation: Any,
    seed: int,
    target: Path,
    overwrite: bool,
    gap: float,
    as_json: bool,
    yield_strength: float | None = None,
) -> None:
    """Simulate, write and summarize a run-up record.

    Parameters
    ----------
    params : Params
        The case with its unbalance.
    profile_spec : str
        ``--profile``: the compact text or a CSV/TOML path.
    config : DaqConfig
        Acquisition settings (its duration is replaced by the profile's).
    formulation : {"paper", "consistent"}
        Equations of motion.
    seed : int
        Noise seed.
    target : pathlib.Path
        Output record.
    overwrite : bool
        Replace an existing file.
    gap : float
        Tub-to-cabinet gap [m].
    as_json : bool
        Print one JSON document.
    yield_strength : float, optional
        Rod yield strength [Pa] (``--yield``); default the summary's.
    """
    from bench.model.profile import profile_from_text_or_file
    from bench.records import write_record
    from bench.runup import record_summary, simulate_runup

    profile = profile_from_text_or_file(profile_spec)
    if profile.duration > PROGRESS_ABOVE_S and verbosity() >= 0 and not as_json:
        with click.progressbar(length=1000, label="simulating the spin", file=sys.stderr) as bar:
            state = {"done": 0}

            def progress(fraction: float) -> None:
                step = int(1000 * fraction) - state["done"]
                if step > 0:
                    bar.update(step)
                    state["done"] += step

            rec = simulate_runup(
                params, profile, config=config, formulation=formulation, seed=seed, progress=progress
            )
    else:
        rec = simulate_runup(params, profile, config=config, formulation=formulation, seed=seed)
    write_record(rec, target, overwrite=overwrite)
    summary = (
        record_summary(rec, gap=gap)
        if yield_strength is None
        else record_summary(rec, gap=gap, yield_strength=yield_strength)
    )
    for warning in rec.warnings:
        click.echo(f"Warning: {warning}", err=True)
    if as_json:
        document = {"path": str(target), **rec.describe(), "runup": summary.to_dict()}
        echo_json({**document, "warnings": list(rec.warnings)})
        return
    echo(f"wrote {target}")
    echo(
        f"case {params.name}, unbalance {params.m_D * 1e3:g} g, profile {profile.text}, "
        f"{formulation} formulation"
    )
    echo(
        f"{rec.n_samples} samples x {len(rec.channels)} channels at {rec.sample_rate:g} Hz "
        f"({rec.duration:g} s)"
    )
    rows = [
        [plane, f"{v['radius'] * 1e3:.2f}", f"{v['speed_hz']:.2f}", f"{v['time']:.2f}"]
        for plane, v in summary.peak.items()
    ]
    for line in format_table(["plane", "peak orbit [mm]", "at speed [Hz]", "at time [s]"], rows):
        echo(line)
    echo(f"clearance margin {summary.clearance_margin * 1e3:.2f} mm against a {summary.gap * 1e3:g} mm gap")
    if summary.peak_stress == summary.peak_stress:  # not NaN: a free absorber
        echo(
            f"peak rod stress {summary.peak_stress / 1e6:.0f} MPa at {summary.peak_stress_speed_hz:.2f} Hz "
            f"({summary.peak_stress_time:.2f} s), yield {summary.yield_strength / 1e6:.0f} MPa"
        )
        if summary.first_yield_time is None:
            echo("the rods stay below yield")
        else:
            echo(
                f"the rods yield first at {summary.first_yield_time:.2f} s, "
                f"{summary.first_yield_speed_hz:.2f} Hz"
            )
