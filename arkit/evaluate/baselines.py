"""Inertial baselines for prediction through occlusion.

Each predictor takes the visible history of the hidden channels (frames before
the gap, oldest first) and the gap length, and returns the predicted angles.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_frame_2d, check_order, check_positive
from ..errors import ArkitValueError, InsufficientDataError

__all__ = ["zero_velocity", "constant_velocity", "damped_velocity"]


def _checked(history, steps, need: int) -> tuple[np.ndarray, int]:
    """The history as a finite (frames, channels) array with at least ``need`` frames."""
    values, _ = as_frame_2d(history, "history")
    if len(values) < need:
        raise InsufficientDataError(f"history needs at least {need} frame(s), got {len(values)}")
    return values, check_order(steps, "steps", minimum=1)


def zero_velocity(history: np.ndarray, steps: int) -> np.ndarray:
    """Hold the last seen pose: ``y_{n+i} = y_n``.

    Examples
    --------
    >>> zero_velocity(np.array([[0.0], [1.0], [3.0]]), 2)
    array([[3.],
           [3.]])
    """
    history, steps = _checked(history, steps, 1)
    return np.repeat(history[-1:], steps, axis=0)


def constant_velocity(history: np.ndarray, steps: int) -> np.ndarray:
    """The paper's inertial baseline: ``y_{n+i} = y_n + i (y_n - y_{n-1})``.

    Examples
    --------
    >>> constant_velocity(np.array([[0.0], [1.0], [3.0]]), 2)
    array([[5.],
           [7.]])
    """
    history, steps = _checked(history, steps, 2)
    v = history[-1] - history[-2]
    return history[-1] + np.arange(1, steps + 1)[:, None] * v


def damped_velocity(history: np.ndarray, steps: int, damping: float = 0.9) -> np.ndarray:
    """Velocity that decays geometrically: ``y_{n+i} = y_n + v sum_{j=1}^i d^j``.

    ``damping`` is per frame; 0.9 halves the velocity in about 6.6 frames (0.22 s
    at 30 fps), a fixed choice made before looking at any evaluation.

    Examples
    --------
    >>> damped_velocity(np.array([[0.0], [1.0]]), 2, damping=0.5)
    array([[1.5 ],
           [1.75]])
    """
    history, steps = _checked(history, steps, 2)
    damping = check_positive(damping, "damping")
    if damping > 1:
        raise ArkitValueError(f"damping must lie in [0, 1] (a per-frame velocity factor), got {damping:g}")
    v = history[-1] - history[-2]
    gain = np.cumsum(damping ** np.arange(1, steps + 1))
    return history[-1] + gain[:, None] * v
