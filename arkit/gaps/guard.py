"""The guard on history: too few frames before a gap to fit a model hold the angle and widen.

An AR model fitted on a handful of frames is noise: with ``p`` coefficients on ``n`` samples
the one-step error variance is inflated by about ``(n + p) / (n - p)`` (Akaike's FPE factor)
and the order criterion cannot tell orders apart. :data:`MIN_HISTORY` is 20 frames: ten per
coefficient for the smallest model with dynamics, AR(2) (position and velocity; the factor is
then 1.22), two thirds of a second at 30 fps. Below it (or below ``min_history`` as the caller
sets it) the gap is predicted by *hold and widen*: the last observed angle, held, with the
variance of a random walk, ``h sigma2`` after ``h`` frames, ``sigma2`` the mean squared frame-to-
frame change over the history: the ARIMA(0, 1, 0) model, which fits no coefficient at all.
A :class:`~arkit.errors.ShortHistoryWarning` says so, naming the channel, the gap and the count.
The joint model degrades in steps: below its own floor (ten frames per coefficient of a VAR(1)
equation) but above the univariate one, each hidden channel gets its own AR model
(:func:`arkit.predict_gaps`); hold-and-widen only below the univariate floor.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._validate import check_order
from ..errors import ShortHistoryWarning

__all__ = ["MIN_HISTORY", "check_min_history", "hold_and_widen", "warn_short"]

#: Frames of history below which no AR model is fitted (see the module docstring).
MIN_HISTORY = 20


def check_min_history(min_history, default: int = MIN_HISTORY) -> int:
    """``min_history`` validated (a positive int), or ``default`` for None."""
    return default if min_history is None else check_order(min_history, "min_history", minimum=1)


def step_variance(run: np.ndarray) -> float:
    """``sigma2`` of hold-and-widen: the mean squared frame-to-frame change of ``run``
    (NaN with fewer than two frames)."""
    d = np.diff(np.asarray(run, dtype=float))
    d = d[np.isfinite(d)]
    return float(np.mean(d ** 2)) if d.size else float("nan")


def hold_and_widen(last: float, sigma2: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The held angle and its random-walk variance ``h sigma2``, ``h = 1..steps``.

    Examples
    --------
    >>> m, v = hold_and_widen(3.0, 0.5, 3)
    >>> m.tolist(), v.tolist()
    ([3.0, 3.0, 3.0], [0.5, 1.0, 1.5])
    """
    return np.full(steps, float(last)), sigma2 * np.arange(1, steps + 1, dtype=float)


HOLD = "no model fitted: the last angle is held with a random-walk variance (hold and widen)"


def warn_short(what: str, n: int, min_history: int, stacklevel: int = 3, fallback: str = HOLD) -> None:
    """The :class:`~arkit.errors.ShortHistoryWarning` of one gap, naming the ``fallback`` used."""
    warnings.warn(f"{what}: only {n} frames of history before it, fewer than min_history={min_history}; "
                  f"{fallback}", ShortHistoryWarning, stacklevel=stacklevel)
