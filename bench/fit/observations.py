"""Measured 1X data of one run, as the fit consumes it, and the lab-notebook TOML of runs.

One :class:`Observation` holds what one run at constant spin says about the machine, in one of three
forms (its :attr:`Observation.kind`):

``"complex"``
    The complex 1X amplitudes of ``x`` and ``y`` [m] in both planes (``"bottom"`` at point A, ``"top"``
    at point B), each with its standard error: the orbit pipeline's form. The phase reference is
    arbitrary (no tachometer); the fit uses only phase-free combinations.
``"semi_major"``
    Per-plane 1X semi-major axes [m] with standard errors: what a lab notebook or a paper gives.
``"reduction"``
    Per-plane orbit reductions against a baseline case (``100 (1 - candidate / baseline)`` percent,
    :mod:`bench.compare`), with standard errors: the paper's Sect. 8 numbers.

The unbalance mass ``m_D`` [kg] is known on a test bench with a test mass, else None.

The TOML form (:func:`read_observations`) holds an array of ``[[run]]`` tables::

    description = "tuned machine, lab notebook of 2024-05-02"
    [[run]]
    label = "tuned-250g"
    spin_hz = 13.0             # Hz
    m_D = 0.25                 # kg (omit when unknown)
    semi_major = {bottom = 1.61e-3, top = 0.52e-3}       # m
    semi_major_se = {bottom = 0.02e-3, top = 0.02e-3}    # m
    [[run]]
    label = "paper-250g"
    spin_hz = 13.0
    baseline = "mistuned"      # case (name or file) of the baseline run
    reduction_pct = {bottom = 22.0, top = 69.0}          # %
    reduction_pct_se = {bottom = 3.0, top = 3.0}         # %

References
----------
Campos & Nicoletti (2014), Sect. 8 (measured reductions), DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Literal

from bench.errors import ParameterError

__all__ = ["PLANES", "POINTS", "Observation", "read_observations"]

#: Measurement planes, bottom (point A, suspension plane) and top (point B, basket top).
PLANES: Final[tuple[str, ...]] = ("bottom", "top")
#: Model point of each plane (``bench.model.response`` names).
POINTS: Final[dict[str, str]] = {"bottom": "A", "top": "B"}

ObservationKind = Literal["complex", "semi_major", "reduction"]

_RUN_KEYS: Final = (
    "label",
    "spin_hz",
    "m_D",
    "semi_major",
    "semi_major_se",
    "reduction_pct",
    "reduction_pct_se",
    "baseline",
)


def _finite(value: object) -> bool:
    return (
        isinstance(value, int | float | complex) and not isinstance(value, bool) and math.isfinite(abs(value))
    )


def _check_planes(where: str, name: str, values: Mapping[str, Any], *, both: bool) -> None:
    unknown = sorted(set(values) - set(PLANES))
    if unknown:
        raise ParameterError(
            f"{where}: {name} has unknown plane(s) {', '.join(unknown)}; allowed: bottom, top"
        )
    if not values or (both and set(values) != set(PLANES)):
        raise ParameterError(f"{where}: {name} needs {'both planes' if both else 'a plane'} (bottom, top)")
    for plane, value in values.items():
        if not _finite(value):
            raise ParameterError(f"{where}: {name}.{plane} must be a finite number, got {value!r}")


def _check_se(where: str, name: str, values: Mapping[str, Any], se: Mapping[str, Any] | None) -> None:
    if se is None or set(se) != set(values):
        raise ParameterError(f"{where}: {name}_se must give a standard error for each plane of {name}")
    for plane, value in se.items():
        if not (_finite(value) and float(value) > 0):
            raise ParameterError(f"{where}: {name}_se.{plane} must be a number > 0, got {value!r}")


@dataclass(frozen=True, kw_only=True)
class Observation:
    """The measured 1X data of one run at constant spin (SI).

    Exactly one form is given: complex amplitudes (``x``, ``y`` with ``x_se``, ``y_se``), semi-major
    axes (``semi_major`` with ``semi_major_se``) or reductions (``reduction`` with ``reduction_se`` and
    ``baseline``). Planes are ``"bottom"`` (point A) and ``"top"`` (point B).

    Raises
    ------
    ParameterError
        On construction, if no form or more than one is given, a plane is unknown or missing, a value is
        not finite, a standard error is not > 0, the spin is not > 0 or ``m_D`` is not > 0.

    References
    ----------
    Campos & Nicoletti (2014), Sect. 8, DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> obs = Observation(source="a.h5", spin_hz=13.0, semi_major={"top": 5e-4}, semi_major_se={"top": 1e-5})
    >>> obs.kind
    'semi_major'
    """

    #: Where the run came from (record file, TOML file and label).
    source: str
    #: Spin (= 1X frequency) of the run [Hz].
    spin_hz: float
    #: Unbalance mass [kg]; None when unknown.
    m_D: float | None = None
    #: Plane -> complex 1X amplitude of the x displacement [m] (arbitrary phase reference).
    x: Mapping[str, complex] | None = None
    #: Plane -> complex 1X amplitude of the y displacement [m], same phase reference as ``x``.
    y: Mapping[str, complex] | None = None
    #: Plane -> standard error of each of the real and imaginary parts of ``x`` [m].
    x_se: Mapping[str, float] | None = None
    #: Plane -> standard error of each of the real and imaginary parts of ``y`` [m].
    y_se: Mapping[str, float] | None = None
    #: Plane -> 1X orbit semi-major axis [m].
    semi_major: Mapping[str, float] | None = None
    #: Plane -> standard error of ``semi_major`` [m].
    semi_major_se: Mapping[str, float] | None = None
    #: Plane -> orbit reduction against ``baseline``, ``1 - candidate / baseline`` [1].
    reduction: Mapping[str, float] | None = None
    #: Plane -> standard error of ``reduction`` [1].
    reduction_se: Mapping[str, float] | None = None
    #: Case (built-in name or TOML file) whose model is the baseline of ``reduction``.
    baseline: str | None = None

    def __post_init__(self) -> None:
        where = f"run {self.source!r}"
        if not (_finite(self.spin_hz) and isinstance(self.spin_hz, int | float) and self.spin_hz > 0):
            raise ParameterError(f"{where}: spin_hz must be a finite number > 0 Hz, got {self.spin_hz!r}")
        if self.m_D is not None and not (_finite(self.m_D) and float(self.m_D) > 0):
            raise ParameterError(f"{where}: m_D must be a number > 0 kg or unknown (None), got {self.m_D!r}")
        given = [name for name in ("x", "y", "semi_major", "reduction") if getattr(self, name) is not None]
        if sorted(given) not in (["x", "y"], ["semi_major"], ["reduction"]):
            raise ParameterError(
                f"{where}: give exactly one of complex amplitudes (x and y), semi_major or reduction; "
                f"got {', '.join(given) or 'none'}"
            )
        for name in given:
            values = getattr(self, name)
            _check_planes(where, name, values, both=name in ("x", "y"))
            _check_se(where, name, values, getattr(self, f"{name}_se"))
        if self.reduction is not None and not self.baseline:
            raise ParameterError(f"{where}: reduction needs a baseline case (e.g. baseline = 'mistuned')")

    @property
    def kind(self) -> ObservationKind:
        """``"complex"``, ``"semi_major"`` or ``"reduction"``: the form of the data."""
        if self.x is not None:
            return "complex"
        return "semi_major" if self.semi_major is not None else "reduction"

    @property
    def planes(self) -> tuple[str, ...]:
        """Planes observed, in :data:`PLANES` order."""
        data = self.x if self.x is not None else self.semi_major or self.reduction or {}
        return tuple(plane for plane in PLANES if plane in data)


def _plane_table(where: str, run: Mapping[str, Any], key: str, scale: float) -> dict[str, float] | None:
    table = run.get(key)
    if table is None:
        return None
    if not isinstance(table, Mapping):
        raise ParameterError(f"{where}: {key} must be a table of planes (bottom, top), got {table!r}")
    out: dict[str, float] = {}
    for plane, value in table.items():
        if not _finite(value) or isinstance(value, complex):
            raise ParameterError(f"{where}: {key}.{plane} must be a finite number, got {value!r}")
        out[plane] = scale * float(value)
    return out


def _run_from_table(path: Path, index: int, run: object) -> Observation:
    where = f"{path}: run[{index}]"
    if not isinstance(run, Mapping):
        raise ParameterError(f"{where} must be a table ([[run]]), got {run!r}")
    unknown = [key for key in run if key not in _RUN_KEYS]
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(_RUN_KEYS)}")
    if "spin_hz" not in run:
        raise ParameterError(f"{where}: missing required key spin_hz [Hz]")
    label = run.get("label", f"run[{index}]")
    baseline = run.get("baseline")
    if not isinstance(label, str) or not (baseline is None or isinstance(baseline, str)):
        raise ParameterError(f"{where}: label and baseline must be strings")
    for key in ("spin_hz", "m_D"):
        if key in run and (not _finite(run[key]) or isinstance(run[key], complex)):
            raise ParameterError(f"{where}: {key} must be a finite number, got {run[key]!r}")
    m_D = run.get("m_D")
    reduction = _plane_table(where, run, "reduction_pct", 0.01)
    try:
        return Observation(
            source=f"{path}:{label}",
            spin_hz=float(run["spin_hz"]),
            m_D=None if m_D is None else float(m_D),
            semi_major=_plane_table(where, run, "semi_major", 1.0),
            semi_major_se=_plane_table(where, run, "semi_major_se", 1.0),
            reduction=reduction,
            reduction_se=_plane_table(where, run, "reduction_pct_se", 0.01),
            baseline=baseline,
        )
    except ParameterError as err:
        raise ParameterError(
            f"{where}: {str(err).split(': ', 1)[-1]}".replace("reduction", "reduction_pct")
        ) from err


def read_observations(path: str | os.PathLike[str]) -> tuple[Observation, ...]:
    """Read measured numbers without records: a TOML file of ``[[run]]`` tables.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file (format in the module docstring): per run ``spin_hz`` [Hz], optional ``m_D``
        [kg], and either ``semi_major`` [m] with ``semi_major_se`` [m], or ``reduction_pct`` [%] with
        ``reduction_pct_se`` [%] and ``baseline`` (a case), each a table of planes ``bottom``/``top``.

    Returns
    -------
    tuple of Observation
        One per run, in file order; reductions converted to fractions [1]; ``source`` is
        ``"PATH:LABEL"``.

    Raises
    ------
    InputFormatError
        If the file is not UTF-8 TOML (the message names the file and the line).
    ParameterError
        If the file is missing, has no runs, or a run has an unknown, missing or bad key (the message
        names the file, the run and the key).

    References
    ----------
    Campos & Nicoletti (2014), Sect. 8, DOI 10.1007/s40430-014-0161-1.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     f = Path(tmp) / "runs.toml"
    ...     _ = f.write_text(
    ...         "[[run]]\\nspin_hz = 13\\nsemi_major = {top = 5e-4}\\nsemi_major_se = {top = 1e-5}\\n"
    ...     )
    ...     read_observations(f)[0].semi_major
    {'top': 0.0005}
    """
    from bench.inputs import parse_side_toml, read_side_text, side_file_kind

    path = Path(path)
    if not os.path.lexists(path):
        raise ParameterError(f"{path}: no such file of measured runs")
    # a FIFO, device or directory, a record, non-UTF-8 text, 3,000-deep arrays: one line (bench.inputs)
    data = parse_side_toml(read_side_text(path, "lab notebook"), where=str(path), what="lab notebook")
    unknown = [key for key in data if key not in ("description", "run")]
    if unknown:
        kind = side_file_kind(data) if "run" not in data else ""
        raise ParameterError(
            f"{path}: unknown top-level key(s) {', '.join(unknown)}; allowed: description, run{kind}"
        )
    runs = data.get("run")
    if not isinstance(runs, list) or not runs:
        raise ParameterError(f"{path}: no runs; give at least one [[run]] table")
    return tuple(_run_from_table(path, i, run) for i, run in enumerate(runs))
