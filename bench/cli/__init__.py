"""Command-line interface of bench: ``bench cases``, ``bench response``, ``bench campbell``.

Thin commands on top of the library: parse options (units at the edge), call the library, print an
aligned table or one JSON document (``--json``), write figures atomically (``--plot``, never
clobbering without ``--overwrite``). Library errors become one line ``Error: ...`` and exit status 2
(:mod:`bench.cli.errors`). Nothing in the library imports this package.
"""

import click

from bench import __version__
from bench.cli.campbell import campbell_command
from bench.cli.cases import cases_command
from bench.cli.errors import BenchGroup
from bench.cli.response import response_command

__all__ = ["cli", "main"]


@click.group(cls=BenchGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="bench")
def cli() -> None:
    """Virtual test bench for the rotating dynamic absorber of a vertical washing machine.

    After Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1. Quantities take units
    (250g, 13Hz, 1.5GPa); --set values are plain SI numbers.
    """


cli.add_command(cases_command)
cli.add_command(response_command)
cli.add_command(campbell_command)


def main() -> None:
    """Console-script entry point (``bench = "bench.cli:main"``)."""
    cli()
