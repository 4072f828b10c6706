"""A folder of runs through the orbit pipeline: a summary row per run, and pairs scored as ``bench compare``.

:func:`find_runs` lists every file under a folder (recursively) that is a bench record or an export
bench reads, by content (:func:`bench.inputs.is_hdf5`, bench's own ``.mat``/UFF,
:func:`bench.replay.detect_format`), never by extension. :func:`process_run` opens one
(:func:`bench.inputs.open_input`) and runs :func:`bench.signal.pipeline.record_orbits`; a file that fails
becomes a row with its one-line reason, and the batch goes on. :func:`run_batch` does every file,
in this process (the default) or on Dask workers (``n_workers`` or ``scheduler``; the ``cluster``
extra), then pairs the runs by machine state and scores each pair with
:func:`bench.compare.compare_runs` (the two files of a pair are read again for that).

Pairing (:mod:`bench.pairing`): a pairs file (``[[pair]]`` tables), else the ``[runs."PATTERN"]``
tables of the channel map (a state, baseline or candidate, and a group per file), else the records'
case metadata (per unbalance, the locked-absorber run against each free-absorber run).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.cluster import dask_client
from bench.errors import BenchError, InputFormatError
from bench.pairing import (
    Pair,
    RunState,
    case_pairs,
    load_pairs,
    load_run_states,
    match_states,
    state_pairs,
)

__all__ = [
    "BatchResult",
    "PairRow",
    "RunRow",
    "find_runs",
    "is_run",
    "load_pairs",
    "process_run",
    "run_batch",
]

Progress = Callable[[int, int], None]
#: most files in one Dask task (a task holds about a quarter of a worker's share, at most this many)
CHUNK_FILES = 50
#: plane quantities of a run row, in the order of the table's columns [mm]
PLANE_KEYS = ("semi_major_mm", "semi_major_stderr_mm", "semi_minor_mm", "semi_minor_stderr_mm", "smax_mm")


@dataclass(frozen=True)
class RunRow:
    """One run of the batch: its 1X orbit summary, or why it failed."""

    #: the file, relative to the batch folder
    file: str
    #: "ok" or "failed"
    status: str
    #: the one-line reason of a failure, else None
    reason: str | None = None
    #: "bench-record" or the export format (``lvm``, ``tdms``, ``mat``, ``uff``, ...)
    format: str | None = None
    #: 1X speed [Hz]
    speed_hz: float | None = None
    #: plane -> :data:`PLANE_KEYS` [mm] (a standard error is None when unknown)
    planes: Mapping[str, Mapping[str, float | None]] = field(default_factory=dict)
    whirl_mode: str | None = None
    warnings: tuple[str, ...] = ()
    #: the case name, its absorber mode ("locked"/"free") and unbalance [kg], when the record says
    case: str | None = None
    absorber: str | None = None
    unbalance_kg: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The ``runs`` entry of ``bench batch --json`` (sizes in mm)."""
        return {
            "file": self.file,
            "status": self.status,
            "reason": self.reason,
            "format": self.format,
            "speed_hz": self.speed_hz,
            "planes": {p: dict(v) for p, v in self.planes.items()},
            "whirl_mode": self.whirl_mode,
            "warnings": list(self.warnings),
        }

    def to_row(self) -> dict[str, Any]:
        """The row of the summary table: one column per plane quantity (``top_semi_major_mm``, ...)."""
        row: dict[str, Any] = {
            "file": self.file,
            "status": self.status,
            "reason": self.reason or "",
            "format": self.format or "",
            "speed_hz": self.speed_hz,
            "whirl_mode": self.whirl_mode or "",
        }
        for plane in ("bottom", "top"):
            for key in PLANE_KEYS:
                row[f"{plane}_{key}"] = self.planes.get(plane, {}).get(key)
        row["warnings"] = "; ".join(self.warnings)
        return row


@dataclass(frozen=True)
class PairRow:
    """A candidate run scored against its baseline (as ``bench compare``), or why it could not be."""

    baseline: str
    candidate: str
    #: what paired them: "pairs file" or "unbalance 0.25 kg"
    state: str
    status: str
    reason: str | None = None
    #: plane -> :meth:`bench.compare.PlaneScore.to_dict` (mm, %)
    planes: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The ``pairs`` entry of ``bench batch --json``."""
        return {
            "baseline": self.baseline,
            "candidate": self.candidate,
            "state": self.state,
            "status": self.status,
            "reason": self.reason,
            "planes": {p: dict(v) for p, v in self.planes.items()},
            "warnings": list(self.warnings),
        }

    def to_row(self) -> dict[str, Any]:
        """The row of the pairs table (``top_reduction_pct``, ...)."""
        row: dict[str, Any] = {
            "baseline": self.baseline,
            "candidate": self.candidate,
            "state": self.state,
            "status": self.status,
            "reason": self.reason or "",
        }
        for plane in ("bottom", "top"):
            for key in ("baseline_mm", "candidate_mm", "reduction_pct", "reduction_smax_pct"):
                row[f"{plane}_{key}"] = self.planes.get(plane, {}).get(key)
        row["warnings"] = "; ".join(self.warnings)
        return row


@dataclass(frozen=True)
class BatchResult:
    """Every run of a folder and the pairs scored."""

    runs: tuple[RunRow, ...]
    pairs: tuple[PairRow, ...]
    #: e.g. "in-process" or "dask LocalCluster, 2 worker(s)"
    backend: str = "in-process"
    #: runs taken from the journal of an interrupted batch, not processed again
    resumed: int = 0
    #: files with a run's suffix that no reader recognised, and problems of the pairing (a ``[runs]``
    #: table of the channel map that matches no file)
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """``{"runs": [...], "pairs": [...]}`` (the ``bench batch --json`` contract)."""
        return {"runs": [r.to_dict() for r in self.runs], "pairs": [p.to_dict() for p in self.pairs]}

    def runs_frame(self) -> Any:
        """The summary table, one row per run (pandas.DataFrame)."""
        import pandas as pd

        return pd.DataFrame([r.to_row() for r in self.runs])

    def pairs_frame(self) -> Any:
        """The pairs table, one row per pair (pandas.DataFrame)."""
        import pandas as pd

        return pd.DataFrame([p.to_row() for p in self.pairs])


def _recognised(path: Path) -> bool:
    from bench.export.mat import is_mat
    from bench.export.uff import is_uff
    from bench.inputs import bench_table, is_hdf5
    from bench.replay import detect_format

    if bench_table(path) is not None:  # a summary, sweep or orbits table bench wrote: not a run
        return False
    if is_hdf5(path) or is_mat(path) or is_uff(path):
        return True
    try:
        detect_format(path)
    except InputFormatError:
        return False
    return True


def is_run(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a file :func:`find_runs` takes for a run (a record or an export, by content).

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    bool
        False for a missing file and for the tables bench writes (:func:`bench.inputs.bench_table`).
    """
    target = Path(path)
    return target.is_file() and _recognised(target)


def find_runs(directory: str | os.PathLike[str], *, exclude: Sequence[Path] = ()) -> list[Path]:
    """Every record or export under ``directory`` (recursive, sorted), recognised by content.

    Parameters
    ----------
    directory : path-like
        The folder.
    exclude : sequence of pathlib.Path
        Files to leave out (the channel map, the pairs file, the output); hidden files are left out too.

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    InputFormatError
        If ``directory`` is not a folder.
    """
    return [p for p in _candidates(directory, exclude) if _recognised(p)]


#: suffixes of the files a lab folder's runs have: one of them that no reader recognises is named
RUN_SUFFIXES = (".h5", ".hdf5", ".lvm", ".csv", ".txt", ".tdms", ".mat", ".uff", ".unv")


def _candidates(directory: str | os.PathLike[str], exclude: Sequence[Path]) -> list[Path]:
    """The files :func:`find_runs` looks at: not hidden, not excluded, not ``.toml`` (sorted)."""
    root = Path(directory)
    if not root.is_dir():
        raise InputFormatError(f"{root}: not a folder")
    skip = {p.resolve() for p in exclude}
    return sorted(
        p
        for p in root.rglob("*")
        if p.is_file()
        and not any(part.startswith(".") for part in p.relative_to(root).parts)
        and p.resolve() not in skip
        and p.suffix.lower() != ".toml"
    )


def _left_out(root: Path, exclude: Sequence[Path], files: Sequence[Path]) -> list[str]:
    """A warning naming the files with a run's suffix that no reader recognised (an empty ``run.lvm``
    copied short is a run missing from the summary), or none."""
    from bench.inputs import bench_table

    found = set(files)
    left = [p for p in _candidates(root, exclude) if p.suffix.lower() in RUN_SUFFIXES and p not in found]
    tables = [p for p in left if bench_table(p) is not None]
    left = [p for p in left if p not in tables]
    warnings = []
    dangling = sorted(p for p in root.rglob("*") if p.is_symlink() and not p.exists())
    if dangling:  # a run whose file was moved or deleted: not a silent gap in the summary
        warnings.append(
            f"left out, links to missing files: {', '.join(_name(p, root) for p in dangling[:20])}"
        )
    for what, paths in (("not a record or an export bench recognises", left), ("tables bench wrote", tables)):
        if paths:
            names = [f"{_name(p, root)}{' (empty)' if p.stat().st_size == 0 else ''}" for p in paths[:20]]
            more = f" and {len(paths) - 20} more" if len(paths) > 20 else ""
            warnings.append(f"left out, {what}: {', '.join(names)}{more}")
    return warnings


def _detected(path: Path) -> str | None:
    """The format a run that failed was recognised as (its row keeps it), else None."""
    from bench.export.mat import is_mat
    from bench.export.uff import is_uff
    from bench.inputs import is_hdf5
    from bench.replay import detect_format

    try:
        if is_hdf5(path):
            return "bench-record"
        return "mat" if is_mat(path) else "uff" if is_uff(path) else detect_format(path)
    except (BenchError, OSError):
        return None


def _format(record: Any) -> str:
    meta = record.metadata.get("import")
    if isinstance(meta, Mapping) and meta.get("format"):
        return str(meta["format"])
    return "bench-record"


def _case(record: Any) -> tuple[str | None, str | None, float | None]:
    case = record.metadata.get("case")
    if not isinstance(case, Mapping):
        return None, None, record.unbalance
    absorber = case.get("absorber")  # a record keeps it as a flag (free: true), a case file as text
    if isinstance(absorber, str):
        mode = absorber if absorber in ("locked", "free") else None
    else:
        mode = None if absorber is None else ("free" if bool(absorber) else "locked")
    return None if case.get("name") is None else str(case["name"]), mode, record.unbalance


def _one_line(err: BaseException) -> str:
    text = _text(str(err)).strip().splitlines()
    return text[0] if text else type(err).__name__


def _text(value: str) -> str:
    """``value`` with the bytes of a file name that are not UTF-8 shown as ``\\xff`` (a name read
    with surrogate escapes cannot be written to the tables, the journal or JSON)."""
    return value.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def _name(path: Path, root: Path) -> str:
    """The row's name of ``path``: relative to ``root`` (see :func:`_text`)."""
    return _text(str(path.relative_to(root)) if path.is_relative_to(root) else str(path))


def process_run(path: Path, *, root: Path, channels: Path | None = None) -> RunRow:
    """One file through :func:`bench.inputs.open_input` and the orbit pipeline, as a :class:`RunRow`.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    root : pathlib.Path
        The batch folder (the row names the file relative to it).
    channels : pathlib.Path, optional
        Channel map for the exports.

    Returns
    -------
    RunRow
        ``status = "failed"`` with the error's first line when the file cannot be read or processed.
    """
    from bench.inputs import open_input
    from bench.signal.pipeline import record_orbits
    from bench.signal.quality import check_clear_one_times, orbit_checks

    name = _name(path, root)
    try:
        record = open_input(path, channels=channels)
        orbits = record_orbits(record, source=str(path))
        check_clear_one_times(orbits, str(path), spin_hz=record.spin_hz, speed_hint=False)  # noise: no run
    except (BenchError, ValueError, OSError) as err:
        return RunRow(file=name, status="failed", reason=_one_line(err), format=_detected(path))
    doubts = orbit_checks(orbits, record, speed_given=False)
    planes: dict[str, dict[str, float | None]] = {}
    for plane, orbit in orbits.planes.items():
        stderr = orbit.semi_axes_stderr
        planes[plane] = {
            "semi_major_mm": 1e3 * orbit.semi_major,
            "semi_major_stderr_mm": None if stderr is None else 1e3 * stderr[0],
            "semi_minor_mm": 1e3 * orbit.semi_minor,
            "semi_minor_stderr_mm": None if stderr is None else 1e3 * stderr[1],
            "smax_mm": 1e3 * orbit.smax,
        }
    case, absorber, unbalance = _case(record)
    return RunRow(
        file=name,
        status="ok",
        format=_format(record),
        speed_hz=orbits.speed_hz,
        planes=planes,
        whirl_mode=None if orbits.whirl_mode is None else str(orbits.whirl_mode),
        warnings=tuple(_text(w) for w in (*record.warnings, *orbits.settings.get("warnings", []), *doubts)),
        case=case,
        absorber=absorber,
        unbalance_kg=unbalance,
    )


def _key(path: Path) -> str:
    """What identifies one version of a file in the journal: its size and modification time."""
    st = path.stat()
    return f"{st.st_size}:{st.st_mtime_ns}"


def _context(root: Path, channel_map: Path | None) -> str:
    """What else a journal's rows depend on: the folder and the channel map's content (a resume
    with another map, or in another folder, processes every run again)."""
    import hashlib

    digest = hashlib.sha256(str(root.resolve()).encode("utf-8", "surrogateescape"))
    if channel_map is not None:
        try:
            digest.update(b"\0map\0" + channel_map.read_bytes())
        except OSError:
            digest.update(b"unreadable map")
    return digest.hexdigest()[:16]


def _read_journal(journal: Path) -> dict[str, tuple[str, RunRow]]:
    """file -> (key, row) of the runs a previous batch finished (a cut last line is ignored)."""
    import json

    out: dict[str, tuple[str, RunRow]] = {}
    if not journal.is_file():
        return out
    data = journal.read_bytes()
    if data and not data.endswith(b"\n"):  # cut short: the next entry starts on a line of its own
        with journal.open("ab") as f:
            f.write(b"\n")
    for line in data.splitlines():
        try:  # a damaged line (cut short, bytes that are not UTF-8, not an entry) is processed again
            entry = json.loads(line.decode("utf-8"))
            row = RunRow(**{**entry["row"], "warnings": tuple(entry["row"]["warnings"])})
            key = entry["key"]
        except (ValueError, KeyError, TypeError, AttributeError):
            continue
        if isinstance(key, str) and isinstance(row.file, str):
            out[row.file] = (key, row)
    return out


def _append_journal(journal: Path, key: str, row: RunRow) -> None:
    import json
    from dataclasses import asdict

    with journal.open("a", encoding="utf-8") as f:
        f.write(json.dumps({"key": key, "row": asdict(row)}, allow_nan=True) + "\n")


def _score(root: Path, pair: Pair, runs: Mapping[str, RunRow], channels: Path | None) -> PairRow:
    from bench.compare import compare_runs
    from bench.inputs import open_input
    from bench.signal.pipeline import record_orbits

    base, cand, state, notes = pair
    if not base:
        return PairRow(base, cand, state, "failed", f"{state} has no baseline run", warnings=notes)
    if base == cand:  # scores 0 % whatever the run holds
        return PairRow(base, cand, state, "failed", f"{base} is both baseline and candidate", warnings=notes)
    for name in (base, cand):
        run = runs.get(name)
        if run is None or run.status != "ok":
            there = (root / name).is_file()  # a file no reader recognises is there, but no run
            why = (
                f"failed: {run.reason}"
                if run
                else "not a run bench recognises"
                if there
                else "not in the folder"
            )
            return PairRow(base, cand, state, "failed", f"{name}: {why}", warnings=notes)
    try:
        sides = []
        for name in (base, cand):
            record = open_input(root / name, channels=channels)
            sides.append((record_orbits(record), record, name))
        comparison = compare_runs(sides[0], sides[1])
    except (BenchError, ValueError, OSError) as err:
        return PairRow(base, cand, state, "failed", _one_line(err), warnings=notes)
    planes = {p: s.to_dict() for p, s in comparison.planes.items()}
    return PairRow(base, cand, state, "ok", None, planes, (*notes, *comparison.warnings))


def _pairs(
    rows: Sequence[RunRow], named: list[tuple[str, str]] | None, states: list[RunState], where: str
) -> tuple[list[Pair], list[str]]:
    """The pairs to score (pairs file, else the map's ``[runs]`` states, else the case metadata), and
    warnings about the map's states."""
    if named is not None:
        return [(b, c, "pairs file", ()) for b, c in named], []
    if not states:
        return case_pairs(rows), []
    files = [r.file for r in rows]
    matched, warnings = match_states(files, states, where=where)
    return state_pairs(files, matched), warnings


def run_batch(
    directory: str | os.PathLike[str],
    *,
    channels: str | os.PathLike[str] | None = None,
    pairs: str | os.PathLike[str] | None = None,
    exclude: Sequence[Path] = (),
    n_workers: int = 0,
    scheduler: str | None = None,
    progress: Progress | None = None,
    journal: str | os.PathLike[str] | None = None,
) -> BatchResult:
    """Every run under ``directory`` through the orbit pipeline, then the pairs scored.

    Parameters
    ----------
    directory : path-like
        The folder (searched recursively; files recognised by content).
    channels : path-like, optional
        Channel map (TOML) for the exports.
    pairs : path-like, optional
        Pairs file (:func:`bench.pairing.load_pairs`); without it, pairs come from the ``[runs]``
        tables of the channel map, else from the case metadata.
    exclude : sequence of pathlib.Path
        Files to leave out (the output, for instance).
    n_workers : int
        0: in this process (the default); N >= 1: a Dask ``LocalCluster`` of N single-threaded workers.
    scheduler : str, optional
        Address of a running Dask scheduler (instead of a local cluster).
    progress : callable, optional
        ``progress(done_files, total_files)`` after each file.
    journal : path-like, optional
        A JSON-lines file of finished runs: runs found there for the same file version (size and
        modification time), folder and channel map content are not processed again, and every new
        run is appended as it finishes, so that an interrupted batch resumes. The caller removes it
        once the tables are written.

    Returns
    -------
    BatchResult

    Raises
    ------
    InputFormatError
        If ``directory`` is not a folder or the pairs file is malformed.
    BenchError
        If Dask is asked for but not installed, or the scheduler cannot be reached.
    """
    root = Path(directory)
    channel_map = None if channels is None else Path(channels)
    sides = (channel_map, None if pairs is None else Path(pairs), None if journal is None else Path(journal))
    skip = [*exclude, *(p for p in sides if p is not None)]  # the journal too: its JSON reads as a table
    named = load_pairs(pairs) if pairs is not None else None
    states = load_run_states(channel_map) if channel_map is not None and named is None else []
    files = find_runs(root, exclude=skip)
    left_out = _left_out(root, skip, files)
    done = _read_journal(Path(journal)) if journal is not None else {}
    context = _context(root, channel_map)
    keys = {p: f"{_key(p)}:{context}" for p in files}
    names = {p: _name(p, root) for p in files}
    kept = {p: done[names[p]][1] for p in files if names[p] in done and done[names[p]][0] == keys[p]}
    todo_files = [p for p in files if p not in kept]

    def finished(path: Path, row: RunRow) -> None:
        if journal is not None:
            _append_journal(Path(journal), keys[path], row)

    backend = "in-process"
    if progress is not None:
        progress(len(kept), len(files))
    if todo_files and (n_workers or scheduler):
        count = [len(kept)]

        def arrived(k: int, row: RunRow) -> None:
            finished(todo_files[k], row)
            count[0] += 1
            if progress is not None:
                progress(count[0], len(files))

        new, backend = _run_dask(todo_files, root, channel_map, n_workers, scheduler, arrived)
    else:
        new = []
        for k, path in enumerate(todo_files, start=1):
            new.append(process_run(path, root=root, channels=channel_map))
            finished(path, new[-1])
            if progress is not None:
                progress(len(kept) + k, len(files))
    fresh = dict(zip(todo_files, new, strict=True))
    rows = [kept[p] if p in kept else fresh[p] for p in files]
    by_name = {r.file: r for r in rows}
    todo, warnings = _pairs(rows, named, states, str(channel_map))
    warnings = [*left_out, *warnings]
    scored = tuple(_score(root, pair, by_name, channel_map) for pair in todo)
    return BatchResult(
        runs=tuple(rows), pairs=scored, backend=backend, resumed=len(kept), warnings=tuple(warnings)
    )


def _process_many(paths: Sequence[Path], root: Path, channels: Path | None) -> list[RunRow]:
    """:func:`process_run` of several files (one Dask task)."""
    return [process_run(path, root=root, channels=channels) for path in paths]


def _run_dask(
    files: Sequence[Path],
    root: Path,
    channels: Path | None,
    n_workers: int,
    scheduler: str | None,
    arrived: Callable[[int, RunRow], None],
) -> tuple[list[RunRow], str]:
    """The runs on Dask workers, in file order, each handed to ``arrived(index, row)`` as it comes back;
    the backend's description."""
    from dask.distributed import as_completed

    with dask_client(n_workers=n_workers, scheduler=scheduler) as (client, backend):
        # a file takes ~15 ms: tasks of several files keep the scheduler's per-task cost out of the way
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        size = max(1, min(CHUNK_FILES, -(-len(files) // (4 * workers))))
        chunks = [list(range(a, min(a + size, len(files)))) for a in range(0, len(files), size)]
        futures = {
            client.submit(_process_many, [files[k] for k in chunk], root, channels, pure=False): chunk
            for chunk in chunks
        }
        out: list[RunRow | None] = [None] * len(files)
        for future in as_completed(futures):
            for k, row in zip(futures[future], future.result(), strict=True):
                out[k] = row
                arrived(k, row)
    return [r for r in out if r is not None], backend
