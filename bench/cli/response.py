"""``bench response``: unbalance response (paper Figs. 9/12), landmarks, operating point, rod stress."""

from typing import Any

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
    result_line,
    save_figure,
)
from bench.cli.options import (
    Quantity,
    Range,
    case_option,
    formulation_option,
    json_option,
    overwrite_option,
    plot_option,
    set_option,
    unbalance_option,
    verbosity_option,
    yield_option,
)
from bench.model.absorber import absorber_frequency_hz
from bench.model.eom import Formulation, absorber_values
from bench.model.linear import check_stability
from bench.model.response import DEFAULT_SWEEP, Landmarks, campbell, landmarks, unbalance_response
from bench.operating import NonlinearCheck, OperatingPoint, nonlinear_check, operating_point
from bench.rods import rod_model_warnings

#: spins of the Campbell data behind the critical speeds (at most)
CAMPBELL_POINTS = 600

_POINT_NAMES = {"A": "A (basket bottom)", "B": "B (basket top)", "absorber": "absorber (relative)"}


@click.command("response")
@case_option
@set_option
@unbalance_option
@click.option(
    "--spin",
    type=Quantity("frequency"),
    default=None,
    help="Operating spin, e.g. 13Hz or 780rpm (default: the case's spin_hz).",
)
@click.option(
    "--sweep",
    type=Range("frequency"),
    default=None,
    metavar="START:STOP:COUNT",
    help=f"Spin sweep for the curves and landmarks [default: {DEFAULT_SWEEP[0]:g}Hz:"
    f"{DEFAULT_SWEEP[1]:g}Hz:{DEFAULT_SWEEP[2]}].",
)
@formulation_option
@yield_option("Yield strength of the absorber rods, e.g. 1.5GPa.")
@click.option("--nonlinear", is_flag=True, help="Also solve the nonlinear periodic steady state.")
@json_option
@plot_option
@overwrite_option
@verbosity_option
def response_command(
    case: str,
    overrides: tuple[str, ...],
    unbalance: float,
    spin: float | None,
    sweep: tuple[float, float, int] | None,
    formulation: Formulation,
    yield_strength: float,
    nonlinear: bool,
    as_json: bool,
    plot_path: str | None,
    overwrite: bool,
) -> None:
    """Unbalance response per unit unbalance over a spin sweep and the orbits at the operating spin."""
    check_plot_path(plot_path, overwrite=overwrite)
    params = load_params(case, overrides, unbalance=unbalance, spin=spin)
    check_stability(params, formulation=formulation)
    start, stop, count = DEFAULT_SWEEP if sweep is None else sweep
    response = unbalance_response(params, np.linspace(start, stop, count), formulation=formulation)
    marks = landmarks(response)
    critical = campbell(
        params, np.linspace(start, stop, min(count, CAMPBELL_POINTS)), formulation=formulation
    ).critical_speeds_hz()
    op = operating_point(params, formulation=formulation, yield_strength=yield_strength)
    check = (
        nonlinear_check(params, formulation=formulation, yield_strength=yield_strength) if nonlinear else None
    )
    if plot_path is not None:
        from bench.plots import plot_unbalance_response

        save_figure(plot_unbalance_response(response), plot_path, overwrite=overwrite)
    warnings = _warnings(op, check)
    if params.absorber:
        warnings += rod_model_warnings(params.n_rods, params.rod_length, params.rod_diameter)
    emit_warnings(warnings)
    if as_json:
        document: dict[str, Any] = {
            "case": params.name,
            "source": params.source,
            "formulation": formulation,
            "unbalance_kg": params.m_D,
            **response.to_dict(),
            "omega_a_hz": _omega_a(params),
            "landmarks": marks.to_dict(),
            "crossings_hz": marks.crossings_hz,
            "critical_speeds_hz": critical,
            "operating_point": op.to_dict(),
            "rod_stress": None if op.rod_stress is None else op.rod_stress.to_dict(),
            "nonlinear": None if check is None else check.to_dict(),
            "params": params.to_dict(),
            "plot": plot_path,
            "warnings": warnings,
        }
        echo_json(document)
        return
    _print_header(params, formulation, (start, stop, count))
    _print_landmarks(params, marks, critical)
    _print_operating_point(op)
    if check is not None:
        _print_nonlinear(check)
    if plot_path is not None:
        echo(f"\nwrote {plot_path}")


def _warnings(op: OperatingPoint, check: NonlinearCheck | None) -> list[str]:
    """Rods above yield at the operating point (linear, and nonlinear when solved)."""
    warnings = []
    for how, stress in (
        ("linear", op.rod_stress),
        ("nonlinear", None if check is None else check.rod_stress),
    ):
        if stress is not None and stress.yields:
            warnings.append(
                f"rod stress ({how}) {stress.stress / 1e6:,.0f} MPa is above the "
                f"{stress.yield_strength / 1e6:,.0f} MPa yield ({1e3 * stress.rod_length:g} mm rods): "
                "the rods of this absorber would yield"
            )
    return warnings


def _omega_a(params: Params) -> float | None:
    if not params.absorber:
        return None
    m_a, _, k_a, _ = absorber_values(params)
    return absorber_frequency_hz(k_a, m_a)


def _print_header(params: Params, formulation: str, sweep: tuple[float, float, int]) -> None:
    echo(f"case         {params.name}: {params.description}")
    echo(f"formulation  {formulation}")
    echo(
        f"unbalance    {1e3 * params.m_D:g} g at {1e3 * params.e_D:g} mm "
        f"(m_D e_D = {params.m_D * params.e_D:.4g} kg m)"
    )
    omega_a = _omega_a(params)
    if omega_a is None:
        echo("absorber     locked to the basket (4 DOF)")
    else:
        echo(
            f"absorber     free, omega_a = {omega_a:.2f} Hz "
            f"(k_a = {params.k_a:g} N/m, m_a = {params.m_a:g} kg)"
        )
    echo(f"sweep        {sweep[0]:g} to {sweep[1]:g} Hz, {sweep[2]} points", level=1)


def _print_landmarks(params: Params, marks: Landmarks, critical: list[float]) -> None:
    omega_a = _omega_a(params)
    items: list[tuple[str, float]] = [("resonance", f) for f in marks.resonances_hz]
    items += [(f"anti-resonance {p}", f) for p in ("A", "B") for f in marks.antiresonances_hz[p]]
    items += [("|A| = |B| crossing", f) for f in marks.crossings_hz]
    items += [("critical speed (1X)", f) for f in critical]
    headers = ["landmark", "spin [Hz]"]
    if omega_a is not None:
        headers.append("phi'/omega_a [-]")
    rows = []
    for label, f in items:
        row = [label, f"{f:.3f}"]
        if omega_a is not None:
            row.append(f"{f / omega_a:.3f}")
        rows.append(row)
    result_line()
    for line in format_table(headers, rows) if rows else ["landmarks: none in the sweep"]:
        result_line(line)


def _print_operating_point(op: OperatingPoint) -> None:
    ratio = "" if op.frequency_ratio is None else f", phi'/omega_a = {op.frequency_ratio:.3f}"
    result_line()
    result_line(f"operating point: spin {op.spin_hz:g} Hz{ratio}")
    headers = ["point", "response [mm/(kg m)]", "orbit radius [mm]", "phase [deg]", "whirl"]
    rows = [
        [
            _POINT_NAMES[name],
            f"{1e3 * o.amplitude:.2f}",
            f"{1e3 * o.radius:.3f}",
            f"{o.phase_deg:.1f}",
            o.whirl,
        ]
        for name, o in op.orbits.items()
    ]
    for line in format_table(headers, rows, align="lrrrl"):
        result_line(line)
    a, b = op.orbits["A"].radius, op.orbits["B"].radius
    result_line(f"whirl mode: {op.mode}; top/bottom orbit ratio |B|/|A| = {b / a:.3f}")
    stress = op.rod_stress
    if stress is not None:
        verdict = "YIELDS" if stress.yields else "PASS"
        result_line(
            f"rod stress: {stress.stress / 1e6:.1f} MPa vs yield {stress.yield_strength / 1e6:.0f} MPa "
            f"({1e3 * stress.rod_length:g} mm rods, ring deflection {1e3 * stress.deflection:.3f} mm): "
            f"{verdict}, safety factor {stress.safety_factor:.2f}"
        )


def _print_nonlinear(check: NonlinearCheck) -> None:
    result_line()
    result_line(f"nonlinear periodic steady state: {check.steady.message}")
    diff = check.relative_difference()
    rows = [
        [
            _POINT_NAMES[p],
            f"{1e3 * lin:.4f}",
            f"{1e3 * check.nonlinear_radius[p]:.4f}",
            f"{100 * diff[p]:+.3f} %",
        ]
        for p, lin in check.linear_radius.items()
    ]
    for line in format_table(["point", "linear [mm]", "nonlinear 1X [mm]", "difference"], rows):
        result_line(line)
    if check.rod_stress is not None:
        s = check.rod_stress
        verdict = "YIELDS" if s.yields else "PASS"
        result_line(
            f"rod stress (nonlinear): {s.stress / 1e6:.1f} MPa: {verdict}, "
            f"safety factor {s.safety_factor:.2f}"
        )
