"""Per-channel start times of an export: channels of one scan a fraction of a sample apart.

**per-channel X0** (LVM, SignalExpress): channels of one scan that start a fraction of a sample apart
were sampled one after another by a multiplexed converter; the difference becomes each channel's
``delay`` (what the orbit pipeline corrects). Larger differences are reported, not corrected.
bench's own LVM notes (the record's facts that ``bench export`` writes in ``Notes``) are read back by
:mod:`bench.export.notes`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from bench.records import ChannelInfo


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
