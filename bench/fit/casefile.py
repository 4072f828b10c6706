"""The fitted case as a TOML file that :func:`bench.cases.load_case` (and so ``--case FILE``) loads.

The file has the keys of the built-in cases (``bench/data/cases/*.toml``), each value with its unit, the
fitted ones marked with their standard error and 95 % interval, and a provenance header: bench version,
date (UTC), start case, runs, free parameters, chi-square, convergence and formulation. It is written
atomically (:func:`bench.outputs.write_text_atomic`).

References
----------
Campos & Nicoletti (2014), Tables 1 and 2, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import datetime
import json
import os
from pathlib import Path

from bench import __version__
from bench.cases import PARAMETER_KEYS, ROD_KEYS, UNITS
from bench.fit.result import FitResult
from bench.outputs import write_text_atomic

__all__ = ["fitted_case_text", "write_fitted_case"]

_ABSORBER_KEYS = ("m_a", "L_C", "k_a", "d_a")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _header(result: FitResult, when: datetime.datetime) -> list[str]:
    runs = ", ".join(_one_line(run.source) for run in result.runs)
    lines = [
        f"# Fitted case written by bench {__version__} (bench.fit) on {when.isoformat(timespec='seconds')}.",
        f"# Start case: {result.start.name} ({_one_line(result.start.source)}); "
        f"formulation {result.formulation}.",
        f"# Runs ({len(result.runs)}): {runs}",
        f"# Free parameters: {', '.join(result.free)}; observables: {', '.join(result.observables)}.",
        f"# chi2 = {result.chi2:.6g}, dof = {result.dof}, chi2_reduced = {result.chi2_reduced:.4g}; "
        f"converged: {result.converged} ({_one_line(result.message)}).",
    ]
    if result.omega_a_hz is not None:
        ci = result.omega_a_hz["ci95"]
        span = "not identifiable" if ci is None else f"95 % [{ci[0]:.6g}, {ci[1]:.6g}] Hz"
        lines.append(f"# omega_a = {result.omega_a_hz['estimate']:.6g} Hz ({span}).")
    lines.append("# Model: Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1.")
    return lines


def _derived(result: FitResult, key: str) -> bool:
    """True for the partner of a fitted Eq. 26 key (rod_length for k_a, k_a for a rod key)."""
    if key == "rod_length":
        return "k_a" in result.free
    return key == "k_a" and bool(set(result.free) & set(ROD_KEYS))


def _value_line(result: FitResult, key: str) -> str:
    value = getattr(result.params, key)
    if value is None:  # k_clamp of a perfect clamp: omitted, as in the built-in cases
        return f"# {key} omitted: perfect clamp (Eq. 26)"
    text = str(value) if key == "n_rods" else repr(float(value))
    note = f"{UNITS[key]}, start case"
    est = result.parameters.get(key)
    if est is not None and est.identifiable and est.ci95 is not None:
        note = f"{UNITS[key]}, FITTED: stderr {est.stderr:.3g}, 95 % [{est.ci95[0]:.6g}, {est.ci95[1]:.6g}]"
    elif est is not None:
        note = f"{UNITS[key]}, FITTED but not identifiable ({_one_line(est.reason)})"
    elif _derived(result, key):
        note = f"{UNITS[key]}, derived by Eq. 26 from the fitted value"
    return f"{key} = {text}  # {note}"


def fitted_case_text(result: FitResult, *, when: datetime.datetime | None = None) -> str:
    """The TOML text of the fitted case (see the module docstring).

    Parameters
    ----------
    result : FitResult
        The fit.
    when : datetime.datetime, optional
        Time stamp of the provenance header; default now (UTC).

    Returns
    -------
    str
        TOML loadable by :func:`bench.cases.load_case`.

    References
    ----------
    Campos & Nicoletti (2014), Tables 1 and 2, DOI 10.1007/s40430-014-0161-1.
    """
    when = when or datetime.datetime.now(datetime.UTC)
    p = result.params
    description = f"fit of {p.name} ({', '.join(result.free)}) to {len(result.runs)} run(s)"
    lines = [*_header(result, when), f"description = {json.dumps(description)}"]
    lines.append(f"absorber = {json.dumps('free' if p.absorber else 'locked')}")
    lines.append("")
    for key in PARAMETER_KEYS:
        if key in ROD_KEYS or (key in _ABSORBER_KEYS and not p.absorber):
            continue
        lines.append(_value_line(result, key))
    lines += ["", "[rods]", *(_value_line(result, key) for key in ROD_KEYS), ""]
    return "\n".join(lines)


def write_fitted_case(result: FitResult, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write the fitted case TOML atomically.

    Parameters
    ----------
    result : FitResult
        The fit.
    path : str or os.PathLike
        Destination (``.toml``); missing parent directories are created.
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path
        The destination.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.

    References
    ----------
    Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1.
    """
    return write_text_atomic(path, fitted_case_text(result), overwrite=overwrite)
