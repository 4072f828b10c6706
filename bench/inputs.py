"""One entry point for every file the analysis commands accept: a bench record or a lab export.

``open_input`` returns a :class:`~bench.records.Record` for a bench HDF5 record; other files are lab
exports, read by :mod:`bench.replay` (imported only then), with an optional channel map naming which
column is which sensor.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bench.errors import InputFormatError

if TYPE_CHECKING:
    from bench.records import Record

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"

#: largest side file (case file, channel map) read [bytes]; real ones hold a few kilobytes
SIDE_FILE_MAX_BYTES = 1 << 20
#: deepest nesting of tables and arrays accepted in a side file
SIDE_FILE_MAX_DEPTH = 16
#: integers in side files must fit in this many bits (signed), as TOML's own 64-bit integers
SIDE_FILE_INT_BITS = 63


def regular_file(path: str | os.PathLike[str], what: str = "input") -> Path:
    """Refuse anything that is not a readable regular file, before reading a byte of it.

    A FIFO (it would block the reader), a directory, a character device (``/dev/zero`` never ends), a
    symbolic link loop, a name too long, a parent that is a file, or a file without read permission
    each give one line naming the path.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str, optional
        What the file is for, in the message ("input", "channel map", "case file").

    Returns
    -------
    pathlib.Path
        The path.

    Raises
    ------
    InputFormatError
        If the path cannot be statted, is not a regular file, or cannot be opened for reading.

    Examples
    --------
    >>> regular_file("/")
    Traceback (most recent call last):
    ...
    bench.errors.InputFormatError: /: input is a directory, not a file
    """
    path = Path(path)
    try:
        mode = path.stat().st_mode  # follows links: a loop or a dangling link fails here
    except OSError as err:
        reason = "no such file" if isinstance(err, FileNotFoundError) else err.strerror or str(err)
        raise InputFormatError(f"{path}: cannot read the {what}: {reason}") from err
    except ValueError as err:  # an embedded NUL
        raise InputFormatError(f"{path}: not a valid file name: {err}") from err
    if not stat.S_ISREG(mode):
        kind = (
            "a directory"
            if stat.S_ISDIR(mode)
            else "a FIFO (named pipe)"
            if stat.S_ISFIFO(mode)
            else "a character device"
            if stat.S_ISCHR(mode)
            else "a block device"
            if stat.S_ISBLK(mode)
            else "a socket"
            if stat.S_ISSOCK(mode)
            else "not a regular file"
        )
        raise InputFormatError(f"{path}: {what} is {kind}, not a file")
    if not os.access(path, os.R_OK):
        raise InputFormatError(f"{path}: cannot read the {what}: permission denied")
    return path


def read_side_text(path: str | os.PathLike[str], what: str) -> str:
    """Read a small UTF-8 side file (case file, channel map) safely.

    Parameters
    ----------
    path : str or os.PathLike
        The file; a UTF-8 byte-order mark is dropped.
    what : str
        What the file is, for messages ("case file", "channel map").

    Returns
    -------
    str
        The text.

    Raises
    ------
    InputFormatError
        If the file is not a regular readable file (:func:`regular_file`), is larger than
        :data:`SIDE_FILE_MAX_BYTES`, or is not UTF-8 (Latin-1, UTF-16, invalid bytes: the message
        gives the byte offset).
    """
    path = regular_file(path, what)
    try:
        with path.open("rb") as f:
            raw = f.read(SIDE_FILE_MAX_BYTES + 1)
    except OSError as err:
        raise InputFormatError(f"{path}: cannot read the {what}: {err.strerror or err}") from err
    if len(raw) > SIDE_FILE_MAX_BYTES:
        raise InputFormatError(f"{path}: {what} larger than {SIDE_FILE_MAX_BYTES >> 10} KiB; not a {what}")
    if raw.startswith(HDF5_SIGNATURE):
        raise InputFormatError(f"{path}: this is an HDF5 file (a bench record or sweep table), not a {what}")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputFormatError(f"{path}: {what} is UTF-16; save it as UTF-8")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise InputFormatError(
            f"{path}: {what} is not valid UTF-8 (byte {err.start}: {raw[err.start : err.start + 1]!r}); "
            "save it as UTF-8"
        ) from err


#: what a side file of each kind holds, by a key only it has -> (what it is, where it goes)
_SIDE_KINDS = (
    ("absorber", "a case file", "--case"),
    ("channels", "a channel map", "--channels"),
    ("geometry", "a channel map", "--channels"),
    ("run", "a lab notebook of runs", "bench fit --runs"),
    ("pair", "a pairs file", "bench batch --pairs"),
    ("time_s", "a speed program", "bench record --profile"),
)


def side_file_kind(doc: Any) -> str:
    """A hint naming what a side file of another kind is: ``" (this is a case file: give it with
    --case)"``, or ``""`` when its keys say nothing.

    Parameters
    ----------
    doc : Any
        The parsed TOML document.

    Returns
    -------
    str
        The hint, to append to the error message of the reader that did not expect it.
    """
    if not isinstance(doc, dict):
        return ""
    for key, what, where in _SIDE_KINDS:
        if key in doc:
            return f" (this is {what}: give it with {where})"
    return ""


def parse_side_toml(text: str, *, where: str, what: str = "") -> dict[str, Any]:
    """Parse a side file's TOML, refusing what would exhaust the parser or overflow a float.

    Parameters
    ----------
    text : str
        The TOML text.
    where : str
        The file, for messages.
    what : str, optional
        What the file is ("channel map"), for the message on invalid TOML.

    Returns
    -------
    dict
        The document.

    Raises
    ------
    InputFormatError
        If the text is not TOML (with the parser's line), nests tables or arrays deeper than
        :data:`SIDE_FILE_MAX_DEPTH`, or holds an integer beyond 64 bits.

    Examples
    --------
    >>> parse_side_toml("a = 1", where="x.toml")
    {'a': 1}
    >>> parse_side_toml("a = " + "9" * 400, where="x.toml")
    Traceback (most recent call last):
    ...
    bench.errors.InputFormatError: x.toml: a: integer of 400 digits is out of range (64 bits at most)
    """
    import tomllib

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        kind = f"not a valid TOML {what}" if what else "invalid TOML"
        raise InputFormatError(f"{where}: {kind}: {err}") from err
    except (RecursionError, MemoryError) as err:
        raise InputFormatError(f"{where}: nested too deeply to parse") from err
    _check_tree(doc, where, "", 0)
    return doc


def _check_tree(value: Any, where: str, key: str, depth: int) -> None:
    if depth > SIDE_FILE_MAX_DEPTH:
        raise InputFormatError(f"{where}: {key or 'document'}: nested more than {SIDE_FILE_MAX_DEPTH} levels")
    if isinstance(value, dict):
        for k, v in value.items():
            _check_tree(v, where, f"{key}.{k}" if key else str(k), depth + 1)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_tree(v, where, f"{key}[{i}]", depth + 1)
    elif isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > SIDE_FILE_INT_BITS:
        raise InputFormatError(
            f"{where}: {key}: integer of {len(str(abs(value)))} digits is out of range (64 bits at most)"
        )


def is_hdf5(path: str | os.PathLike[str]) -> bool:
    """True when the file starts with the HDF5 signature.

    Parameters
    ----------
    path : str or os.PathLike
        The file; one that cannot be read gives False.
    """
    try:
        with Path(path).open("rb") as f:
            return f.read(8) == HDF5_SIGNATURE
    except OSError:
        return False


#: first line of a CSV table bench writes -> what it is (none of them holds accelerations)
_BENCH_CSV_HEADERS = (
    ("point,", "radius_A_m", "a parameter-sweep table written by `bench sweep`"),
    ("file,status,reason,", "", "a run summary written by `bench batch`"),
    ("baseline,candidate,", "", "a pairs table written by `bench batch`"),
    ("time_s,bottom_x_mm", "", "the displacement orbits written by `bench orbits --csv`"),
    ("time_s,speed_hz,", "", "an order-tracking table written by `bench track --csv`"),
)


def bench_table(path: str | os.PathLike[str]) -> str | None:
    """What a table that bench itself wrote is (a sweep, a batch summary, orbits or tracking CSV), else None.

    Parameters
    ----------
    path : str or os.PathLike
        The file; one that cannot be read gives None (the reader says what is wrong with it).

    Returns
    -------
    str or None
        E.g. ``"a parameter-sweep table written by `bench sweep`"``.
    """
    target = Path(path)
    try:
        with target.open("rb") as f:
            head = f.read(4096)
        if head.startswith(HDF5_SIGNATURE):
            import h5py

            with h5py.File(target, "r") as h5:
                return "a parameter-sweep table written by `bench sweep`" if "sweep" in h5 else None
        if head.startswith(b"PAR1"):
            return "a Parquet table of `bench sweep` or `bench batch`"
    except (OSError, RuntimeError, ValueError):
        return None
    first = head.decode("utf-8", "replace").lstrip("\ufeff").splitlines()[:1]
    for start, holds, what in _BENCH_CSV_HEADERS:
        if first and first[0].startswith(start) and holds in first[0]:
            return what
    return None


def _refuse_bench_table(path: Path) -> None:
    """Say what a table bench wrote is, rather than calling it a damaged record or a bad export."""
    what = bench_table(path)
    if what is None:
        return
    sweep = what.startswith("a parameter-sweep")
    hint = f" (read it with {'bench.sweep.read_sweep or ' if sweep else ''}pandas)"
    raise InputFormatError(
        f"{path}: this is {what}{hint}, not a record of accelerations; give a record (`bench record`) "
        "or a lab export"
    )


def open_input(
    path: str | os.PathLike[str],
    *,
    channels: str | os.PathLike[str] | None = None,
    fmt: str | None = None,
    rate: float | None = None,
    takes_rate: bool = False,
) -> Record:
    """Read a bench record, or import a lab export (CSV, LVM, TDMS, UFF 58, bench's .mat, ...) into a record.

    Parameters
    ----------
    path : path-like
        The input file.
    channels : path-like, optional
        Channel map (TOML) for exports: which column is which sensor, sensitivities, geometry.
    fmt : str, optional
        Force an export format instead of detecting it.
    rate : float, optional
        Sample rate [Hz] for exports that do not state it.
    takes_rate : bool, optional
        The command has a ``--rate`` option: an export without a time axis is refused asking for it
        (else for ``bench import --rate`` first).

    Raises
    ------
    InputFormatError
        If the file is missing or not a regular file (a FIFO, a directory, a device:
        :func:`regular_file`), damaged, or of a layout no reader accepts.
    """
    path = regular_file(path)
    if fmt is None:
        _refuse_bench_table(path)
    if fmt is None and is_hdf5(path):
        from bench.records import read_record

        return read_record(path)
    from bench.export import read_bench_file
    from bench.export.notes import restore

    # bench's .mat and UFF 58 are read by bench.export
    own = read_bench_file(path, channels=channels, rate=rate) if fmt is None else None
    if own is not None:
        return own
    from bench.replay import import_file
    from bench.replay.importer import NoTimeAxisError

    try:
        return restore(import_file(path, channel_map=channels, fmt=fmt, rate=rate))
    except NoTimeAxisError as err:
        if rate is not None or takes_rate:  # the command has --rate: the import's own words
            raise
        text = str(err).removesuffix("give the sample rate with --rate").rstrip("; ")
        raise NoTimeAxisError(
            f"{text}; import it with its sample rate first (`bench import {path} --rate RATE -o RUN.h5`) "
            "and give the record"
        ) from None
