"""The CLI's single error-translation point: library errors become one line and exit status 2.

:class:`BenchGroup` wraps every command: a :class:`~bench.errors.BenchError` raised by the library,
or a :class:`click.BadParameter` raised while parsing an option (units, ranges, choices), is
re-raised as :class:`CliError`, which click prints as ``Error: <message>`` on stderr, without a
traceback or usage text.
"""

from typing import Any

import click

from bench.errors import BenchError

__all__ = ["EXIT_BAD_INPUT", "BenchGroup", "CliError"]

#: exit status for bad input (unknown case, bad override, unstable system, existing output, ...)
EXIT_BAD_INPUT = 2


class CliError(click.ClickException):
    """A one-line error for the user; exit status 2."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(message.split()))  # one line, whatever the source message holds


class BenchGroup(click.Group):
    """A click group that translates library and option errors into :class:`CliError`."""

    def invoke(self, ctx: click.Context) -> Any:
        """Invoke the subcommand, translating errors (the only place where this happens)."""
        try:
            return super().invoke(ctx)
        except BenchError as err:
            raise CliError(str(err)) from err
        except click.BadParameter as err:
            raise CliError(err.format_message()) from err
