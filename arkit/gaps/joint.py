"""Joint prediction through occlusion: one vector AR model for all channels (the paper's future work).

:func:`predict_gaps_var` is the multivariate sibling of :func:`arkit.predict_gaps`.
All channels share one VAR model, written in block-companion form, and the
Kalman filter runs through every *episode* (a maximal run of frames in which
any channel is missing). Frames in which only some channels are hidden are
updated with the observed ones, so the visible joints steer the prediction of
the hidden ones through the model's cross-lag and innovation correlations.

Choices, as in :func:`arkit.predict_gaps`: causally, each episode's model is
fitted (:func:`arkit.fit_var`) on the longest run of complete frames before it;
observations are exact (R = 0), so filtering starts ``p`` frames before the
episode. A model that is not stable starts from a diffuse state.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np

from .._validate import as_frame_2d, check_flag, check_option, check_order
from .._wrap import Labels
from ..ar.fit import METHODS
from ..errors import ArkitError, ArkitValueError, GapWarning, InsufficientDataError
from ..kalman import KalmanFilter
from ..var import fit_var, max_var_order
from .guard import MIN_HISTORY, check_min_history, step_variance, warn_short
from .result import GapPrediction
from .univariate import predict_gaps

__all__ = ["predict_gaps_var"]

log = logging.getLogger(__name__)


def _episodes(complete: np.ndarray) -> list[tuple[int, int]]:
    d = np.diff(np.r_[1, complete.astype(int), 1])
    return list(zip(np.flatnonzero(d == -1), np.flatnonzero(d == 1)))


def _longest_complete_run(complete: np.ndarray, stop: int) -> tuple[int, int]:
    d = np.diff(np.r_[0, complete[:stop].astype(int), 0])
    a, b = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    if a.size == 0:
        return 0, 0
    i = int(np.argmax(b - a))
    return int(a[i]), int(b[i])


def _hold_episode(arr, finite, a, b, s, e):
    """Hold-and-widen for the hidden entries of the episode ``s:e`` (see :mod:`.guard`): each
    channel's last observed value, variance ``h sigma2_j`` after ``h`` hidden frames."""
    vals, var = np.full((e - s, arr.shape[1]), np.nan), np.full((e - s, arr.shape[1]), np.nan)
    for j in range(arr.shape[1]):
        sigma2 = step_variance(arr[a:b, j])
        last, since = np.nan, 0
        seen = np.flatnonzero(finite[:s, j])
        if seen.size:
            last, since = arr[seen[-1], j], s - 1 - seen[-1]
        for t in range(s, e):
            if finite[t, j]:
                last, since = arr[t, j], 0
                continue
            since += 1
            vals[t - s, j], var[t - s, j] = last, since * sigma2
    return vals, var


def predict_gaps_var(frame, *, method: str = "burg", order: int | None = None, max_order: int | None = None,
                     criterion: str = "aic", shrinkage: float = 0.0, min_history: int | None = None,
                     causal: bool = True, max_donors: int = 1, flips: str = "auto",
                     candidates=None) -> GapPrediction:
    """Predict the hidden entries of several channels with one vector AR model and the Kalman filter.

    ``causal=False`` fills the gaps offline instead, as when cleaning a recording: each hidden
    channel gets candidate fills, each a Rauch-Tung-Striebel smoother that uses the frames before
    and after each gap and the donors in it (an integrated VAR of its velocities alone and with up
    to ``max_donors`` visible channels, order by AICc, at most ``max_order``, default 8; the
    stationary AR of its angles), combined by their score on pseudo-gaps hidden in the observed
    frames, with one set of weights for the channels hidden together and intervals scaled on the
    pseudo-gaps (:mod:`arkit.gaps.offline`); ``candidates`` names the families to stack (default
    ``("velocity", "AR")``; ``("velocity",)`` is the velocity models alone, ``"spline"`` adds a
    cubic spline; causally it must be None). With ``flips="auto"``
    Euler-angle flips are detected and handled: whole turns are unwrapped and the fill wrapped
    back; a three-angle joint whose angles still jump by ``>= 90`` degrees (a branch change) is
    filled as rotation vectors and converted back (:mod:`arkit.gaps.flips`). What was done is in
    ``values.attrs["flips"]``, with a :class:`~arkit.errors.GapWarning`. ``models[channel]``
    then lists ``(start, stop, OfflineFit)`` per gap: the weights, scores, donors and orders. ``method``,
    ``order``, ``criterion``, ``shrinkage`` and ``min_history`` apply to the causal model only
    (offline, the velocity order is capped by the frames there are).

    Parameters
    ----------
    frame : DataFrame or array-like (n, k)
        Joint angles, NaN where a channel was hidden. Channels observed during
        a gap (the visible joints) update the prediction of the hidden ones.
    method, order, max_order, criterion, shrinkage :
        As in :func:`arkit.fit_var` (``max_order`` is also clipped to what each
        fitting run supports).
    min_history : int, optional
        Fewest complete frames to fit the VAR on (default ``max(20, 10 k)`` for ``k``
        channels: ten per coefficient of one equation of a VAR(1), and at least
        :data:`arkit.gaps.guard.MIN_HISTORY`). A shorter run before an episode, with a
        :class:`~arkit.errors.ShortHistoryWarning` naming the fallback: each hidden channel
        gets its own AR model (:func:`arkit.predict_gaps`) when the run has at least
        ``min(20, min_history)`` frames; below that, each hidden entry is held at its
        channel's last value with a random-walk variance.
    causal : bool
        True: predict each gap from its past (a live tracker). False: fill offline (above).
    max_donors, flips, candidates :
        Offline only: the most visible donors per hidden channel, the Euler-flip handling
        (``"auto"`` or ``"off"``) and the candidate families to stack.

    Returns
    -------
    GapPrediction
        ``values``, ``variance`` (0 where observed) and ``mask`` on the input's
        index and columns; ``models[channel]`` lists ``(start, stop, model)`` for every
        episode (frames ``start:stop`` in which any channel was hidden) that predicted the
        channel, ``model`` being the episode's VARModel (see :class:`GapPrediction`). The
        fit's warnings (an unstable or ill-conditioned model) reach the caller with the
        episode they concern.

    Examples
    --------
    Two channels driven by the same oscillation; the first is hidden for 20 frames
    while the second stays visible:

    >>> import numpy as np, pandas as pd
    >>> t = np.arange(400)
    >>> rng = np.random.default_rng(0)
    >>> base = np.sin(2 * np.pi * t / 50) + 0.05 * rng.standard_normal(400).cumsum() * 0.1
    >>> frame = pd.DataFrame({"arm": base + 0.01 * rng.standard_normal(400),
    ...                       "leg": -base + 0.01 * rng.standard_normal(400)})
    >>> hidden = frame.copy()
    >>> hidden.iloc[300:320, 0] = np.nan
    >>> gp = predict_gaps_var(hidden, max_order=4)
    >>> bool(gp.mask["arm"].iloc[300:320].all()), bool(gp.mask["leg"].any())
    (True, False)
    >>> err = np.abs(gp.values["arm"] - frame["arm"]).iloc[300:320].max()
    >>> bool(err < 0.1)
    True
    """
    if not check_flag(causal, "causal"):
        from .offline import fill_offline

        from .offline import DEFAULT_CANDIDATES

        return fill_offline(frame, max_order=8 if max_order is None else max_order, max_donors=max_donors,
                            flips=flips, candidates=DEFAULT_CANDIDATES if candidates is None else candidates)
    if candidates is not None:
        raise ArkitValueError("candidates= chooses the offline fill's families; it needs causal=False")
    method = check_option(method, "method", METHODS)
    order = check_order(order, "order", allow_none=True)
    max_order = check_order(max_order, "max_order", allow_none=True)
    arr, df = as_frame_2d(frame, "frame", allow_nan=True)
    n, k = arr.shape
    min_history = check_min_history(min_history, max(MIN_HISTORY, 10 * k))
    finite = np.isfinite(arr)
    empty = ~finite.any(axis=0)
    if empty.any():
        names = list(df.columns) if df is not None else list(range(k))
        raise InsufficientDataError(f"channel {names[int(np.argmax(empty))]!r} has no observed values")
    labels = Labels.of(df if df is not None else arr, arr)
    complete = finite.all(axis=1)
    values, var, mask = arr.copy(), np.zeros_like(arr), np.zeros(arr.shape, dtype=bool)
    models = {name: [] for name in labels.channels}
    for s, e in _episodes(complete):
        a, b = _longest_complete_run(complete, s)
        if 2 <= b - a < min_history:
            floor = min(MIN_HISTORY, min_history)
            if b - a >= floor:  # enough for univariate models: one AR per hidden channel
                warn_short(f"frames {s}:{e}", b - a, min_history, fallback=(
                    f"a VAR of {k} channels is not fitted: each hidden channel is predicted by its own AR "
                    f"model (predict_gaps, method={method!r})"))
                for j in np.flatnonzero((~finite[s:e]).any(axis=0)):
                    one = predict_gaps(arr[a:e, j], method=method, max_order=max_order, min_history=floor)
                    hid = ~finite[s:e, j] & np.isfinite(one.values[s - a:])
                    values[s:e, j][hid], var[s:e, j][hid] = one.values[s - a:][hid], one.variance[s - a:][hid]
                    mask[s:e, j] = hid
                    models[labels.channels[j]] += [(a + g0, a + g1, m) for g0, g1, m in one.models[0]]
                continue
            warn_short(f"frames {s}:{e}", b - a, min_history)
            hv, hvar = _hold_episode(arr, finite, a, b, s, e)
            hidden = ~finite[s:e] & np.isfinite(hv)
            values[s:e][hidden], var[s:e][hidden] = hv[hidden], hvar[hidden]
            mask[s:e] = hidden
            continue
        try:
            if b - a < 3:
                raise InsufficientDataError(f"only {b - a} complete frames before it")
            cap = None if max_order is None or order is not None else min(max_order, max_var_order(b - a, k, method))
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                fit = fit_var(arr[a:b], order=order, method=method, criterion=criterion, shrinkage=shrinkage,
                              max_order=cap)
        except ArkitError as exc:
            warnings.warn(f"frames {s}:{e} were not predicted: {exc}", GapWarning, stacklevel=2)
            continue
        for w in caught:  # the fit's warnings reach the caller, naming the episode they concern
            warnings.warn(f"frames {s}:{e} (VAR fitted on frames {a}:{b}): {w.message}", w.category, stacklevel=2)
        ss = fit.model.to_statespace()
        start = max(a, s - max(fit.order, 1))
        # p exact, complete frames before the episode pin the state down whatever the prior,
        # so the (costly) stationary Lyapunov start is only needed when fewer are available
        exact_start = s - start >= fit.order
        kf = KalmanFilter(ss, init="stationary" if ss.is_stable and not exact_start else "diffuse")
        res = kf.filter(arr[start:e])
        rows = slice(s - start, e - start)
        pred = res.filtered_mean[rows, :k] + fit.mean
        pvar = np.diagonal(res.filtered_cov[rows, :k, :k], axis1=1, axis2=2)
        hidden = ~finite[s:e]
        values[s:e][hidden] = pred[hidden]
        var[s:e][hidden] = np.maximum(pvar[hidden], 0.0)
        mask[s:e] = hidden
        for j in np.flatnonzero(hidden.any(axis=0)):
            models[labels.channels[j]].append((int(s), int(e), fit.model))
        log.debug("episode %d:%d predicted with VAR(%d) fitted on %d:%d", s, e, fit.order, a, b)
    return GapPrediction(labels.out(values), labels.out(var), labels.out(mask), models)
