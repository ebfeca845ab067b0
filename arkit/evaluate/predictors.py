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


class inertial:  # noqa: N801 - used like a function
    """Wrap a baseline rule ``(history array, steps) -> prediction`` as a predictor.

    A class rather than a closure, so that predictors pickle into worker processes.
    """

    def __init__(self, rule: Callable[[np.ndarray, int], np.ndarray]):
        self.rule = rule

    def __call__(self, window: Window):
        return self.rule(window.history[window.hidden].to_numpy(dtype=float), window.steps), None

    def __repr__(self) -> str:
        return f"inertial({self.rule.__name__})"


def default_predictors() -> dict:
    """The built-in predictors, by display name."""
    return {
        "zero velocity": inertial(baselines.zero_velocity),
        "constant velocity": inertial(baselines.constant_velocity),
        "damped velocity": inertial(baselines.damped_velocity),
    }
