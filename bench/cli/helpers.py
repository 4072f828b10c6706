"""Small helpers the commands share: case loading with overrides, aligned tables, JSON, figures."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import click

from bench.cases import Params, load_case, parse_override
from bench.cli.options import verbosity
from bench.errors import ParameterError
from bench.outputs import check_output, json_dumps, write_atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["check_plot_path", "echo", "echo_json", "format_table", "load_params", "save_figure"]


def load_params(case: str, overrides: Sequence[str]) -> Params:
    """Load ``--case`` and apply the ``--set`` overrides (the last of a repeated key wins).

    ``k_a`` and the rods stay tied by Eq. (26), as in ``bench design`` and ``bench sweep``: setting
    ``k_a`` re-derives the rod length (so the rod stress is that of the rods giving the stiffness),
    setting a rod key re-derives ``k_a`` (:func:`bench.design.apply_design`).
    """
    values = dict(parse_override(text) for text in overrides)
    if not values:  # nothing to tie: bench record without --set does not import bench.design
        return load_case(case)
    from bench.design import apply_design

    return apply_design(load_case(case), values)


def echo(text: str = "", *, level: int = 0) -> None:
    """Print ``text`` when the verbosity (``-v``/``-q``) is at least ``level``."""
    if verbosity() >= level:
        click.echo(text)


def echo_json(document: Any) -> None:
    """Print one strict JSON document (NaN as null)."""
    click.echo(json_dumps(document))


def format_table(headers: Sequence[str], rows: Sequence[Sequence[str]], *, align: str = "") -> list[str]:
    """Aligned plain-text table; ``align`` holds one ``l`` or ``r`` per column (default: first ``l``).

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


def check_plot_path(path: str | os.PathLike[str] | None, *, overwrite: bool) -> None:
    """Refuse a ``--plot`` file early: existing without ``--overwrite``, or an unknown format."""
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
    """Write a figure atomically (format from the suffix), refusing an existing file."""
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=150), overwrite=overwrite)
