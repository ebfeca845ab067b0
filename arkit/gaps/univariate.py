"""Prediction through occlusion gaps: the paper's use case as one function.

:func:`predict_gaps` takes joint angles with NaN where tracking failed and, for
each channel, fits an AR model, filters up to each gap, predicts through it with
growing variance (eqs. 16-17) and resumes filtering when observations return.

Choices, stated once:

* **What a model is fitted on.** ``fit_ar`` needs a contiguous, complete
  series, so each model is fitted on the *longest run of consecutive observed
  samples* available: before the gap for ``causal=True`` (what a live tracker
  has), anywhere in the channel for ``causal=False``. Only measured samples
  enter a fit; predictions are never fed back into one.
* **Exact observations.** The filter uses R = 0 (the paper's ``w_n = 0``): an
  observed angle is taken as exact, so the state at the start of a gap is the
  last p observed samples and only those matter (the filter is started p
  samples before the gap, or at the start of the channel when fewer are
  observed in a row).
* **Angles or velocities.** ``on="angle"`` fits AR(p) to the angles.
  ``on="velocity"`` fits AR(p) to the first differences (the angular
  velocities, as the paper's tracker estimates them) and integrates back: an
  ARIMA(p, 1, 0) model with the mean velocity as drift. It runs as the
  companion form of the AR(p + 1) polynomial ``(1 - L)(1 - a_1 L - ... - a_p L^p)``,
  an augmented state equivalent to (angle, p velocities), so the variance of
  the integrated prediction comes out of eq. (17) exactly, cross-covariances
  of the velocities included.
* ``causal=False`` fits one model per channel and fills every gap with the
  Rauch-Tung-Striebel smoother, which also uses the frames after the gap.

A gap that cannot be predicted (it starts the channel, with ``causal=True``, or
the observed run before it is too short to fit the requested order) is left as
NaN with ``mask`` False, and an :class:`~arkit.errors.GapWarning` says so.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np

from .._validate import as_frame_2d, check_flag, check_option, check_order
from .._wrap import Labels
from ..ar.fit import METHODS, fit_ar
from ..ar.model import ARModel
from ..errors import (ConstantSeriesError, GapWarning, InsufficientDataError,
                      OrderError, UnstableModelError)
from ..kalman import KalmanFilter
from .guard import MIN_HISTORY, check_min_history, hold_and_widen, step_variance, warn_short
from .result import GapPrediction

__all__ = ["predict_gaps", "ON"]

log = logging.getLogger(__name__)

ON = {"angle": "angle", "angles": "angle", "velocity": "velocity", "velocities": "velocity"}


def _runs(finite: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and stop positions of the runs of True."""
    d = np.diff(np.r_[0, finite.astype(np.int8), 0])
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def _longest_run(x: np.ndarray, stop: int) -> tuple[int, int]:
    """The longest run of observed samples in ``x[:stop]`` (ties: the latest)."""
    a, b = _runs(np.isfinite(x[:stop]))
    if a.size == 0:
        return 0, 0
    lengths = b - a
    i = len(lengths) - 1 - int(np.argmax(lengths[::-1]))
    return int(a[i]), int(b[i])


def _fit(run: np.ndarray, on: str, method: str, order, max_order):
    """Fit the AR model of one run (of angles, or of their differences)."""
    data = np.diff(run) if on == "velocity" else run
    n = data.size
    limit = n - 1 if method != "lsq" else (n - 1) // 2
    if limit < 0 or n < 2:
        raise InsufficientDataError(f"{n} usable samples")
    M = max_order
    if M is not None and M > limit:
        M = limit
    if order is not None and order > limit:
        raise InsufficientDataError(f"order={order} needs more than the {n} samples available")
    return fit_ar(data, order=order, method=method, max_order=M).model


def _statespace(model: ARModel, on: str):
    """The model to filter with, and a function of time giving the mean it adds back."""
    if on == "angle":
        return model.to_statespace(0.0), None
    # ARIMA(p, 1, 0) with drift: x_t - mu t is an AR(p+1) with a unit root
    b = np.convolve(np.r_[1.0, -model.coef], [1.0, -1.0])
    return ARModel(-b[1:], model.sigma2, 0.0).to_statespace(0.0), model.mean


def _filter_window(x: np.ndarray, start: int, stop: int, model: ARModel, on: str):
    """Filter ``x[start:stop]`` with ``model``; return the predictions and their variances."""
    ss, drift = _statespace(model, on)
    y = x[start:stop]
    t = np.arange(start, stop, dtype=float)
    if drift is not None:
        y = y - drift * t
    try:  # the stationary start when the model has one, else a diffuse one
        kf = KalmanFilter(ss, init="stationary" if drift is None else "diffuse")
    except UnstableModelError:
        kf = KalmanFilter(ss, init="diffuse")
    res = kf.filter(y)
    return res, (drift * t if drift is not None else 0.0)


def _window_start(finite: np.ndarray, gap_start: int, m: int) -> int:
    """Where the filter needs to start so that the state at ``gap_start`` is exact: the first
    of the last m consecutive observed samples before the gap, else the channel's first sample."""
    a, b = _runs(finite[:gap_start])
    long = np.flatnonzero(b - a >= m)
    return int(b[long[-1]] - m) if long.size else int(a[0]) if a.size else 0


def _hold(x: np.ndarray, a: int, b: int, s: int, e: int, name, min_history: int):
    """Hold-and-widen for the gap ``s:e`` after the run ``a:b`` (see :mod:`.guard`)."""
    warn_short(f"channel {name!r}, gap {s}:{e}", b - a, min_history, stacklevel=5)
    last = x[:s][np.isfinite(x[:s])][-1]
    return hold_and_widen(last, step_variance(x[a:b]), e - s)


def _channel(x: np.ndarray, name, *, method, order, max_order, causal, on, min_history=MIN_HISTORY):
    n = x.size
    finite = np.isfinite(x)
    if not finite.any():
        raise InsufficientDataError(f"channel {name!r} has no observed values: every entry is NaN")
    values, var = x.copy(), np.zeros(n)
    mask = np.zeros(n, dtype=bool)
    starts, stops = _runs(~finite)
    models = []
    if starts.size == 0:
        return values, var, mask, models

    def skip(s, e, why):
        warnings.warn(f"channel {name!r}: the gap at positions {s}:{e} is not predicted ({why}); "
                      "it stays NaN", GapWarning, stacklevel=4)
        var[s:e] = np.nan

    if not causal:
        a, b = _longest_run(x, n)
        if b - a < min_history:
            warn_short(f"channel {name!r}", b - a, min_history, stacklevel=4)
            sigma2 = step_variance(x[a:b])
            for s, e in zip(starts, stops):
                if s == 0 or not np.isfinite(sigma2):
                    skip(s, e, f"only {b - a} frames observed")
                    continue
                # nothing to smooth with: the held angle, widened (offline too)
                values[s:e], var[s:e] = hold_and_widen(x[s - 1], sigma2, e - s)
                mask[s:e] = True
            return values, var, mask, models
        try:
            model = _fit(x[a:b], on, method, order, max_order)
        except (InsufficientDataError, OrderError, ConstantSeriesError) as exc:
            for s, e in zip(starts, stops):
                skip(s, e, f"the longest observed run, {b - a} samples, cannot be fitted: {exc}")
            return values, var, mask, models
        res, trend = _filter_window(x, 0, n, model, on)
        sm = res.smooth()
        fill, fvar = sm.smoothed_obs + trend, sm.smoothed_obs_variance
        for s, e in zip(starts, stops):
            values[s:e], var[s:e], mask[s:e] = fill[s:e], fvar[s:e], True
            models.append((int(s), int(e), model))
        return values, var, mask, models

    for s, e in zip(starts, stops):
        if s == 0:
            skip(s, e, "no observation before it, and causal=True")
            continue
        a, b = _longest_run(x, s)
        if b - a < min_history and b - a >= 2:
            values[s:e], var[s:e] = _hold(x, a, b, s, e, name, min_history)
            mask[s:e] = True
            continue
        try:
            model = _fit(x[a:b], on, method, order, max_order)
        except (InsufficientDataError, OrderError, ConstantSeriesError) as exc:
            skip(s, e, f"the longest observed run before it, {b - a} samples, cannot be fitted: {exc}")
            continue
        m = max(model.order, 1) + (on == "velocity")
        w0 = _window_start(finite, s, m)
        res, trend = _filter_window(x, w0, e, model, on)
        pred = res.predicted_obs + trend
        values[s:e] = pred[s - w0:]
        var[s:e] = res.predicted_obs_variance[s - w0:]
        mask[s:e] = True
        models.append((int(s), int(e), model))
        log.debug("predict_gaps: channel %r gap %d:%d AR(%d) fitted on %d:%d", name, s, e, model.order, a, b)
    return values, var, mask, models


def predict_gaps(frame, *, method: str = "burg", order: int | None = None, max_order: int | None = None,
                 causal: bool = True, on: str = "angle", min_history: int | None = None) -> GapPrediction:
    """Predict every gap (NaN run) of each channel with an AR model and the Kalman filter.

    For each channel and each gap (``causal=True``): fit an AR model
    (:func:`arkit.fit_ar`) on the longest observed run before the gap, filter up
    to the gap, predict through it (eqs. 16-17), and resume when observations
    return. With ``causal=False``: one model per channel, fitted on its longest
    observed run, and the Rauch-Tung-Striebel smoother, which also uses the
    frames after each gap. See the module docstring for the choices made.

    Parameters
    ----------
    frame : Series, DataFrame or array-like (n,) / (n, channels)
        Joint angles, NaN where tracking failed.
    method : {"burg", "levinson", "lsq"}
        The AR estimator (aliases as in :func:`arkit.fit_ar`).
    order, max_order : int, optional
        A fixed order, or the largest order AIC may choose (clipped to what each
        fitting run can support).
    causal : bool
        True: use only the past of each gap (a live tracker). False: smooth.
    on : {"angle", "velocity"}
        Fit the angles, or their first differences (ARIMA(p, 1, 0), integrated back).
    min_history : int, optional
        Fewest frames in the fitting run (default :data:`arkit.gaps.guard.MIN_HISTORY`, 20:
        ten per coefficient of an AR(2)). A gap with a shorter run before it is held at the
        last angle with a random-walk variance, with a :class:`~arkit.errors.ShortHistoryWarning`.

    Returns
    -------
    GapPrediction

    Examples
    --------
    >>> import numpy as np, arkit
    >>> y = arkit.ARModel([1.8, -0.9], 0.01, mean=20.0).simulate(400, seed=3)
    >>> y[300:330] = np.nan
    >>> gp = arkit.predict_gaps(y, order=2)
    >>> bool(gp.mask[300:330].all()), float(gp.variance[299]), bool(gp.variance[329] > gp.variance[300])
    (True, 0.0, True)
    """
    causal = check_flag(causal, "causal")
    method = check_option(method, "method", METHODS)
    on = check_option(on, "on", ON)
    order = check_order(order, "order", allow_none=True)
    max_order = check_order(max_order, "max_order", allow_none=True)
    min_history = check_min_history(min_history)
    arr, _ = as_frame_2d(frame, "frame", allow_nan=True)
    labels = Labels.of(frame, arr)
    names = labels.channels
    empty = ~np.isfinite(arr).any(axis=0)
    if empty.any():
        raise InsufficientDataError(f"channel {names[int(np.argmax(empty))]!r} has no observed values: "
                                    "every entry is NaN")
    values, var, mask = np.empty_like(arr), np.empty_like(arr), np.zeros(arr.shape, dtype=bool)
    models = {}
    for j, name in enumerate(names):
        values[:, j], var[:, j], mask[:, j], models[name] = _channel(
            arr[:, j], name, method=method, order=order, max_order=max_order, causal=causal, on=on,
            min_history=min_history)
    return GapPrediction(labels.out(values), labels.out(var), labels.out(mask), models)
