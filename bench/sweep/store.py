"""Where a sweep's rows go: chunk parts and their manifest (resume), the result table, writers, reader.

With an output file every finished chunk is written at once, atomically, to
``<output>.parts/chunk-NNNNNN.npz`` beside a ``manifest.json`` of the sweep (:func:`prepare_parts` checks
it when a run is resumed and lists the chunks already done); when all are done they are combined into
one table (:func:`build_table`, the spec as JSON in ``attrs``) and written to the output (Parquet, HDF5 or
CSV, by suffix, :data:`OUTPUT_SUFFIXES`) atomically. :func:`read_sweep` reads any of the three back;
:func:`best_rows` picks the best feasible rows of a table, :func:`edge_axes` says when one lies on the
grid's edge.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import numpy as np
from numpy.typing import NDArray

from bench.design import STATUS_OK
from bench.errors import BenchError, ParameterError
from bench.outputs import write_atomic, write_text_atomic
from bench.sweep.grid import COLUMNS, SweepSpec, axis_column

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "OUTPUT_SUFFIXES",
    "best_rows",
    "build_table",
    "edge_axes",
    "parts_dir",
    "prepare_parts",
    "read_part",
    "read_sweep",
    "write_part",
    "write_table",
]

#: output formats by file suffix
OUTPUT_SUFFIXES: Final = {".parquet": "parquet", ".h5": "hdf5", ".hdf5": "hdf5", ".csv": "csv"}
_PART = re.compile(r"chunk-(\d{6})\.npz")
_MANIFEST = "manifest.json"
_META_KEY = "bench.sweep"


def parts_dir(output: Path) -> Path:
    """The parts directory of the sweep written to ``output``: ``<output>.parts``.

    Examples
    --------
    >>> parts_dir(Path("runs/results.parquet")).name
    'results.parquet.parts'
    """
    return output.with_name(output.name + ".parts")


def write_part(parts: Path, index: int, columns: Mapping[str, NDArray]) -> None:
    """Write finished chunk ``index`` atomically to ``parts/chunk-NNNNNN.npz``.

    Parameters
    ----------
    parts : pathlib.Path
        The parts directory (:func:`parts_dir`).
    index : int
        Chunk number, from 0.
    columns : mapping of str to ndarray
        The chunk's result columns (:data:`bench.sweep.grid.COLUMNS`, SI units), each of shape (n_rows,).
    """

    def write(tmp: Path) -> None:
        with tmp.open("wb") as fh:
            np.savez(fh, **dict(columns))  # type: ignore[arg-type]

    write_atomic(parts / f"chunk-{index:06d}.npz", write, overwrite=True)


def read_part(path: Path) -> dict[str, NDArray] | None:
    """A finished chunk written by :func:`write_part`, or None when its file is damaged: redo it.

    Parameters
    ----------
    path : pathlib.Path
        The chunk file (cut short by a full disk, say, it reads as None).

    Returns
    -------
    dict of str to ndarray or None
        The chunk's columns, as written.
    """
    try:
        with path.open("rb") as fh, np.load(fh, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile):
        return None


def prepare_parts(
    output: Path, manifest: dict[str, Any], *, resume: bool, overwrite: bool
) -> dict[int, Path]:
    """Create or check ``<output>.parts``; return the finished chunks found there (resume).

    Parameters
    ----------
    output : pathlib.Path
        The sweep's output file.
    manifest : dict
        JSON-safe description of the sweep; a resumed run must have the same.
    resume : bool
        Continue from the chunks found; otherwise existing parts are refused (or removed with
        ``overwrite``).
    overwrite : bool
        Remove the parts of an earlier, unfinished sweep.

    Returns
    -------
    dict of int to pathlib.Path
        Chunk number -> its file, for the chunks already done (empty for a new sweep).

    Raises
    ------
    ParameterError
        If parts exist and neither ``resume`` nor ``overwrite`` is given, or they belong to another sweep.
    """
    parts = parts_dir(output)
    if parts.exists() and not resume:
        if not overwrite:
            raise ParameterError(
                f"{parts} holds the parts of an unfinished sweep; pass --resume to continue it "
                "or --overwrite to start again"
            )
        shutil.rmtree(parts)
    if not parts.exists():
        parts.mkdir(parents=True)
        write_text_atomic(parts / _MANIFEST, json.dumps(manifest, indent=1), overwrite=True)
        return {}
    try:
        found = json.loads((parts / _MANIFEST).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as err:
        raise ParameterError(f"{parts}: cannot read {_MANIFEST} ({err}); remove the directory") from err
    if found != manifest:
        differ = sorted(k for k in set(found) | set(manifest) if found.get(k) != manifest.get(k))
        raise ParameterError(
            f"{parts} belongs to a different sweep (differs in {', '.join(differ)}); "
            "rerun with the same options, or pass --overwrite without --resume to start again"
        )
    return {int(m.group(1)): p for p in parts.iterdir() if (m := _PART.fullmatch(p.name))}


def build_table(spec: SweepSpec, columns: Sequence[Mapping[str, NDArray]]) -> pd.DataFrame:
    """The result table of a sweep from its chunks' columns, ordered by point, with the spec in ``attrs``.

    Parameters
    ----------
    spec : SweepSpec
        The sweep (its axes name the parameter columns).
    columns : sequence of mappings of str to ndarray
        Every chunk's columns (SI units), in any order.

    Returns
    -------
    pandas.DataFrame
        One row per point: ``point``, the axes (:func:`~bench.sweep.grid.axis_column`, names ending in
        their unit), :data:`bench.sweep.grid.COLUMNS`.
    """
    import pandas as pd

    names = list(dict.fromkeys(["point", *(axis_column(k) for k in spec.keys), *COLUMNS]))
    data = {name: np.concatenate([c[name] for c in columns]) for name in names}
    data["status"] = data["status"].astype(str)
    table = pd.DataFrame(data).sort_values("point", kind="stable").reset_index(drop=True)
    table.attrs[_META_KEY] = json.dumps(spec.to_dict())
    return table


def write_table(table: pd.DataFrame, path: Path, *, overwrite: bool) -> None:
    """Write a table of :func:`build_table` atomically as Parquet, HDF5 or CSV, chosen by ``path``'s suffix.

    Parameters
    ----------
    table : pandas.DataFrame
        The result table (its ``attrs`` carry the spec, kept in the file).
    path : pathlib.Path
        Output file; its suffix is a key of :data:`OUTPUT_SUFFIXES`.
    overwrite : bool
        Replace an existing file.

    Raises
    ------
    BenchError
        If Parquet is asked for without pyarrow, or the file cannot be written.
    """
    fmt = OUTPUT_SUFFIXES[path.suffix.lower()]
    meta = table.attrs[_META_KEY]
    if fmt == "parquet":
        if importlib.util.find_spec("pyarrow") is None:
            raise BenchError(
                f"{path}: writing Parquet needs pyarrow (pip install '.[cluster]'); or use .h5 or .csv"
            )
        write_atomic(
            path, lambda tmp: table.to_parquet(tmp, engine="pyarrow", index=False), overwrite=overwrite
        )
    elif fmt == "hdf5":
        import h5py

        def write(tmp: Path) -> None:
            # built in memory, written by Python: a full disk is an OSError, not an HDF5 crash (issue 16)
            with h5py.File(tmp.name, "w", driver="core", backing_store=False) as f:
                group = f.create_group("sweep")
                group.attrs["spec"] = meta
                group.attrs["columns"] = json.dumps(list(table.columns))
                for name in table.columns:
                    values = table[name].to_numpy()
                    group.create_dataset(name, data=values.astype("S") if name == "status" else values)
                f.flush()
                image = f.id.get_file_image()
            tmp.write_bytes(image)

        write_atomic(path, write, overwrite=overwrite)
    else:
        write_atomic(path, lambda tmp: table.to_csv(tmp, index=False), overwrite=overwrite)


def read_sweep(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read a sweep written by :func:`run_sweep` (Parquet, HDF5 or CSV); the spec is in ``attrs``.

    Parameters
    ----------
    path : str or os.PathLike
        The sweep's table file (``.parquet``, ``.h5``/``.hdf5`` or ``.csv``).

    Returns
    -------
    pandas.DataFrame
        One row per grid point; ``attrs["spec"]`` holds the sweep's settings.

    Raises
    ------
    InputFormatError
        If the suffix is not a sweep format, or an HDF5 file has no ``sweep`` group.
    """
    import pandas as pd

    from bench.errors import InputFormatError

    path = Path(path)
    fmt = OUTPUT_SUFFIXES.get(path.suffix.lower())
    if fmt is None:
        raise InputFormatError(f"{path}: not a sweep file; expected one of {', '.join(OUTPUT_SUFFIXES)}")
    if fmt == "parquet":
        return pd.read_parquet(path, engine="pyarrow")
    if fmt == "csv":
        return pd.read_csv(path)
    import h5py

    with h5py.File(path, "r") as f:
        if "sweep" not in f:
            raise InputFormatError(f"{path}: no 'sweep' group; not written by bench sweep")
        group = f["sweep"]
        names = json.loads(group.attrs["columns"])
        data = {name: group[name][()] for name in names}
        data["status"] = data["status"].astype(str)
        table = pd.DataFrame(data)
        table.attrs[_META_KEY] = group.attrs["spec"]
    return table


def best_rows(table: pd.DataFrame, n: int = 5, *, feasible_only: bool = True) -> dict[str, pd.DataFrame]:
    """The ``n`` best rows for the top plane and for both planes (status ok, rods below yield).

    Parameters
    ----------
    table : pandas.DataFrame
        A sweep table (:func:`read_sweep`).
    n : int
        Rows per ranking [-].
    feasible_only : bool
        Rank only the feasible rows (``feasible``: rod stress at or below the yield strength); False ranks
        every row with a steady state, above-yield ones included.

    Returns
    -------
    dict of str to pandas.DataFrame
        ``"top"``: by the top plane's reduction; ``"both"``: by the smaller of the two planes' reductions.
    """
    keep = table["status"] == STATUS_OK
    if feasible_only and "feasible" in table:
        keep &= table["feasible"].astype(bool)
    ok = table[keep]
    both = np.minimum(ok["reduction_A_pct"], ok["reduction_B_pct"])
    return {
        "top": ok.sort_values("reduction_B_pct", ascending=False).head(n),
        "both": ok.loc[both.sort_values(ascending=False).index].head(n),
    }


def edge_axes(spec: SweepSpec, point: int) -> list[str]:
    """The axes on whose first or last value grid point ``point`` lies (axes of three or more values).

    An optimum there may lie outside the grid: widen that axis's range.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    point : int
        Grid index [-].

    Returns
    -------
    list of str
        The keys of those axes, in grid order (empty for an interior point).

    Examples
    --------
    >>> from bench.sweep.grid import default_spec
    >>> spec = default_spec(k_a=[1e4, 2e4, 3e4], d_a=[10.0, 20.0])
    >>> edge_axes(spec, 1), edge_axes(spec, 2)
    (['k_a'], [])
    """
    where = np.unravel_index(int(point), spec.shape)
    return [
        key
        for (key, values), i in zip(spec.axes, where, strict=True)
        if len(values) >= 3 and i in (0, len(values) - 1)
    ]
