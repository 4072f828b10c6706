"""Scoring one run against another: orbit reductions per plane, whirl-mode change, model vs measurement.

The baseline is the machine without a working absorber (the paper's mistuned run), the candidate the
machine with it. Per plane (bottom = point A, top = point B) the orbit size is measured two ways, the 1X
semi-major axis (robust to noise and edge effects) and the direct orbit's Smax(pk), and the reduction is
``100 (1 - candidate / baseline)`` percent for each. Both runs must be processed identically (same
pipeline settings), so that common multiplicative biases cancel in the ratio.

References
----------
Campos & Nicoletti (2014), section 8 (69/57 % top, 22/13 % bottom), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bench.errors import ParameterError
from bench.records import Record
from bench.signal.orbits import Orbits

#: speeds further apart than this fraction are not scored without ``force``
SPEED_TOLERANCE = 0.02


@dataclass(frozen=True)
class RunSummary:
    """What the comparison needs to know of one run."""

    #: label (file name)
    label: str
    #: ``"simulation"`` or ``"import"``
    source: str
    #: 1X speed [Hz]
    speed_hz: float
    #: unbalance mass [kg], None if unknown (imports)
    unbalance_kg: float | None
    #: sample rate [Hz]
    sample_rate_hz: float
    #: whirl mode words of :func:`bench.signal.orbits.whirl_mode`, None with one plane
    whirl_mode: str | None
    #: plane -> 1X semi-major axis [m]
    semi_major: Mapping[str, float]
    #: plane -> direct-orbit Smax(pk) [m]
    smax: Mapping[str, float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (sizes in mm)."""
        return {
            "label": self.label,
            "source": self.source,
            "speed_hz": self.speed_hz,
            "unbalance_kg": self.unbalance_kg,
            "sample_rate_hz": self.sample_rate_hz,
            "whirl_mode": self.whirl_mode,
            "semi_major_mm": {k: 1e3 * v for k, v in self.semi_major.items()},
            "smax_mm": {k: 1e3 * v for k, v in self.smax.items()},
        }


@dataclass(frozen=True)
class PlaneScore:
    """Baseline against candidate at one plane."""

    plane: str
    #: 1X semi-major axes [m]
    baseline: float
    candidate: float
    #: direct-orbit Smax(pk) [m]
    baseline_smax: float
    candidate_smax: float

    @property
    def reduction_pct(self) -> float:
        """Reduction of the 1X semi-major axis, ``100 (1 - candidate / baseline)`` [%]."""
        return 100.0 * (1.0 - self.candidate / self.baseline)

    @property
    def reduction_smax_pct(self) -> float:
        """Reduction of Smax(pk) [%]."""
        return 100.0 * (1.0 - self.candidate_smax / self.baseline_smax)

    def to_dict(self) -> dict[str, Any]:
        """The ``planes.<plane>`` entry of the ``bench compare --json`` contract (mm, %)."""
        return {
            "baseline_mm": 1e3 * self.baseline,
            "candidate_mm": 1e3 * self.candidate,
            "reduction_pct": self.reduction_pct,
            "baseline_smax_mm": 1e3 * self.baseline_smax,
            "candidate_smax_mm": 1e3 * self.candidate_smax,
            "reduction_smax_pct": self.reduction_smax_pct,
        }


@dataclass(frozen=True)
class Comparison:
    """The score of a candidate run against a baseline run."""

    baseline: RunSummary
    candidate: RunSummary
    #: plane -> score, for the planes both runs have
    planes: Mapping[str, PlaneScore]
    #: things that differ between the runs and may bias the score
    warnings: tuple[str, ...] = ()
    #: scored although the speeds differ by more than :data:`SPEED_TOLERANCE`
    forced: bool = False
    #: plane -> (simulated - measured) / measured of the 1X semi-major axis [-], when exactly one run is
    #: simulated; the same-named runs are compared directly (see :func:`model_error`)
    model_error: Mapping[str, float] | None = field(default=None)

    def to_dict(self) -> dict[str, Any]:
        """The ``bench compare --json`` document."""
        out: dict[str, Any] = {
            "planes": {name: score.to_dict() for name, score in self.planes.items()},
            "whirl_mode": {"baseline": self.baseline.whirl_mode, "candidate": self.candidate.whirl_mode},
            "speed_hz": {"baseline": self.baseline.speed_hz, "candidate": self.candidate.speed_hz},
            "unbalance_kg": {
                "baseline": self.baseline.unbalance_kg,
                "candidate": self.candidate.unbalance_kg,
            },
            "baseline": self.baseline.to_dict(),
            "candidate": self.candidate.to_dict(),
            "warnings": list(self.warnings),
            "forced": self.forced,
        }
        if self.model_error is not None:
            out["model_error_pct"] = {k: 100.0 * v for k, v in self.model_error.items()}
        return out


def describe_run(orbits: Orbits, record: Record, label: str) -> RunSummary:
    """The facts of one processed run that the comparison uses.

    Parameters
    ----------
    orbits : Orbits
        The run's processed orbits (1X speed, per-plane semi-major axis and Smax(pk), whirl mode).
    record : Record
        The record they came from (source, unbalance, sample rate).
    label : str
        The run's label in tables and plots (the file name).

    Returns
    -------
    RunSummary
    """
    return RunSummary(
        label=label,
        source=record.source,
        speed_hz=float(orbits.speed_hz),
        unbalance_kg=record.unbalance,
        sample_rate_hz=float(record.sample_rate),
        whirl_mode=orbits.whirl_mode,
        semi_major={k: float(v.semi_major) for k, v in orbits.planes.items()},
        smax={k: float(v.smax) for k, v in orbits.planes.items()},
    )


def _layout(record: Record) -> dict[str, tuple[Any, Any]]:
    return {ch.name: (ch.position, ch.axis) for ch in record.channels}


def _differences(base: RunSummary, cand: RunSummary, base_rec: Record, cand_rec: Record) -> list[str]:
    out = []
    if base.unbalance_kg is not None and cand.unbalance_kg is not None:
        if not np.isclose(base.unbalance_kg, cand.unbalance_kg, rtol=1e-6):
            out.append(
                f"unbalances differ: {base.unbalance_kg * 1e3:g} g vs {cand.unbalance_kg * 1e3:g} g "
                "(orbits scale with the unbalance; the reduction does not)"
            )
    elif (base.unbalance_kg is None) != (cand.unbalance_kg is None):
        out.append("the unbalance of one run is unknown")
    if not np.isclose(base.sample_rate_hz, cand.sample_rate_hz, rtol=1e-9):
        out.append(f"sample rates differ: {base.sample_rate_hz:g} Hz vs {cand.sample_rate_hz:g} Hz")
    lb, lc = _layout(base_rec), _layout(cand_rec)
    shared = sorted(set(lb) & set(lc))
    moved = [n for n in shared if lb[n] != lc[n] and None not in (lb[n][0], lc[n][0])]
    if set(lb) != set(lc) or moved:
        detail = f" (moved: {', '.join(moved)})" if moved else ""
        out.append(f"sensor layouts differ{detail}")
    unknown = [
        label
        for label, layout in ((base.label, lb), (cand.label, lc))
        if any(p is None for p, _ in layout.values())
    ]
    if unknown and len(unknown) < 2:
        out.append(f"sensor positions of {unknown[0]} are unknown; the layouts cannot be compared")
    if {base.source, cand.source} == {"simulation", "import"}:
        out.append(
            "model vs measurement assumes both runs are the same machine at the same unbalance and speed; "
            "the measured chain (filter, multiplexer, tilt) is corrected only where its record states it"
        )
    return out


def model_error(base: RunSummary, cand: RunSummary) -> dict[str, float] | None:
    """``(simulated - measured) / measured`` per plane when exactly one of the runs is a simulation.

    Parameters
    ----------
    base, cand : RunSummary
        The baseline and candidate runs, in either order of simulation and import.

    Returns
    -------
    dict of str to float or None
        Plane -> relative error of the 1X semi-major axis [-], for the planes both runs have; None unless
        one run is a simulation and the other an import.
    """
    sources = {base.source, cand.source}
    if sources != {"simulation", "import"}:
        return None
    sim, meas = (base, cand) if base.source == "simulation" else (cand, base)
    return {p: sim.semi_major[p] / meas.semi_major[p] - 1.0 for p in sim.semi_major if p in meas.semi_major}


def compare_runs(
    baseline: tuple[Orbits, Record, str],
    candidate: tuple[Orbits, Record, str],
    *,
    force: bool = False,
    speed_tolerance: float = SPEED_TOLERANCE,
) -> Comparison:
    """Score ``candidate`` against ``baseline``, each given as ``(orbits, record, label)``.

    The doubts of :func:`bench.signal.quality.orbit_checks` about either run (a weak 1X, a speed off
    the record's spin) and its clipped channels are among the comparison's warnings.

    Raises
    ------
    ParameterError
        If the runs' 1X speeds differ by more than ``speed_tolerance`` (unless ``force``), or they share
        no plane.
    InputFormatError
        If a run has no clear 1X (:func:`bench.signal.quality.check_clear_one_times`): noise is not scored.
    """
    from bench.signal.planes import clipping_warnings, select_planes
    from bench.signal.quality import check_clear_one_times, orbit_checks

    doubts = []
    for orbits, record, label in (baseline, candidate):
        check_clear_one_times(orbits, label, spin_hz=record.spin_hz, speed_hint=False)  # noise: no score
        found = [
            *orbit_checks(orbits, record, speed_given=False),
            *clipping_warnings(record, select_planes(record, label)),
        ]
        doubts += [f"{label}: {w}" for w in found]
    base = describe_run(*baseline)
    cand = describe_run(*candidate)
    rel = abs(cand.speed_hz - base.speed_hz) / base.speed_hz
    warnings = [*_differences(base, cand, baseline[1], candidate[1]), *doubts]
    if rel > speed_tolerance:
        message = (
            f"speeds differ by {100 * rel:.1f} % ({base.label}: {base.speed_hz:.3f} Hz, "
            f"{cand.label}: {cand.speed_hz:.3f} Hz), more than {100 * speed_tolerance:g} %"
        )
        if not force:
            raise ParameterError(f"{message}; the runs are not comparable (pass --force to score anyway)")
        warnings.insert(0, message)
    shared = [p for p in ("bottom", "top") if p in base.semi_major and p in cand.semi_major]
    if not shared:
        raise ParameterError(f"{base.label} and {cand.label} share no measurement plane")
    planes = {
        p: PlaneScore(
            plane=p,
            baseline=base.semi_major[p],
            candidate=cand.semi_major[p],
            baseline_smax=base.smax[p],
            candidate_smax=cand.smax[p],
        )
        for p in shared
    }
    return Comparison(
        baseline=base,
        candidate=cand,
        planes=planes,
        warnings=tuple(warnings),
        forced=force and rel > speed_tolerance,
        model_error=model_error(base, cand),
    )
