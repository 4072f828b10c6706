"""Options shared by the commands, defined once: ``--case``, ``--set``, ``--unbalance``,
``--formulation``, ``--json``, ``--overwrite``, ``-v/-q``; and the click types that parse quantities
with units ("250g", "13Hz", "1.5GPa") and ranges ("0.1Hz:30Hz:300") at the edge.

A quantity option needs its unit: a bare number is accepted only for speeds and frequencies (Hz), for
zero, and where an option's help says it is SI (``--damping``; ``--set`` and ``--vary`` values);
otherwise it is refused with a hint (``--unbalance 250``: "did you mean 250g?").
"""

from collections.abc import Callable
from typing import Any, TypeVar

import click

from bench.errors import ParameterError, UnitError
from bench.model.eom import FORMULATIONS
from bench.units import SI_UNITS, Kind, parse_quantity, parse_range

__all__ = [
    "Quantity",
    "Range",
    "case_option",
    "channels_option",
    "formulation_option",
    "json_option",
    "overwrite_option",
    "plot_option",
    "reference_option",
    "set_option",
    "unbalance_option",
    "verbosity",
    "verbosity_option",
    "yield_option",
]

F = TypeVar("F", bound=Callable[..., Any])

_VERBOSITY_KEY = "bench.verbosity"


class Quantity(click.ParamType):
    """A quantity with its unit, converted to SI by :func:`bench.units.parse_quantity`.

    A bare number is refused with a hint unless the kind's unit is obvious (Hz for frequencies,
    :data:`bench.units.BARE_UNITS`) or the number is zero; ``bare_si=True`` accepts it as SI (say so in
    the option's help).
    """

    name = "quantity"

    def __init__(self, kind: Kind, *, positive: bool = False, bare_si: bool = False) -> None:
        self.kind: Kind = kind
        self.positive = positive
        self.bare_si = bare_si

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        """Parse ``value``; a bad one fails with the accepted units listed, a bare one with a hint."""
        if isinstance(value, float):
            return value
        try:
            number = parse_quantity(value, self.kind, require_unit=not self.bare_si)
        except UnitError as err:
            self.fail(str(err), param, ctx)
        if self.positive and not number > 0:
            self.fail(f"{value!r} must be > 0 {SI_UNITS[self.kind]}", param, ctx)
        return number


class Range(click.ParamType):
    """A ``START:STOP:COUNT`` range, parsed by :func:`bench.units.parse_range`."""

    name = "range"

    def __init__(self, kind: Kind) -> None:
        self.kind: Kind = kind

    def convert(
        self, value: Any, param: click.Parameter | None, ctx: click.Context | None
    ) -> tuple[float, float, int]:
        """Parse ``value`` into ``(start, stop, count)``."""
        if isinstance(value, tuple):
            return value
        try:
            return parse_range(value, self.kind)
        except UnitError as err:
            self.fail(str(err), param, ctx)


json_option = click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON document (SI and mm) instead of tables."
)
overwrite_option = click.option("--overwrite", is_flag=True, help="Replace output files that exist.")
case_option = click.option(
    "--case",
    "case",
    required=True,
    metavar="NAME|FILE",
    help="Built-in case name (see `bench cases`) or a case TOML file.",
)
set_option = click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a case parameter (repeatable): a unit of the key's kind or a plain SI number, e.g. "
    "--set rod_length=100mm, --set k_a=40kN/m, --set spin_hz=780rpm. k_a and the rods stay tied by Eq. 26.",
)
unbalance_option = click.option(
    "--unbalance",
    type=Quantity("mass"),
    default="250g",
    show_default=True,
    help="Unbalance mass m_D, e.g. 250g or 0.5kg.",
)
formulation_option = click.option(
    "--formulation",
    type=click.Choice(FORMULATIONS),
    default="paper",
    show_default=True,
    help="Equations of motion: as published, or Lagrange-consistent absorber coupling.",
)
channels_option = click.option(
    "--channels",
    "channel_map",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="MAP",
    help="Channel map (TOML) naming the columns of a lab export (docs/channel-map.md).",
)


reference_option = click.option(
    "--reference",
    default="mistuned",
    show_default=True,
    metavar="NAME|FILE",
    help="Machine the reductions are measured against (same unbalance and spin).",
)


def yield_option(help_text: str) -> Callable[[F], F]:
    """``--yield``: the rods' yield strength [Pa], default :data:`bench.model.absorber.DEFAULT_YIELD`.

    Parameters
    ----------
    help_text : str
        The option's ``--help`` text, which differs between commands.

    Returns
    -------
    callable
        A decorator adding the option, passed to the command as ``yield_strength`` [Pa].
    """
    from bench.model.absorber import DEFAULT_YIELD

    return click.option(
        "--yield",
        "yield_strength",
        type=Quantity("stress", positive=True),
        default=f"{DEFAULT_YIELD / 1e9:g}GPa",
        show_default=True,
        help=help_text,
    )


plot_option = click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="FILE",
    help="Write the figure to FILE (format from the suffix: .png, .pdf, .svg).",
)


def _add_verbosity(step: int) -> Callable[[click.Context, click.Parameter, int], None]:
    def callback(ctx: click.Context, param: click.Parameter, count: int) -> None:
        root = ctx.find_root()
        root.meta[_VERBOSITY_KEY] = root.meta.get(_VERBOSITY_KEY, 0) + step * count

    return callback


def verbosity_option(func: F) -> F:
    """``-v/--verbose`` (more detail) and ``-q/--quiet`` (no progress or notes; the result always prints).

    Parameters
    ----------
    func : callable
        The click command (or its callback) to decorate; the options add to the shared verbosity rather
        than passing a value to it.

    Returns
    -------
    callable
        ``func`` with both options attached.
    """
    func = click.option(
        "-v",
        "--verbose",
        count=True,
        expose_value=False,
        callback=_add_verbosity(+1),
        help="Print more detail (repeatable).",
    )(func)
    return click.option(
        "-q",
        "--quiet",
        count=True,
        expose_value=False,
        callback=_add_verbosity(-1),
        help="Print only the result: no progress bar or notes (warnings still go to stderr).",
    )(func)


def verbosity() -> int:
    """The net verbosity of the current invocation: ``#-v - #-q`` (0 by default)."""
    ctx = click.get_current_context(silent=True)
    return 0 if ctx is None else int(ctx.find_root().meta.get(_VERBOSITY_KEY, 0))


def output_option(help_text: str, *, metavar: str | None = "FILE") -> Callable[[F], F]:
    """``-o/--output``: the file a command writes (never a directory), None when not given.

    Parameters
    ----------
    help_text : str
        The option's help, with the command's default file name.
    metavar : str or None
        Shown for the value in ``--help`` (None: click's default for a path).
    """
    return click.option(
        "-o",
        "--output",
        type=click.Path(dir_okay=False),
        default=None,
        metavar=metavar,
        help=help_text,
    )


#: grids beyond this many points need ``--yes`` (issue 16): the size and an estimate are printed first
LARGE_GRID_POINTS = 1_000_000

yes_option = click.option(
    "--yes", is_flag=True, help=f"Run a grid of more than {LARGE_GRID_POINTS:,} points (refused otherwise)."
)


def check_grid_size(n_points: int, *, seconds_per_point: float, bytes_per_point: float, yes: bool) -> None:
    """Refuse a grid of more than :data:`LARGE_GRID_POINTS` points unless ``--yes``, with an estimate.

    Parameters
    ----------
    n_points : int
        Points in the grid [1].
    seconds_per_point : float
        Computing time per point on one core [s], for the estimate.
    bytes_per_point : float
        Memory per point of the result [bytes], for the estimate.
    yes : bool
        The user insists (``--yes``).

    Raises
    ------
    ParameterError
        If the grid is larger than the limit and ``yes`` is false (one line with the estimate).
    """
    if n_points <= LARGE_GRID_POINTS or yes:
        return
    hours = n_points * seconds_per_point / 3600
    gigabytes = n_points * bytes_per_point / 1e9
    raise ParameterError(
        f"the grid holds {n_points:.3g} points: about {hours:.3g} h on one core and {gigabytes:.3g} GB of "
        f"results; pass --yes to run it anyway, or use at most {LARGE_GRID_POINTS:,} points"
    )
