"""Small helpers the commands share: case loading with overrides, aligned tables, JSON, figures."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import click
from click.core import ParameterSource

from bench.cases import Params, apply_overrides, load_case, parse_override
from bench.cli.options import verbosity
from bench.errors import ParameterError
from bench.outputs import check_output, json_dumps, write_atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "check_distinct_outputs",
    "check_plot_path",
    "echo",
    "echo_json",
    "emit_warnings",
    "format_table",
    "load_params",
    "option_given",
    "refuse_set_conflicts",
    "result_line",
    "save_figure",
]


def load_params(
    case: str, overrides: Sequence[str], *, unbalance: float | None = None, spin: float | None = None
) -> Params:
    """Load ``--case`` and apply the ``--set`` overrides (the last of a repeated key wins).

    Values take units (``rod_length=100mm``) or are SI. ``k_a`` and the rods stay tied by Eq. (26), as
    in ``bench design`` and ``bench sweep``: setting ``k_a`` re-derives the rod length (so the rod
    stress is that of the rods giving the stiffness), setting a rod key re-derives ``k_a``
    (:func:`bench.cases.apply_overrides`).

    ``unbalance`` (``--unbalance``) and ``spin`` (``--spin``) replace ``m_D`` and ``spin_hz`` unless
    ``--set`` gives the key and the option was left at its default (``--set m_D=500g`` is not undone by
    a default ``--unbalance 250g``); both given on the command line are refused.
    """
    params = apply_overrides(load_case(case), overrides)
    keys = refuse_set_conflicts(
        overrides, {"m_D": ("unbalance", "--unbalance"), "spin_hz": ("spin", "--spin")}
    )
    if unbalance is not None and "m_D" not in keys:
        params = params.with_overrides(m_D=unbalance)
    if spin is not None and "spin_hz" not in keys:
        params = params.with_overrides(spin_hz=spin)
    return params


def option_given(name: str) -> bool:
    """Whether the current command's parameter ``name`` was given on the command line (not its default).

    Parameters
    ----------
    name : str
        The parameter's name in the command function (``"unbalance"`` for ``--unbalance``).

    Returns
    -------
    bool
        False outside a click command, or when the value is the option's default.
    """
    ctx = click.get_current_context(silent=True)
    if ctx is None:
        return False
    source = ctx.get_parameter_source(name)
    return source is not None and source not in (ParameterSource.DEFAULT, ParameterSource.DEFAULT_MAP)


def refuse_set_conflicts(overrides: Sequence[str], ties: Mapping[str, tuple[str, str]]) -> set[str]:
    """Refuse a ``--set KEY`` whose key another option given on the command line also sets.

    Parameters
    ----------
    overrides : sequence of str
        The ``--set`` texts.
    ties : mapping
        Parameter key -> (the option's parameter name, its flag), e.g. ``{"m_D": ("unbalance",
        "--unbalance")}``.

    Returns
    -------
    set of str
        The keys ``--set`` gives.

    Raises
    ------
    ParameterError
        Naming both options, when one of the tied options was given with ``--set`` of its key.
    """
    keys = {parse_override(text)[0] for text in overrides}
    for key, (name, flag) in ties.items():
        if key in keys and option_given(name):
            raise ParameterError(f"--set {key}=... and {flag} both give {key}: give one of them")
    return keys


def echo(text: str = "", *, level: int = 0) -> None:
    """Print ``text`` when the verbosity (``-v``/``-q``) is at least ``level``."""
    if verbosity() >= level:
        click.echo(text)


def result_line(text: str = "") -> None:
    """Print a line of the command's result: ``-q`` quiets progress and notes, never the result.

    Parameters
    ----------
    text : str
        The line.
    """
    click.echo(text)


def emit_warnings(warnings: Sequence[str]) -> None:
    """Print each warning as ``Warning: ...`` on stderr (``-q`` does not hide them).

    The commands also put them in their ``--json`` document as the ``warnings`` list.

    Parameters
    ----------
    warnings : sequence of str
        One sentence each.
    """
    for warning in warnings:
        click.echo(f"Warning: {warning}", err=True)


def echo_json(document: Any) -> None:
    """Print one strict JSON document (NaN as null)."""
    click.echo(json_dumps(document))


def format_table(headers: Sequence[str], rows: Sequence[Sequence[str]], *, align: str = "") -> list[str]:
    """Aligned plain-text table; ``align`` holds one ``l`` or ``r`` per column (default: first ``l``).

    Parameters
    ----------
    headers : sequence of str
        Column headers; their number sets the number of columns.
    rows : sequence of sequence of str
        Table rows, one cell per column (cells are passed through ``str``).
    align : str, optional
        One ``l`` (left) or ``r`` (right) per column; empty for the first left and the rest right.

    Returns
    -------
    list of str
        The header line and one line per row, without trailing blanks.

    Examples
    --------
    >>> print("\\n".join(format_table(["a", "bb"], [["x", "1"], ["yy", "22"]])))
    a   bb
    x    1
    yy  22
    """
    n = len(headers)
    align = align or "l" + "r" * (n - 1)
    widths = [max(len(str(r[i])) for r in [headers, *rows]) for i in range(n)]

    def line(cells: Sequence[str]) -> str:
        parts = [
            str(c).ljust(w) if a == "l" else str(c).rjust(w)
            for c, w, a in zip(cells, widths, align, strict=True)
        ]
        return "  ".join(parts).rstrip()

    return [line(headers), *(line(r) for r in rows)]


def check_distinct_outputs(inputs: Sequence[str | os.PathLike[str]], outputs: dict[str, Any]) -> None:
    """Refuse an output that names an input, or two outputs that name one file (one would be lost).

    Parameters
    ----------
    inputs : sequence of str or os.PathLike
        The files the command reads.
    outputs : dict
        Option name (``"--plot"``) -> its path, or None when not given.

    Raises
    ------
    ParameterError
        Naming the options, before any work is done (``--overwrite`` or not).
    """
    from pathlib import Path

    seen: dict[Path, str] = {Path(p).resolve(): "the input" for p in inputs}
    for option, path in outputs.items():
        if path is None:
            continue
        key = Path(path).resolve()
        if key in seen:
            raise ParameterError(f"{option} {path} is {seen[key]} too: give each output its own file")
        seen[key] = option
    return None


def check_plot_path(path: str | os.PathLike[str] | None, *, overwrite: bool) -> None:
    """Refuse a ``--plot`` file early: existing without ``--overwrite``, or an unknown format.

    Parameters
    ----------
    path : str or os.PathLike or None
        The figure file; None (no ``--plot``) checks nothing.
    overwrite : bool
        Whether an existing file may be replaced.

    Raises
    ------
    OutputExistsError
        If the path is a directory, or exists and ``overwrite`` is false (:func:`check_output`).
    ParameterError
        If the suffix names no figure format matplotlib writes.
    """
    if path is None:
        return
    target = check_output(path, overwrite=overwrite)
    supported = ("png", "pdf", "svg", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")
    suffix = target.suffix.lower().lstrip(".")
    if suffix not in supported:
        raise ParameterError(
            f"--plot {target}: cannot tell the figure format from the suffix {target.suffix!r}; "
            f"use one of {', '.join('.' + s for s in supported)}"
        )


def save_figure(fig: Figure, path: str | os.PathLike[str], *, overwrite: bool) -> None:
    """Write a figure atomically (format from the suffix), refusing an existing file.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, saved at 150 dpi.
    path : str or os.PathLike
        The output file; its suffix sets the format.
    overwrite : bool
        Whether an existing file may be replaced.
    """
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=150), overwrite=overwrite)


def start_clock(fmt: str) -> str:
    """How an import's wall-clock start reads, by the export's format ``fmt``: TDMS stores UTC
    (``wf_start_time``), text exports the local time they were written in."""
    return "UTC" if fmt == "tdms" else "local time as written"
