"""The CLI's single error-translation point: every failure becomes one line and exit status 2.

:class:`BenchGroup` wraps every command. A :class:`~bench.errors.BenchError` raised by the library, a
:class:`click.BadParameter` raised while parsing an option (units, ranges, choices), and whatever the
operating system, h5py, the TOML parser or the decoders raise (:class:`OSError`,
:class:`UnicodeError`, :class:`RecursionError`, :class:`OverflowError`, :class:`MemoryError`) become
``Error: <message>`` on one line of stderr with exit status 2 (a reader that goes away,
``bench ... | head``, is not an error: the outputs stay, nothing is printed, exit status 141 as for
SIGPIPE). Anything else is a bug in bench: it is reported as ``Error: internal error: ...`` (exit
status 2 too), with the traceback only under ``-v``. Click's usage errors (unknown option or command,
extra argument) take the same one-line form.

Around the whole invocation (:meth:`BenchGroup.main`): SIGTERM and SIGHUP unwind the command like
SIGINT does, so temporary files are removed (:func:`bench.outputs.write_atomic`); outputs the failed
command had already published are removed (:func:`bench.outputs.discard_created`); library log lines
and Python warnings stay off the terminal (under ``-v`` warnings are printed, one line each, after the
command).
"""

from __future__ import annotations

import contextlib
import logging
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Iterator
from typing import Any

import click

from bench.errors import BenchError

__all__ = ["EXIT_BAD_INPUT", "BenchGroup", "CliError", "Terminated", "translate"]

#: exit status for bad input (unknown case, bad override, unstable system, existing output, ...)
EXIT_BAD_INPUT = 2
#: exit status when the reader of the output went away (``bench ... | head``): 128 + SIGPIPE, as the shell
#: reports a tool killed by the signal
EXIT_BROKEN_PIPE = 128 + 13

#: the click context key of the verbosity (``bench.cli.options``)
_VERBOSITY_KEY = "bench.verbosity"
#: the verbosity of the last invocation (read after the context is gone, to print warnings under -v)
_LAST: dict[str, int] = {"verbosity": 0}


class _NeverRaised(click.UsageError):
    """Stands in for click's NoArgsIsHelpError on click < 8.2."""


#: click's "no arguments: show the help" (click >= 8.2), not an error to squeeze into one line
_NO_ARGS_IS_HELP: type[click.UsageError] = getattr(click.exceptions, "NoArgsIsHelpError", _NeverRaised)


def _one_line(message: str) -> str:
    return " ".join(str(message).split())


class CliError(click.ClickException):
    """A one-line error for the user; exit status 2."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, message: str) -> None:
        super().__init__(_one_line(message))  # one line, whatever the source message holds


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwinds the command (cleaning temporaries) like KeyboardInterrupt."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        #: the signal number
        self.signum = signum


def _os_message(err: OSError) -> str:
    reason = err.strerror or str(err) or type(err).__name__
    name = err.filename
    return f"{name}: {reason}" if name else reason


def translate(err: BaseException) -> str | None:
    """The one-line message for an error that is the user's or the machine's, None for a bug.

    Parameters
    ----------
    err : BaseException
        The exception a command raised.

    Returns
    -------
    str or None
        The message (without ``Error:``); None when ``err`` is a bug in bench (an internal error).

    Examples
    --------
    >>> translate(OSError(28, "No space left on device", "out.h5"))
    'out.h5: No space left on device'
    >>> translate(ZeroDivisionError("division by zero")) is None
    True
    """
    if isinstance(err, BenchError):
        return str(err)
    if isinstance(err, click.BadParameter):
        return err.format_message()
    if isinstance(err, MemoryError):
        return "out of memory: the input or the requested size is too large for this machine"
    if isinstance(err, RecursionError):
        return "input nested too deeply (Python's recursion limit reached)"
    if isinstance(err, OSError):
        return _os_message(err)
    if isinstance(err, UnicodeError):
        return f"cannot decode the input: {err}"
    if isinstance(err, OverflowError):
        return f"number too large: {err}"
    if type(err).__name__ == "TOMLDecodeError":
        return f"invalid TOML: {err}"
    return None


class BenchGroup(click.Group):
    """A click group that turns every failure into one line ``Error: ...`` and exit status 2."""

    def invoke(self, ctx: click.Context) -> Any:
        """Invoke the subcommand, translating errors (the only place where this happens).

        Parameters
        ----------
        ctx : click.Context
            The group's context.
        """
        from bench.outputs import discard_created, track_created

        with track_created():
            try:
                return super().invoke(ctx)
            except (click.ClickException, click.exceptions.Exit, click.Abort):
                discard_created()
                raise
            except BrokenPipeError:
                # the reader of the output went away (``bench record ... | head -1``): what the command
                # wrote is complete (every output is published atomically) and stays; nothing more is said
                _detach_standard_streams()
                raise SystemExit(EXIT_BROKEN_PIPE) from None
            except Exception as err:
                discard_created()
                message = translate(err)
                if message is not None:
                    raise CliError(message) from err
                if int(ctx.meta.get(_VERBOSITY_KEY, 0)) > 0:
                    traceback.print_exception(err, file=sys.stderr)
                detail = _one_line(str(err))
                raise CliError(
                    f"internal error: {type(err).__name__}{': ' + detail if detail else ''} "
                    "(a bug in bench; rerun with -v for the traceback and report it)"
                ) from err
            except BaseException:
                discard_created()
                raise
            finally:
                _LAST["verbosity"] = int(ctx.meta.get(_VERBOSITY_KEY, 0))

    def main(
        self,
        args: Any = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        """Run the group; in standalone mode every error is printed as one line.

        Parameters
        ----------
        args : list of str, optional
            The command line (default: ``sys.argv[1:]``).
        prog_name : str, optional
            The program name shown in messages.
        complete_var : str, optional
            Shell completion variable (click).
        standalone_mode : bool, optional
            False: exceptions propagate as in click (no printing, no exit).
        **extra
            Passed to :meth:`click.Command.make_context`.
        """
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        _LAST["verbosity"] = 0
        with _terminating_signals(), _quiet_libraries() as caught:
            try:
                rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
            except _NO_ARGS_IS_HELP as err:  # ``bench`` alone: the help, as click shows it
                err.show()
                sys.exit(err.exit_code)
            except click.UsageError as err:
                hint = ""
                if err.ctx is not None and not isinstance(err, click.BadParameter):
                    hint = f" (see '{err.ctx.command_path} --help')"
                click.echo(f"Error: {_one_line(err.format_message())}{hint}", err=True)
                sys.exit(EXIT_BAD_INPUT)
            except click.ClickException as err:
                click.echo(f"Error: {_one_line(err.format_message())}", err=True)
                sys.exit(err.exit_code)
            except click.Abort:
                click.echo("Aborted!", err=True)
                sys.exit(1)
            except Terminated as err:
                click.echo(f"Error: terminated by {signal.Signals(err.signum).name}", err=True)
                sys.exit(128 + err.signum)
            finally:
                if _LAST["verbosity"] > 0:
                    for w in caught:
                        click.echo(f"warning: {_one_line(str(w.message))}", err=True)
        sys.exit(rv if isinstance(rv, int) and not isinstance(rv, bool) else 0)


def _detach_standard_streams() -> None:
    """Point stdout and stderr at /dev/null, so that the interpreter's last flush does not fail again."""
    import os

    devnull = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(devnull, stream.fileno())
    os.close(devnull)


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def _terminating_signals() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Terminated` in the main thread while the command runs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        previous[sig] = signal.signal(sig, _raise_terminated)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def _quiet_libraries() -> Iterator[list[warnings.WarningMessage]]:
    """No library log line (npTDMS) and no Python warning on the terminal; the warnings are kept."""
    root = logging.getLogger()
    quiet = logging.NullHandler()
    root.addHandler(quiet)  # logging's last-resort handler prints to stderr only when none is set
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield caught
    finally:
        root.removeHandler(quiet)
