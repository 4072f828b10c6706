"""Figures drawn from result objects; matplotlib is imported lazily inside each function.

Every function takes ``ax=None``/``axes=None``, returns the figure and never calls ``show()``.
Modules: :mod:`~bench.plots.response` (unbalance response, Figs. 9/12; Campbell diagram).
"""

from bench.plots.response import plot_campbell, plot_unbalance_response

__all__ = ["plot_campbell", "plot_unbalance_response"]
