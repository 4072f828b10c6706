"""``bench campbell``: natural frequencies versus spin, forward/backward whirl, critical speeds."""

import click
import numpy as np

from bench.cases import Params
from bench.cli.helpers import (
    check_plot_path,
    echo,
    echo_json,
    emit_warnings,
    format_table,
    load_params,
    save_figure,
)
from bench.cli.options import (
    Range,
    case_option,
    formulation_option,
    json_option,
    overwrite_option,
    plot_option,
    set_option,
    verbosity,
    verbosity_option,
)
from bench.model.eom import Formulation
from bench.model.response import campbell

#: number of spins, besides the case's own, shown in the table
TABLE_SPINS = 5


@click.command("campbell")
@case_option
@set_option
@click.option(
    "--sweep",
    type=Range("frequency"),
    default="0.1Hz:30Hz:300",
    show_default=True,
    metavar="START:STOP:COUNT",
    help="Spin grid for the diagram and the critical speeds.",
)
@formulation_option
@json_option
@plot_option
@overwrite_option
@verbosity_option
def campbell_command(
    case: str,
    overrides: tuple[str, ...],
    sweep: tuple[float, float, int],
    formulation: Formulation,
    as_json: bool,
    plot_path: str | None,
    overwrite: bool,
) -> None:
    """Campbell data: damped natural frequencies at a few spins (F forward, B backward whirl)."""
    check_plot_path(plot_path, overwrite=overwrite)
    params = load_params(case, overrides)
    diagram = campbell(params, np.linspace(*sweep[:2], sweep[2]), formulation=formulation)
    spins = np.unique(np.round(np.r_[np.linspace(sweep[0], sweep[1], TABLE_SPINS), params.spin_hz], 9))
    table = campbell(params, spins, formulation=formulation)
    critical = diagram.critical_speeds_hz()
    warnings = _instability(params, diagram.spin_hz, formulation)
    emit_warnings(warnings)
    if plot_path is not None:
        from bench.plots import plot_campbell

        title = f"Campbell diagram: case {params.name!r} ({formulation} formulation)"
        save_figure(plot_campbell(diagram, title=title), plot_path, overwrite=overwrite)
    if as_json:
        echo_json(
            {
                "case": params.name,
                "formulation": formulation,
                **diagram.to_dict(),
                "table": table.to_dict(),
                "plot": plot_path,
                "warnings": warnings,
            }
        )
        return
    echo(f"case         {params.name}: {params.description}")
    echo(f"formulation  {formulation}")
    echo()
    n = table.frequency_hz.shape[1]
    headers = ["spin [Hz]", *(f"mode {k + 1} [Hz]" for k in range(n))]
    rows = []
    for i, spin in enumerate(table.spin_hz):
        mark = " *" if np.isclose(spin, params.spin_hz) else ""
        cells = [f"{spin:.3g}{mark}"]
        for k in range(n):
            f = table.frequency_hz[i, k]
            zeta = table.damping_ratio[i, k]
            whirl = "F" if table.forward[i, k] else "B"
            cell = "overdamped" if np.isnan(f) else f"{f:.3f} {whirl}"
            if verbosity() > 0 and not np.isnan(f):
                cell += f" z={zeta:.3f}"
            cells.append(cell)
        rows.append(cells)
    for line in format_table(headers, rows):
        echo(line)
    echo("(* the case's spin; F forward, B backward whirl; -v adds damping ratios z)", level=0)
    echo()
    text = ", ".join(f"{c:.3f} Hz" for c in critical) or "none in the sweep"
    echo(f"critical speeds (forward modes crossing 1X, {sweep[0]:g}-{sweep[1]:g} Hz): {text}")
    if plot_path is not None:
        echo(f"wrote {plot_path}")


def _instability(params: Params, spins: np.ndarray, formulation: Formulation) -> list[str]:
    """A warning naming the spins of the sweep at which the linearized machine grows (a mode of negative
    damping), with the case's own spin when it is one of them; none when it is stable throughout."""
    from bench.errors import StabilityError
    from bench.model.linear import check_stability

    grows = []
    for spin in spins:
        try:
            check_stability(params, formulation=formulation, spin_hz=float(spin))
        except StabilityError:
            grows.append(float(spin))
    if not grows:
        return []
    try:
        check_stability(params, formulation=formulation)
        at_case = f"stable at the case's {params.spin_hz:g} Hz"
    except StabilityError as err:
        at_case = f"at the case's spin: {str(err).split(': ', 1)[-1]}, refused by bench response and record"
    span = f"{grows[0]:.4g} to {grows[-1]:.4g} Hz"
    return [
        f"the machine is unstable at {len(grows)} of the {len(spins)} spins (from {span}): a mode has "
        f"negative damping (z < 0, shown with -v); {at_case}"
    ]
