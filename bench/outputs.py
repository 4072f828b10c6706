"""Output files: atomic writes that never clobber an existing file unless asked, and JSON text.

Every file bench writes (figures, JSON, records) goes through :func:`write_atomic`: the content is
written to a temporary file in the destination directory and renamed over the destination with
:func:`os.replace`, so a reader never sees a half-written file and a failed write leaves nothing
behind. An existing destination is refused with :class:`~bench.errors.OutputExistsError` unless
``overwrite`` is true (the CLI's ``--overwrite``).
"""

import json
import math
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from bench.errors import BenchError, OutputExistsError

__all__ = ["check_output", "json_dumps", "jsonable", "write_atomic", "write_text_atomic"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output(path: str | os.PathLike[str], *, overwrite: bool) -> Path:
    """Refuse an output path early, before any work is done; :func:`write_atomic` checks again.

    Raises
    ------
    OutputExistsError
        If ``path`` is a directory, or exists and ``overwrite`` is false.

    Examples
    --------
    >>> check_output("surely/not/here.png", overwrite=False).name
    'here.png'
    """
    path = Path(path)
    if path.is_dir():
        raise OutputExistsError(f"{path} is a directory; give a file name")
    if path.exists() and not overwrite:
        raise OutputExistsError(f"{path} exists; pass --overwrite to replace it")
    return path


def write_atomic(path: str | os.PathLike[str], write: Callable[[Path], object], *, overwrite: bool) -> Path:
    """Write a file atomically through a temporary file in the same directory.

    Parameters
    ----------
    path : str or os.PathLike
        Destination. Missing parent directories are created.
    write : callable
        ``write(tmp_path)`` writes the whole content to ``tmp_path``; the temporary name keeps the
        destination's suffix (``.fig.png.tmpXXXX.png``) so writers that pick the format from the
        suffix (matplotlib's ``savefig``) do the right thing.
    overwrite : bool
        Replace an existing file; when false an existing ``path`` is refused.

    Returns
    -------
    pathlib.Path
        The destination path.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false, or ``path`` is a directory.
    BenchError
        If the directory cannot be created or the file cannot be renamed into place (the message
        carries the operating system's reason). Exceptions raised by ``write`` propagate unchanged;
        in every case the temporary file is removed.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_atomic(Path(tmp) / "a.txt", lambda p: p.write_text("hi"), overwrite=False)
    ...     out.read_text()
    'hi'
    """
    path = check_output(path, overwrite=overwrite)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.tmp", suffix=path.suffix, dir=path.parent)
    except OSError as err:
        raise BenchError(f"cannot write {path}: {err.strerror or err}") from err
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        tmp.chmod(0o666 & ~_umask())  # mkstemp makes 0600 files; give the usual permissions
        tmp.replace(path)  # os.replace: atomic within one file system
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise BenchError(f"cannot write {path}: {err.strerror or err}") from err
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(
    path: str | os.PathLike[str], text: str, *, overwrite: bool, encoding: str = "utf-8"
) -> Path:
    """Write ``text`` to ``path`` atomically; see :func:`write_atomic` for the rules and errors.

    Parameters
    ----------
    path : str or os.PathLike
        The output file; missing parent directories are created.
    text : str
        The content.
    overwrite : bool
        Whether an existing file may be replaced.
    encoding : str, optional
        Text encoding.

    Returns
    -------
    pathlib.Path
        The file written.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_text_atomic(Path(tmp) / "sub" / "b.json", "{}", overwrite=False)
    ...     out.read_text()
    '{}'
    """
    return write_atomic(path, lambda tmp: tmp.write_text(text, encoding=encoding), overwrite=overwrite)


def jsonable(value: Any) -> Any:
    """Convert numpy arrays and scalars to lists and floats, non-finite floats to None (JSON null).

    Parameters
    ----------
    value : object
        Mappings (keys become str), lists, tuples, numpy arrays and scalars, and plain values, nested.

    Returns
    -------
    object
        The same structure in plain Python types; tuples become lists.

    Examples
    --------
    >>> jsonable({"a": np.array([1.0, np.nan]), "b": np.bool_(True), "c": (np.inf,)})
    {'a': [1.0, None], 'b': True, 'c': [None]}
    """
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_dumps(value: Any, *, indent: int | None = 2) -> str:
    """Serialize to strict JSON (no NaN/Infinity: they become null) after :func:`jsonable`.

    Parameters
    ----------
    value : object
        Mappings, sequences, numpy arrays and scalars, and plain JSON values.
    indent : int or None, optional
        Indentation [characters]; None for one line.

    Examples
    --------
    >>> json_dumps({"x": float("nan")}, indent=None)
    '{"x": null}'
    """
    return json.dumps(jsonable(value), indent=indent, allow_nan=False)
