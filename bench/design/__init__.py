"""Absorber design: Eqs. 25-26 both ways, many-point evaluation, and the search under a rod-stress limit.

The paper ends with an open design problem (sections 8-9): the absorber tuned to the 13 Hz spin on 105 mm
rods collapsed because its rods yielded, the slightly mistuned 95 mm one worked, and "the design of the
absorber must be improved regarding geometry of the elastic elements and damping". This package holds

* :mod:`~bench.design.rods`: Eqs. (25)-(26) both ways, the rod length that tunes the ring to a frequency,
  and the frequency of a rod set (:func:`tuning_rod_length`, :func:`rod_set_frequency_hz`); every
  candidate is a :meth:`bench.cases.Params.with_overrides` of the case, which keeps ``k_a`` and the rods
  consistent (``k_a = n_rods * 12 E I / l^3``, Eq. 26) whenever either changes;
* :mod:`~bench.design.evaluation`: :func:`evaluate`, orbit radii at A, B and of the ring, rod stress and
  the reductions against a reference machine (the mistuned one, at the same unbalance and spin) for many
  parameter points at once: the linear response in one batched solve, or the nonlinear periodic steady
  state point by point;
* :mod:`~bench.design.space`: :func:`parse_values` (value sets from option text) and the
  :class:`DesignSpace` of candidate absorbers;
* :mod:`~bench.design.search`: :func:`design_absorber`, the search over rod length (and, where allowed,
  diameter, number of rods, ring mass and damping ``d_a``) for the smallest top orbit (``target="top"``)
  or the best trade-off of both planes (``target="both"``), subject to ``stress <= yield / safety_factor``
  at the worst unbalance; linear for the search, confirmed with the nonlinear periodic steady state.

Every public name is importable from ``bench.design`` (and the statuses ``STATUS_*`` and ``Target``).

References
----------
Campos & Nicoletti (2014), sections 8-9, Eqs. (25)-(26), DOI 10.1007/s40430-014-0161-1.
"""

from bench.design.evaluation import STATUS_FAILED as STATUS_FAILED
from bench.design.evaluation import STATUS_OK as STATUS_OK
from bench.design.evaluation import STATUS_UNSTABLE as STATUS_UNSTABLE
from bench.design.evaluation import Evaluation, evaluate
from bench.design.rods import ROD_GEOMETRY_KEYS, rod_set_frequency_hz, tuning_rod_length
from bench.design.search import (
    DEFAULT_SAFETY_FACTOR,
    PAPER_WINDOW_HZ,
    TARGETS,
    Design,
    DesignCurve,
    DesignMetrics,
    design_absorber,
)
from bench.design.search import Target as Target
from bench.design.space import DesignSpace, parse_values

__all__ = [
    "DEFAULT_SAFETY_FACTOR",
    "PAPER_WINDOW_HZ",
    "ROD_GEOMETRY_KEYS",
    "TARGETS",
    "Design",
    "DesignCurve",
    "DesignMetrics",
    "DesignSpace",
    "Evaluation",
    "design_absorber",
    "evaluate",
    "parse_values",
    "rod_set_frequency_hz",
    "tuning_rod_length",
]
