"""The predictors that ``occlusion_benchmark`` compares by default.

A predictor maps a :class:`~arkit.evaluate.Window` to ``(mean, var)``, arrays of
shape (steps, hidden channels); ``var`` is ``None`` for predictors without one.
Every predictor is a small class, not a closure, so that it pickles into the
worker processes of :func:`arkit.batch.evaluate_many`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from contextlib import contextmanager

import numpy as np
import pandas as pd

from .._validate import check_flag, check_option, check_order, check_positive
from ..ar.fit import fit_ar
from ..errors import (
    ArkitError,
    ArkitTypeError,
    ArkitValueError,
    GapWarning,
    IllConditionedWarning,
    InsufficientDataError,
    UnstableModelWarning,
)
from ..gaps import predict_gaps, predict_gaps_var
from ..var.fit import fit_var, max_var_order
from . import baselines
from .window import Window

__all__ = ["inertial", "ARKalman", "ARRecursion", "VARKalman", "default_predictors", "small_sample_factor"]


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


def small_sample_factor(n: int, m: int) -> float:
    """Akaike's FPE factor ``(n + m) / (n - m)``: the one-step prediction error variance of a
    model with ``m`` coefficients fitted to ``n`` samples, over its innovation variance.

    Estimating the coefficients adds about ``m / n`` of ``sigma2`` to each prediction's
    error variance (Akaike 1969; Lutkepohl 2005, sec. 3.5), and the maximum-likelihood
    ``sigma2`` itself is biased low by about ``m / n``: together ``(n + m) / (n - m)``.
    ``inf`` when ``m >= n``.

    Examples
    --------
    >>> small_sample_factor(60, 10)
    1.4
    """
    return (n + m) / (n - m) if n > m else float("inf")


@contextmanager
def _fit_diagnostics_ignored():
    """Silence only the estimators' own diagnostics, which the predictors act on: Yule-Walker's
    ill-conditioning on short seeds and near-collinear channels (``IllConditionedWarning``: the
    benchmark reports the estimator's accuracy instead) and an unstable least-squares fit
    (``UnstableModelWarning``: replaced by the stable order, ``stabilise``). Every other
    warning, a short history's included, reaches the caller."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=IllConditionedWarning)
        warnings.filterwarnings("ignore", category=UnstableModelWarning)
        yield


def _gap_frame(window: Window, cols: list) -> pd.DataFrame:
    """The history of ``cols`` followed by the gap rows, NaN."""
    gap = pd.DataFrame(np.nan, index=window.visible.index, columns=cols)
    return pd.concat([window.history[cols], gap])


def _deterministic(window: Window, col, on: str) -> tuple[np.ndarray, np.ndarray]:
    """The exact prediction of a channel whose fitted series is constant (no AR model can be
    fitted to it): the held angle (``on="angle"``) or the held velocity (``on="velocity"``),
    with zero variance. Any other unfittable channel is an error."""
    x = window.history[col].to_numpy(dtype=float)
    data = np.diff(x) if on == "velocity" else x
    if data.size and np.ptp(data) == 0.0:
        rule = baselines.constant_velocity if on == "velocity" else baselines.zero_velocity
        return rule(x[:, None], window.steps)[:, 0], np.zeros(window.steps)
    raise InsufficientDataError(f"channel {col!r}: no AR model could be fitted to its {x.size} frames "
                                "of history")


#: Root moduli within this of 1 count as on the unit circle, not explosive: ``sqrt(eps)``, the
#: accuracy of a computed simple root. A sinusoid (or the drift of ``on="velocity"``) has
#: roots exactly on the circle, and rounding puts their computed moduli at ``1 +- 1e-15``.
ROOT_TOLERANCE = float(np.sqrt(np.finfo(float).eps))


def explosive(model) -> bool:
    """Whether an :class:`~arkit.ARModel` or :class:`~arkit.VARModel` has a root outside the
    unit circle by more than :data:`ROOT_TOLERANCE`, so its forecasts grow without bound.

    ``model.is_stable`` is the strict test ``|root| < 1``; it is the right test for the
    stationary quantities, but not for replacing a model: a root *on* the circle (a
    persistent oscillation) forecasts a bounded path, and whether rounding places it at
    ``1 - 1e-15`` or ``1 + 1e-15`` depends on the BLAS, not on the data.

    Examples
    --------
    >>> from arkit import ARModel
    >>> w = 2 * np.pi / 23
    >>> explosive(ARModel([2 * np.cos(w), -1.0], 1.0)), explosive(ARModel([1.06], 1.0))
    (False, True)
    """
    roots = np.asarray(model.roots)
    return bool(roots.size and np.abs(roots).max() > 1.0 + ROOT_TOLERANCE)


def _stable_order(x: np.ndarray, method: str, max_order: int | None, on: str) -> int:
    """The order of least AIC among the orders whose fitted model is not :func:`explosive`, with
    predict_gaps' order cap. Order 0 never is, so there is always an answer."""
    data = np.diff(x) if on == "velocity" else x
    limit = data.size - 1 if method != "lsq" else (data.size - 1) // 2
    M = None if max_order is None else min(max_order, limit)
    with _fit_diagnostics_ignored():
        fit = fit_ar(data, method=method, max_order=M)
        if not explosive(fit.model):
            return fit.order
        for p in fit.criteria["aic"].sort_values(kind="stable").index:
            if p == 0 or not explosive(fit_ar(data, order=int(p), method=method, max_order=M).model):
                return int(p)
    return 0


class ARKalman:
    """Univariate AR-Kalman prediction of each hidden channel: :func:`arkit.predict_gaps`.

    Each hidden channel gets its own AR model, order by AIC, fitted on the window's
    history (the seed, or everything before the gap), and the Kalman filter predicts
    through the gap (eqs. 16-17). ``on="velocity"`` fits the angular velocities and
    integrates back (ARIMA(p, 1, 0)).

    Parameters
    ----------
    method : {"burg", "levinson", "lsq"}
    on : {"angle", "velocity"}
    max_order : int, optional
        The largest order AIC may choose (default: ``fit_ar``'s).
    stabilise : bool
        Least squares has no stability guarantee, and an explosive model fitted on a short
        seed diverges through a gap. When AIC's model is :func:`explosive` (a root outside
        the unit circle beyond rounding), use the non-explosive order of least AIC instead
        (order 0 always is). Burg and Levinson are stable by construction.
    calibrate : bool
        Multiply the Kalman variance by :func:`small_sample_factor` ``(n + p) / (n - p)``
        for the ``p`` coefficients fitted on ``n`` samples (parameter uncertainty and the
        bias of ``sigma2``; see docs/evaluation.md for its measured effect on coverage).

    Examples
    --------
    A sinusoid is a noiseless AR(2), ``y_n = 2 cos(w) y_{n-1} - y_{n-2}``, which least
    squares recovers exactly:

    >>> import numpy as np, pandas as pd, pickle
    >>> from arkit.evaluate import Window
    >>> y = 10 * np.sin(2 * np.pi * np.arange(130) / 23)
    >>> frame = pd.DataFrame({"arm": y, "leg": -y})
    >>> w = Window(frame.iloc[:100], ["arm"], frame[["leg"]].iloc[100:], 30)
    >>> mean, var = ARKalman("lsq")(w)
    >>> bool(np.allclose(mean[:, 0], y[100:], atol=1e-8)), mean.shape == var.shape
    (True, True)
    >>> pickle.loads(pickle.dumps(ARKalman("lsq", on="velocity")))
    ARKalman(method='lsq', on='velocity')
    """

    def __init__(self, method: str = "burg", on: str = "angle", max_order: int | None = None, *,
                 stabilise: bool = True, calibrate: bool = True):
        from ..ar.fit import METHODS
        from ..gaps.univariate import ON

        self.method = check_option(method, "method", METHODS)
        self.on = check_option(on, "on", ON)
        self.max_order = check_order(max_order, "max_order", allow_none=True)
        self.stabilise = check_flag(stabilise, "stabilise")
        self.calibrate = check_flag(calibrate, "calibrate")

    def __repr__(self) -> str:
        extra = "".join(f", {k}={getattr(self, k)!r}" for k, d in
                        (("max_order", None), ("stabilise", True), ("calibrate", True)) if getattr(self, k) != d)
        return f"ARKalman(method={self.method!r}, on={self.on!r}{extra})"

    def _predict(self, data: pd.DataFrame, order=None):
        with _fit_diagnostics_ignored():
            return predict_gaps(data, method=self.method, on=self.on, max_order=self.max_order, order=order)

    def __call__(self, window: Window):
        cols = list(window.hidden)
        data = _gap_frame(window, cols)
        gp = self._predict(data)
        mean = gp.values.to_numpy()[-window.steps:].copy()
        var = gp.variance.to_numpy()[-window.steps:].copy()
        n = len(window.history) - (self.on == "velocity")
        for j, col in enumerate(cols):
            if not gp.models[col]:  # predict_gaps could not fit this channel
                if np.all(np.isfinite(var[:, j])):  # held and widened: history below min_history
                    continue
                mean[:, j], var[:, j] = _deterministic(window, col, self.on)
                continue
            _, _, model = gp.models[col][-1]  # the last gap is the window's (others: NaN in the history)
            if self.stabilise and explosive(model):
                x = window.history[col].to_numpy(dtype=float)
                order = _stable_order(x, self.method, self.max_order, self.on)
                one = self._predict(data[[col]], order)
                mean[:, j] = one.values[col].to_numpy()[-window.steps:]
                var[:, j] = one.variance[col].to_numpy()[-window.steps:]
                _, _, model = one.models[col][-1]
            if self.calibrate:
                var[:, j] *= small_sample_factor(n, model.order)
        return mean, var


class ARRecursion:
    """:class:`ARKalman` (``on="angle"``) computed without the Kalman filter, for a complete history.

    When the last ``p`` angles before the gap are observed, the Kalman filter's state at the gap
    is known exactly, and its predictions (eqs. 16-17) are the AR recursion from those angles,
    ``z_{n+h} = sum_i phi_i z_{n+h-i}`` (``z = y - mu``), with variance ``sigma2 sum_{j<h}
    psi_j^2`` (``psi`` the model's MA weights). The same models are fitted (order by AIC, the
    stable order of least AIC for an explosive fit, the small-sample factor), so the predictions
    are :class:`ARKalman`'s to rounding, at a fraction of the cost: the stacked joint predictor runs
    its univariate candidates twice per window. A history with a NaN, or shorter than
    :data:`arkit.gaps.guard.MIN_HISTORY`, goes to :class:`ARKalman` itself.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import Window
    >>> rng = np.random.default_rng(0)
    >>> y = np.cumsum(rng.standard_normal(130))
    >>> frame = pd.DataFrame({"arm": y, "leg": -y})
    >>> w = Window(frame.iloc[:100], ["arm"], frame[["leg"]].iloc[100:], 30)
    >>> [bool(np.allclose(a, b)) for a, b in zip(ARRecursion("lsq")(w), ARKalman("lsq")(w))]
    [True, True]
    """

    def __init__(self, method: str = "burg", max_order: int | None = None, *, stabilise: bool = True,
                 calibrate: bool = True):
        self._kalman = ARKalman(method, "angle", max_order, stabilise=stabilise, calibrate=calibrate)

    def __repr__(self) -> str:
        return "ARRecursion" + repr(self._kalman)[len("ARKalman"):].replace(", on='angle'", "")

    def __call__(self, window: Window):
        from ..gaps.guard import MIN_HISTORY

        k = self._kalman
        H = window.history[list(window.hidden)].to_numpy(dtype=float)
        if len(H) < MIN_HISTORY or not np.all(np.isfinite(H)):
            return k(window)
        steps, n = window.steps, len(H)
        M = None if k.max_order is None else min(k.max_order, n - 1 if k.method != "lsq" else (n - 1) // 2)
        mean, var = np.empty((steps, H.shape[1])), np.empty((steps, H.shape[1]))
        for j, col in enumerate(window.hidden):
            x = H[:, j]
            if np.ptp(x) == 0.0:
                mean[:, j], var[:, j] = _deterministic(window, col, "angle")
                continue
            with _fit_diagnostics_ignored():
                model = fit_ar(x, method=k.method, max_order=M).model
                if k.stabilise and explosive(model):
                    model = fit_ar(x, order=_stable_order(x, k.method, k.max_order, "angle"), method=k.method,
                                   max_order=M).model
            phi, p = np.asarray(model.coef, dtype=float), model.order
            z = list(x[n - p:] - model.mean) if p else []
            psi = [1.0]
            for h in range(steps):
                z.append(float(np.dot(phi, z[::-1][:p])) if p else 0.0)
                if h:
                    psi.append(float(np.dot(phi[:min(p, h)], psi[::-1][:min(p, h)])))
            mean[:, j] = np.asarray(z[p:]) + model.mean
            var[:, j] = model.sigma2 * np.cumsum(np.square(psi))
            if k.calibrate:
                var[:, j] *= small_sample_factor(n, p)
        return mean, var


def _mirror(name: str) -> str | None:
    """The contralateral channel of a :func:`~arkit.evaluate.limb_frame` name: r_knee/X <-> l_knee/X."""
    side = {"r_": "l_", "l_": "r_"}.get(str(name)[:2])
    return side + str(name)[2:] if side else None


def _rank_visible(history: pd.DataFrame, target: str, candidates: list, select: str = "correlation") -> list:
    """Visible channels by the absolute correlation of their velocities with the target's;
    ``select="mirror"`` puts the contralateral channel first when it is visible."""
    dv = history[[target] + candidates].diff().iloc[1:]
    corr = dv[candidates].corrwith(dv[target]).abs().fillna(0.0)
    ranked = list(corr.sort_values(ascending=False, kind="stable").index)
    if select == "mirror" and _mirror(target) in ranked:
        ranked.remove(_mirror(target))
        ranked.insert(0, _mirror(target))
    return ranked


class VARKalman:
    """Vector AR prediction of each hidden channel jointly with a visible one.

    For each hidden channel, a VAR is fitted (:func:`arkit.fit_var`) on the window's
    history of that channel and ``n_visible`` visible channels; its block-companion
    form (eqs. 5-9) runs through the Kalman filter. With ``update=True`` the rows of
    the gap carry the visible channels' observed values, so the filter updates the
    hidden channel from them at every frame (rows with only some channels missing);
    with ``update=False`` the gap rows are empty and the VAR is a pure forecast.

    The defaults are the design chosen on a development task (docs/evaluation.md):
    one visible channel, the contralateral twin of the hidden one (``r_knee/Xrotation``
    for ``l_knee/Xrotation``: in gait the two sides are phase-locked), multivariate
    Burg (stable by construction) with the order chosen by the vector AICc.

    Parameters
    ----------
    n_visible : int
        Visible channels per hidden channel (0: a univariate model through ``fit_var``).
    method : {"burg", "levinson", "lsq"}
    max_order : int, optional
        The largest order the criterion may choose; default the largest the data
        support (:func:`arkit.var.fit.max_var_order`), AICc's penalty keeping it low.
    criterion : str
        As in :func:`arkit.fit_var`.
    shrinkage : float
        Ridge parameter (lsq only).
    update : bool
        Update with the visible channels during the gap.
    order : {"criterion", "univariate"} or int
        ``"univariate"``: the order AIC picks for the hidden channel alone with the same
        estimator (``fit_ar``); an int: that fixed order (capped by the data).
    select : {"mirror", "correlation"}
        Which visible channels: ``"correlation"`` ranks them by the absolute correlation
        of their velocities with the hidden channel's over the history; ``"mirror"``
        puts the contralateral twin first (when it is visible) and ranks the rest so.
    calibrate : bool
        Multiply the variance by :func:`small_sample_factor` for the ``k p``
        coefficients of one equation fitted on the ``n - p`` rows after the largest lag.
        An unstable fit (only possible with lsq) is replaced by the stable order of
        least criterion, as in :class:`ARKalman`.

    Examples
    --------
    A hidden hip that is twice its visible twin, up to small noise:

    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import Window
    >>> rng = np.random.default_rng(0)
    >>> right = np.sin(2 * np.pi * np.arange(160) / 37) + 0.01 * rng.standard_normal(160)
    >>> frame = pd.DataFrame({"l_hip/Xrotation": 2 * right + 0.01 * rng.standard_normal(160),
    ...                       "r_hip/Xrotation": right})
    >>> w = Window(frame.iloc[:130], ["l_hip/Xrotation"], frame[["r_hip/Xrotation"]].iloc[130:], 30)
    >>> truth = frame["l_hip/Xrotation"].to_numpy()[130:]
    >>> [round(float(np.max(np.abs(p(w)[0][:, 0] - truth))), 2) for p in (VARKalman(), ARKalman())]
    [0.04, 0.27]
    """

    def __init__(self, n_visible: int = 1, method: str = "burg", max_order: int | None = None, *,
                 criterion: str = "aicc", shrinkage: float = 0.0, update: bool = True,
                 order="criterion", select: str = "mirror", calibrate: bool = True):
        from ..ar.fit import METHODS
        from ..var.fit import CRITERIA

        self.n_visible = check_order(n_visible, "n_visible")
        self.method = check_option(method, "method", METHODS)
        self.max_order = check_order(max_order, "max_order", allow_none=True)
        self.criterion = check_option(criterion, "criterion", CRITERIA)
        self.shrinkage = check_positive(shrinkage, "shrinkage")
        if self.shrinkage and self.method != "lsq":
            raise ArkitValueError("shrinkage needs method='lsq'")
        if isinstance(order, str):
            order = check_option(order, "order", ("criterion", "univariate"))
        elif isinstance(order, (int, np.integer)) and not isinstance(order, bool):
            order = check_order(order, "order")
        else:
            raise ArkitTypeError(f"order must be 'criterion', 'univariate' or an int, got {order!r}")
        self.order = order
        self.select = check_option(select, "select", ("correlation", "mirror"))
        self.update = check_flag(update, "update")
        self.calibrate = check_flag(calibrate, "calibrate")

    def __repr__(self) -> str:
        return (f"VARKalman(n_visible={self.n_visible}, method={self.method!r}, max_order={self.max_order}, "
                f"criterion={self.criterion!r}, shrinkage={self.shrinkage:g}, update={self.update}, "
                f"order={self.order!r}, select={self.select!r}, calibrate={self.calibrate})")

    def _fit(self, H: pd.DataFrame):
        n, k = H.shape
        cap = max_var_order(n, k, self.method)
        M = cap if self.max_order is None else min(self.max_order, cap)
        order = None
        if self.order == "univariate":
            with _fit_diagnostics_ignored():
                order = min(fit_ar(H.iloc[:, 0], method=self.method, max_order=M).order, cap)
            M = max(M, order)
        elif not isinstance(self.order, str):
            order = min(self.order, cap)
            M = max(M, order)
        with _fit_diagnostics_ignored():
            fit = fit_var(H, order, method=self.method, max_order=M, criterion=self.criterion,
                          shrinkage=self.shrinkage)
            if explosive(fit.model) and order is None:
                # the stable order of least criterion (order 0 always is), as ARKalman(stabilise=True)
                for p in fit.criteria[self.criterion].sort_values(kind="stable").index:
                    cand = fit_var(H, int(p), method=self.method, max_order=M, shrinkage=self.shrinkage)
                    if not explosive(cand.model) or p == 0:
                        fit = cand
                        break
        return fit

    def _one(self, window: Window, target: str, visible: list):
        cols = [target] + visible
        H = window.history[cols]
        fit = self._fit(H)
        gap = pd.DataFrame(np.nan, index=window.visible.index, columns=cols)
        if self.update and visible:
            gap[visible] = window.visible[visible].to_numpy()
        with warnings.catch_warnings():
            warnings.simplefilter("error", GapWarning)  # a gap left unpredicted is an error here
            gp = predict_gaps_var(pd.concat([H, gap]), method=self.method, order=fit.order,
                                  shrinkage=self.shrinkage)
        mean = gp.values[target].to_numpy()[-window.steps:]
        var = gp.variance[target].to_numpy()[-window.steps:]
        if self.calibrate:
            var = var * small_sample_factor(len(H) - fit.order, len(cols) * fit.order)
        return mean, var

    def __call__(self, window: Window):
        candidates = [c for c in window.visible.columns if c in window.history.columns]
        means, variances = [], []
        for col in window.hidden:
            x = window.history[col].to_numpy(dtype=float)
            if np.ptp(x) == 0.0:  # a constant channel: held exactly, as ARKalman does
                mean, var = _deterministic(window, col, "angle")
                means.append(mean)
                variances.append(var)
                continue
            visible = _rank_visible(window.history, col, candidates, self.select)[: self.n_visible] if self.n_visible else []
            while True:
                try:
                    mean, var = self._one(window, col, visible)
                    break
                except (ArkitError, GapWarning):  # e.g. collinear channels: drop the last visible one
                    if not visible:
                        raise
                    visible = visible[:-1]
            means.append(mean)
            variances.append(var)
        return np.column_stack(means), np.column_stack(variances)


def default_predictors() -> dict:
    """The built-in predictors, by display name.

    The baselines; univariate AR-Kalman with each estimator, on the angles and on the
    angular velocities (ARIMA(p, 1, 0)); the VAR design, as a pure forecast and updating
    with the visible channel during the gap; and the joint stack (AR-Kalman Burg, computed as
    :class:`ARRecursion`; the ridge ARX on the visible channels in error-correction form and on
    velocities only; zero velocity; weighed by their errors on a pseudo-gap at the end of the
    history: :class:`arkit.evaluate.stacking.Stacked`). Every model's variance is
    calibrated on the history (:class:`arkit.evaluate.calibration.HistoryCalibrated`, one
    pseudo-gap), on top of the small-sample factor.

    Examples
    --------
    >>> list(default_predictors())[:4]
    ['zero velocity', 'constant velocity', 'damped velocity', 'AR levinson']
    >>> default_predictors()["joint stacked"]
    Stacked(AR burg, ridge ARX, ridge ARX on velocity, zero velocity; folds=1)
    """
    from .calibration import HistoryCalibrated
    from .joint import RidgeARX
    from .stacking import Stacked

    def cal(p):
        return HistoryCalibrated(p, folds=1)

    hold = inertial(baselines.zero_velocity)
    return {
        "zero velocity": hold,
        "constant velocity": inertial(baselines.constant_velocity),
        "damped velocity": inertial(baselines.damped_velocity),
        "AR levinson": cal(ARKalman("levinson")),
        "AR lsq": cal(ARKalman("lsq")),
        "AR burg": cal(ARKalman("burg")),
        "AR levinson on velocity": cal(ARKalman("levinson", on="velocity")),
        "AR lsq on velocity": cal(ARKalman("lsq", on="velocity")),
        "AR burg on velocity": cal(ARKalman("burg", on="velocity")),
        "VAR forecast": cal(VARKalman(update=False)),
        "VAR updating": cal(VARKalman(update=True)),
        "joint stacked": Stacked({"AR burg": ARRecursion("burg"), "ridge ARX": RidgeARX(),
                                  "ridge ARX on velocity": RidgeARX(level=False), "zero velocity": hold}),
    }
