"""Figures drawn from result objects; matplotlib is imported lazily inside each function.

Every function takes ``ax=None``/``axes=None``, returns the figure and never calls ``show()``.
Modules: :mod:`~bench.plots.response` (unbalance response, Figs. 9/12; Campbell diagram),
:mod:`~bench.plots.orbits` (Figs. 8/11), :mod:`~bench.plots.compare` (two runs overlaid),
:mod:`~bench.plots.stress` (rod stress against yield), :mod:`~bench.plots.design` (absorber design).
"""

from bench.plots.compare import plot_comparison
from bench.plots.design import plot_design
from bench.plots.orbits import plot_orbits
from bench.plots.response import plot_campbell, plot_unbalance_response
from bench.plots.stress import plot_rod_stress

__all__ = [
    "plot_campbell",
    "plot_comparison",
    "plot_design",
    "plot_orbits",
    "plot_rod_stress",
    "plot_unbalance_response",
]
