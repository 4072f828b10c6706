"""bench's own notes in an exported LVM: what LVM has no tag for, written as JSON and read back.

``bench export --format lvm`` writes the record's facts that LVM has no tag for (source, rate, each
channel's sensitivity, position, axis, delay, range, code scale; the typed chain, geometry, spin and
unbalance; provenance metadata) as one JSON object in the segment's ``Notes`` field
(:func:`notes_text`). The import keeps that text in ``metadata/import/segment_header/Notes``;
:func:`restore` (called by :func:`bench.inputs.open_input` and ``bench import``) applies it, so that an
exported record is processed as the original was. One owner for both directions of the format.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from bench import __version__
from bench.errors import BenchError, InputFormatError
from bench.outputs import jsonable
from bench.records import ChannelInfo, Record, legacy_fields, typed_facts, typed_from_facts

__all__ = [
    "MAX_NOTES_CHARS",
    "RESTORED_METADATA",
    "Restored",
    "apply_bench_notes",
    "bench_notes",
    "notes_text",
    "restore",
]

#: the record metadata kept in the LVM Notes is cut beyond this many characters of JSON
MAX_NOTES_CHARS = 200_000
#: metadata keys of an exported record brought back on import (not its own "import" section); the
#: typed fields (chain, geometry, spin, unbalance) come back as fields
RESTORED_METADATA = ("daq", "case", "solver", "seed", "time_origin")


def notes_text(record: Record) -> str:
    """The JSON object ``bench export`` writes in an LVM's ``Notes`` field (one line, ASCII).

    Parameters
    ----------
    record : Record
        The record exported.

    Returns
    -------
    str
        ``{"bench_export", "source", "sample_rate_hz", "start_time_s", "start_datetime", "channels",
        typed fields, "metadata"}``; metadata over :data:`MAX_NOTES_CHARS` characters is replaced by a note.
    """
    facts: dict[str, Any] = {
        "bench_export": f"bench {__version__}",
        "source": record.source,
        "sample_rate_hz": record.sample_rate,
        "start_time_s": record.start_time,
        "start_datetime": record.start_datetime,
        "channels": [ch.to_dict() for ch in record.channels],
        **typed_facts(record),
        "metadata": record.metadata,
    }
    text = json.dumps(jsonable(facts), separators=(",", ":"), ensure_ascii=True)
    if len(text) > MAX_NOTES_CHARS:
        facts["metadata"] = {"omitted": f"{len(text)} characters of JSON, over {MAX_NOTES_CHARS}"}
        text = json.dumps(jsonable(facts), separators=(",", ":"), ensure_ascii=True)
    return text


def bench_notes(header: Mapping[str, Any]) -> dict[str, Any] | None:
    """The JSON ``bench export`` wrote in the ``Notes`` field, or None.

    Parameters
    ----------
    header : Mapping
        The segment's header fields; ``Notes`` is looked at.

    Returns
    -------
    dict or None
        The parsed notes when they hold a ``bench_export`` key; None otherwise (absent, other text or
        invalid JSON).
    """
    text = header.get("Notes")
    if not isinstance(text, str) or '"bench_export"' not in text:
        return None
    try:
        facts = json.loads(text.strip())
    except json.JSONDecodeError:
        return None
    return facts if isinstance(facts, dict) and "bench_export" in facts else None


@dataclass(frozen=True)
class Restored:
    """What an exported record's notes bring back."""

    #: the channels with their restored facts
    channels: list[ChannelInfo]
    #: typed :class:`~bench.records.Record` fields (chain, geometry, spin_hz, unbalance)
    fields: dict[str, Any]
    #: provenance metadata (:data:`RESTORED_METADATA`)
    metadata: dict[str, Any]
    notes: list[str]


def apply_bench_notes(infos: Sequence[ChannelInfo], facts: Mapping[str, Any]) -> Restored:
    """Restore an exported record's channel facts, typed fields and metadata.

    A channel is matched by name; what the import or a channel map already set (axis with its sign,
    sensitivity, unit) is kept, the rest (position, axis, delay, range, a volt channel's sensitivity) is
    taken from the notes. Notes of a format-1 record (chain, geometry, spin and unbalance inside the
    metadata) are read too.

    Parameters
    ----------
    infos : sequence of ChannelInfo
        The imported channels.
    facts : Mapping
        The notes' JSON, from :func:`bench_notes`.

    Returns
    -------
    Restored
        The channels, the typed :class:`Record` fields and metadata restored, and notes saying what was
        restored (or why the typed fields were not).
    """
    by_name = {c.get("name"): c for c in facts.get("channels", []) if isinstance(c, Mapping)}
    out, restored = [], []
    for ch in infos:
        saved = by_name.get(ch.name)
        if saved is None:
            out.append(ch)
            continue
        position = ch.position if ch.position is not None else _triple(saved.get("position_m"))
        axis = ch.axis if ch.axis is not None else _triple(saved.get("axis"))
        delay = ch.delay if ch.delay else float(saved.get("delay_s") or 0.0)
        range_v = ch.range_v if ch.range_v is not None else saved.get("range_v")
        # a volt channel's sensitivity (an import in V with a map): the orbits need it back
        sensitivity = ch.sensitivity
        if (
            sensitivity is None
            and ch.unit == "V"
            and isinstance(saved.get("sensitivity_v_per_m_s2"), int | float)
        ):
            sensitivity = float(saved["sensitivity_v_per_m_s2"])
        out.append(
            replace(ch, position=position, axis=axis, delay=delay, range_v=range_v, sensitivity=sensitivity)
        )
        restored.append(ch.name)
    meta = facts.get("metadata")
    meta = meta if isinstance(meta, Mapping) else {}
    notes = []
    try:
        legacy, meta = legacy_fields(meta)
        fields = {**legacy, **typed_from_facts(facts, where="bench export notes")}
    except (ValueError, BenchError) as err:
        fields = {}  # the samples are still the file's; nothing more is claimed
        notes.append(f"bench export notes: chain/geometry/spin/unbalance not restored ({err})")
    metadata = {k: meta[k] for k in RESTORED_METADATA if k in meta}
    if restored or metadata or fields:
        what = ", ".join(sorted([*metadata, *fields])) or "no metadata"
        names = ", ".join(restored) or "none"
        notes.append(
            f"bench export notes ({facts.get('bench_export')}): channel facts of {names} and {what} restored"
        )
    return Restored(channels=out, fields=fields, metadata=metadata, notes=notes)


def _triple(value: Any) -> tuple[float, float, float] | None:
    if isinstance(value, list | tuple) and len(value) == 3:
        return (float(value[0]), float(value[1]), float(value[2]))
    return None


def restore(record: Record) -> Record:
    """An imported record with the facts of bench's own notes applied (unchanged without them).

    Parameters
    ----------
    record : Record
        A record from :func:`bench.replay.import_file`.

    Returns
    -------
    Record
        Channel facts, typed fields and :data:`RESTORED_METADATA` from the notes; what was restored is
        said in ``metadata["import"]["notes"]``.
    """
    meta = record.metadata.get("import")
    if not isinstance(meta, Mapping):
        return record
    facts = bench_notes(meta.get("segment_header", {}))
    if facts is None:
        return record
    got = apply_bench_notes(record.channels, facts)
    imported = {**meta, "notes": [*meta.get("notes", []), *got.notes]}
    metadata = {**record.metadata, **got.metadata, "import": imported}
    # a field the import already set (plane geometry from a channel map) is kept
    fields = {k: v for k, v in got.fields.items() if getattr(record, k, None) is None}
    codes = _tdms_codes(record, meta)
    if codes is not None:
        group = meta["segment_header"]["bench_codes_group"]
        fields["codes"] = codes
        imported["notes"].append(f"raw ADC codes from group {group!r}")
        # the codes group is the second segment the import saw: not another recording to choose
        imported["warnings"] = [
            w
            for w in meta.get("warnings", [])
            if not (w.startswith("the file has 2 segments") and repr(group) in w)
        ]
    return replace(record, channels=tuple(got.channels), metadata=metadata, **fields)


def _tdms_codes(record: Record, meta: Mapping[str, Any]) -> Any:
    """The raw codes of a TDMS file bench wrote with a codes group (:mod:`bench.export.tdms`), else None."""
    group = meta.get("segment_header", {}).get("bench_codes_group")
    if meta.get("format") != "tdms" or not group or record.codes is not None:
        return None
    from bench.export.tdms import read_codes

    names = [str(ch.extra.get("column", ch.name)) for ch in record.channels]  # the file's names
    codes = read_codes(meta["path"], group, names)
    if codes.shape[0] != record.n_samples:
        raise InputFormatError(
            f"{meta['path']}: group {group!r}: {codes.shape[0]} codes for {record.n_samples} samples"
        )
    return codes
