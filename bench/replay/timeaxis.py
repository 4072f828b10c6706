"""The time axis of an export: which way it runs, how uniform it is, and the sample rate it implies.

A record is equally spaced, so an import needs one sample rate. It is taken, in this order, from
``--rate``; from the file's time column (X column); from the stated interval (``Delta_X``, ``dt``,
``Interval``, ``wf_increment``). LabVIEW prints both with 6 digits (1/1024 s is written
``0.000977``), so the estimate is known only to its print resolution, and it is *snapped* to the
most plausible rate inside that uncertainty window: first a round decade rate (1, 2, 2.5, 5 x 10^k
Hz), then an NI family rate (2^k Hz, 51.2 kHz/n as in DSA modules), then the integer with the most
trailing zeros. If no candidate fits, the estimate is kept as it is. Either way the record's
metadata says which (``import.rate``). Non-uniform steps and gaps are reported, never resampled.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields, replace
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.errors import InputFormatError

__all__ = [
    "RateEstimate",
    "TimeAxisReport",
    "check_forward",
    "continue_clock",
    "loop_blocks",
    "loop_segments",
    "print_resolution",
    "rate_from_step",
    "snap_rate",
]

#: the uncertainty window is widened by this factor beyond the strict print-rounding bound
WINDOW_MARGIN = 1.5

_DECADE_MANTISSAS = (1.0, 2.0, 2.5, 5.0)
_NUMBER = re.compile(r"^\s*[+-]?(\d*)(?:[.,](\d*))?(?:[eE]([+-]?\d+))?\s*$")


def print_resolution(texts: Sequence[str]) -> float:
    """Half a unit in the last printed digit of number texts [same unit].

    Writers that drop trailing zeros (``0.00293`` for 0.002930) print some values with fewer
    digits than others, so the finest resolution among texts with a fraction is taken; texts
    without one (integers) count only when no text has a fraction.

    Examples
    --------
    >>> print_resolution(["0", "0.000488", "0.00293"])
    5e-07
    >>> print_resolution(["3,906250E-5"])
    5e-12
    >>> print_resolution(["12", "13"])
    0.5
    """
    fractional: list[float] = []
    whole: list[float] = []
    for text in texts:
        m = _NUMBER.match(text)
        if not m or not (m[1] or m[2]):
            continue
        digits = len(m[2] or "")
        res = 0.5 * 10.0 ** (int(m[3] or 0) - digits)
        (fractional if digits else whole).append(res)
    if fractional:
        return min(fractional)
    return max(whole, default=0.0)


def _finite(time: NDArray) -> tuple[NDArray | None, NDArray]:
    """``(mask of non-NaN samples or None when all are, those samples)``."""
    if not time.size or not np.isnan(time.max()):
        return None, time
    ok = ~np.isnan(time)
    return ok, time[ok]


def check_forward(time: NDArray, lines: NDArray | None, path: Path, *, what: str = "time") -> None:
    """Raise if the time column ever decreases, naming the line (NaN cells are skipped).

    Parameters
    ----------
    time : numpy.ndarray, shape (n_samples,)
        The time column [s].
    lines : numpy.ndarray or None
        File line number of each sample; None names the sample index instead.
    path : pathlib.Path
        The file, for the message.
    what : str, optional
        What the column is called in the message.

    Raises
    ------
    InputFormatError
        At the first decrease.
    """
    ok, t = _finite(time)
    if t.size < 2:
        return
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        i = back[0] + 1
        k = int(np.flatnonzero(ok)[i]) if ok is not None else int(i)  # the sample's index in the column
        where = f"line {int(lines[k])}" if lines is not None else f"sample {k}"
        raise InputFormatError(
            f"{path}: {where}: the time axis goes backwards "
            f"({what} {float(t[i])!r} after {float(t[i - 1])!r})"
        )


def loop_blocks(x: NDArray) -> list[tuple[int, int]] | None:
    """Row ranges of the blocks of an X column ``x`` that falls back to its first value (a LabVIEW loop
    appending a block a turn, each block's X restarting), else None (a step back elsewhere is left to
    :func:`check_forward`)."""
    back = np.flatnonzero(np.diff(x) < 0) + 1
    if not back.size or not np.all(x[back] == x[0]):
        return None
    edges = [0, *back.tolist(), x.size]
    return list(pairwise(edges))


def continue_clock(x: NDArray, blocks: list[tuple[int, int]], resolution: float) -> bool:
    """Whether the ``blocks`` of a restarting X column ``x`` are regular: blocks of one length with
    the same X values and one uniform step (within the print ``resolution``), the last one possibly
    shorter (a loop stopped part-way through a turn). If so, ``x`` is rewritten in place so that each
    block continues the previous one's sample clock, and the blocks are one series."""
    n = blocks[0][1] - blocks[0][0]
    if n < 2 or any(b - a != n for a, b in blocks[:-1]) or blocks[-1][1] - blocks[-1][0] > n:
        return False
    first = x[:n].copy()
    steps = np.diff(first)
    step = float(np.median(steps))
    k = np.arange(x.size)
    within, turn = k % n, k // n
    if not (step > 0 and np.ptp(steps) <= 2 * resolution + 1e-9 * step and np.all(x == first[within])):
        return False
    x[:] = first[within] + turn * (n * step)
    return True


def loop_segments(
    x: NDArray, resolution: float, lines: NDArray, column: str, notes: list[str]
) -> list[tuple[int, int]] | None:
    """The rule for an X column ``x`` that falls back to its first value (a LabVIEW loop appending a
    block a turn; ``column`` names it in the note added to ``notes``, ``lines`` the file line of each
    row): None when it does not restart, or when its blocks are regular within the print
    ``resolution`` [s] (:func:`continue_clock`: ``x`` is then rewritten to one series); else the row
    ranges of the blocks, each a segment."""
    blocks = loop_blocks(x)
    if blocks is None or min(b - a for a, b in blocks[:-1]) < 2:
        return None  # no restart to the first X value (a step back is reported by check_forward)
    where = f"lines {', '.join(str(int(lines[a])) for a, _ in blocks[1:6])}..."
    if continue_clock(x, blocks, resolution):
        notes.append(
            f"the {column} restarts every {blocks[0][1]} rows ({len(blocks)} blocks appended by a loop, "
            f"{where}), each block of the same length and step (the last one may be shorter): read as one "
            "series, each block's X continuing the previous one's sample clock"
        )
        return None
    notes.append(
        f"the {column} restarts at {len(blocks) - 1} rows (blocks appended by a loop, {where}), "
        "blocks of different lengths or steps: each block is a segment"
    )
    return blocks


def _candidates(lo: float, hi: float) -> list[list[float]]:
    """Plausible rates in [lo, hi] by class: decade-round, NI families, the roundest integers."""
    decade = [m * 10.0**k for k in range(-3, 8) for m in _DECADE_MANTISSAS if lo <= m * 10.0**k <= hi]
    family = [2.0**k for k in range(-10, 24) if lo <= 2.0**k <= hi]
    family += [51200.0 / n for n in range(1, 8193) if lo <= 51200.0 / n <= hi]
    integers: list[float] = []
    if hi >= 1 and math.floor(hi) - math.ceil(lo) < 10000:
        ints = range(max(1, math.ceil(lo)), math.floor(hi) + 1)
        zeros = {i: len(str(i)) - len(str(i).rstrip("0")) for i in ints}
        most = max(zeros.values(), default=0)
        integers = [float(i) for i, z in zeros.items() if z == most]
    return [decade, family, integers]


def snap_rate(estimate: float, rel_tol: float) -> float | None:
    """The most plausible sample rate within ``estimate * (1 +- rel_tol)`` [Hz], or None.

    Examples
    --------
    >>> snap_rate(1 / 0.000977, 0.5e-6 / 0.000977 * 1.5)
    1024.0
    >>> round(snap_rate(1 / 0.000605, 0.5e-6 / 0.000605 * 1.5), 4)
    1651.6129
    >>> snap_rate(1234.567, 1e-9) is None
    True
    """
    lo, hi = estimate * (1 - rel_tol), estimate * (1 + rel_tol)
    found = next((c for c in _candidates(lo, hi) if c), None)
    return None if found is None else min(found, key=lambda f: abs(f - estimate))


@dataclass(frozen=True)
class RateEstimate:
    """The sample rate of an import and how it was obtained."""

    #: the rate used [Hz]
    rate_hz: float
    #: where it came from: "--rate", "X column", "Delta_X", "dt", "Interval", "wf_increment"
    derived_from: str
    #: the raw estimate before snapping [Hz]
    estimate_hz: float
    #: relative half-width of the estimate's uncertainty window [1]
    relative_uncertainty: float
    #: True when the rate was snapped to a plausible value
    snapped: bool
    #: one sentence for people
    rule: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (``import.rate`` in the record's metadata)."""
        return asdict(self)


def _decide(estimate: float, rel_tol: float, source: str, how: str) -> RateEstimate:
    snapped = snap_rate(estimate, rel_tol)
    if snapped is None:
        text = f"{estimate:.10g} Hz from {how}; no plausible round rate within +-{rel_tol:.2g}, kept as is"
        return RateEstimate(estimate, source, estimate, rel_tol, False, text)
    verb = "snapped" if snapped != estimate else "exact"
    text = f"{snapped:.10g} Hz: {how} gives {estimate:.10g} Hz +-{rel_tol:.2g}, {verb}"
    return RateEstimate(snapped, source, estimate, rel_tol, snapped != estimate, text)


def rate_from_step(step: float, step_text: str, source: str) -> RateEstimate:
    """Rate from a stated interval (``Delta_X`` as written), snapped within its print resolution.

    Parameters
    ----------
    step : float
        The stated sample interval [s], > 0.
    step_text : str
        The interval as printed in the file (its digits set the resolution); empty for an exact value.
    source : str
        The name of the interval field (``Delta_X``, ``dt``, ...), for :attr:`RateEstimate.derived_from`.

    Returns
    -------
    RateEstimate
    """
    res = print_resolution([step_text]) if step_text else 0.0
    rel_tol = max(WINDOW_MARGIN * res / step, 1e-9)
    return _decide(1.0 / step, rel_tol, source, f"{source} {step_text or repr(step)}")


@dataclass(frozen=True)
class TimeAxisReport:
    """How the time column of an import runs (``import.time_axis`` in the metadata)."""

    #: median step [s]
    nominal_step_s: float
    #: number of steps (samples - 1, NaN cells skipped)
    n_steps: int
    #: steps that differ from the nominal one by more than the print resolution
    n_irregular_steps: int
    #: steps longer than 1.5 nominal steps
    n_gaps: int
    #: shortest and longest step [s]
    min_step_s: float
    max_step_s: float
    #: file lines where irregular steps end (first 20)
    irregular_step_lines: tuple[int, ...]
    #: empty or NaN time cells (their samples are kept, at their place in the row order)
    n_missing_times: int
    #: file lines of the first 20 of them
    missing_time_lines: tuple[int, ...]
    #: rate implied by the column
    rate: RateEstimate | None

    @property
    def uniform(self) -> bool:
        """True when every step is the nominal one within the print resolution."""
        return self.n_irregular_steps == 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict, without the rate (``import.rate`` holds the one used)."""
        facts = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "rate"}
        lines = {k: list(getattr(self, k)) for k in ("irregular_step_lines", "missing_time_lines")}
        return {"uniform": self.uniform, **facts, **lines}

    def warnings(self) -> list[str]:
        """The warnings kept in the record: empty time cells, a column that is not uniform."""
        out = []
        if self.n_missing_times:
            s = "s" if self.n_missing_times != 1 else ""
            where = ", ".join(str(n) for n in self.missing_time_lines[:5])
            out.append(
                f"{self.n_missing_times} time cell{s} empty or NaN (line{s} {where}): the sample{s} kept in "
                "place, at the nominal time (start + i/rate)"
            )
        if not self.uniform:
            where = ", ".join(str(n) for n in self.irregular_step_lines[:5])
            gaps = f", {self.n_gaps} gaps" if self.n_gaps else ""
            out.append(
                f"time axis not uniform: {self.n_irregular_steps} of {self.n_steps} steps differ from "
                f"{self.nominal_step_s:.6g} s (steps {self.min_step_s:.6g} to {self.max_step_s:.6g} s{gaps}; "
                f"first at lines {where}); samples kept as recorded, not resampled; the record's time "
                "axis is nominal (start + i/rate)"
            )
        return out


def _column_rate(
    regular: NDArray, dt: NDArray, intervals: NDArray | None, resolution: float
) -> RateEstimate | None:
    """The rate the regular steps of an X column give (their sample intervals over their span, ``dt``
    the steps between the times given, ``intervals`` the sample intervals each spans), snapped."""
    if regular.all():  # one run of regular steps: the same sums, without the copies
        n_runs, span = 1, float(dt.sum())
        count = float(dt.size if intervals is None else intervals.sum())
    else:
        n_runs = 1 + int(np.count_nonzero(np.diff(regular.astype(np.int8)) == 1)) + (0 if regular[0] else -1)
        span = float(dt[regular].sum())
        count = float(np.count_nonzero(regular) if intervals is None else intervals[regular].sum())
    if not span > 0:
        return None
    rel_tol = max(WINDOW_MARGIN * 2 * resolution * max(n_runs, 1) / span, 1e-9)
    return _decide(count / span, rel_tol, "X column", "the X column")


def _fitting(rate: RateEstimate, t: NDArray, at: NDArray | None, resolution: float) -> RateEstimate:
    """``rate`` when a uniform clock at it fits the printed times ``t``; else the first rate of its
    window that does (the snap's classes in order, then the estimate as it is); else ``rate`` (the
    column then has gaps or repeats: :func:`analyse_time`)."""
    if not _slips(t, at, rate.rate_hz, resolution):
        return rate
    est, tol = rate.estimate_hz, rate.relative_uncertainty
    for klass in _candidates(est * (1 - tol), est * (1 + tol)):
        for f in sorted(klass, key=lambda f: abs(f - est))[:20]:
            if f != rate.rate_hz and not _slips(t, at, f, resolution):
                text = (
                    f"{f:.10g} Hz: the X column gives {est:.10g} Hz +-{tol:.2g}, snapped to the round rate "
                    f"whose clock fits its printed times ({rate.rate_hz:.10g} Hz does not)"
                )
                return replace(rate, rate_hz=f, snapped=f != est, rule=text)
    if rate.snapped and not _slips(t, at, est, resolution):
        text = f"{est:.10g} Hz from the X column; no round rate within +-{tol:.2g} fits its printed times"
        return replace(rate, rate_hz=est, snapped=False, rule=text)
    return rate


def _slips(t: NDArray, at: NDArray | None, rate_hz: float, resolution: float) -> bool:
    """Whether the times ``t`` (of samples ``at``) leave the uniform clock of ``rate_hz`` that their
    printing (``resolution`` [s]) allows: their residuals spread wider than two print units, or fall in
    two clusters more than half a step apart (a repeated stamp, a dropped row)."""
    k = np.arange(t.size, dtype=np.float64) if at is None else at.astype(np.float64)
    r = t - k / rate_hz
    slack = 2 * resolution * (1 + 1e-9) + 4 * float(np.spacing(max(abs(float(t[0])), abs(float(t[-1])))))
    if float(np.ptp(r)) > slack:
        return True
    if float(np.ptp(r)) <= 0.5 / rate_hz:
        return False
    return bool(np.diff(np.sort(r)).max() > 0.5 / rate_hz)


def analyse_time(time: NDArray, lines: NDArray | None, resolution: float) -> TimeAxisReport | None:
    """Uniformity and implied rate of a time column whose print resolution is ``resolution`` [s].

    Parameters
    ----------
    time : numpy.ndarray, shape (n_samples,)
        The time column [s]; NaN cells are skipped.
    lines : numpy.ndarray or None
        File line number of each sample, to name irregular steps; None names sample indices.
    resolution : float
        Half a unit in the last printed digit of the times [s] (:func:`print_resolution`).

    Returns
    -------
    TimeAxisReport or None
        None when fewer than two finite times or no positive median step.
    """
    ok, t = _finite(time)
    if t.size < 2:
        return None
    at = np.flatnonzero(ok) if ok is not None else None  # the sample of each time (NaN cells skipped)
    dt = np.diff(t)
    # a step across empty time cells spans several sample intervals: per interval it is the nominal one
    intervals = np.diff(at) if at is not None else None
    steps = dt if intervals is None else dt / intervals
    nominal = float(np.median(steps))
    if not nominal > 0:
        return None
    # the times are doubles: far from 0 (a Unix time, 1.7e9 s) their spacing (2.4e-7 s) adds to the
    # print resolution of their text, and the steps scatter by both
    resolution += float(np.spacing(max(abs(float(t[0])), abs(float(t[-1])))))
    tol = 2 * resolution + 1e-6 * nominal
    regular = np.abs(steps - nominal) <= tol
    rate = _column_rate(regular, dt, intervals, resolution)
    # a coarse print (two print units of at least a quarter step, LabVIEW's %.3f at 1 kHz) hides dropped
    # rows and repeated stamps among the rounding: the clock is checked against the printed times
    coarse = rate is not None and regular.all() and 2 * resolution >= 0.25 * nominal
    if coarse and rate is not None:
        rate = _fitting(rate, t, at, resolution)  # a round rate the prints contradict is not taken
    if coarse and rate is not None and _slips(t, at, rate.rate_hz, resolution):
        # no uniform clock fits the prints at that rate: with a coarse print (a step of two print units)
        # dropped rows and repeated stamps hide among the rounding; the steps off the median by half a
        # step are taken as what they are, and the rate is worked again without them
        regular = np.abs(steps - nominal) <= 0.5 * nominal
        rate = _column_rate(regular, dt, intervals, resolution)
    irregular = np.flatnonzero(~regular)
    after = [int(i) + 1 if at is None else int(at[i + 1]) for i in irregular[:20]]  # sample index
    irregular_lines = tuple(int(lines[k]) if lines is not None else k for k in after)
    missing = np.flatnonzero(~ok) if ok is not None else np.zeros(0, dtype=np.int64)
    missing_lines = tuple(int(lines[k]) if lines is not None else int(k) for k in missing[:20])
    return TimeAxisReport(
        nominal_step_s=nominal,
        n_steps=int(steps.size),
        n_irregular_steps=int(irregular.size),
        n_gaps=int(np.count_nonzero(steps > 1.5 * nominal)),
        min_step_s=float(steps.min()),
        max_step_s=float(steps.max()),
        irregular_step_lines=irregular_lines,
        n_missing_times=int(missing.size),
        missing_time_lines=missing_lines,
        rate=rate,
    )
