"""Stored fields: each field of a stored dataclass declares its file key, unit and meaning once.

A record's typed fields (:class:`~bench.records.Record`, :class:`~bench.records.ChannelInfo`,
:class:`~bench.records.PlaneGeometry`, :class:`~bench.analog.AnalogChain`) are written as HDF5 attributes,
printed as JSON and documented in ``docs/record-format.md``. The names used in all three places come from
the declaration next to the field (:func:`stored`), so there is no hand-kept map from field names to keys:
:func:`to_attrs` writes, :func:`from_attrs` reads and :func:`field_rows` documents.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, Literal

__all__ = ["StoredField", "field_rows", "from_attrs", "stored", "stored_fields", "to_attrs"]

#: how a stored value is checked and converted when it is read back
Kind = Literal["float", "int", "str", "vector3"]

_MISSING: Any = dataclasses.MISSING


@dataclasses.dataclass(frozen=True)
class StoredField:
    """One declared field: its Python name, file/JSON key, unit, value kind and meaning."""

    #: attribute name of the dataclass field
    name: str
    #: HDF5 attribute and JSON key
    key: str
    #: SI unit of the value ("1" for a number without unit, "" for text)
    unit: str
    #: how the value is converted on reading
    kind: Kind
    #: one-line meaning, for the format documentation
    doc: str


def stored(key: str, unit: str, doc: str, *, kind: Kind = "float", default: Any = _MISSING) -> Any:
    """Declare a dataclass field stored under ``key`` with ``unit`` (use as ``x: float = stored(...)``).

    Parameters
    ----------
    key : str
        HDF5 attribute name and JSON key.
    unit : str
        SI unit of the value ("1": a pure number; "": text).
    doc : str
        One-line meaning (goes into ``docs/record-format.md``).
    kind : {"float", "int", "str", "vector3"}
        Value kind, for conversion and checks on reading.
    default : optional
        Default value of the field.
    """
    meta = {"stored": StoredField("", key, unit, kind, doc)}
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def stored_fields(cls: Any) -> tuple[StoredField, ...]:
    """The declared fields of a dataclass (instance or class), in definition order.

    Parameters
    ----------
    cls : type or object
        A dataclass, or an instance of one; fields declared without :func:`stored` are left out.

    Returns
    -------
    tuple of StoredField
        With ``name`` set to each field's attribute name.
    """
    out = []
    for f in dataclasses.fields(cls):
        spec = f.metadata.get("stored")
        if spec is not None:
            out.append(dataclasses.replace(spec, name=f.name))
    return tuple(out)


def to_attrs(obj: Any) -> dict[str, Any]:
    """The declared fields of ``obj`` keyed by their stored keys; None (unknown) is left out."""
    out: dict[str, Any] = {}
    for spec in stored_fields(obj):
        value = getattr(obj, spec.name)
        if value is None:
            continue
        out[spec.key] = list(value) if spec.kind == "vector3" else value
    return out


def _convert(spec: StoredField, value: Any, where: str) -> Any:
    """One stored value back to its Python type, or ValueError naming the key and the problem."""
    problem = f"{where}: {spec.key} "
    if spec.kind == "str":
        if not isinstance(value, str):
            raise ValueError(problem + f"must be text, got {value!r}")
        return value
    if spec.kind == "vector3":
        if not isinstance(value, list | tuple) or len(value) != 3:
            raise ValueError(problem + f"must hold 3 numbers, got {value!r}")
        items = tuple(_number(problem, v) for v in value)
        return (items[0], items[1], items[2])
    number = _number(problem, value)
    if spec.kind == "int":
        if not number.is_integer():
            raise ValueError(problem + f"must be an integer, got {value!r}")
        return int(number)
    return number


def _number(problem: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(problem + f"must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(problem + f"must be finite, got {value!r}")
    return number


def from_attrs(cls: Any, attrs: Mapping[str, Any], *, where: str) -> dict[str, Any]:
    """Constructor arguments of ``cls`` read from stored attributes (absent keys are left out).

    Parameters
    ----------
    cls : type
        A dataclass whose fields are declared as stored fields.
    attrs : Mapping
        Stored key -> value (HDF5 attributes or JSON metadata).
    where : str
        Where the attributes come from, for error messages (e.g. ``"root"``, ``"channel 'top-x'"``).

    Returns
    -------
    dict
        Field name -> converted value, for the keys present in ``attrs``.

    Raises
    ------
    ValueError
        If a present value has the wrong kind or is not finite; the message names ``where`` and the key.
    """
    return {
        spec.name: _convert(spec, attrs[spec.key], where) for spec in stored_fields(cls) if spec.key in attrs
    }


def field_rows(cls: Any, prefix: str = "") -> list[tuple[str, str, str]]:
    """``(key, unit, meaning)`` rows of the declared fields, for the format documentation.

    Parameters
    ----------
    cls : type
        A dataclass whose fields are declared as stored fields.
    prefix : str, optional
        Text put before every key (e.g. a group path).

    Returns
    -------
    list of tuple of str
        ``(key, unit, meaning)`` per field; the unit is ``"text"`` for a field without one.
    """
    return [(prefix + spec.key, spec.unit or "text", spec.doc) for spec in stored_fields(cls)]
