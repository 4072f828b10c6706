"""``bench design``: absorber search under the rod-stress limit; linear search, nonlinear confirmation."""

import math
from typing import Any, Literal

import click

from bench.cases import Params, load_case, parse_override
from bench.cli.helpers import (
    check_plot_path,
    echo,
    echo_json,
    emit_warnings,
    format_table,
    load_params,
    option_given,
    refuse_set_conflicts,
    result_line,
    save_figure,
)
from bench.cli.options import (
    Quantity,
    check_grid_size,
    formulation_option,
    json_option,
    overwrite_option,
    plot_option,
    reference_option,
    set_option,
    verbosity_option,
    yes_option,
    yield_option,
)
from bench.design import (
    DEFAULT_SAFETY_FACTOR,
    PAPER_WINDOW_HZ,
    Design,
    DesignSpace,
    design_absorber,
    parse_values,
    rod_set_frequency_hz,
    tuning_rod_length,
)
from bench.errors import BenchError, ParameterError
from bench.model.absorber import tuning_stiffness
from bench.model.eom import Formulation, absorber_values
from bench.rods import rod_model_warnings
from bench.units import Kind

#: points of a range given without COUNT
RANGE_COUNTS = {"rod_length": 501, "rod_diameter": 5, "m_a": 5, "d_a": 20}


class Values(click.ParamType):
    """One value, a comma list or ``START:STOP[:COUNT]`` (:func:`bench.design.parse_values`).

    Values need their unit as for :class:`~bench.cli.options.Quantity` (a bare number is refused with a
    hint, except counts and zero), unless ``bare_si=True``.
    """

    name = "values"

    def __init__(
        self, kind: Kind, *, count: int, integer: bool = False, positive: bool = True, bare_si: bool = False
    ) -> None:
        self.kind: Kind = kind
        self.count = count
        self.integer = integer
        self.positive = positive
        self.bare_si = bare_si

    def convert(
        self, value: Any, param: click.Parameter | None, ctx: click.Context | None
    ) -> tuple[float, ...]:
        """Parse ``value``; a bad one fails with the rule."""
        if isinstance(value, tuple):
            return value
        try:
            values = parse_values(
                str(value), self.kind, count=self.count, integer=self.integer, require_unit=not self.bare_si
            )
        except BenchError as err:
            self.fail(str(err), param, ctx)
        low = min(values)
        if low < 0 or (self.positive and low == 0):
            self.fail(f"{value!r}: every value must be {'> 0' if self.positive else '>= 0'}", param, ctx)
        return values


@click.command("design")
@click.option(
    "--case",
    "case",
    default="tuned",
    show_default=True,
    metavar="NAME|FILE",
    help="Built-in case name (see `bench cases`) or a case TOML file, with a free absorber.",
)
@set_option
@click.option(
    "--target-top",
    "target_top",
    is_flag=True,
    help="Smallest orbit at the basket top, B (default).",
)
@click.option(
    "--target-both",
    "target_both",
    is_flag=True,
    help="Best trade-off of both planes: the largest of the smaller reduction (paper: 11.6-13 Hz).",
)
@click.option(
    "--unbalance",
    type=Quantity("mass", positive=True),
    default="500g",
    show_default=True,
    help="Worst unbalance: the stress is checked and the orbits reported there.",
)
@yield_option("Yield strength of the rods (assumed spring-steel wire, docs/model.md).")
@click.option(
    "--safety-factor",
    type=click.FloatRange(min=1.0),
    default=DEFAULT_SAFETY_FACTOR,
    show_default=True,
    help="Safety factor on the yield strength.",
)
@click.option(
    "--length",
    "lengths",
    type=Values("length", count=RANGE_COUNTS["rod_length"]),
    default="80mm:130mm",
    show_default=True,
    metavar="START:STOP[:COUNT]",
    help=f"Rod lengths to search (COUNT default {RANGE_COUNTS['rod_length']}).",
)
@click.option(
    "--diameter",
    "diameters",
    type=Values("length", count=RANGE_COUNTS["rod_diameter"]),
    default=None,
    metavar="VALUES",
    help="Rod diameters, e.g. 2.5mm or 2.5mm,3mm or 2mm:3.5mm:7 (default: the case's).",
)
@click.option(
    "--rods",
    "rods",
    type=Values("dimensionless", count=0, integer=True),
    default=None,
    metavar="VALUES",
    help="Numbers of rods, e.g. 8 or 8,10,12 or 6:12 (default: the case's).",
)
@click.option(
    "--ring-mass",
    "ring_masses",
    type=Values("mass", count=RANGE_COUNTS["m_a"]),
    default=None,
    metavar="VALUES",
    help="Ring masses m_a, e.g. 5kg or 4kg:6kg:5 (default: the case's).",
)
@click.option(
    "--damping",
    "dampings",
    type=Values("damping", count=RANGE_COUNTS["d_a"], positive=False, bare_si=True),
    default=None,
    metavar="VALUES",
    help=f"Absorber damping d_a [N s/m], e.g. 10 or 5:200 (COUNT default {RANGE_COUNTS['d_a']}).",
)
@reference_option
@click.option("--no-confirm", is_flag=True, help="Skip the nonlinear confirmation of the chosen design.")
@formulation_option
@json_option
@plot_option
@overwrite_option
@yes_option
@verbosity_option
def design_command(
    case: str,
    overrides: tuple[str, ...],
    target_top: bool,
    target_both: bool,
    unbalance: float,
    yield_strength: float,
    safety_factor: float,
    lengths: tuple[float, ...],
    diameters: tuple[float, ...] | None,
    rods: tuple[float, ...] | None,
    ring_masses: tuple[float, ...] | None,
    dampings: tuple[float, ...] | None,
    reference: str,
    no_confirm: bool,
    formulation: Formulation,
    as_json: bool,
    plot_path: str | None,
    overwrite: bool,
    yes: bool,
) -> None:
    """Search rod length (and diameter, rods, ring mass, damping where given) under the rod stress limit.

    k_a of every candidate follows from Eq. 26 (n_rods 12 E I / l^3; Eq. 26' with k_clamp); the search uses
    the linear response and the chosen design is confirmed with the nonlinear periodic steady state.
    """
    if target_top and target_both:
        raise ParameterError("--target-top and --target-both: give one target")
    target: Literal["top", "both"] = "both" if target_both else "top"
    check_plot_path(plot_path, overwrite=overwrite)
    _refuse_searched_sets(overrides)
    params = load_params(case, overrides)
    if "m_D" in {parse_override(text)[0] for text in overrides} and not option_given("unbalance"):
        unbalance = params.m_D  # --set m_D=... is the worst unbalance unless --unbalance is given
    allowed: dict[str, tuple[float, ...]] = {"rod_length": lengths}
    for key, values in (
        ("rod_diameter", diameters),
        ("n_rods", rods),
        ("m_a", ring_masses),
        ("d_a", dampings),
    ):
        if values is not None:
            allowed[key] = values
    check_grid_size(  # before any computation (issue 16)
        math.prod(len(v) for v in allowed.values()),
        seconds_per_point=1e-4,
        bytes_per_point=400.0,
        yes=yes,
    )
    space = DesignSpace.around(params, **allowed)
    design = design_absorber(
        params,
        space,
        target=target,
        unbalance=unbalance,
        yield_strength=yield_strength,
        safety_factor=safety_factor,
        reference=load_case(reference),
        formulation=formulation,
        confirm=not no_confirm,
    )
    if plot_path is not None:
        from bench.plots.design import plot_design

        save_figure(plot_design(design), plot_path, overwrite=overwrite)
    warnings = [
        *_warnings(design, space),
        *rod_model_warnings(design.params.n_rods, design.params.rod_length, design.params.rod_diameter),
    ]
    emit_warnings(warnings)
    if as_json:
        echo_json(
            {
                "case": params.name,
                "tuning": _tuning(params),
                **design.to_dict(),
                "plot": plot_path,
                "warnings": warnings,
            }
        )
        return
    _print(params, design)
    if plot_path is not None:
        echo(f"\nwrote {plot_path}")


def _refuse_searched_sets(overrides: tuple[str, ...]) -> None:
    """Refuse a ``--set`` that the search would undo: the rod length (``k_a`` re-derives it) is always
    searched, the other design variables when their option is given; ``m_D`` with ``--unbalance``."""
    keys = refuse_set_conflicts(
        overrides,
        {
            "m_D": ("unbalance", "--unbalance"),
            "n_rods": ("rods", "--rods"),
            "rod_diameter": ("diameters", "--diameter"),
            "m_a": ("ring_masses", "--ring-mass"),
            "d_a": ("dampings", "--damping"),
        },
    )
    searched = sorted(keys & {"rod_length", "k_a"})
    if searched:
        raise ParameterError(
            f"--set {searched[0]}=...: bench design searches the rod length (and so k_a, Eq. 26) itself; "
            "give the lengths to search with --length"
        )


#: design variable -> (option, display factor, unit) for the edge warning
_EDGE_OPTIONS = {
    "rod_length": ("--length", 1e3, "mm"),
    "rod_diameter": ("--diameter", 1e3, "mm"),
    "n_rods": ("--rods", 1.0, ""),
    "m_a": ("--ring-mass", 1.0, "kg"),
    "d_a": ("--damping", 1.0, "N s/m"),
}


def _warnings(design: Design, space: DesignSpace) -> list[str]:
    """A chosen value on the edge of the searched range: the optimum may be outside, widen it."""
    warnings = []
    for name in design.edges:
        option, factor, unit = _EDGE_OPTIONS[name]
        values = getattr(space, name)
        chosen = factor * float(getattr(design.params, name))
        u = f" {unit}" if unit else ""
        warnings.append(
            f"the best design lies on the edge of the searched {name} ({chosen:g}{u} of "
            f"{factor * min(values):g}-{factor * max(values):g}{u}): the optimum may be outside it; "
            f"widen the range ({option})"
        )
    return warnings


def _tuning(params: Params) -> dict[str, float]:
    """Eq. 25-26 both ways for the case: rods tuned to the spin, and the frequency of the case's rods."""
    m_a, _, _, _ = absorber_values(params)
    n, d, E = params.n_rods, params.rod_diameter, params.E_rod
    k_a = tuning_stiffness(m_a, params.spin_hz)
    return {
        "spin_hz": params.spin_hz,
        "tuned_k_a_n_per_m": k_a,
        "tuned_rod_stiffness_n_per_m": k_a / params.n_rods,
        "tuned_rod_length_m": tuning_rod_length(
            m_a, params.spin_hz, n_rods=n, diameter=d, E=E, k_clamp=params.k_clamp
        ),
        "case_rod_length_m": params.rod_length,
        "case_omega_a_hz": rod_set_frequency_hz(
            m_a, n_rods=n, diameter=d, length=params.rod_length, E=E, k_clamp=params.k_clamp
        ),
    }


def _eq26(params: Params) -> str:
    """The rod equation in force: Eq. 26 (perfect clamp) or Eq. 26' (``k_clamp``, docs/model.md)."""
    return "Eq. 26" if params.k_clamp is None else f"Eq. 26', k_clamp {params.k_clamp:g} N m/rad"


def _print(params: Params, d: Design) -> None:
    t = _tuning(params)
    p = d.params
    echo(f"case         {params.name}: {params.description}")
    echo(
        f"tuning       Eq. 25: k_a = {t['tuned_k_a_n_per_m']:,.1f} N/m "
        f"({t['tuned_rod_stiffness_n_per_m']:,.1f} N/m per rod) tunes to {t['spin_hz']:g} Hz; "
        f"{_eq26(params)}: {1e3 * t['tuned_rod_length_m']:.1f} mm rods; "
        f"the case's {1e3 * t['case_rod_length_m']:g} mm rods give {t['case_omega_a_hz']:.2f} Hz"
    )
    echo(
        f"search       {d.n_candidates} candidates, {d.n_feasible} below {d.allowable_stress / 1e6:.0f} MPa "
        f"(yield {d.yield_strength / 1e6:.0f} MPa / {d.safety_factor:g}) at {1e3 * p.m_D:g} g; "
        f"target: {'top plane (B)' if d.target == 'top' else 'both planes'}"
    )
    window = PAPER_WINDOW_HZ[0] <= d.omega_a_hz <= PAPER_WINDOW_HZ[1]
    result_line()
    result_line(
        f"design       {p.n_rods} rods x {1e3 * p.rod_diameter:g} mm x {1e3 * p.rod_length:.1f} mm, "
        f"m_a = {p.m_a:g} kg, d_a = {p.d_a:g} N s/m"
    )
    result_line(
        f"             k_a = {p.k_a:,.1f} N/m ({_eq26(p)}), omega_a = {d.omega_a_hz:.2f} Hz, "
        f"phi'/omega_a = {d.frequency_ratio:.3f}" + (" (in the paper's 11.6-13 Hz window)" if window else "")
    )
    f2, margin = d.second_resonance_hz, d.resonance_margin
    if f2 is not None and margin is not None:
        echo(f"             second resonance {f2:.2f} Hz, {100 * margin:.0f} % above the spin")
    rows = []
    metrics = [d.linear] if d.nonlinear is None else [d.linear, d.nonlinear]
    for m in metrics:
        rows.append(
            [
                m.method,
                f"{1e3 * m.radius_A:.3f}",
                f"{1e3 * m.radius_B:.3f}",
                f"{1e3 * m.radius_absorber:.3f}",
                f"{100 * m.reduction_A:.1f}",
                f"{100 * m.reduction_B:.1f}",
                f"{m.rod_stress / 1e6:.0f}",
            ]
        )
    headers = [
        "model",
        "A [mm]",
        "B [mm]",
        "ring [mm]",
        "reduction A [%]",
        "reduction B [%]",
        "stress [MPa]",
    ]
    result_line()
    for line in format_table(headers, rows):
        result_line(line)
    diff = d.nonlinear_difference
    if diff is not None:
        worst = max(abs(v) for v in diff.values())
        echo(f"nonlinear vs linear: largest radius difference {100 * worst:.3f} %")
    result_line(
        f"rod stress {d.linear.rod_stress / 1e6:.0f} MPa, safety factor "
        f"{d.yield_strength / d.linear.rod_stress:.2f} on yield (required {d.safety_factor:g})"
    )
    echo(f"reductions against {d.reference!r} at {1e3 * p.m_D:g} g and {p.spin_hz:g} Hz", level=1)
