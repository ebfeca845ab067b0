"""The predictors that ``occlusion_benchmark`` compares by default.

A predictor maps a :class:`~arkit.evaluate.Window` to ``(mean, var)``, arrays of
shape (steps, hidden channels); ``var`` is ``None`` for predictors without one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import baselines
from .occlusion import Window

__all__ = ["inertial", "default_predictors"]


def inertial(rule: Callable[[np.ndarray, int], np.ndarray]):
    """Wrap a baseline rule (history array, steps) -> prediction as a predictor."""

    def predict(window: Window):
        return rule(window.history[window.hidden].to_numpy(dtype=float), window.steps), None

    predict.__name__ = rule.__name__
    return predict


def default_predictors() -> dict:
    """The built-in predictors, by display name."""
    return {
        "zero velocity": inertial(baselines.zero_velocity),
        "constant velocity": inertial(baselines.constant_velocity),
        "damped velocity": inertial(baselines.damped_velocity),
    }
