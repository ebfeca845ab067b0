"""Standard errors of AR coefficients, and forecasts and predictions of a fit through the Kalman filter.

The covariances follow the two references arkit is checked against:

* Yule-Walker and Burg: R's ``ar()`` ``asy.var.coef``,
  ``var.pred / n * solve(toeplitz(acf(x, type = "covariance")[1:p]))``, the
  asymptotic covariance ``sigma^2 Gamma_p^{-1} / n`` of the Yule-Walker
  estimator (Brockwell and Davis, Theorem 8.1.1) with R's ``var.pred``
  (Yule-Walker: ``v_p n / (n - p - 1)``; Burg: ``v_p``);
* least squares: statsmodels ``AutoReg(trend="n")``, ``sigma2 (X'X)^{-1}``
  with ``X`` the lag matrix of rows ``t = p..n-1`` and ``sigma2 = RSS / (n - p)``.

Forecasts run :class:`arkit.KalmanFilter` (eqs. 10-17) through the data and
forecast from its last state. The filter lives one layer above the estimators,
so it is reached through the public top level (``arkit.KalmanFilter``) at call
time, not imported by module.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import ArkitValueError, UnknownNameError
from .levinson import acovf
from .lsq import lagged_design

__all__ = ["coefficient_cov", "kalman_forecast", "kalman_predict"]


def coefficient_cov(fit) -> np.ndarray:
    """The (p, p) asymptotic covariance of ``fit.coef`` (see the module docstring)."""
    p, x, scale = fit.order, fit._scaled, fit._scale
    if p == 0:
        return np.zeros((0, 0))
    if fit.method == "lsq":
        X = lagged_design(x, p)[:, :p]
        return fit.sigma2 / scale**2 * np.linalg.inv(X.T @ X)
    n = x.size
    r = acovf(x, p - 1) * scale**2
    lags = np.arange(p)
    T = r[np.abs(lags[:, None] - lags[None, :])]
    var_pred = fit.sigma2 * n / (n - (p + 1)) if fit.method == "levinson" and n > p + 1 else fit.sigma2
    return var_pred / n * np.linalg.inv(T)


def kalman_forecast(fit, steps: int):
    """``KalmanFilter(fit.model).filter(fit.data).forecast(steps)``."""
    import arkit

    return arkit.KalmanFilter(fit.model).filter(fit.data).forecast(steps)


def _position(value, index: pd.Index | None, n: int, name: str) -> int:
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        if value < 0:
            raise ArkitValueError(f"{name} must be a position >= 0 (or a label of the index), got {value}")
        return int(value)
    if index is not None:
        try:
            pos = index.get_loc(value)
        except KeyError:
            raise UnknownNameError(f"{name}={value!r} is not a label of the data's index "
                                   f"({index[0]!r} .. {index[-1]!r})") from None
        if isinstance(pos, (int, np.integer)):
            return int(pos)
    raise ArkitValueError(f"{name} must be an integer position or one label of the data's index, got {value!r}")


def kalman_predict(fit, start=None, end=None):
    """One-step predictions for rows ``start..min(end, n-1)``, then forecasts up to ``end``."""
    import arkit

    data = fit.data
    index = data.index if isinstance(data, pd.Series) else None
    n = len(data)
    start = fit.order if start is None else _position(start, index, n, "start")
    end = n - 1 if end is None else _position(end, index, n, "end")
    if start > n:
        raise ArkitValueError(f"start={start} lies beyond the data (n={n}); use forecast() for the future")
    if end < start:
        raise ArkitValueError(f"end={end} is before start={start}")
    res = arkit.KalmanFilter(fit.model).filter(data)
    stop = min(end + 1, n)
    mean = np.asarray(res.predicted_obs, dtype=float)[start:stop]
    var = np.asarray(res.predicted_obs_variance, dtype=float)[start:stop]
    idx = index[start:stop] if index is not None else pd.RangeIndex(start, stop)
    if end >= n:
        fc = res.forecast(end - n + 1)
        mean = np.r_[mean, np.asarray(fc.mean, dtype=float)]
        var = np.r_[var, np.asarray(fc.variance, dtype=float)]
        idx = idx.append(fc.index)
    cov = var[:, None, None].copy()
    if index is not None:
        return arkit.Forecast(pd.Series(mean, index=idx, name=data.name), pd.Series(var, index=idx, name=data.name),
                              cov, idx)
    return arkit.Forecast(mean, var, cov, idx)
