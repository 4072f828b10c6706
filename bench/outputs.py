"""Output files: atomic writes that never clobber an existing file unless asked, and JSON text.

Every file bench writes (figures, JSON, records) goes through :func:`write_atomic`: the content is
written to a temporary file in the destination directory and published under the destination's name
(a hard link, which cannot replace a file another process created meanwhile; :func:`os.replace` with
``overwrite``), so a reader never sees a half-written file and a failed write leaves nothing behind.
An existing destination is refused with :class:`~bench.errors.OutputExistsError` unless
``overwrite`` is true (the CLI's ``--overwrite``). Temporaries are named ``.<name>.bench-tmp.<pid>.*``:
those of a killed process are removed by the next write of the same destination. Inside
:func:`track_created`, the files created are remembered, and :func:`discard_created` removes them when
the command fails.
"""

import contextlib
import errno
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from bench.errors import BenchError, OutputExistsError

__all__ = [
    "check_output",
    "discard_created",
    "json_dumps",
    "jsonable",
    "stale_temporaries",
    "track_created",
    "write_atomic",
    "write_text_atomic",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output(path: str | os.PathLike[str], *, overwrite: bool) -> Path:
    """Refuse an output path early, before any work is done; :func:`write_atomic` checks again.

    Raises
    ------
    OutputExistsError
        If ``path`` is a directory, or exists and ``overwrite`` is false, or exists and is not a
        regular file (``/dev/null``), or lies under a file.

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
    if path.exists() and not path.is_file():  # /dev/null, a FIFO: never replaced by a regular file
        raise OutputExistsError(f"{path} is not a regular file (a device, a FIFO); give a file name")
    parent = next((p for p in path.parents if p.exists()), None)  # what mkdir would build on
    if parent is not None and not parent.is_dir():
        raise OutputExistsError(f"cannot write {path}: {parent} is not a directory")
    return path


#: marker in the names of bench's temporary files: ``.<name>.bench-tmp.<pid>.<random><suffix>``
TMP_MARK = ".bench-tmp."

#: files published by the current command (:func:`track_created`); removed if the command fails
_created: list[list[Path]] = []


@contextlib.contextmanager
def track_created() -> Iterator[list[Path]]:
    """Within the block, remember every file :func:`write_atomic` creates (not those it replaces).

    The CLI wraps each command in it and calls :func:`discard_created` when the command fails, so a
    run that fails leaves no output it created.

    Yields
    ------
    list of pathlib.Path
        The files created so far, in order.
    """
    files: list[Path] = []
    _created.append(files)
    try:
        yield files
    finally:
        _created.remove(files)


def discard_created() -> list[Path]:
    """Remove the files created inside the innermost :func:`track_created` block (a failed run).

    Returns
    -------
    list of pathlib.Path
        The files removed.
    """
    if not _created:
        return []
    files = _created[-1]
    removed = []
    for path in reversed(files):
        with contextlib.suppress(OSError):
            path.unlink()
            removed.append(path)
    files.clear()
    return removed


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # someone else's process (or a value we cannot test): leave its file alone
    return True


def stale_temporaries(path: str | os.PathLike[str]) -> list[Path]:
    """Temporary files of earlier writes of ``path`` whose writing process no longer exists (SIGKILL).

    Parameters
    ----------
    path : str or os.PathLike
        The destination; its directory is searched for ``.<name>.bench-tmp.<pid>.*``.

    Returns
    -------
    list of pathlib.Path
        The leftovers, to be removed by the next write of the same destination.
    """
    path = Path(path)
    prefix = f".{path.name}{TMP_MARK}"
    try:
        entries = list(os.scandir(path.parent if str(path.parent) else "."))
    except OSError:
        return []
    out = []
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        pid_text = entry.name[len(prefix) :].split(".", 1)[0]
        if pid_text.isdigit() and int(pid_text) != os.getpid() and not _pid_alive(int(pid_text)):
            out.append(path.parent / entry.name)
    return out


_RACED = "exists (written meanwhile by another process?); not replaced"


def _publish(tmp: Path, path: Path, *, overwrite: bool) -> None:
    """Move ``tmp`` to ``path``; without ``overwrite`` with a primitive that cannot replace a file."""
    if overwrite:
        tmp.replace(path)  # os.replace: atomic within one file system
        return
    try:
        os.link(tmp, path)  # fails if path exists, even if another process created it a moment ago
    except FileExistsError:
        raise OutputExistsError(f"{path} {_RACED}") from None
    except OSError as err:
        if err.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EMLINK, errno.ENOSYS):
            raise
        # no hard links on this file system: claim the name exclusively, then replace the claim
        try:
            os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except FileExistsError:
            raise OutputExistsError(f"{path} {_RACED}") from None
        tmp.replace(path)
        return
    tmp.unlink()


def write_atomic(path: str | os.PathLike[str], write: Callable[[Path], object], *, overwrite: bool) -> Path:
    """Write a file atomically through a temporary file in the same directory.

    Parameters
    ----------
    path : str or os.PathLike
        Destination. Missing parent directories are created.
    write : callable
        ``write(tmp_path)`` writes the whole content to ``tmp_path``; the temporary name keeps the
        destination's suffix (``.fig.png.bench-tmp.<pid>.XXXX.png``) so writers that pick the format
        from the suffix (matplotlib's ``savefig``) do the right thing.
    overwrite : bool
        Replace an existing file; when false an existing ``path`` is refused, and the file is published
        with a hard link, which fails rather than replace a file another process created meanwhile.

    Returns
    -------
    pathlib.Path
        The destination path.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false, or ``path`` is a directory.
    BenchError
        If the directory cannot be created, the content cannot be written (disk full, ``ulimit -f``)
        or the file cannot be published (the message carries the operating system's reason).
        Other exceptions raised by ``write`` propagate unchanged; in every case the temporary file
        is removed. Temporaries left by a killed earlier write of ``path`` are removed first.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_atomic(Path(tmp) / "a.txt", lambda p: p.write_text("hi"), overwrite=False)
    ...     out.read_text()
    'hi'
    """
    path = check_output(path, overwrite=overwrite)
    existed = path.exists()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        for stale in stale_temporaries(path):
            stale.unlink(missing_ok=True)
        fd, name = tempfile.mkstemp(
            prefix=f".{path.name}{TMP_MARK}{os.getpid()}.", suffix=path.suffix, dir=path.parent
        )
    except OSError as err:
        raise BenchError(f"cannot write {path}: {err.strerror or err}") from err
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        tmp.chmod(0o666 & ~_umask())  # mkstemp makes 0600 files; give the usual permissions
        _publish(tmp, path, overwrite=overwrite)
    except OutputExistsError:
        raise
    except OSError as err:
        raise BenchError(f"cannot write {path}: {err.strerror or err}") from err
    finally:
        tmp.unlink(missing_ok=True)
    if not existed and _created:
        _created[-1].append(path)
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
