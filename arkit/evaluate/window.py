"""What a predictor sees (:class:`Window`) and what a predictor is (:data:`Predictor`).

The occlusion benchmark (:mod:`arkit.evaluate.occlusion`) builds windows and calls
predictors (:mod:`arkit.evaluate.predictors`); both import these types from here,
so that neither imports the other.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import pandas as pd

if TYPE_CHECKING:
    import numpy as np

__all__ = ["Window", "Predictor"]


@dataclass(frozen=True, eq=False)
class Window:
    """What a predictor sees: the history before the gap and the visible channels during it.

    Attributes
    ----------
    history : DataFrame
        Every channel, frames before the gap (the seed, or all frames before it).
    hidden : list
        The columns hidden during the gap.
    visible : DataFrame
        The other channels during the gap (observed: a live tracker still sees them).
    steps : int
        The gap length in frames.
    after : DataFrame or None
        Every channel, frames after the gap: given to offline fillers
        (``occlusion_benchmark(mode="offline")``), None for causal prediction.
    """

    history: pd.DataFrame
    hidden: list
    visible: pd.DataFrame
    steps: int
    after: pd.DataFrame | None = None


Predictor = Callable[[Window], "tuple[np.ndarray, np.ndarray | None]"]
"""A predictor maps a :class:`Window` to ``(mean, var)``: arrays of shape (steps, hidden), the
variance None for a point predictor."""
