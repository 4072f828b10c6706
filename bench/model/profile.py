"""Speed programs of a spin: run-up, hold and coast-down, as a piecewise-linear speed over time.

A :class:`SpeedProfile` is a list of breakpoints ``(t_k, f_k)`` [s, Hz] joined by straight lines: the
basket speed ``phi'(t) = 2 pi f(t)``, its angle ``phi(t)``, the exact integral of the speed from
``t_0`` (a quadratic in each segment, docs/model.md, Eq. 27'), and its angular acceleration
``phi''(t)``, constant in each segment. Profiles come from a compact text
(``ramp:0Hz:13Hz:10s,hold:5s,ramp:13Hz:0Hz:20s``, :func:`parse_profile`) or a CSV/TOML file of
``(time, speed)`` (:func:`load_profile`). Validation refuses NaN, time steps that are not positive,
speeds outside the model's validity (0 to :data:`MAX_SPEED_HZ`), jumps between segments and holds
(text segments, or runs of equal speeds in a file) shorter than :data:`MIN_HOLD_REVOLUTIONS`
revolutions, each with one line naming the segment or row.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.errors import InputFormatError, ParameterError, UnitError

__all__ = [
    "MAX_SPEED_HZ",
    "MIN_HOLD_REVOLUTIONS",
    "SpeedProfile",
    "load_profile",
    "parse_profile",
    "profile_from_text_or_file",
]

#: the highest speed the model is used at [Hz] (the upper end of bench.model.response.DEFAULT_SWEEP)
MAX_SPEED_HZ = 30.0
#: a hold at a nonzero speed must last at least this many revolutions [-] (tracking needs a few
#: revolutions per window; a shorter plateau is a typing error more often than a plan)
MIN_HOLD_REVOLUTIONS = 5.0
#: a hold at rest must last at least this long [s]
MIN_HOLD_REST_S = 0.1


@dataclass(frozen=True)
class SpeedProfile:
    """A piecewise-linear speed program, breakpoints ``(time [s], speed [Hz])``."""

    #: breakpoint times [s], strictly increasing, shape (n,), n >= 2
    time: NDArray
    #: speed at the breakpoints [Hz], in [0, MAX_SPEED_HZ], shape (n,)
    speed_hz: NDArray
    #: how it was given (the text, or the file name), for provenance
    text: str = ""

    def __post_init__(self) -> None:
        t, f = np.asarray(self.time, dtype=float), np.asarray(self.speed_hz, dtype=float)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "speed_hz", f)
        check_breakpoints(t, f, where="profile")

    @property
    def start(self) -> float:
        """Time of the first breakpoint [s]."""
        return float(self.time[0])

    @property
    def duration(self) -> float:
        """Length of the program [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def max_speed_hz(self) -> float:
        """Highest speed [Hz]."""
        return float(self.speed_hz.max())

    @property
    def is_constant(self) -> bool:
        """True when the speed never changes."""
        return bool(np.all(self.speed_hz == self.speed_hz[0]))

    def speed(self, t: ArrayLike) -> NDArray:
        """Speed ``f(t)`` [Hz] (held at the end values outside the program).

        Parameters
        ----------
        t : array_like
            Time [s].
        """
        return np.interp(np.asarray(t, dtype=float), self.time, self.speed_hz)

    def acceleration(self, t: ArrayLike) -> NDArray:
        """Angular acceleration ``phi''(t)`` [rad/s^2], constant in each segment (0 outside).

        At an inner breakpoint (and the end) it is the mean of the two sides, at the start the first
        segment's value, so that the trapezoidal rule of
        :mod:`bench.model.transient` integrates the jump exactly when the breakpoint is a grid node.

        Parameters
        ----------
        t : array_like
            Time [s].
        """
        t = np.asarray(t, dtype=float)
        slope = np.concatenate([[0.0], np.diff(self.speed_hz) / np.diff(self.time), [0.0]])
        tol = 1e-9 * max(1.0, float(np.max(np.abs(self.time))))  # a grid node k dt equal up to rounding
        at = np.clip(np.searchsorted(self.time, t), 0, len(self.time) - 1)
        near = np.where(np.abs(self.time[at - 1] - t) < np.abs(self.time[at] - t), at - 1, at)
        on_break = np.abs(self.time[near] - t) <= tol
        t_eff = np.where(on_break, self.time[near], t)
        k = np.searchsorted(self.time, t_eff, side="right")  # slope index of the segment holding t
        at = near
        mean = np.where(
            at == 0, slope[1], 0.5 * (slope[np.maximum(k - 1, 0)] + slope[k])
        )  # motion starts at t0
        value = np.where(on_break, mean, slope[k])
        return 2.0 * math.pi * value

    def angle(self, t: ArrayLike) -> NDArray:
        """Basket angle ``phi(t) = 2 pi int_{t0}^t f dt`` [rad] (docs/model.md, Eq. 27').

        Exact for the piecewise-linear speed: in the segment starting at ``t_k``,
        ``phi = phi_k + 2 pi (f_k (t - t_k) + s_k (t - t_k)^2 / 2)`` with ``s_k`` its slope [Hz/s].

        Parameters
        ----------
        t : array_like
            Time [s]; before ``t0`` and after the end the speed is held at its end values.
        """
        t = np.asarray(t, dtype=float)
        tk, fk = self.time, self.speed_hz
        slope = np.diff(fk) / np.diff(tk)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (fk[1:] + fk[:-1]) * np.diff(tk))])
        k = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, len(slope) - 1)
        tau = np.clip(t, tk[0], tk[-1]) - tk[k]
        inner = cum[k] + fk[k] * tau + 0.5 * slope[k] * tau**2  # Eq. (27')
        before = np.minimum(t - tk[0], 0.0) * fk[0]
        after = np.maximum(t - tk[-1], 0.0) * fk[-1]
        return 2.0 * math.pi * (inner + before + after)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe breakpoints: ``{"time_s": [...], "speed_hz": [...], "text": ...}``."""
        return {"time_s": self.time.tolist(), "speed_hz": self.speed_hz.tolist(), "text": self.text}


def check_breakpoints(time: NDArray, speed_hz: NDArray, *, where: str) -> None:
    """Refuse breakpoints that are not a valid speed program (one-line :class:`ParameterError`).

    Parameters
    ----------
    time : numpy.ndarray
        Breakpoint times [s].
    speed_hz : numpy.ndarray
        Speeds [Hz].
    where : str
        What to name in the message (the text or the file).

    Raises
    ------
    ParameterError
        For fewer than two points, NaN or infinite values, a time step that is not positive, a speed
        outside 0 to :data:`MAX_SPEED_HZ`.
    """
    if time.shape != speed_hz.shape or time.ndim != 1 or len(time) < 2:
        raise ParameterError(f"{where}: a speed profile needs at least two (time, speed) points")
    for name, values in (("time", time), ("speed", speed_hz)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise ParameterError(f"{where}: {name} of point {bad[0] + 1} is {values[bad[0]]} (not a number)")
    steps = np.diff(time)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = bad[0]
        raise ParameterError(
            f"{where}: time steps must be positive; point {i + 2} at {time[i + 1]:g} s follows {time[i]:g} s"
        )
    bad = np.flatnonzero((speed_hz < 0) | (speed_hz > MAX_SPEED_HZ))
    if bad.size:
        i = bad[0]
        raise ParameterError(
            f"{where}: speed {speed_hz[i]:g} Hz at {time[i]:g} s is outside the model's validity "
            f"(0 to {MAX_SPEED_HZ:g} Hz)"
        )


def _hold_check(speed: float, duration: float, where: str) -> None:
    need = MIN_HOLD_REST_S if speed == 0 else MIN_HOLD_REVOLUTIONS / speed
    if duration < need:
        raise ParameterError(
            f"{where}: a hold of {duration:g} s at {speed:g} Hz is too short (at least {need:.3g} s"
            + (f", {MIN_HOLD_REVOLUTIONS:g} revolutions)" if speed else ")")
        )


def parse_profile(text: str) -> SpeedProfile:
    """A profile from its compact text, segments joined by commas.

    ``ramp:F0:F1:T`` goes linearly from speed F0 to F1 in T; ``hold:T`` keeps the current speed for T
    (``hold:F:T`` names it, and must match); the first segment may be ``hold:F:T``. Speeds take
    frequency units (``13Hz``, ``780rpm``; bare numbers are Hz),
    durations take time units (``10s``, ``500ms``).


    Parameters
    ----------
    text : str
        E.g. ``"ramp:0Hz:13Hz:10s,hold:5s,ramp:13Hz:0Hz:20s"``.

    Returns
    -------
    SpeedProfile
        Starting at t = 0.

    Raises
    ------
    ParameterError
        For an unknown segment, a missing field, a jump between segments, a hold that is too short,
        and whatever :func:`check_breakpoints` refuses.

    Examples
    --------
    >>> p = parse_profile("ramp:0Hz:13Hz:10s,hold:5s,ramp:13Hz:0Hz:20s")
    >>> p.time.tolist(), p.speed_hz.tolist()
    ([0.0, 10.0, 15.0, 35.0], [0.0, 13.0, 13.0, 0.0])
    """
    from bench.units import parse_quantity

    def quantity(field: str, kind: Any, where: str) -> float:
        try:
            return parse_quantity(field, kind)
        except UnitError as err:
            raise ParameterError(f"{where}: {err}") from None

    times: list[float] = [0.0]
    speeds: list[float | None] = [None]
    segments = [s.strip() for s in text.split(",")]
    for i, seg in enumerate(segments, start=1):
        where = f"profile segment {i} {seg!r}"
        parts = [p.strip() for p in seg.split(":")]
        kind = parts[0].lower()
        current = speeds[-1]
        if kind == "ramp" and len(parts) == 4:
            f0, f1 = quantity(parts[1], "frequency", where), quantity(parts[2], "frequency", where)
            dt = quantity(parts[3], "time", where)
        elif kind == "hold" and len(parts) in (2, 3):
            if len(parts) == 3:
                f0 = quantity(parts[1], "frequency", where)
            elif current is None:
                raise ParameterError(f"{where}: the first hold must name its speed, e.g. hold:13Hz:5s")
            else:
                f0 = current
            f1, dt = f0, quantity(parts[-1], "time", where)
        else:
            raise ParameterError(
                f"{where}: expected ramp:FROM:TO:DURATION or hold:DURATION (or hold:SPEED:DURATION)"
            )
        if not math.isfinite(f0) or not math.isfinite(f1) or not math.isfinite(dt):
            raise ParameterError(f"{where}: NaN or infinite value")
        if not dt > 0:
            raise ParameterError(f"{where}: duration must be > 0 s, got {dt:g} s")
        if current is not None and abs(f0 - current) > 1e-9 * max(1.0, current):
            raise ParameterError(
                f"{where}: starts at {f0:g} Hz but the previous segment ends at {current:g} Hz"
            )
        if kind == "hold":
            _hold_check(f0, dt, where)
        speeds[-1] = f0
        times.append(times[-1] + dt)
        speeds.append(f1)
    return SpeedProfile(np.array(times), np.array(speeds, dtype=float), text=text)


def load_profile(path: str | os.PathLike[str]) -> SpeedProfile:
    """A profile from a CSV (two columns, time [s] and speed [Hz], optional header) or TOML file.

    A CSV header may state the units (``time [ms], speed [rpm]``, ``time_s,speed_rpm``); without one
    the columns are s and Hz. A byte-order mark is ignored. The TOML form holds two arrays,
    ``time_s = [...]`` and ``speed_hz = [...]`` (or ``speed_rpm``).

    Parameters
    ----------
    path : str or os.PathLike
        The file; ``.toml`` is read as TOML, anything else as CSV (comma, semicolon or whitespace).

    Returns
    -------
    SpeedProfile

    Raises
    ------
    InputFormatError
        If the file cannot be read or parsed (naming the file and line).
    ParameterError
        If the points are not a valid program (:func:`check_breakpoints`).
    """
    from bench.inputs import regular_file

    p = regular_file(path, "profile")  # a FIFO (it hung), a directory or a device: one line
    try:
        text = p.read_text(encoding="utf-8-sig")  # a byte-order mark is not part of the first row
    except (OSError, UnicodeDecodeError) as err:
        raise InputFormatError(f"{p}: cannot read the profile ({err})") from None
    t, f = _toml_points(p, text) if p.suffix.lower() == ".toml" else _csv_points(p, text)
    check_breakpoints(t, f, where=str(p))
    _file_holds(t, f, str(p))
    return SpeedProfile(t, f, text=p.name)


def _toml_points(p: Path, text: str) -> tuple[NDArray, NDArray]:
    """``time_s`` and ``speed_hz`` (or ``speed_rpm``) of a TOML profile, as float arrays."""
    import tomllib

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputFormatError(f"{p}: not TOML ({err})") from None
    keys = [k for k in ("speed_hz", "speed_rpm") if k in data]
    if "time_s" not in data or len(keys) != 1:
        from bench.inputs import side_file_kind

        raise InputFormatError(
            f"{p}: expected the arrays time_s and speed_hz (or speed_rpm) of numbers{side_file_kind(data)}"
        )
    out = []
    for key, scale in (("time_s", 1.0), (keys[0], 1.0 / 60.0 if keys[0] == "speed_rpm" else 1.0)):
        values = data[key]
        if not isinstance(values, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in values
        ):
            raise InputFormatError(f"{p}: {key} must be an array of numbers, got {values!r:.60}")
        out.append(scale * np.asarray(values, dtype=float))
    if out[0].shape != out[1].shape:
        raise InputFormatError(f"{p}: time_s has {out[0].size} values but {keys[0]} has {out[1].size}")
    return out[0], out[1]


def _csv_points(p: Path, text: str) -> tuple[NDArray, NDArray]:
    """The (time, speed) rows of a CSV profile in s and Hz; a header line may state their units."""
    rows: list[tuple[float, float]] = []
    scales = (1.0, 1.0)
    header_seen = False
    for n, line in enumerate(text.splitlines(), start=1):
        fields = line.replace(";", ",").replace(",", " ").split()
        if not fields or line.lstrip().startswith("#"):
            continue
        try:
            rows.append((scales[0] * float(fields[0]), scales[1] * float(fields[1])))
        except (ValueError, IndexError):
            if rows or header_seen:
                raise InputFormatError(
                    f"{p}, line {n}: expected two numbers, time [s] and speed [Hz]"
                ) from None
            header_seen = True
            scales = _header_scales(p, n, line)
    if not rows:
        raise InputFormatError(f"{p}: no (time, speed) rows")
    t, f = np.array(rows).T
    return t, f


def _header_scales(p: Path, n: int, line: str) -> tuple[float, float]:
    """Factors to s and Hz from a header's units: ``time [ms]``, ``speed (rpm)``, ``speed_rpm``.

    A bracketed unit must be one of its column's kind; a ``_suffix`` counts only when it is a unit
    (``time_s``, ``speed_hz``; ``motor_speed`` states none). No unit: s and Hz.
    """
    import re

    from bench.units import Kind, parse_quantity

    names = [c.strip() for c in re.split(r"[,;\t]", line) if c.strip()]
    if len(names) < 2:  # whitespace-separated: "time (s)  speed (rpm)" keeps its bracketed units
        units = re.findall(r"[\[(][^\])]*[\])]", line)
        names = units if len(units) == 2 else line.split()
    scales = []
    kinds: tuple[Kind, Kind] = ("time", "frequency")
    for name, kind, si in zip(names[:2], kinds, ("s", "Hz"), strict=False):
        bracket = re.search(r"[\[(]\s*([^\])]+?)\s*[\])]", name)
        unit = bracket.group(1) if bracket else name.rsplit("_", 1)[-1] if "_" in name else None
        try:
            scales.append(parse_quantity(f"1 {unit}", kind) if unit else 1.0)
        except UnitError:
            if bracket:
                raise InputFormatError(
                    f"{p}, line {n}: column {name!r} states the unit {unit!r}, not a "
                    f"{'time' if kind == 'time' else 'speed'} unit (give {si}"
                    + (" or ms)" if kind == "time" else ", rpm or rad/s)")
                ) from None
            scales.append(1.0)
    scales += [1.0] * (2 - len(scales))
    return scales[0], scales[1]


def _file_holds(time: NDArray, speed_hz: NDArray, where: str) -> None:
    """The holds of a file's points (runs of equal speeds) must be as long as a text hold's."""
    i = 0
    while i < len(time) - 1:
        j = i
        while j + 1 < len(time) and speed_hz[j + 1] == speed_hz[i]:
            j += 1
        if j > i:
            _hold_check(float(speed_hz[i]), float(time[j] - time[i]), f"{where}, points {i + 1}-{j + 1}")
        i = max(j, i + 1)


def profile_from_text_or_file(spec: str) -> SpeedProfile:
    """A profile from ``--profile``: a file if ``spec`` names one (``.csv``/``.toml``), else the text.

    Parameters
    ----------
    spec : str
        A path or the compact text of :func:`parse_profile`.
    """
    if spec.lower().endswith((".csv", ".toml", ".txt")) or Path(spec).is_file():
        return load_profile(spec)
    return parse_profile(spec)
