"""Command-line interface of bench: ``bench cases``, ``bench response``, ``bench campbell``.

Thin commands on top of the library: parse options (units at the edge), call the library, print an
aligned table or one JSON document (``--json``), write figures atomically (``--plot``, never
clobbering without ``--overwrite``). Library errors become one line ``Error: ...`` and exit status 2
(:mod:`bench.cli.errors`). Nothing in the library imports this package.
"""

import importlib

import click

from bench import __version__
from bench.cli.errors import BenchGroup

__all__ = ["cli", "main"]

#: command name -> (module, attribute, one-line help). Commands are imported only when run, so that
#: ``bench --help`` does not pay for numpy, scipy or matplotlib.
COMMANDS: dict[str, tuple[str, str, str]] = {
    "cases": ("bench.cli.cases", "cases_command", "List the built-in cases with their key parameters."),
    "response": (
        "bench.cli.response",
        "response_command",
        "Unbalance response (Figs. 9/12), landmarks, operating point, rod stress.",
    ),
    "campbell": (
        "bench.cli.campbell",
        "campbell_command",
        "Natural frequencies versus spin (forward/backward) and critical speeds.",
    ),
    "record": (
        "bench.cli.record",
        "record_command",
        "Simulate the four-accelerometer NI USB-6009 recording into an HDF5 record.",
    ),
    "info": ("bench.cli.info", "info_command", "What a record holds: channels, rate, case, clipping."),
    "design": (
        "bench.cli.design",
        "design_command",
        "Absorber design (Eqs. 25-26): rod search under the stress limit, nonlinear check.",
    ),
    "sweep": (
        "bench.cli.sweep",
        "sweep_command",
        "Parameter grids, linear or nonlinear, in-process or on Dask, resumable.",
    ),
    "import": (
        "bench.cli.import_cmd",
        "import_command",
        "Read a LabVIEW/SignalExpress/NI CSV/TDMS export into a record.",
    ),
    "export": (
        "bench.cli.export",
        "export_command",
        "Write a record as CSV, LabVIEW .lvm, MATLAB .mat, TDMS or UFF 58.",
    ),
    "compare": (
        "bench.cli.compare",
        "compare_command",
        "Score a run against a baseline: percent reduction per plane, whirl mode of each.",
    ),
    "reproduce": (
        "bench.cli.reproduce",
        "reproduce_command",
        "The paper from scratch: records, orbits, comparison, figures, summary (make demo).",
    ),
    "orbits": (
        "bench.cli.orbits",
        "orbits_command",
        "Orbits of both planes from acceleration records (Figs. 8/11): 1X ellipse, Smax, whirl mode.",
    ),
    "track": (
        "bench.cli.track",
        "track_command",
        "Order tracking of a run-up or coast-down: speed, 1X orbit of each plane versus speed.",
    ),
    "batch": (
        "bench.cli.batch",
        "batch_command",
        "A folder of runs through the orbit pipeline: summary table, pairs scored like compare.",
    ),
    "fit": (
        "bench.cli.fit",
        "fit_command",
        "Identify case parameters from measured runs: estimates, 95 % intervals, fitted case.",
    ),
}


class LazyBenchGroup(BenchGroup):
    """The bench group: subcommands from :data:`COMMANDS`, imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        """Names of the subcommands, in the order of :data:`COMMANDS`."""
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        """Import and return one subcommand (None for an unknown name)."""
        if cmd_name not in COMMANDS:
            return None
        module, attribute, _ = COMMANDS[cmd_name]
        command: click.Command = getattr(importlib.import_module(module), attribute)
        return command

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """List the subcommands with their one-line help, without importing them."""
        with formatter.section("Commands"):
            formatter.write_dl([(name, text) for name, (_, _, text) in COMMANDS.items()])


@click.group(cls=LazyBenchGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="bench")
def cli() -> None:
    """Virtual test bench for the rotating dynamic absorber of a vertical washing machine.

    After Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1. Quantities take units
    (250g, 13Hz, 1.5GPa); --set values are plain SI numbers.
    """


def main() -> None:
    """Console-script entry point (``bench = "bench.cli:main"``)."""
    cli()
