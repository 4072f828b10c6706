"""``bench cases``: the built-in cases, one row each."""

from typing import Any

import click

from bench.cases import builtin_cases, load_case
from bench.cli.helpers import echo_json, format_table, result_line
from bench.cli.options import json_option, verbosity, verbosity_option
from bench.model.absorber import absorber_frequency_hz


@click.command("cases")
@json_option
@verbosity_option
def cases_command(as_json: bool) -> None:
    """List the built-in cases, one line each: what the case is, its absorber tuning and rods.

    -v adds k_a, the rod clamp and the case file.
    """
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
                "source": p.source,
                "params": p.to_dict(),
            }
        )
    if as_json:
        echo_json({"cases": entries, "warnings": []})
        return
    detail = verbosity() > 0
    rows = []
    for e in entries:
        locked = e["k_a"] is None
        row = [
            e["name"],
            str(e["n_dof"]),
            f"{e['m']:g}",
            "locked" if locked else f"{e['omega_a_hz']:.2f}",
            "-" if locked else f"{1e3 * e['rod_length']:g}",
        ]
        if detail:
            row += [
                "-" if locked else f"{e['k_a']:.1f}",
                "-" if locked else ("perfect" if e["k_clamp"] is None else f"{e['k_clamp']:g}"),
                str(e["source"] or "-"),
            ]
        rows.append([*row, e["description"]])
    headers = ["name", "DOF", "m [kg]", "omega_a [Hz]", "rods [mm]"]
    if detail:
        headers += ["k_a [N/m]", "clamp [N m/rad]", "file"]
    headers.append("what it is")
    align = "lrrrr" + ("rrl" if detail else "") + "l"
    for line in format_table(headers, rows, align=align):
        result_line(line)
