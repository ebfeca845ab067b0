"""The occlusion hand-off: what an occluded DOF's value is while its segment cannot be tracked.

When a segment is lost, the DOFs of its joint switch from the gradient solve to
prediction: an AR model fitted, causally, on the track so far, and the Kalman
filter of the paper run through the gap (:func:`arkit.predict_gaps`, eqs. 10-17).
The forecast is made once, when the segment is lost, for a horizon that is
extended if the gap outlasts it. With too short a history for an AR fit, the DOF
continues at its last velocity, decaying geometrically to a stop
within a few frames (:func:`extrapolate`), and every prediction is clipped to the
joint limits.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
import pandas as pd

from ..errors import ArkitError, ArkitValueError
from ..gaps import predict_gaps

__all__ = ["Predictor", "ar_predictor", "extrapolate", "Forecaster"]

log = logging.getLogger(__name__)

#: ``predictor(history, horizon) -> (values, variance)``: ``history`` is a DataFrame of
#: the DOFs' values so far (TimedeltaIndex), the result two arrays (horizon, k) for
#: the next ``horizon`` frames.
Predictor = Callable[[pd.DataFrame, int], tuple[np.ndarray, np.ndarray]]


def extrapolate(past: np.ndarray, horizon: int, decay: float = 0.6) -> tuple[np.ndarray, np.ndarray]:
    """Continue at the last velocity, decaying geometrically (for too short a history).

    The velocity (the mean change over the last three frames) shrinks by
    ``decay`` per frame, so the extrapolation never goes further than
    ``v decay / (1 - decay)`` (1.5 frames' worth of motion) from the last value,
    however long the gap: a short history says too little to go on for longer.

    Examples
    --------
    >>> values, var = extrapolate(np.array([0.0, 1.0, 2.0]), 4)
    >>> values.round(3).tolist()
    [2.6, 2.96, 3.176, 3.306]
    """
    if past.size == 0:
        return np.zeros(horizon), np.full(horizon, 1e4)
    v = float(np.mean(np.diff(past[-4:]))) if past.size > 1 else 0.0
    h = np.arange(1, horizon + 1)
    values = past[-1] + v * decay * (1.0 - decay ** h) / (1.0 - decay)
    var = (0.5 * v) ** 2 * np.minimum(h, 10) + (0.5 * h) ** 2
    return values, var


def ar_predictor(method: str) -> Predictor:
    """The default predictor: :func:`arkit.predict_gaps` (causal; an AR model fitted on the
    track so far and the Kalman filter through the gap), asked for the next ``horizon`` frames.

    Examples
    --------
    >>> t = np.arange(120) / 30.0
    >>> history = pd.DataFrame({"x": 20 * np.sin(2 * np.pi * t)},
    ...                        index=pd.to_timedelta(t, unit="s"))
    >>> values, variance = ar_predictor("burg")(history, 5)
    >>> values.shape, bool(abs(values[0, 0] - 20 * np.sin(2 * np.pi * 4.0)) < 1.0)
    ((5, 1), True)
    """

    def predict(history: pd.DataFrame, horizon: int) -> tuple[np.ndarray, np.ndarray]:
        step = history.index[1] - history.index[0] if len(history) > 1 else pd.Timedelta(seconds=1 / 30)
        future = pd.timedelta_range(history.index[-1] + step, periods=horizon, freq=step, name=history.index.name)
        frame = pd.concat([history, pd.DataFrame(np.nan, index=future, columns=history.columns)])
        result = predict_gaps(frame, method=method, causal=True)
        values = np.asarray(result.values, dtype=float).reshape(len(frame), -1)[-horizon:]
        variance = np.asarray(result.variance, dtype=float).reshape(len(frame), -1)[-horizon:]
        return values, variance

    predict.__name__ = method
    return predict


class Forecaster:
    """The predictions of occluded DOFs, each made when its segment was lost.

    Parameters
    ----------
    predictor : Predictor
    names : list of (joint, channel)
        The tracked DOFs (the predictor's columns).
    rate : float
        Frames per second.
    min_history : int
        Fewer tracked frames than this: extrapolate instead of asking ``predictor``.
    limits : (low, high) arrays, optional
        Per-DOF bounds the predictions are clipped to.
    """

    def __init__(self, predictor: Predictor, names, rate: float, min_history: int,
                 limits: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        self.predictor = predictor
        self.names = list(names)
        self.rate = float(rate)
        self.min_history = int(min_history)
        self.limits = limits
        self._entries: dict[int, tuple[int, np.ndarray, np.ndarray]] = {}

    def start(self, k: int) -> int | None:
        """The frame from which DOF ``k`` is predicted (None if it is not)."""
        entry = self._entries.get(k)
        return None if entry is None else entry[0]

    def drop(self, k: int) -> None:
        """Forget DOF ``k``'s prediction (it is tracked again, or lost anew)."""
        self._entries.pop(k, None)

    def value(self, k: int, t: int, angles: np.ndarray) -> tuple[float, float]:
        """The prediction and its variance for DOF ``k`` at frame ``t``; ``angles`` (T, K) is the track so far."""
        entry = self._entries.get(k)
        if entry is None or t - entry[0] >= len(entry[1]):
            start = t if entry is None else entry[0]
            entry = (start, *self._predict(k, start, angles[:start, k], t))
            self._entries[k] = entry
        start, values, var = entry
        return float(values[t - start]), float(var[t - start])

    def _predict(self, k: int, start: int, past: np.ndarray, t: int) -> tuple[np.ndarray, np.ndarray]:
        horizon = max(int(2 * self.rate), 2 * (t - start + 1), 30)
        values = var = None
        if start >= self.min_history:
            index = pd.timedelta_range(0, periods=start, freq=pd.Timedelta(seconds=1.0 / self.rate), name="time")
            frame = pd.DataFrame({self.names[k]: past}, index=index)
            try:
                values, var = self.predictor(frame, horizon)
                values = np.asarray(values, dtype=float).reshape(horizon, -1)[:, 0]
                var = np.asarray(var, dtype=float).reshape(horizon, -1)[:, 0]
                if not (np.all(np.isfinite(values)) and np.all(np.isfinite(var))):
                    raise ArkitValueError(f"the predictor returned non-finite values for {self.names[k]}")
            except ArkitError as exc:
                log.warning("prediction of %s from frame %d failed (%s); extrapolating instead",
                            self.names[k], start, exc)
                values = None
        if values is None:
            values, var = extrapolate(past, horizon)
        if self.limits is not None:
            values = np.clip(values, self.limits[0][k], self.limits[1][k])
        return values, var
