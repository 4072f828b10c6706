"""``bench cases``: the built-in cases, one row each."""

from typing import Any

import click

from bench.cases import builtin_cases, load_case
from bench.cli.helpers import echo, echo_json, format_table
from bench.cli.options import json_option, verbosity_option
from bench.model.absorber import absorber_frequency_hz


@click.command("cases")
@json_option
@verbosity_option
def cases_command(as_json: bool) -> None:
    """List the built-in cases (name, DOF, mass, absorber tuning, rod length and clamp, description)."""
    entries: list[dict[str, Any]] = []
    for name in builtin_cases():
        p = load_case(name)
        free = p.absorber and p.k_a is not None and p.m_a is not None
        omega_a = absorber_frequency_hz(p.k_a, p.m_a) if free and p.k_a and p.m_a else None
        entries.append(
            {
                "name": name,
                "n_dof": p.n_dof,
                "m": p.m,
                "k_a": p.k_a if p.absorber else None,
                "omega_a_hz": omega_a,
                "rod_length": p.rod_length,
                "k_clamp": p.k_clamp,
                "description": p.description,
                "params": p.to_dict(),
            }
        )
    if as_json:
        echo_json({"cases": entries})
        return
    rows = [
        [
            e["name"],
            str(e["n_dof"]),
            f"{e['m']:g}",
            "locked" if e["k_a"] is None else f"{e['k_a']:.1f}",
            "-" if e["omega_a_hz"] is None else f"{e['omega_a_hz']:.2f}",
            f"{1e3 * e['rod_length']:g}",
            "perfect" if e["k_clamp"] is None else f"{e['k_clamp']:g}",
            e["description"],
        ]
        for e in entries
    ]
    headers = [
        "name",
        "DOF",
        "m [kg]",
        "k_a [N/m]",
        "omega_a [Hz]",
        "rod length [mm]",
        "clamp [N m/rad]",
        "description",
    ]
    for line in format_table(headers, rows, align="lrrrrrrl"):
        echo(line)
