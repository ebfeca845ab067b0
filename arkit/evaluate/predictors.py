"""The predictors that ``occlusion_benchmark`` compares by default.

A predictor maps a :class:`~arkit.evaluate.Window` to ``(mean, var)``, arrays of
shape (steps, hidden channels); ``var`` is ``None`` for predictors without one.
Every predictor is a small class, not a closure, so that it pickles into the
worker processes of :func:`arkit.batch.evaluate_many`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import pandas as pd

from .._validate import check_option, check_order, check_positive
from ..ar.fit import fit_ar
from ..errors import ArkitError, ArkitTypeError, ArkitValueError, UnstableModelError
from ..gaps import predict_gaps
from ..kalman import KalmanFilter
from ..var.fit import fit_var, max_var_order
from . import baselines
from .occlusion import Window

__all__ = ["inertial", "ARKalman", "VARKalman", "default_predictors", "small_sample_factor"]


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


def _gap_frame(window: Window, cols: list) -> pd.DataFrame:
    """The history of ``cols`` followed by the gap rows, NaN."""
    gap = pd.DataFrame(np.nan, index=window.visible.index, columns=cols)
    return pd.concat([window.history[cols], gap])


def _stable_order(x: np.ndarray, method: str, max_order: int | None, on: str) -> int:
    """The order of least AIC among the orders whose fitted model is stable, with predict_gaps'
    order cap. Order 0 is always stable, so there is always an answer."""
    data = np.diff(x) if on == "velocity" else x
    limit = data.size - 1 if method != "lsq" else (data.size - 1) // 2
    M = None if max_order is None else min(max_order, limit)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_ar(data, method=method, max_order=M)
        if fit.is_stable:
            return fit.order
        for p in fit.criteria["aic"].sort_values(kind="stable").index:
            if p == 0 or fit_ar(data, order=int(p), method=method, max_order=M).is_stable:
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
        seed diverges through a gap. When AIC's model is unstable, use the stable order of
        least AIC instead (order 0 always is). Burg and Levinson are stable by construction.
    calibrate : bool
        Multiply the Kalman variance by :func:`small_sample_factor` ``(n + p) / (n - p)``
        for the ``p`` coefficients fitted on ``n`` samples (parameter uncertainty and the
        bias of ``sigma2``; see docs/evaluation.md for its measured effect on coverage).

    Examples
    --------
    >>> import numpy as np, pandas as pd, pickle
    >>> from arkit import ARModel
    >>> from arkit.evaluate import Window
    >>> y = ARModel([1.8, -0.9], 1e-12).simulate(130, seed=1)
    >>> frame = pd.DataFrame({"arm": y, "leg": -y})
    >>> w = Window(frame.iloc[:100], ["arm"], frame[["leg"]].iloc[100:], 30)
    >>> mean, var = ARKalman("burg")(w)
    >>> bool(np.allclose(mean[:, 0], y[100:], atol=1e-3 * np.ptp(y))), mean.shape == var.shape
    (True, True)
    >>> pickle.loads(pickle.dumps(ARKalman("lsq", on="velocity")))
    ARKalman(method='lsq', on='velocity')
    """

    def __init__(self, method: str = "burg", on: str = "angle", max_order: int | None = None, *,
                 stabilise: bool = True, calibrate: bool = False):
        from ..ar.fit import METHODS
        from ..gaps import ON

        self.method = check_option(method, "method", METHODS)
        self.on = check_option(on, "on", ON)
        self.max_order = check_order(max_order, "max_order", allow_none=True)
        self.stabilise = bool(stabilise)
        self.calibrate = bool(calibrate)

    def __repr__(self) -> str:
        extra = "".join(f", {k}={getattr(self, k)!r}" for k, d in
                        (("max_order", None), ("stabilise", True), ("calibrate", False)) if getattr(self, k) != d)
        return f"ARKalman(method={self.method!r}, on={self.on!r}{extra})"

    def _predict(self, data: pd.DataFrame, order=None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # short seeds: Yule-Walker's bias warning
            return predict_gaps(data, method=self.method, on=self.on, max_order=self.max_order, order=order)

    def __call__(self, window: Window):
        cols = list(window.hidden)
        data = _gap_frame(window, cols)
        gp = self._predict(data)
        mean = gp.values.to_numpy()[-window.steps:].copy()
        var = gp.variance.to_numpy()[-window.steps:].copy()
        n = len(window.history) - (self.on == "velocity")
        for j, col in enumerate(cols):
            (_, _, model), = gp.models[col]
            if self.stabilise and not model.is_stable:
                x = window.history[col].to_numpy(dtype=float)
                order = _stable_order(x, self.method, self.max_order, self.on)
                one = self._predict(data[[col]], order)
                mean[:, j] = one.values[col].to_numpy()[-window.steps:]
                var[:, j] = one.variance[col].to_numpy()[-window.steps:]
                (_, _, model), = one.models[col]
            if self.calibrate:
                var[:, j] *= small_sample_factor(n, model.order)
        return mean, var


def _rank_visible(history: pd.DataFrame, target: str, candidates: list) -> list:
    """Visible channels by the absolute correlation of their velocities with the target's."""
    dv = history[[target] + candidates].diff().iloc[1:]
    corr = dv[candidates].corrwith(dv[target]).abs().fillna(0.0)
    return list(corr.sort_values(ascending=False, kind="stable").index)


class VARKalman:
    """Vector AR prediction of each hidden channel jointly with a few visible channels.

    For each hidden channel, a VAR is fitted (:func:`arkit.fit_var`) on the window's
    history of that channel and the ``n_visible`` visible channels whose velocities
    correlate most with it; its block-companion form runs through the Kalman filter.
    With ``update=True`` the rows of the gap carry the visible channels' observed
    values, so the filter updates the hidden channel from them at every frame (the
    rows with only some channels missing); with ``update=False`` the gap rows are
    empty and the VAR is a pure forecast.

    Parameters
    ----------
    n_visible : int
        Visible channels per hidden channel (0: a univariate model through ``fit_var``).
    method : {"burg", "levinson", "lsq"}
    max_order : int, optional
        The largest order the criterion may choose (capped by what the data support).
    criterion : str
        As in :func:`arkit.fit_var`.
    shrinkage : float
        Ridge parameter (lsq only).
    update : bool
        Update with the visible channels during the gap.
    order : {"criterion", "univariate"} or int
        ``"univariate"``: the order AIC picks for the hidden channel alone with the same
        estimator (``fit_ar``); an int: that fixed order (capped by the data).
    calibrate : bool
        Multiply the variance by :func:`small_sample_factor` with the ``k p``
        coefficients of one equation.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import Window
    >>> t = np.arange(160)
    >>> leg = np.sin(2 * np.pi * t / 37) + 0.01 * np.random.default_rng(0).standard_normal(160)
    >>> frame = pd.DataFrame({"arm": 2 * leg, "leg": leg})
    >>> w = Window(frame.iloc[:130], ["arm"], frame[["leg"]].iloc[130:], 30)
    >>> mean, var = VARKalman(n_visible=1, method="lsq", max_order=2)(w)
    >>> bool(np.max(np.abs(mean[:, 0] - frame["arm"].iloc[130:])) < 0.05)
    True
    """

    def __init__(self, n_visible: int = 2, method: str = "burg", max_order: int | None = 2, *,
                 criterion: str = "aicc", shrinkage: float = 0.0, update: bool = True,
                 order="criterion", calibrate: bool = False):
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
        self.update = bool(update)
        self.calibrate = bool(calibrate)

    def __repr__(self) -> str:
        return (f"VARKalman(n_visible={self.n_visible}, method={self.method!r}, max_order={self.max_order}, "
                f"criterion={self.criterion!r}, shrinkage={self.shrinkage:g}, update={self.update}, "
                f"order={self.order!r}, calibrate={self.calibrate})")

    def _fit(self, H: pd.DataFrame):
        n, k = H.shape
        cap = max_var_order(n, k, self.method)
        M = cap if self.max_order is None else min(self.max_order, cap)
        order = None
        if self.order == "univariate":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                order = min(fit_ar(H.iloc[:, 0], method=self.method, max_order=M).order, cap)
            M = max(M, order)
        elif not isinstance(self.order, str):
            order = min(self.order, cap)
            M = max(M, order)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # near-collinear channels, Yule-Walker's bias: reported in docs
            fit = fit_var(H, order, method=self.method, max_order=M, criterion=self.criterion,
                          shrinkage=self.shrinkage)
            if not fit.is_stable and order is None:
                # the stable order of least criterion (order 0 always is), as ARKalman(stabilise=True)
                for p in fit.criteria[self.criterion].sort_values(kind="stable").index:
                    cand = fit_var(H, int(p), method=self.method, max_order=M, shrinkage=self.shrinkage)
                    if cand.is_stable or p == 0:
                        fit = cand
                        break
        return fit

    def _one(self, window: Window, target: str, visible: list):
        cols = [target] + visible
        H = window.history[cols]
        fit = self._fit(H)
        ss = fit.model.to_statespace()
        try:
            kf = KalmanFilter(ss, init="stationary")
        except UnstableModelError:
            kf = KalmanFilter(ss, init="diffuse")
        gap = pd.DataFrame(np.nan, index=window.visible.index, columns=cols)
        if self.update and visible:
            gap[visible] = window.visible[visible].to_numpy()
        res = kf.filter(pd.concat([H, gap]).to_numpy(dtype=float))
        mean = np.asarray(res.filtered_obs)[-window.steps:, 0]
        P = res.filtered_cov[-window.steps:]
        var = np.maximum(P[:, 0, 0], 0.0)
        if self.calibrate:
            var = var * small_sample_factor(len(H) - fit.order, len(cols) * fit.order)
        return mean, var

    def __call__(self, window: Window):
        candidates = [c for c in window.visible.columns if c in window.history.columns]
        means, variances = [], []
        for col in window.hidden:
            visible = _rank_visible(window.history, col, candidates)[: self.n_visible] if self.n_visible else []
            while True:
                try:
                    mean, var = self._one(window, col, visible)
                    break
                except ArkitError:  # e.g. collinear channels: drop the least correlated visible one
                    if not visible:
                        raise
                    visible = visible[:-1]
            means.append(mean)
            variances.append(var)
        return np.column_stack(means), np.column_stack(variances)


def default_predictors() -> dict:
    """The built-in predictors, by display name."""
    return {
        "zero velocity": inertial(baselines.zero_velocity),
        "constant velocity": inertial(baselines.constant_velocity),
        "damped velocity": inertial(baselines.damped_velocity),
        "AR burg": ARKalman("burg"),
        "AR levinson": ARKalman("levinson"),
        "AR lsq": ARKalman("lsq"),
        "AR burg on velocity": ARKalman("burg", on="velocity"),
        "AR levinson on velocity": ARKalman("levinson", on="velocity"),
        "AR lsq on velocity": ARKalman("lsq", on="velocity"),
        "VAR forecast": VARKalman(update=False),
        "VAR updating": VARKalman(update=True),
    }
