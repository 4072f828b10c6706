"""What an export says about its channels beyond their samples: per-channel start times and bench's own notes.

Two sources are applied to the imported channels:

* **per-channel X0** (LVM, SignalExpress): channels of one scan that start a fraction of a sample apart
  were sampled one after another by a multiplexed converter; the difference becomes each channel's
  ``delay`` (what the orbit pipeline corrects). Larger differences are reported, not corrected.
* **bench's own LVM notes**: ``bench export`` writes the record's channel facts (position, axis, delay,
  range) and metadata (DAQ chain, case, seed, unbalance) as JSON in the ``Notes`` header field; importing
  such a file restores them, so that an exported record is processed as the original was.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from bench.errors import BenchError
from bench.records import ChannelInfo, legacy_fields, typed_from_facts

#: metadata keys of an exported record brought back on import (not its own "import" section); the
#: typed fields (chain, geometry, spin, unbalance) come back as fields
RESTORED_METADATA = ("daq", "case", "solver", "seed", "time_origin")


def apply_x0_delays(
    infos: Sequence[ChannelInfo], x0: Sequence[float | None], sample_rate: float
) -> tuple[list[ChannelInfo], list[str], list[str]]:
    """Per-channel start times within one sample period become channel delays.

    Returns the channels, notes and warnings.

    Parameters
    ----------
    infos : sequence of ChannelInfo
        The imported channels.
    x0 : sequence of float or None
        Each channel's start time ``X0`` [s], one per channel; None or NaN when not stated, and then
        nothing is changed.
    sample_rate : float
        [Hz]; skews of a sample period or more are not corrected, only warned about.

    Returns
    -------
    channels : list of ChannelInfo
        With ``delay`` set to ``X0 - min(X0)`` [s] when corrected, else unchanged.
    notes, warnings : list of str
    """
    values = [v for v in x0 if v is not None and np.isfinite(v)]
    if len(values) < 2 or len(set(values)) == 1 or len(values) != len(infos):
        return list(infos), [], []
    base = min(values)
    skew = [float(v) - base for v in x0 if v is not None]
    if max(skew) >= 1.0 / sample_rate:
        return (
            list(infos),
            [],
            [
                f"the channels start at different times (per-channel X0 up to {max(skew):.6g} s apart, a "
                "sample or more): not corrected; the orbit phases between channels carry this offset"
            ],
        )
    out = [replace(ch, delay=d) for ch, d in zip(infos, skew, strict=True)]
    note = f"per-channel X0 differ by up to {max(skew) * 1e6:.3g} us: taken as each channel's sampling delay"
    return out, [note], []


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
    sensitivity, unit) is kept, the rest (position, axis, delay, range) is taken from the notes. Notes of
    a format-1 record (chain, geometry, spin and unbalance inside the metadata) are read too.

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
        out.append(replace(ch, position=position, axis=axis, delay=delay, range_v=range_v))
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
