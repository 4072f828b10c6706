"""HDF5 attribute and dataset I/O shared by the record layout: plain types in, checked values out.

:func:`write_attrs` stores scalars, strings and lists as attributes and nested mappings as groups;
:func:`read_attrs` reads them back as Python values, following only hard links to a bounded depth;
:func:`read_dataset` reads a dataset after checking its type, shape and stored size, so that a damaged
file is one line; :func:`create_checked` writes a dataset with a Fletcher-32 checksum. h5py is imported
inside the functions (commands that never touch HDF5 do not pay for it).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_GROUP_DEPTH", "create_checked", "python_value", "read_attrs", "read_dataset", "write_attrs"]


def write_attrs(obj: Any, values: Mapping[str, Any]) -> None:
    """Write ``values`` as attributes of ``obj``: nested mappings become subgroups.

    None is omitted; bools are 0/1; lists of strings are string arrays, other lists float arrays.

    Parameters
    ----------
    obj : h5py.Group or h5py.File
        Where the attributes go.
    values : Mapping
        Attribute name -> JSON-safe value (numbers, strings, lists, mappings, None).
    """
    import h5py

    for key, value in values.items():
        if isinstance(value, Mapping):
            write_attrs(obj.require_group(key), value)
        elif value is None:
            continue
        elif isinstance(value, bool | np.bool_):
            obj.attrs[key] = np.uint8(value)
        elif isinstance(value, list | tuple):
            if value and all(isinstance(v, str) for v in value):
                obj.attrs.create(key, [_utf8(v) for v in value], dtype=h5py.string_dtype())
            else:
                obj.attrs[key] = np.asarray(value, dtype=float)
        else:
            obj.attrs[key] = _utf8(value) if isinstance(value, str) else value


def _utf8(text: str) -> str:
    """``text`` with surrogate escapes (the bytes of a file name that are not UTF-8) as ``\\xff``."""
    return text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


#: deepest group nesting read from a record's attributes (metadata holds a few levels)
MAX_GROUP_DEPTH = 16


def read_attrs(obj: Any, depth: int = 0) -> dict[str, Any]:
    """Attributes of a group, and its subgroups' as nested dicts, as Python values.

    Only hard links are followed, to a bounded depth: a soft-link loop or a group linked into itself is
    damage, not an endless walk.

    Parameters
    ----------
    obj : h5py.Group or h5py.File
        The group read.
    depth : int, optional
        Nesting level of ``obj`` (recursion), at most :data:`MAX_GROUP_DEPTH`.

    Raises
    ------
    ValueError
        For an unreadable attribute, a link where a group is expected, or nesting too deep.
    """
    import h5py

    if depth > MAX_GROUP_DEPTH:
        raise ValueError(f"{obj.name}: groups nested more than {MAX_GROUP_DEPTH} deep (a link loop?)")
    out: dict[str, Any] = {}
    for key in obj.attrs:
        try:
            value = obj.attrs[key]
            if isinstance(value, bytes):
                value = value.decode()
            elif isinstance(value, np.ndarray) and value.dtype.kind in "OSU":
                value = [v.decode() if isinstance(v, bytes) else str(v) for v in value.tolist()]
            elif isinstance(value, np.ndarray) and value.dtype.kind not in "biuf":
                raise TypeError(f"holds {value.dtype} values")
        except (OSError, TypeError, ValueError, UnicodeError) as err:
            raise ValueError(f"attribute {key!r} of {obj.name} cannot be read: {err}") from err
        out[key] = python_value(value)
    for key in obj:
        link = obj.get(key, getlink=True)
        if not isinstance(link, h5py.HardLink):
            if depth == 0 and key in ("chain", "geometry", "metadata", "channels"):
                raise ValueError(f"{obj.name.rstrip('/')}/{key} is a {type(link).__name__}, not a group")
            continue
        child = obj[key]
        if isinstance(child, h5py.Group):
            out[key] = read_attrs(child, depth + 1)
    return out


def read_dataset(group: Any, key: str, shape: tuple[int, ...], kinds: str = "fiu") -> NDArray:
    """A dataset read after checking its type, shape and stored size.

    A damaged dataset is one line: retyped or reshaped, an empty chunked dataset of 2^33 elements, a
    checksum error.

    Parameters
    ----------
    group : h5py.Group
        The group holding the dataset.
    key : str
        Name of the dataset in ``group``.
    shape : tuple of int
        The shape it must have.
    kinds : str, optional
        numpy dtype kinds accepted (``"f"`` float, ``"i"``/``"u"`` integers).

    Raises
    ------
    ValueError
        Naming the dataset and what is wrong.
    """
    import h5py

    where = f"{group.name.rstrip('/')}/{key}"
    link = group.get(key, getlink=True)
    if link is None:
        raise ValueError(f"{where} is missing")
    if not isinstance(link, h5py.HardLink):
        raise ValueError(f"{where} is a {type(link).__name__}, not a dataset")
    ds = group[key]
    if not isinstance(ds, h5py.Dataset):
        raise ValueError(f"{where} is a {type(ds).__name__}, not a dataset")
    if ds.dtype.kind not in kinds:
        raise ValueError(f"{where} holds {ds.dtype} values, not numbers")
    if ds.shape != shape:
        raise ValueError(f"{where} has shape {ds.shape}, expected {shape}")
    nbytes = int(np.prod(shape, dtype=np.int64)) * ds.dtype.itemsize
    if ds.compression is None and nbytes and ds.id.get_storage_size() < nbytes:
        raise ValueError(
            f"{where} declares {nbytes} bytes of samples but stores only {ds.id.get_storage_size()} "
            "(truncated or never written)"
        )
    try:
        return np.asarray(ds[...])
    except OSError as err:
        reason = "Fletcher-32 checksum mismatch (flipped bytes)" if ds.fletcher32 else err
        raise ValueError(f"{where} cannot be read: {reason}") from err


def python_value(value: Any) -> Any:
    """numpy scalars and arrays as Python values (NaN kept: a damaged value must stay visible).

    Parameters
    ----------
    value : Any
        An attribute value as h5py returns it.
    """
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def create_checked(group: Any, key: str, arr: NDArray) -> Any:
    """A dataset with HDF5's Fletcher-32 checksum on every chunk, so flipped bytes are detected on reading.

    Fletcher-32 is a filter every HDF5 reader applies; records without it still open.

    Parameters
    ----------
    group : h5py.Group
        Where the dataset is created.
    key : str
        Its name.
    arr : numpy.ndarray
        The values (an empty array is stored without chunks, which HDF5 requires).
    """
    if arr.size == 0:
        return group.create_dataset(key, data=arr)
    return group.create_dataset(key, data=arr, fletcher32=True, chunks=True)
