"""Exception hierarchy of bench.

Every error raised on purpose by the library derives from :class:`BenchError`. The classes also
derive from the matching built-in exception so callers that catch ``ValueError`` etc. keep working.
This module must not import click: the CLI translates these errors into ``click.ClickException``.
"""

__all__ = [
    "BenchError",
    "InputFormatError",
    "OutputExistsError",
    "ParameterError",
    "SimulationError",
    "StabilityError",
    "UnitError",
]


class BenchError(Exception):
    """Base class of all errors raised by bench."""


class InputFormatError(BenchError, ValueError):
    """An input file (case TOML, lab export, record) is malformed; the message names file, line."""


class ParameterError(BenchError, ValueError):
    """A bad case name, override or parameter value; the message names the key and the rule."""


class UnitError(BenchError, ValueError):
    """A quantity string could not be parsed; the message lists the accepted units."""


class SimulationError(BenchError, RuntimeError):
    """A numerical solver failed; the message carries the solver's own message."""


class StabilityError(ParameterError):
    """The parameters describe an unstable system, so no steady state exists."""


class OutputExistsError(BenchError, FileExistsError):
    """An output file exists and overwriting was not requested."""
