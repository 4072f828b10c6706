"""The paper's stated numbers: Campos & Nicoletti (2014), typed in once as package data.

``bench/data/paper/values.toml`` holds every number the paper states (section, equation or figure, and
whether it is a model value, read off a plot, or an experiment); ``bench reproduce`` puts each beside the
bench's computed value, and :mod:`bench.fit.paper` fits the model to the measured reductions.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import os
import tomllib
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

from bench.errors import InputFormatError

__all__ = ["PAPER_VALUES", "load_paper_values"]

#: the paper's stated numbers (section, equation or figure for each), package data
PAPER_VALUES: Traversable = resources.files("bench").joinpath("data", "paper", "values.toml")


def load_paper_values(
    path: str | os.PathLike[str] | Traversable = PAPER_VALUES,
) -> dict[str, dict[str, Any]]:
    """The paper's stated numbers, keyed as in ``bench/data/paper/values.toml``.

    Parameters
    ----------
    path : path-like or Traversable
        The values file (default: the package's own).

    Returns
    -------
    dict
        One table per number: ``value``, ``unit``, ``where``, ``kind``, ``description``.

    Raises
    ------
    InputFormatError
        If the file is missing or not valid TOML.
    """
    source = Path(path) if isinstance(path, str | os.PathLike) else path
    try:
        with source.open("rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise InputFormatError(
            f"{source}: the paper's values are missing (bench/data/paper/values.toml of the package)"
        ) from None
    except tomllib.TOMLDecodeError as err:
        raise InputFormatError(f"{source}: {err}") from err
