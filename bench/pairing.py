"""Which runs of a folder ``bench batch`` scores against which: pairs by machine state.

Three sources, the first present wins:

* a pairs file (:func:`load_pairs`): ``[[pair]]`` tables naming ``baseline`` and ``candidate`` paths;
* the ``[runs."PATTERN"]`` tables of the channel map (:func:`load_run_states`): each names a file (a
  path relative to the folder, or a glob pattern such as ``"mistuned-*.lvm"``) with its ``state``,
  ``"baseline"`` or ``"candidate"``, and optionally the ``group`` (machine state: unbalance, speed, day)
  it belongs to; within a group every candidate is scored against the baseline (:func:`state_pairs`);
* the case metadata of simulated records (:func:`case_pairs`): per unbalance, the run whose absorber
  is locked (the paper's mistuned machine) against every run with a free absorber.

A pair is ``(baseline, candidate, state, warnings)``; ``baseline`` is ``""`` for a group without one
(scored as a failed pair that says so).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from fnmatch import fnmatchcase
from pathlib import Path
from typing import Final, Protocol

from bench.errors import InputFormatError
from bench.inputs import parse_side_toml, read_side_text, side_file_kind

__all__ = ["RunState", "case_pairs", "load_pairs", "load_run_states", "match_states", "state_pairs"]

#: the states a ``[runs."PATTERN"]`` table may give
STATES: Final = ("baseline", "candidate")
_RUN_KEYS: Final = ("state", "group")

#: (baseline, candidate, what paired them, warnings of the pairing)
Pair = tuple[str, str, str, tuple[str, ...]]


class _Run(Protocol):
    """What pairing reads of a run row (:class:`bench.batch.RunRow`)."""

    @property
    def file(self) -> str: ...
    @property
    def status(self) -> str: ...
    @property
    def absorber(self) -> str | None: ...
    @property
    def unbalance_kg(self) -> float | None: ...


@dataclass(frozen=True)
class RunState:
    """One ``[runs."PATTERN"]`` table of a channel map."""

    #: a path relative to the batch folder, or a glob pattern (``*``, ``?``, ``[...]``)
    pattern: str
    #: "baseline" or "candidate"
    state: str
    #: the machine state the run belongs to ("" when the map gives none: one group)
    group: str
    #: line of the map where the table starts
    line: int


def load_pairs(path: str | os.PathLike[str]) -> list[tuple[str, str]]:
    """``(baseline, candidate)`` file names of a pairs file: ``[[pair]]`` tables of two paths.

    Parameters
    ----------
    path : path-like
        The TOML file; paths in it are relative to the batch folder.

    Returns
    -------
    list of (str, str)

    Raises
    ------
    InputFormatError
        If the file is missing, not TOML, a pair lacks ``baseline`` or ``candidate``, or a table
        or key is unknown.
    """
    path = Path(path)
    doc = parse_side_toml(read_side_text(path, "pairs file"), where=str(path), what="pairs file")
    pairs = doc.get("pair")
    if not isinstance(pairs, list) or not pairs:
        raise InputFormatError(
            f'{path}: no [[pair]] tables (baseline = "...", candidate = "..."){side_file_kind(doc)}'
        )
    if set(doc) != {"pair"}:
        raise InputFormatError(
            f"{path}: unknown table or key {sorted(set(doc) - {'pair'})[0]!r}; allowed: pair"
        )
    out = []
    for k, pair in enumerate(pairs, start=1):
        if not (isinstance(pair, dict) and isinstance(pair.get("baseline"), str)):
            raise InputFormatError(f"{path}: pair {k}: needs baseline and candidate (file names)")
        if set(pair) - {"baseline", "candidate"}:
            bad = sorted(set(pair) - {"baseline", "candidate"})[0]
            raise InputFormatError(f"{path}: pair {k}: unknown key {bad!r}; allowed: baseline, candidate")
        if not isinstance(pair.get("candidate"), str):
            raise InputFormatError(f"{path}: pair {k}: needs baseline and candidate (file names)")
        out.append((pair["baseline"], pair["candidate"]))
    return out


def _runs_line(lines: Sequence[str], pattern: str) -> int:
    """Line of ``[runs."pattern"]`` (or of a ``"pattern" = {...}`` key) in the map, else 1."""
    for i, line in enumerate(lines):
        text = line.strip()
        if text.startswith("[runs.") and text[len("[runs.") :].strip("]").strip().strip("'\"") == pattern:
            return i + 1
        if "=" in text and text.split("=", 1)[0].strip().strip("'\"") == pattern:
            return i + 1
    return 1


def load_run_states(path: str | os.PathLike[str]) -> list[RunState]:
    """The ``[runs."PATTERN"]`` tables of a channel map, in file order (none: an empty list).

    Parameters
    ----------
    path : path-like
        The channel map (``docs/channel-map.md``); its other tables are read by
        :func:`bench.replay.load_channel_map`.

    Returns
    -------
    list of RunState

    Raises
    ------
    InputFormatError
        If ``[runs]`` is not a table of tables, a table holds a key other than ``state`` and
        ``group``, or a state other than baseline/candidate; the message names the map and the line.
    """
    path = Path(path)
    text = read_side_text(path, "channel map")
    runs = parse_side_toml(text, where=str(path), what="channel map").get("runs", {})
    lines = text.splitlines()
    if not isinstance(runs, dict):
        raise InputFormatError(f'{path}: [runs] must hold tables [runs."FILE"] with state = "baseline"')
    out = []
    for pattern, table in runs.items():
        line = _runs_line(lines, pattern)
        where = f"{path}: line {line}: [runs.{pattern!r}]"
        if not isinstance(table, dict):
            raise InputFormatError(f"{where}: expected a table of {', '.join(_RUN_KEYS)}")
        bad = sorted(set(table) - set(_RUN_KEYS))
        if bad:
            raise InputFormatError(f"{where}: unknown key {bad[0]!r}; allowed: {', '.join(_RUN_KEYS)}")
        state, group = table.get("state"), table.get("group", "")
        if state not in STATES:
            raise InputFormatError(f"{where}: state must be {' or '.join(map(repr, STATES))}, got {state!r}")
        if isinstance(group, bool) or not isinstance(group, str | int | float) or group != group:
            raise InputFormatError(f"{where}: group must be a name or a number, got {group!r}")
        if isinstance(group, float) and group.is_integer() and abs(group) < 2**53:
            group = int(group)  # group = 1.0 is group = 1
        out.append(RunState(pattern=pattern, state=str(state), group=str(group), line=line))
    return out


def match_states(
    files: Sequence[str], states: Sequence[RunState], *, where: str
) -> tuple[dict[str, RunState], list[str]]:
    """The state of each file (a name equal to the pattern, or matched by it as a glob).

    Parameters
    ----------
    files : sequence of str
        The batch's files, relative to the folder (``/`` separated).
    states : sequence of RunState
        The map's ``[runs]`` tables.
    where : str
        The map, for messages.

    Returns
    -------
    dict, list of str
        file -> its state; warnings for tables that match no file.

    Raises
    ------
    InputFormatError
        If two tables match the same file.
    """
    out: dict[str, RunState] = {}
    warnings = []
    for spec in states:
        hits = [f for f in files if f == spec.pattern or fnmatchcase(f, spec.pattern)]
        if not hits:
            warnings.append(f"{where}: line {spec.line}: [runs.{spec.pattern!r}] matches no file")
        for name in hits:
            if name in out:
                raise InputFormatError(
                    f"{where}: line {spec.line}: [runs.{spec.pattern!r}]: {name} is already given a state "
                    f"by [runs.{out[name].pattern!r}] (line {out[name].line})"
                )
            out[name] = spec
    return out, warnings


def state_pairs(files: Sequence[str], states: dict[str, RunState]) -> list[Pair]:
    """Per group, each candidate against the group's baseline (the first in file order if several).

    Parameters
    ----------
    files : sequence of str
        The batch's files in order.
    states : dict
        file -> state (:func:`match_states`).

    Returns
    -------
    list of pairs
        ``(baseline, candidate, "group NAME", warnings)``; the baseline is ``""`` for a group without one.
    """
    groups: dict[str, list[str]] = {}
    for name in files:
        if name in states:
            groups.setdefault(states[name].group, []).append(name)
    out: list[Pair] = []
    for group, members in groups.items():
        label = f"group {group}" if group else "channel map"
        baselines = [f for f in members if states[f].state == "baseline"]
        notes: tuple[str, ...] = ()
        if len(baselines) > 1:
            notes = (f"{label} has {len(baselines)} baselines; each candidate is scored against the first",)
        for cand in (f for f in members if states[f].state == "candidate"):
            out.append((baselines[0] if baselines else "", cand, label, notes))
    return out


def case_pairs(runs: Sequence[_Run]) -> list[Pair]:
    """Pairs from the case metadata: per unbalance, the locked-absorber run against each free one.

    Parameters
    ----------
    runs : sequence of RunRow
        The batch's rows (their ``absorber`` and ``unbalance_kg``).

    Returns
    -------
    list of pairs
        ``(baseline, candidate, "unbalance 0.25 kg", ())``.
    """
    groups: dict[float, list[_Run]] = {}
    for run in runs:
        if run.status == "ok" and run.absorber is not None and run.unbalance_kg is not None:
            groups.setdefault(round(run.unbalance_kg, 9), []).append(run)
    out: list[Pair] = []
    for unbalance, members in sorted(groups.items()):
        baselines = [r for r in members if r.absorber == "locked"]
        if not baselines:
            continue
        for cand in members:
            if cand.absorber != "locked":
                out.append((baselines[0].file, cand.file, f"unbalance {unbalance:g} kg", ()))
    return out
