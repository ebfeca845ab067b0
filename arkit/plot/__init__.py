"""Diagnostic plots (matplotlib). Each function draws on an ``Axes`` and returns it.

Plots never compute what the numerics already give: they draw ``select_order``
tables, ``ARFit`` results, forecasts and evaluation tables. Every axis is
labelled with its units. The figures live in one module per family (``ar``: order
selection and fit diagnostics; ``gaps``: prediction through gaps; ``overlay``: the
tracked body over a frame); every public function is importable from here, and
matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

from .ar import (plot_acf, plot_criteria, plot_ljungbox, plot_pacf, plot_residual_hist, plot_residuals,
                 plot_roots)
from .gaps import plot_error_horizon, plot_gap_forecast
from .overlay import plot_overlay

__all__ = ["plot_criteria", "plot_acf", "plot_pacf", "plot_roots", "plot_residuals",
           "plot_residual_hist", "plot_ljungbox", "plot_error_horizon", "plot_gap_forecast", "plot_overlay"]
