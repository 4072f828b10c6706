"""Observations from records and exports: the measurement side of ``bench fit``.

Each run (a bench record or any export :func:`bench.inputs.open_input` reads) goes through the orbit
pipeline's stages (:mod:`bench.signal.pipeline`: plane selection, calibration, speed, chain and delay
correction, harmonics fitted on the calibrated acceleration, exact double integration per harmonic,
gravity tilt undone) up to the complex 1X displacement of ``x`` and ``y`` in both planes with the standard
error of each real and imaginary part. The time-domain double integration (direct orbit, Smax) is not
needed and not run. What the fit needs of the run beyond the 1X:

* spin [Hz]: the stated one (:attr:`Record.spin_hz`, else the ``spin_hz`` option) when it agrees with the
  1X speed estimated from the data within :data:`SPIN_AGREEMENT_CYCLES` cycles over the record; else the
  estimate (with a warning when a stated spin disagrees). The harmonics are fitted at the spin used, so
  the 1X and its errors are conditional on it (a speed error turns every phase by one common angle, which
  cancels in the fit's phase-free observables);
* unbalance [kg]: :attr:`Record.unbalance`, else the ``unbalance`` option, else unknown (the fit then uses
  only ratios, which need neither the unbalance nor its phase).

Refused in one line: a run without both planes, a clipped plane channel, a spin outside
:data:`bench.fit.residuals.VALID_SPIN_HZ`, and (:func:`check_same_machine`) runs from different machines
(sensor layout, or the case stated in the records).

References
----------
Campos & Nicoletti (2014), Sect. 3 (the measurement), DOI 10.1007/s40430-014-0161-1. ``docs/fit.md``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, Literal

from bench.errors import InputFormatError, ParameterError
from bench.fit.observations import Observation
from bench.fit.residuals import VALID_SPIN_HZ
from bench.records import Record
from bench.signal import pipeline
from bench.signal.orbits import DEFAULT_HARMONICS
from bench.signal.speed import DEFAULT_BAND

__all__ = [
    "SPIN_AGREEMENT_CYCLES",
    "MeasuredRun",
    "check_same_machine",
    "measure_file",
    "measure_record",
]

#: A stated spin is used when it differs from the estimated 1X speed by at most this many cycles over the
#: record (``|f_stated - f_est| T``): a 1X fitted at a speed off by ``c / T`` loses ``(pi c)^2 / 6`` of its
#: amplitude (0.07 % at 0.02 cycles).
SPIN_AGREEMENT_CYCLES: Final = 0.02

#: case keys that describe the run, not the machine (ignored when comparing the records' cases)
_RUN_CASE_KEYS: Final = frozenset({"spin_hz", "m_D", "name", "description", "source"})

SpinSource = Literal["record", "option", "estimated"]
UnbalanceSource = Literal["record", "option", "unknown"]
#: one channel of the layout: name, position [m] (or None), axis (or None)
Channel = tuple[str, tuple[float, ...] | None, tuple[float, ...] | None]


@dataclass(frozen=True)
class MeasuredRun:
    """One record's 1X observation, and where its spin and unbalance came from."""

    #: the complex-form observation the fit consumes (``source`` is the file)
    observation: Observation
    #: spin used [Hz] came from the record, from the option, or was estimated from the data
    spin_source: SpinSource
    #: 1X speed estimated from the data [Hz]
    estimated_spin_hz: float
    #: spin stated by the record or the option [Hz], None when neither gives one
    stated_spin_hz: float | None
    #: unbalance came from the record, from the option, or is unknown (ratios only)
    unbalance_source: UnbalanceSource
    #: every channel's (name, position [m], axis), sorted by name: the sensor layout
    layout: tuple[Channel, ...] = field(repr=False)
    #: the case the record states (machine keys only), None when it states none
    machine: Mapping[str, Any] | None = field(default=None, repr=False)
    #: what the user should know about this run (stated spin rejected, few revolutions)
    warnings: tuple[str, ...] = ()

    @property
    def file(self) -> str:
        """The run's file (the observation's source)."""
        return self.observation.source

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary: file, spin and unbalance with their sources, warnings (SI)."""
        return {
            "file": self.file,
            "kind": "record",
            "spin_hz": self.observation.spin_hz,
            "spin_source": self.spin_source,
            "estimated_spin_hz": self.estimated_spin_hz,
            "stated_spin_hz": self.stated_spin_hz,
            "unbalance_kg": self.observation.m_D,
            "unbalance_source": self.unbalance_source,
            "warnings": list(self.warnings),
        }


def _check_planes(record: Record, source: str) -> pipeline.PlaneSelection:
    selection = pipeline.select_planes(record, source)
    missing = [plane for plane in pipeline.PLANES if plane not in selection.planes]
    if missing:
        raise InputFormatError(
            f"{source}: the fit needs both planes; no {' or '.join(missing)} plane "
            f"(channels {', '.join(f'{p}-x and {p}-y' for p in missing)}; the record has "
            f"{', '.join(record.channel_names)})"
        )
    clipped = [
        f"{record.channels[c].name} ({record.channels[c].clipped})"
        for c in selection.columns
        if record.channels[c].clipped > 0
    ]
    if clipped:
        raise InputFormatError(
            f"{source}: clipped samples in {', '.join(clipped)}: the 1X of a clipped channel is wrong; "
            "record again with a larger input range"
        )
    return selection


def _spin(
    record: Record, estimated: float, option: float | None, source: str
) -> tuple[float, SpinSource, float | None, list[str]]:
    """The spin to use [Hz], where it came from, the stated one, and a warning if it was rejected."""
    stated, stated_from = (record.spin_hz, "record") if record.spin_hz is not None else (option, "option")
    if stated is None:
        return estimated, "estimated", None, []
    tolerance = SPIN_AGREEMENT_CYCLES / record.duration
    if abs(stated - estimated) <= tolerance:
        return float(stated), "record" if stated_from == "record" else "option", float(stated), []
    warning = (
        f"{source}: the {stated_from}'s spin {stated:.4f} Hz disagrees with the 1X speed estimated from "
        f"the data, {estimated:.4f} Hz (more than {tolerance:.2g} Hz apart): used the estimate"
    )
    return estimated, "estimated", float(stated), [warning]


def _check_spin(spin: float, source: str) -> None:
    lo, hi = VALID_SPIN_HZ
    if not lo <= spin <= hi:
        raise ParameterError(
            f"{source}: spin {spin:g} Hz is outside the model's validity ({lo:g}-{hi:g} Hz); "
            "the fit cannot use this run"
        )


def _layout(record: Record) -> tuple[Channel, ...]:
    def vec(v: tuple[float, float, float] | None) -> tuple[float, ...] | None:
        return None if v is None else tuple(float(x) for x in v)

    return tuple(sorted((ch.name, vec(ch.position), vec(ch.axis)) for ch in record.channels))


def _machine(record: Record) -> dict[str, Any] | None:
    case = record.metadata.get("case")
    if not isinstance(case, Mapping):
        return None
    return {key: value for key, value in case.items() if key not in _RUN_CASE_KEYS}


def measure_record(
    record: Record,
    *,
    source: str = "record",
    spin_hz: float | None = None,
    unbalance: float | None = None,
) -> MeasuredRun:
    """The complex 1X observation of one record, through the orbit pipeline's stages.

    Parameters
    ----------
    record : Record
        Channels ``bottom-x``, ``bottom-y``, ``top-x``, ``top-y`` (accelerations or volts).
    source : str
        The run's name (its file), used in messages and as the observation's source.
    spin_hz : float, optional
        Spin [Hz] for a record that states none (checked against the estimate like the record's).
    unbalance : float, optional
        Unbalance mass [kg] for a record that states none; without either the unbalance is unknown.

    Returns
    -------
    MeasuredRun
        ``x``, ``y`` [m] (1X, arbitrary common phase) with standard errors [m] per plane, the spin [Hz]
        and unbalance [kg] used and their sources.

    Raises
    ------
    InputFormatError
        If a plane is missing, a plane channel is clipped, or the channels are not accelerations.
    ParameterError
        If the spin used lies outside :data:`bench.fit.residuals.VALID_SPIN_HZ`, or the record is of a
        speed program (:func:`bench.signal.pipeline.check_constant_speed`).

    References
    ----------
    Campos & Nicoletti (2014), Sect. 3, DOI 10.1007/s40430-014-0161-1.
    """
    pipeline.check_constant_speed(record, source)
    selection = _check_planes(record, source)
    acc = pipeline.calibrated_acceleration(record, selection, source)
    fs = record.sample_rate
    estimate = pipeline.one_times_speed(
        acc, fs, speed=None, band=DEFAULT_BAND, harmonics=DEFAULT_HARMONICS
    ).speed_hz
    spin, spin_source, stated, warnings = _spin(record, estimate, spin_hz, source)
    _check_spin(spin, source)
    one_times = pipeline.harmonic_displacement(
        acc,
        fs,
        spin,
        start_time=record.start_time,
        harmonics=DEFAULT_HARMONICS,
        correction=pipeline.chain_correction(record, selection, enabled=True),
        tilt_spacing=selection.spacing,
    )
    revolutions = spin * record.duration
    if revolutions < pipeline.MIN_REVOLUTIONS:
        warnings.append(
            f"{source}: {revolutions:.1f} revolutions (fewer than {pipeline.MIN_REVOLUTIONS}): the 1X "
            "standard errors come from a short residual and scatter more (on 1 s records the reduced "
            "chi-square runs about 10 % high); record longer when you can"
        )
    amps, se = one_times.amplitudes[0], one_times.stderr[0]  # columns bottom-x, bottom-y, top-x, top-y
    m_D = record.unbalance if record.unbalance is not None else unbalance
    observation = Observation(
        source=source,
        spin_hz=float(spin),
        m_D=None if m_D is None else float(m_D),
        x={"bottom": complex(amps[0]), "top": complex(amps[2])},
        y={"bottom": complex(amps[1]), "top": complex(amps[3])},
        x_se={"bottom": float(se[0]), "top": float(se[2])},
        y_se={"bottom": float(se[1]), "top": float(se[3])},
    )
    return MeasuredRun(
        observation=observation,
        spin_source=spin_source,
        estimated_spin_hz=float(estimate),
        stated_spin_hz=stated,
        unbalance_source="record"
        if record.unbalance is not None
        else ("option" if unbalance is not None else "unknown"),
        layout=_layout(record),
        machine=_machine(record),
        warnings=tuple(warnings),
    )


def measure_file(
    path: str | os.PathLike[str],
    *,
    channels: str | os.PathLike[str] | None = None,
    fmt: str | None = None,
    spin_hz: float | None = None,
    unbalance: float | None = None,
) -> MeasuredRun:
    """:func:`measure_record` of a bench record or a lab export (:func:`bench.inputs.open_input`).

    Parameters
    ----------
    path : path-like
        The record or export.
    channels : path-like, optional
        Channel map (TOML) naming an export's columns.
    fmt : str, optional
        Export format, instead of detecting it.
    spin_hz : float, optional
        Spin [Hz] when the file states none.
    unbalance : float, optional
        Unbalance mass [kg] when the file states none.

    Returns
    -------
    MeasuredRun

    Raises
    ------
    InputFormatError, ParameterError
        As :func:`bench.inputs.open_input` and :func:`measure_record`; a ``.toml`` file is refused with
        a hint (lab notebooks are read by :func:`bench.fit.read_observations`).
    """
    from bench.inputs import open_input

    if str(path).lower().endswith(".toml"):
        raise ParameterError(
            f"{path}: a TOML file is not a record; a lab notebook of runs is given with --runs {path}"
        )
    record = open_input(path, channels=channels, fmt=fmt)
    return measure_record(record, source=str(path), spin_hz=spin_hz, unbalance=unbalance)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a == b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def _layout_difference(a: Sequence[Channel], b: Sequence[Channel]) -> str | None:
    names_a, names_b = [ch[0] for ch in a], [ch[0] for ch in b]
    if names_a != names_b:
        return f"the channels ({', '.join(names_a)} vs {', '.join(names_b)})"
    for (name, pos_a, axis_a), (_, pos_b, axis_b) in zip(a, b, strict=True):
        if not _same(pos_a, pos_b):
            return f"the position of {name} ({_vec(pos_a)} vs {_vec(pos_b)} m)"
        if not _same(axis_a, axis_b):
            return f"the axis of {name} ({_vec(axis_a)} vs {_vec(axis_b)})"
    return None


def _vec(v: Sequence[float] | None) -> str:
    return "unknown" if v is None else "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def _machine_difference(a: Mapping[str, Any] | None, b: Mapping[str, Any] | None) -> str | None:
    if a is None or b is None:
        return None
    for key in sorted(set(a) | set(b)):
        if not _same(a.get(key), b.get(key)):
            return f"the case's {key} ({a.get(key)!r} vs {b.get(key)!r})"
    return None


def check_same_machine(runs: Sequence[MeasuredRun]) -> None:
    """Refuse runs of different machines: sensor layout, or the case the records state.

    Parameters
    ----------
    runs : sequence of MeasuredRun
        The runs to fit together (any spins and unbalances).

    Raises
    ------
    InputFormatError
        Naming the first run that differs from the first one, and what differs (channel names,
        positions [m] or axes; or a machine parameter of the stated case, ``spin_hz`` and ``m_D``
        excepted).

    Examples
    --------
    >>> check_same_machine([])  # nothing to compare
    """
    if not runs:
        return
    first = runs[0]
    for run in runs[1:]:
        what = _layout_difference(first.layout, run.layout) or _machine_difference(first.machine, run.machine)
        if what is not None:
            raise InputFormatError(
                f"runs from different machines: {first.file} and {run.file} differ in {what}; "
                "fit the runs of one machine together"
            )
