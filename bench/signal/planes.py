"""Stages 1-2 of the orbit pipeline: which channels make the measurement planes, and their acceleration.

:func:`select_planes` finds the complete planes (``<plane>-x`` and ``<plane>-y``) and their heights;
:func:`calibrated_acceleration` turns their samples into acceleration along the nominal axes [m/s^2]
and refuses gaps and constant channels. Used by :mod:`bench.signal.pipeline`, ``bench track`` and
``bench fit``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError
from bench.records import Record
from bench.signal import calibrate

__all__ = [
    "PLANES",
    "PlaneSelection",
    "calibrated_acceleration",
    "clipping_warnings",
    "select_planes",
    "tilt_warning",
]

#: measurement planes and their channels
PLANES = ("bottom", "top")


@dataclass(frozen=True)
class PlaneSelection:
    """Which columns of a record make the measurement planes, and where the planes are."""

    #: plane name -> (column of x, column of y) in the record, bottom first
    planes: Mapping[str, tuple[int, int]]
    #: plane heights above point A [m], for the planes whose height is known
    heights: Mapping[str, float]

    @property
    def columns(self) -> list[int]:
        """Record columns in processing order: x, y of each plane."""
        return [c for pair in self.planes.values() for c in pair]

    @property
    def spacing(self) -> float | None:
        """Height of the top plane above the bottom one [m], when both are known and differ."""
        if len(self.heights) == 2 and self.heights["top"] != self.heights["bottom"]:
            return self.heights["top"] - self.heights["bottom"]
        return None


def select_planes(record: Record, source: str = "record") -> PlaneSelection:
    """Stage 1: the complete planes (``<plane>-x`` and ``<plane>-y``) and their heights.

    Heights come from the channels' positions, else from :attr:`Record.geometry`.

    Parameters
    ----------
    record : Record
        The record, channels named as in the glossary.
    source : str, optional
        Name of the input (file) for error messages.

    Returns
    -------
    PlaneSelection

    Raises
    ------
    InputFormatError
        If the record has no complete plane.
    """
    names = record.channel_names
    planes: dict[str, tuple[int, int]] = {}
    for plane in PLANES:
        x, y = f"{plane}-x", f"{plane}-y"
        if x in names and y in names:
            planes[plane] = (names.index(x), names.index(y))
    if not planes:
        raise InputFormatError(
            f"{source}: no measurement plane: orbits need channels bottom-x and bottom-y and/or top-x and "
            f"top-y; the record has {', '.join(names) or 'none'} (name them with --channels MAP)"
        )
    heights: dict[str, float] = {}
    for plane, cols in planes.items():
        pos = [record.channels[c].position for c in cols]
        stated = None if record.geometry is None else record.geometry.height(plane)
        if all(p is not None for p in pos):
            heights[plane] = float(np.mean([p[2] for p in pos if p is not None]))
        elif stated is not None:
            heights[plane] = stated
    return PlaneSelection(planes=planes, heights=heights)


def calibrated_acceleration(record: Record, selection: PlaneSelection, source: str = "record") -> NDArray:
    """Stage 2: the planes' channels as acceleration along the nominal axes [m/s^2], gap-free.

    Parameters
    ----------
    record : Record
        The record (codes, volts or accelerations, with each channel's unit and sensitivity).
    selection : PlaneSelection
        The planes' columns, from :func:`select_planes`.
    source : str, optional
        Name of the input (file) for error messages.

    Returns
    -------
    numpy.ndarray, shape (n_samples, 2 n_planes)
        Acceleration [m/s^2], columns in processing order (x, y of each plane).

    Raises
    ------
    InputFormatError
        For a unit that is not an acceleration or voltage, empty/non-finite samples, or a constant
        (all-zero) channel.
    """
    cols = selection.columns
    data = record.data if cols == list(range(record.data.shape[1])) else record.data[:, cols]
    channels = [record.channels[c] for c in cols]
    acc = calibrate.to_acceleration(data, channels, [0, 1] * len(selection.planes), source=source)
    bad = ~np.isfinite(acc)
    if bad.any():
        c = int(np.flatnonzero(bad.any(axis=0))[0])
        first = int(np.flatnonzero(bad[:, c])[0])
        raise InputFormatError(
            f"{source}: channel {channels[c].name} has {int(bad[:, c].sum())} empty or non-finite samples "
            f"(the first at sample {first}, t = {record.time[first]:g} s); the orbit pipeline needs gap-free "
            "channels: cut the record to a clean stretch or fill the gap"
        )
    flat = np.ptp(acc, axis=0) == 0
    if flat.any():  # an all-zero (or constant) channel holds no 1X: no orbit, no whirl mode for nothing
        raise InputFormatError(
            f"{source}: channel {channels[int(np.flatnonzero(flat)[0])].name} is constant (every sample "
            "equal): no 1X found, no orbit to compute"
        )
    return acc


def clipping_warnings(record: Record, selection: PlaneSelection) -> list[str]:
    """One warning naming the plane channels with clipped samples (none when no count is known).

    Parameters
    ----------
    record : Record
        The record; :attr:`ChannelInfo.clipped` counts the samples at the input range.
    selection : PlaneSelection
        The plane channels analysed.
    """
    clipped = [
        f"{record.channels[c].name} ({record.channels[c].clipped})"
        for c in selection.columns
        if (record.channels[c].clipped or 0) > 0
    ]
    if not clipped:
        return []
    return [
        f"clipped samples in {', '.join(clipped)}: the 1X and the orbit are wrong where a channel clips; "
        "record again with a larger input range"
    ]


def tilt_warning(selection: PlaneSelection) -> str | None:
    """Why the gravity-tilt correction cannot be applied to these planes, or None when it can.

    A horizontal accelerometer on a tilting tank also senses ``g`` times the tilt, which the pipeline removes
    from the difference of the two planes' motions over their spacing; with one plane, or with heights that
    are unknown or equal, it cannot.

    Parameters
    ----------
    selection : PlaneSelection
        The planes found (:func:`select_planes`).
    """
    if len(selection.planes) < 2:
        only = next(iter(selection.planes))
        return (
            f"gravity tilt not corrected: the record has only the {only} plane (the correction needs both "
            "planes and their heights); the 1X carries g / (L (2 pi f)^2) of the planes' relative motion, "
            "more at low speeds"
        )
    if selection.spacing is None:
        return (
            "gravity tilt not corrected: the planes' heights are unknown or equal (give positions, or "
            "[geometry] bottom_z/top_z in the channel map)"
        )
    return None
