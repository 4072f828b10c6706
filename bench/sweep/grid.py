"""The sweep grid: its spec, ``--vary`` axes, and the chunks of points that are the unit of work.

A :class:`SweepSpec` is a case, one or more axes ``KEY = values`` (:func:`parse_vary`) over any
:data:`bench.cases.PARAMETER_KEYS` and the evaluation settings. Point ``i`` is the ``i``-th combination in
C order (the last axis varies fastest); ``k_a`` and the rods stay tied by Eq. (26), as in every
override (:meth:`bench.cases.Params.with_overrides`). The grid is cut into chunks of contiguous points, and
:func:`evaluate_chunk` turns one chunk into columns: ``point``, the varied keys, then :data:`COLUMNS`.

References
----------
Campos & Nicoletti (2014), sections 7-9, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from bench.cases import KINDS, PARAMETER_KEYS, UNITS, Params, did_you_mean, load_case
from bench.design import STATUS_OK, evaluate, parse_values
from bench.errors import BenchError, ParameterError
from bench.model.absorber import DEFAULT_YIELD
from bench.model.eom import Formulation, check_formulation

__all__ = ["COLUMNS", "SweepSpec", "axis_column", "default_spec", "evaluate_chunk", "parse_vary"]

#: result columns after the varied keys, in order; every name ends in its unit (``_pct``: percent)
COLUMNS: Final = (
    "k_a_n_per_m",
    "rod_length_m",
    "omega_a_hz",
    "radius_A_m",
    "radius_B_m",
    "radius_absorber_m",
    "rod_stress_pa",
    "safety_factor",
    "reduction_A_pct",
    "reduction_B_pct",
    "feasible",
    "status",
)

#: SI unit of a parameter key -> the suffix of its column name
_UNIT_SUFFIX: Final = {
    "kg": "kg",
    "m": "m",
    "Hz": "hz",
    "Pa": "pa",
    "N/m": "n_per_m",
    "N s/m": "ns_per_m",
    "kg m^2": "kg_m2",
    "N m/rad": "nm_per_rad",
    "N m s/rad": "nms_per_rad",
    "1": "",
}


def axis_column(key: str) -> str:
    """The column name of a varied key: the key with its SI unit (``d_a`` -> ``d_a_ns_per_m``).

    Parameters
    ----------
    key : str
        A parameter key (:data:`bench.cases.PARAMETER_KEYS`).

    Returns
    -------
    str
        ``KEY_UNIT``; a key that already ends in its unit (``spin_hz``) or is a count (``n_rods``) as is.

    Examples
    --------
    >>> axis_column("d_a"), axis_column("rod_length"), axis_column("spin_hz"), axis_column("n_rods")
    ('d_a_ns_per_m', 'rod_length_m', 'spin_hz', 'n_rods')
    """
    suffix = _UNIT_SUFFIX[UNITS[key]]
    return key if not suffix or key.endswith(f"_{suffix}") else f"{key}_{suffix}"


def parse_vary(text: str, *, count: int = 11) -> tuple[str, tuple[float, ...]]:
    """Parse one ``--vary KEY=START:STOP:COUNT`` (or ``KEY=V1,V2,...``) axis.

    Values take a unit of the key's kind (:data:`bench.cases.KINDS`: ``rod_length=90mm:110mm:21``,
    ``m_D=250g,500g``) or are plain SI numbers (``k_a=30000:60000:200``); ``I_P``, ``k_t``, ``d_t`` have
    only their SI spelling.

    Parameters
    ----------
    text : str
        The axis, ``KEY=START:STOP:COUNT`` or ``KEY=V1,V2,...``.
    count : int
        Number of points when the text gives ``KEY=START:STOP`` without a count [-].

    Returns
    -------
    (str, tuple of float)
        The key and its values [SI].

    Raises
    ------
    ParameterError
        If there is no ``=``, the key is unknown, or the values do not parse.

    Examples
    --------
    >>> parse_vary("k_a=30000:60000:3")
    ('k_a', (30000.0, 45000.0, 60000.0))
    >>> parse_vary("rod_length=95mm,105mm")
    ('rod_length', (0.095, 0.105))
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or not raw.strip():
        raise ParameterError(
            f"bad --vary {text!r}: expected KEY=START:STOP:COUNT, e.g. 'k_a=30000:60000:200'"
        )
    if key not in PARAMETER_KEYS:
        raise ParameterError(
            f"bad --vary {text!r}: unknown key {key!r}{did_you_mean(key, PARAMETER_KEYS)}; "
            f"allowed keys: {', '.join(PARAMETER_KEYS)}"
        )
    try:
        values = parse_values(raw, KINDS[key], count=count, integer=key == "n_rods")
    except BenchError as err:
        raise ParameterError(f"bad --vary {text!r}: {err}") from err
    return key, values


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep evaluates: a case, the axes and the evaluation settings (SI)."""

    #: the case every point starts from
    params: Params
    #: ``(key, values)`` per varied parameter, in grid order (the last varies fastest)
    axes: tuple[tuple[str, tuple[float, ...]], ...]
    #: nonlinear periodic steady state instead of the linear response
    nonlinear: bool = False
    formulation: Formulation = "paper"
    #: yield strength of the rods [Pa], for the safety factor column
    yield_strength: float = DEFAULT_YIELD
    #: reference machine of the reductions (default the mistuned case)
    reference: Params | None = None

    def __post_init__(self) -> None:
        check_formulation(self.formulation)
        if not self.axes:
            raise ParameterError("a sweep needs at least one axis (--vary KEY=START:STOP:COUNT)")
        keys = [key for key, _ in self.axes]
        for key, values in self.axes:
            if key not in PARAMETER_KEYS:
                raise ParameterError(
                    f"unknown sweep key {key!r}{did_you_mean(key, PARAMETER_KEYS)}; "
                    f"allowed keys: {', '.join(PARAMETER_KEYS)}"
                )
            if not values:
                raise ParameterError(f"sweep axis {key!r} has no values")
        if len(set(keys)) != len(keys):
            raise ParameterError(f"sweep keys repeat: {', '.join(keys)}")
        if "k_a" in keys and "rod_length" in keys:
            raise ParameterError("vary k_a or rod_length, not both: Eq. 26 ties them")
        self.params.with_overrides(**{key: values[0] for key, values in self.axes})  # validates early

    @property
    def keys(self) -> tuple[str, ...]:
        """The varied keys."""
        return tuple(key for key, _ in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape, one entry per axis."""
        return tuple(len(values) for _, values in self.axes)

    @property
    def n_points(self) -> int:
        """Number of grid points."""
        return math.prod(self.shape)

    @property
    def method(self) -> str:
        """``"nonlinear"`` or ``"linear"``."""
        return "nonlinear" if self.nonlinear else "linear"

    def point(self, index: int) -> Params:
        """Parameters of grid point ``index`` (k_a and the rods tied by Eq. 26)."""
        where = np.unravel_index(index, self.shape)
        return self.params.with_overrides(**{k: v[i] for (k, v), i in zip(self.axes, where, strict=True)})

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict; equal dicts mean equal sweeps (the resume check)."""
        return {
            "params": self.params.to_dict(),
            "axes": [[key, list(values)] for key, values in self.axes],
            "method": self.method,
            "formulation": self.formulation,
            "yield_strength_pa": self.yield_strength,
            "reference": None if self.reference is None else self.reference.to_dict(),
        }


def evaluate_chunk(spec: SweepSpec, start: int, stop: int) -> dict[str, NDArray]:
    """Evaluate grid points ``start <= i < stop`` into columns (the unit of work of a task).

    Parameters
    ----------
    spec : SweepSpec
        The sweep: base case, varied axes, linear or nonlinear, reference, formulation.
    start, stop : int
        First and one-past-last grid index of the chunk [-].

    Returns
    -------
    dict of str to numpy.ndarray
        ``point`` (grid index), the varied keys (:func:`axis_column`), then :data:`COLUMNS`; arrays of
        shape (stop - start,). ``feasible``: status ok and the rod stress at or below the yield strength.
    """
    index = np.arange(start, stop)
    points = [spec.point(int(i)) for i in index]
    e = evaluate(points, nonlinear=spec.nonlinear, reference=spec.reference, formulation=spec.formulation)
    metrics = e.columns()
    columns: dict[str, NDArray] = {"point": index}
    for key in spec.keys:
        columns[axis_column(key)] = np.array([float(getattr(p, key)) for p in points])
    k_a = np.array([np.nan if p.k_a is None else p.k_a for p in points])
    m_a = np.array([np.nan if p.m_a is None else p.m_a for p in points])
    columns["k_a_n_per_m"] = k_a
    columns["rod_length_m"] = np.array([p.rod_length for p in points])
    stress = metrics["rod_stress_pa"]
    with np.errstate(divide="ignore", invalid="ignore"):
        columns["omega_a_hz"] = np.sqrt(k_a / m_a) / (2.0 * np.pi)  # absorber_frequency_hz, NaN if locked
        columns["safety_factor"] = spec.yield_strength / stress
    for plane in ("A", "B"):
        columns[f"reduction_{plane}_pct"] = 100.0 * metrics[f"reduction_{plane}"]
    # a locked absorber has no rods (NaN stress): feasible when its steady state is
    columns["feasible"] = (metrics["status"] == STATUS_OK) & ~(stress > spec.yield_strength)
    for name in COLUMNS:
        if name not in columns:
            columns[name] = metrics[name]
    return columns


def default_spec(case: str = "tuned", **axes: Sequence[float]) -> SweepSpec:
    """A sweep of a built-in case over ``axes`` (a convenience for scripts and benchmarks).

    Examples
    --------
    >>> default_spec(k_a=[40000.0, 45000.0], d_a=[10.0, 20.0, 30.0]).n_points
    6
    """
    return SweepSpec(
        params=load_case(case), axes=tuple((k, tuple(float(x) for x in v)) for k, v in axes.items())
    )
