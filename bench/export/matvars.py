"""MATLAB ``.mat`` files that bench did not write: one channel per variable, imported as a lab export.

A lab's own MATLAB script saves its channels as variables (``save run.mat ax ay t fs``) or as the
columns of one matrix (``data``, n_samples x n_channels). :func:`read_foreign_mat` makes an
:class:`~bench.replay.export.Export` of them and hands it to :func:`bench.replay.to_record`, so the
time axis, the channel map (``docs/channel-map.md``) and every check are those of a text export:

* **channels**: every real numeric vector of the samples' length (``ax``), and every column of such a
  matrix (``data(:,1)``, ``data(:,2)``, ...; a matrix with more columns than rows is taken as channels
  by rows), in the file's order; other variables are listed in the notes;
* **time base**: a vector named ``t``, ``time``, ``t_s`` or ``time_s`` (its length is the samples'
  length, it is analysed like an X column); else a scalar sample rate named ``fs``, ``Fs``,
  ``sample_rate``, ``sample_rate_hz``, ``samplerate`` or ``rate`` [Hz], or interval ``dt``, ``Ts``,
  ``sample_interval`` [s]; else ``--rate`` is needed. Without a time vector, the samples' length is
  the most common length of the vectors.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Final

import numpy as np

from bench.errors import InputFormatError
from bench.records import Record
from bench.replay.channelmap import ChannelMap
from bench.replay.export import Channel, Export, Segment
from bench.replay.timeaxis import check_forward

__all__ = ["foreign_mat_export", "read_foreign_mat"]

TIME_NAMES: Final = ("t", "time", "t_s", "time_s")
RATE_NAMES: Final = ("fs", "sample_rate", "sample_rate_hz", "samplerate", "rate")
INTERVAL_NAMES: Final = ("dt", "ts", "sample_interval")


def _numeric(value: Any) -> np.ndarray | None:
    """A real numeric 2-D array (what loadmat gives a MATLAB matrix), else None."""
    if not isinstance(value, np.ndarray) or value.ndim != 2 or not value.size:
        return None
    if value.dtype.kind not in "iuf":
        return None
    return value


def _kind(value: Any) -> str:
    """What a variable is, for messages: ``struct 1x1``, ``cell 1x2``, ``complex128 1x1000``, ``char``."""
    if not isinstance(value, np.ndarray):
        return type(value).__name__
    shape = "x".join(map(str, value.shape))
    if value.dtype.names:
        return f"struct {shape}"
    if value.dtype.kind == "O":
        return f"cell {shape}"
    if value.dtype.kind in "US":
        return "char"
    return f"{value.dtype} {shape}"


def _columns(name: str, value: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """The channels of one variable: a vector, or the columns of a matrix (the longer side is time)."""
    rows, cols = value.shape
    if rows == 1 or cols == 1:
        return [(name, value.reshape(-1))]
    matrix = value if rows >= cols else value.T
    return [(f"{name}(:,{k + 1})", matrix[:, k]) for k in range(matrix.shape[1])]


def _scalar(
    path: Path, mat: Mapping[str, Any], names: tuple[str, ...], strict: bool
) -> tuple[str, float] | None:
    """The first scalar variable named in ``names``; one that is not a positive finite number is an
    error when ``strict`` (a NaN ``fs`` is not "no time base"), else ignored (``--rate`` given)."""
    for var, value in mat.items():
        arr = _numeric(value)
        if var.lower() in names and arr is not None and arr.size == 1:
            given = float(arr.ravel()[0])
            what = "rate" if names is RATE_NAMES else "interval"
            if not (np.isfinite(given) and given > 0) and strict:
                raise InputFormatError(
                    f"{path}: the variable {var} = {given!r} is not a sample {what} (a positive finite "
                    "number); correct it or give the sample rate with --rate"
                )
            if not (np.isfinite(given) and given > 0):
                return None
            return var, given
    return None


def _export(path: Path, mat: Mapping[str, Any], rate_given: bool) -> Export:
    variables = {k: v for k, v in mat.items() if not k.startswith("__")}
    vectors = {k for k, v in variables.items() if (a := _numeric(v)) is not None and 1 in a.shape}
    time_var = next((k for k in variables if k.lower() in TIME_NAMES and k in vectors), None)
    candidates: list[tuple[str, np.ndarray]] = []
    for var, value in variables.items():
        arr = _numeric(value)
        if var != time_var and arr is not None and arr.size > 1:
            candidates += _columns(var, arr)
    time = None if time_var is None else np.asarray(variables[time_var], dtype=float).reshape(-1)
    if time is not None:
        check_forward(time, None, path, what=f"the time vector {time_var!r}")
    lengths = [c[1].shape[0] for c in candidates]
    if not lengths:
        kinds = ", ".join(f"{k} ({_kind(v)})" for k, v in list(variables.items())[:12]) or "none"
        kinds += ", ..." if len(variables) > 12 else ""
        raise InputFormatError(
            f"{path}: a MATLAB file without real numeric vectors: no channel to import (variables: {kinds})"
        )
    n = time.shape[0] if time is not None else max(set(lengths), key=lambda m: (lengths.count(m), m))
    notes = [f"MATLAB variables read as channels of {n} samples"]
    rate = _scalar(path, variables, RATE_NAMES, not rate_given)
    interval = _scalar(path, variables, INTERVAL_NAMES, not rate_given)
    step = 1.0 / rate[1] if rate else interval[1] if interval else None
    if time is None and step is None and not rate_given:
        from bench.replay.importer import NoTimeAxisError  # bench info still describes the file

        raise NoTimeAxisError(
            f"{path}: no time base among its variables (a vector {'/'.join(TIME_NAMES)}, a scalar fs or dt); "
            "give the sample rate with --rate"
        )
    if time is None and step is not None:
        given = rate or interval
        assert given is not None
        notes.append(f"sample interval from the variable {given[0]} = {given[1]!r}")
    skipped = [name for name, col in candidates if col.shape[0] != n]
    if skipped:
        notes.append(f"variables of another length left out: {', '.join(skipped)}")
    used = {
        time_var,
        *(name.split("(", 1)[0] for name, _ in candidates),
        *(g[0] for g in (rate, interval) if g),
    }
    other = [k for k in variables if k not in used]
    if other:
        notes.append(f"variables that are not real numeric vectors left out: {', '.join(other)}")
    channels = tuple(
        Channel(name=name, values=np.asarray(col, dtype=float), delta_x=step, index=k)
        for k, (name, col) in enumerate(c for c in candidates if c[1].shape[0] == n)
    )
    if not channels:
        raise InputFormatError(f"{path}: no variable has the {n} samples of the time vector {time_var!r}")
    seg = Segment(channels=channels, time=time, label="the file")
    return Export(path=path, format="mat", segments=(seg,), notes=tuple(notes))


def foreign_mat_export(path: Path) -> Export:
    """The channels of a ``.mat`` file bench did not write, as an export (``bench info`` of a file
    without a time base: what it holds, whatever its time base).

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    Export

    Raises
    ------
    InputFormatError
        If the file is not a readable MAT file or holds no numeric vector.
    """
    from bench.export.mat import _load

    return _export(path, _load(path)[1], True)


def read_foreign_mat(
    path: Path, mat: Mapping[str, Any], *, channel_map: ChannelMap | None = None, rate: float | None = None
) -> Record:
    """Import a ``.mat`` file bench did not write (module docstring) into a record.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    mat : mapping
        Its variables, as :func:`scipy.io.loadmat` returns them.
    channel_map : ChannelMap, optional
        The map naming the variables' sensors (keys: variable names, ``data(:,2)``, ``#N``).
    rate : float, optional
        Sample rate [Hz] (``--rate``); overrides the file's time base.

    Returns
    -------
    Record
        The samples as stored (as float64), ``metadata["import"]["format"] == "mat"``.

    Raises
    ------
    InputFormatError
        If the file holds no numeric vector, has no time base and no ``rate`` is given, or the map
        does not fit it.
    """
    from bench.replay import to_record

    return to_record(_export(path, mat, rate is not None), channel_map=channel_map, rate=rate)
