"""``Forecast``: multi-step predictions with their variances (the paper's eqs. 16-17).

The numbers come from :func:`arkit._filtering.forecast_moments`, which iterates

    x_{n+j|n} = F x_{n+j-1|n},   V_{n+j|n} = F V_{n+j-1|n} F' + G Q G'    (16), (17)

from the last filtered state; this module holds the result type and continues
the input's time index.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.stats import norm

from ._validate import check_positive
from .errors import ArkitValueError

__all__ = ["Forecast", "continue_index"]


def continue_index(index: pd.Index | None, n: int, steps: int) -> pd.Index:
    """The ``steps`` index values after the end of ``index`` (of length n).

    A time index (datetime or timedelta) and a numeric one continue with their
    mean step; anything else (or no index) becomes ``RangeIndex(n, n + steps)``.

    Examples
    --------
    >>> continue_index(pd.RangeIndex(10), 10, 3)
    Index([10, 11, 12], dtype='int64')
    >>> list(continue_index(pd.to_timedelta([0, 1, 2], unit="s"), 3, 2).total_seconds())
    [3.0, 4.0]
    """
    h = np.arange(1, steps + 1)
    if index is None or len(index) == 0:
        return pd.RangeIndex(n, n + steps)
    name = index.name
    if isinstance(index, (pd.DatetimeIndex, pd.TimedeltaIndex)):
        if len(index) < 2:
            return pd.RangeIndex(n, n + steps, name=name)
        if isinstance(index, pd.TimedeltaIndex):
            ns = index.values.astype("timedelta64[ns]").astype(np.int64)
        else:
            ns = index.tz_localize(None).values.astype("datetime64[ns]").astype(np.int64) if index.tz \
                else index.values.astype("datetime64[ns]").astype(np.int64)
        step_ns = (ns[-1] - ns[0]) / (len(index) - 1)
        values = ns[-1] + np.round(step_ns * h).astype(np.int64)
        if isinstance(index, pd.TimedeltaIndex):
            return pd.TimedeltaIndex(pd.to_timedelta(values, unit="ns"), name=name)
        out = pd.DatetimeIndex(pd.to_datetime(values, unit="ns"), name=name)
        return out.tz_localize(index.tz) if index.tz is not None else out
    if pd.api.types.is_numeric_dtype(index.dtype) and not pd.api.types.is_bool_dtype(index.dtype):
        vals = np.asarray(index)
        step = (vals[-1] - vals[0]) / (len(vals) - 1) if len(vals) > 1 else 1
        if pd.api.types.is_integer_dtype(index.dtype) and float(step).is_integer():
            return pd.Index(vals[-1] + int(step) * h, name=name)
        return pd.Index(vals[-1] + step * h, name=name)
    return pd.RangeIndex(n, n + steps, name=name)


@dataclass(frozen=True, eq=False)
class Forecast:
    """Predictions of the next ``steps`` observations and their variances.

    Attributes
    ----------
    mean : ndarray, Series or DataFrame
        The predicted observations in the data's units, shape (steps,) for a
        univariate series or (steps, k); pandas on :attr:`index` when the
        filtered data were pandas.
    var : same type as ``mean``
        Their variances, ``diag(H V_{n+j|n} H' + R)`` (eq. 17).
    cov : ndarray (steps, k, k)
        The full covariance of each step's k channels.
    index : Index
        The forecast's time index, continuing the input's.

    Examples
    --------
    >>> import arkit
    >>> y = arkit.ARModel([0.8], 1.0, mean=2.0).simulate(200, seed=0)
    >>> fc = arkit.KalmanFilter(arkit.ARModel([0.8], 1.0, mean=2.0).to_statespace()).filter(y).forecast(3)
    >>> fc.var.round(2)
    array([1.  , 1.64, 2.05])
    >>> fc.conf_int().shape
    (3, 2)
    """

    mean: np.ndarray | pd.Series | pd.DataFrame
    var: np.ndarray | pd.Series | pd.DataFrame
    cov: np.ndarray
    index: pd.Index

    @property
    def steps(self) -> int:
        """The number of steps ahead."""
        return len(self.index)

    def conf_int(self, alpha: float = 0.05):
        """Gaussian ``1 - alpha`` prediction intervals: ``mean -/+ z_{1-alpha/2} sqrt(var)``.

        Returns an array of shape (steps, 2) (univariate) or (steps, k, 2), with
        the lower bound first; a DataFrame with columns ``lower``, ``upper`` (or
        ``(channel, lower|upper)``) when the data were pandas.
        """
        alpha = check_positive(alpha, "alpha", strict=True)
        if alpha >= 1:
            raise ArkitValueError(f"alpha must lie in (0, 1), got {alpha}")
        z = float(norm.ppf(1 - alpha / 2))
        mean, sd = np.asarray(self.mean, dtype=float), np.sqrt(np.asarray(self.var, dtype=float))
        out = np.stack([mean - z * sd, mean + z * sd], axis=-1)
        if isinstance(self.mean, pd.Series):
            return pd.DataFrame(out, index=self.index, columns=["lower", "upper"])
        if isinstance(self.mean, pd.DataFrame):
            cols = pd.MultiIndex.from_product([self.mean.columns, ["lower", "upper"]])
            return pd.DataFrame(out.reshape(len(self.index), -1), index=self.index, columns=cols)
        return out

    def to_frame(self, alpha: float = 0.05) -> pd.DataFrame:
        """``mean``, ``var``, ``lower``, ``upper`` on the forecast index (per channel when k > 1)."""
        ci = np.asarray(self.conf_int(alpha), dtype=float)
        mean, var = np.asarray(self.mean, dtype=float), np.asarray(self.var, dtype=float)
        if mean.ndim == 1:
            return pd.DataFrame({"mean": mean, "var": var, "lower": ci[:, 0], "upper": ci[:, 1]},
                                index=self.index)
        ci = ci.reshape(mean.shape + (2,))
        names = self.mean.columns if isinstance(self.mean, pd.DataFrame) else range(mean.shape[1])
        data = np.stack([mean, var, ci[..., 0], ci[..., 1]], axis=2).reshape(mean.shape[0], -1)
        cols = pd.MultiIndex.from_product([names, ["mean", "var", "lower", "upper"]])
        return pd.DataFrame(data, index=self.index, columns=cols)
