"""The results of the Kalman filter: filtered states, forecasts (eqs. 16-17), smoothed states.

:class:`KalmanResult` holds what :meth:`arkit.kalman.KalmanFilter.filter` computed
and gives :meth:`KalmanResult.forecast` (eqs. 16-17, from
:func:`arkit.kalman._recursions.forecast_moments`) and :meth:`KalmanResult.smooth`
(the Rauch-Tung-Striebel smoother); :class:`BatchResult` holds the filters of
:func:`arkit.kalman.filter_batch`; :class:`Forecast` and :class:`SmootherResult`
are the forecast and smoothed values in the data's units. The numbers live in
the engine that computed them (see :mod:`arkit.kalman.filter`); the results read
them lazily and put pandas back on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pandas as pd

from .._index import continue_index
from .._moved import renamed
from .._validate import check_order
from .._wrap import Labels, interval
from ..errors import ArkitValueError, UnknownNameError
from ..statespace import StateSpace
from ._recursions import forecast_moments

__all__ = ["KalmanResult", "BatchResult", "Forecast", "SmootherResult", "continue_index"]


@dataclass(frozen=True, eq=False)
class Forecast:
    """Predictions of the next ``steps`` observations and their variances.

    Attributes
    ----------
    mean : ndarray, Series or DataFrame
        The predicted observations in the data's units, shape (steps,) for a
        univariate series or (steps, k); pandas on :attr:`index` when the
        filtered data were pandas.
    variance : same type as ``mean``
        Their variances, ``diag(H V_{n+j|n} H' + R)`` (eq. 17). (``var`` is its
        deprecated old name.)
    cov : ndarray (steps, k, k)
        The full covariance of each step's k channels.
    index : Index
        The forecast's time index, continuing the input's.

    Examples
    --------
    >>> import arkit
    >>> y = arkit.ARModel([0.8], 1.0, mean=2.0).simulate(200, seed=0)
    >>> fc = arkit.KalmanFilter(arkit.ARModel([0.8], 1.0, mean=2.0).to_statespace()).filter(y).forecast(3)
    >>> fc.variance.round(2)
    array([1.  , 1.64, 2.05])
    >>> fc.conf_int().shape
    (3, 2)
    """

    mean: np.ndarray | pd.Series | pd.DataFrame
    variance: np.ndarray | pd.Series | pd.DataFrame
    cov: np.ndarray
    index: pd.Index

    var = renamed("variance")

    @property
    def steps(self) -> int:
        """The number of steps ahead."""
        return len(self.index)

    def conf_int(self, alpha: float = 0.05):
        """Gaussian ``1 - alpha`` prediction intervals: ``mean -/+ z_{1-alpha/2} sqrt(variance)``.

        Returns an array of shape (steps, 2) (univariate) or (steps, k, 2), with
        the lower bound first; a DataFrame with columns ``lower``, ``upper`` (or
        ``(channel, lower|upper)``) when the data were pandas
        (:func:`arkit._wrap.interval`).
        """
        return interval(self.mean, self.variance, alpha)

    def to_frame(self, alpha: float = 0.05) -> pd.DataFrame:
        """``mean``, ``variance``, ``lower``, ``upper`` on the forecast index (per channel when k > 1)."""
        ci = np.asarray(self.conf_int(alpha), dtype=float)
        mean, var = np.asarray(self.mean, dtype=float), np.asarray(self.variance, dtype=float)
        if mean.ndim == 1:
            return pd.DataFrame({"mean": mean, "variance": var, "lower": ci[:, 0], "upper": ci[:, 1]},
                                index=self.index)
        ci = ci.reshape(mean.shape + (2,))
        names = self.mean.columns if isinstance(self.mean, pd.DataFrame) else range(mean.shape[1])
        data = np.stack([mean, var, ci[..., 0], ci[..., 1]], axis=2).reshape(mean.shape[0], -1)
        cols = pd.MultiIndex.from_product([names, ["mean", "variance", "lower", "upper"]])
        return pd.DataFrame(data, index=self.index, columns=cols)


@dataclass(frozen=True, eq=False)
class SmootherResult:
    """The smoothed states and observations of a :class:`~arkit.KalmanResult`.

    Attributes
    ----------
    smoothed_mean : ndarray (n, m)
        ``x_{t|N}``, the zero-mean state given every observation.
    smoothed_cov : ndarray (n, m, m)
        ``V_{t|N}``.
    smoothed_obs : ndarray, Series or DataFrame
        ``H x_{t|N}`` plus the model mean, in the data's units: shape (n,) for a
        univariate series, (n, k) otherwise; pandas on the input's index when the
        input was pandas.
    smoothed_obs_variance : same type
        ``diag(H V_{t|N} H' + R)``, the variance of each observation given all the
        others (0 where an exact observation was made). (``smoothed_obs_var`` is
        its deprecated old name.)
    """

    smoothed_mean: np.ndarray
    smoothed_cov: np.ndarray
    smoothed_obs: np.ndarray | pd.Series | pd.DataFrame
    smoothed_obs_variance: np.ndarray | pd.Series | pd.DataFrame

    smoothed_obs_var = renamed("smoothed_obs_variance")

    def conf_int(self, alpha: float = 0.05):
        """Gaussian ``1 - alpha`` intervals of the smoothed observations, as :meth:`Forecast.conf_int`."""
        return interval(self.smoothed_obs, self.smoothed_obs_variance, alpha)

    def to_frame(self) -> pd.DataFrame:
        """The smoothed observations and their variances as one DataFrame."""
        obs, var = self.smoothed_obs, self.smoothed_obs_variance
        if isinstance(obs, pd.DataFrame):
            data = np.stack([obs.to_numpy(), var.to_numpy()], axis=2).reshape(len(obs), -1)
            cols = pd.MultiIndex.from_tuples([(c, s) for c in obs.columns for s in ("smoothed", "smoothed_var")])
            return pd.DataFrame(data, index=obs.index, columns=cols)
        if isinstance(obs, pd.Series):
            return pd.DataFrame({"smoothed": obs, "smoothed_var": var})
        obs, var = np.asarray(obs), np.asarray(var)
        if obs.ndim == 1:
            return pd.DataFrame({"smoothed": obs, "smoothed_var": var})
        cols = pd.MultiIndex.from_product([range(obs.shape[1]), ["smoothed", "smoothed_var"]])
        return pd.DataFrame(np.stack([obs, var], axis=2).reshape(obs.shape[0], -1), columns=cols)


@dataclass(frozen=True, eq=False)
class KalmanResult:
    """The output of :meth:`KalmanFilter.filter` (time first throughout).

    Observation-space results (``innovations``, ``innovation_variance``,
    ``predicted_obs``, ``predicted_obs_variance``, ``filtered_obs``) are Series or
    DataFrames on the input's index when the input was pandas, arrays otherwise;
    state-space results are arrays. The (n, m, m) covariances are built when
    first read.

    Attributes
    ----------
    model : StateSpace
        The filtered model.
    loglike : float
        The exact Gaussian log-likelihood of the observed entries (missing
        entries are skipped; with ``init="diffuse"`` it includes the diffuse
        prior's large-variance terms).
    nobs : int
        The number of observed entries.
    predicted_mean : ndarray (n, m)
        ``x_{t|t-1}`` (zero-mean state), eq. (10).
    filtered_mean : ndarray (n, m)
        ``x_{t|t}``, eq. (13).
    predicted_cov : ndarray (n, m, m)
        ``V_{t|t-1}``, eq. (11).
    filtered_cov : ndarray (n, m, m)
        ``V_{t|t}``, eq. (14).
    innovations : (n,) or (n, k)
        ``e_t = y_t - H x_{t|t-1} - mean``; NaN where missing.
    innovation_cov : ndarray (n, k, k)
        ``S_t = H V_{t|t-1} H' + R`` (defined for missing entries too).
    innovation_variance : (n,) or (n, k)
        The diagonal of ``S_t``: the variance of each one-step prediction.
    predicted_obs : (n,) or (n, k)
        The one-step predictions ``H x_{t|t-1} + mean``, in the data's units.
    predicted_obs_variance : (n,) or (n, k)
        Their variances (the innovation variances).
    filtered_obs : (n,) or (n, k)
        ``H x_{t|t} + mean``.

    ``innovation_var`` and ``predicted_obs_var`` are deprecated old names of
    ``innovation_variance`` and ``predicted_obs_variance``.
    """

    model: StateSpace
    loglike: float
    nobs: int
    _run: object = field(repr=False)
    _j: int = field(repr=False)
    _meta: Labels = field(repr=False)
    _data: np.ndarray = field(repr=False)

    @classmethod
    def _from_run(cls, ss, run, j, meta, data) -> "KalmanResult":
        return cls(ss, float(run.loglike[j]), int(np.isfinite(data).sum()), run, j, meta, data)

    def __repr__(self) -> str:
        return (f"KalmanResult(n={self._meta.n}, k={self._meta.k}, m={self.model.k_states}, "
                f"nobs={self.nobs}, loglike={self.loglike:.6g})")

    # -- states (lazy) -----------------------------------------------------------------------
    @cached_property
    def _means(self):
        return self._run.means(self._j)

    @cached_property
    def _covs(self):
        return self._run.covs(self._j)

    @property
    def predicted_mean(self) -> np.ndarray:
        return self._means[0]

    @property
    def filtered_mean(self) -> np.ndarray:
        return self._means[1]

    @property
    def predicted_cov(self) -> np.ndarray:
        return self._covs[0]

    @property
    def filtered_cov(self) -> np.ndarray:
        return self._covs[1]

    # -- observation space -------------------------------------------------------------------
    @property
    def innovations(self):
        return self._meta.out(self._run.innov[self._j])

    @property
    def innovation_cov(self) -> np.ndarray:
        return self._run.S[self._j].copy()

    @property
    def innovation_variance(self):
        return self._meta.out(np.diagonal(self._run.S[self._j], axis1=1, axis2=2).copy())

    @property
    def predicted_obs(self):
        return self._meta.out(self._run.predicted_obs[self._j] + self.model.mean)

    @property
    def predicted_obs_variance(self):
        return self.innovation_variance

    innovation_var = renamed("innovation_variance")
    predicted_obs_var = renamed("predicted_obs_variance")

    @property
    def filtered_obs(self):
        return self._meta.out(self.filtered_mean @ self.model.H.T + self.model.mean)

    @property
    def index(self) -> pd.Index:
        """The input's index (a RangeIndex for array input)."""
        return self._meta.index if self._meta.index is not None else pd.RangeIndex(self._meta.n)

    def conf_int(self, alpha: float = 0.05):
        """Gaussian ``1 - alpha`` intervals of the one-step predictions (``predicted_obs``,
        ``predicted_obs_variance``), in the form of :meth:`Forecast.conf_int`."""
        return interval(self.predicted_obs, self.predicted_obs_variance, alpha)

    def to_frame(self) -> pd.DataFrame:
        """Observed, one-step predicted (with variance), innovation and filtered values.

        Columns ``observed, predicted, predicted_var, innovation, filtered``, or
        ``(channel, ...)`` when k > 1, on the input's index.
        """
        stats = {"observed": self._data,
                 "predicted": self._run.predicted_obs[self._j] + self.model.mean,
                 "predicted_var": np.diagonal(self._run.S[self._j], axis1=1, axis2=2),
                 "innovation": self._run.innov[self._j],
                 "filtered": self.filtered_mean @ self.model.H.T + self.model.mean}
        if self._meta.k == 1 and self._meta.ndim == 1:
            return pd.DataFrame({key: v[:, 0] for key, v in stats.items()}, index=self.index)
        names = self._meta.columns if self._meta.columns is not None else range(self._meta.k)
        data = np.stack(list(stats.values()), axis=2).reshape(self._meta.n, -1)
        cols = pd.MultiIndex.from_product([names, list(stats)])
        return pd.DataFrame(data, index=self.index, columns=cols)

    # -- forecast and smoother ---------------------------------------------------------------
    def forecast(self, steps: int) -> Forecast:
        """Predict the next ``steps`` observations from the last filtered state (eqs. 16-17).

        Returns a :class:`Forecast` with the mean and variance in observation
        space, in the data's units; its index continues the input's.

        Examples
        --------
        >>> import arkit
        >>> model = arkit.ARModel([0.9], sigma2=1.0, mean=5.0)
        >>> fc = arkit.KalmanFilter(model).filter([5.0, 6.0, 7.0]).forecast(2)
        >>> fc.mean.round(3), fc.variance.round(3)
        (array([6.8 , 6.62]), array([1.  , 1.81]))
        """
        steps = check_order(steps, "steps", minimum=1)
        run, j = self._run, self._j
        s = slice(j, j + 1)
        mean, cov = forecast_moments(run.F[s], run.GQG[s], run.H, run.R[s], run.x_last[s], run.P_last[s],
                                     steps)
        mean, cov = mean[0] + self.model.mean, cov[0]
        index = continue_index(self._meta.index, self._meta.n, steps)
        var = np.diagonal(cov, axis1=1, axis2=2).copy()
        return Forecast(self._meta.out(mean, index), self._meta.out(var, index), cov, index)

    def smooth(self) -> SmootherResult:
        """The Rauch-Tung-Striebel smoother: every state and observation given all the data.

        Returns
        -------
        SmootherResult
            ``smoothed_mean`` (n, m), ``smoothed_cov`` (n, m, m), and the
            observation-space ``smoothed_obs`` and ``smoothed_obs_variance`` in the
            data's units.

        Examples
        --------
        >>> import numpy as np, arkit
        >>> model = arkit.ARModel([0.9], sigma2=1.0)
        >>> sm = arkit.KalmanFilter(model).filter([1.0, np.nan, 1.0]).smooth()
        >>> sm.smoothed_obs.round(4), sm.smoothed_obs_variance.round(4)
        (array([1.    , 0.9945, 1.    ]), array([0.    , 0.5525, 0.    ]))
        """
        xs, Vs = self._run.smooth(self._j)
        H, R = self.model.H, self.model.R
        obs = xs @ H.T + self.model.mean
        var = np.diagonal(H @ Vs @ H.T + R, axis1=1, axis2=2).copy()
        var = np.maximum(var, 0.0)
        return SmootherResult(xs, Vs, self._meta.out(obs), self._meta.out(var))


@dataclass(frozen=True, eq=False)
class BatchResult:
    """The output of :func:`filter_batch`: one filter per column, computed together.

    Index a ``BatchResult`` by position or column name for that column's full
    :class:`KalmanResult` (states, covariances, smoother), built on demand.

    Attributes
    ----------
    models : tuple of StateSpace
        One model per column.
    loglike : ndarray or Series (c,)
        Each column's log-likelihood (a Series on the columns for DataFrame input).
    predicted_obs : (n, c) array or DataFrame
        One-step predictions, in the data's units.
    predicted_obs_variance : (n, c) array or DataFrame
        Their variances (``predicted_obs_var`` is its deprecated old name).
    innovations : (n, c) array or DataFrame
        The innovations, NaN where missing.
    """

    models: tuple
    _run: object = field(repr=False)
    _meta: Labels = field(repr=False)
    _data: np.ndarray = field(repr=False)

    def __len__(self) -> int:
        return len(self.models)

    def __repr__(self) -> str:
        return f"BatchResult(series={len(self)}, n={self._meta.n})"

    def _position(self, key) -> int:
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            if not -len(self) <= key < len(self):
                raise ArkitValueError(f"series index {key} out of range for {len(self)} series")
            return int(key) % len(self)
        if self._meta.columns is not None and key in self._meta.columns:
            return int(self._meta.columns.get_loc(key))
        raise UnknownNameError(f"no series {key!r}; the columns are {list(self._columns)}")

    @property
    def _columns(self) -> pd.Index:
        return self._meta.columns if self._meta.columns is not None else pd.RangeIndex(len(self))

    def __getitem__(self, key) -> KalmanResult:
        j = self._position(key)
        name = self._columns[j]
        meta = Labels(self._meta.n, 1, 1, self._meta.index, None, name)
        return KalmanResult._from_run(self.models[j], self._run, j, meta, self._data[:, j:j + 1])

    def __iter__(self):
        return (self[j] for j in range(len(self)))

    def _frame(self, arr: np.ndarray, index=None):
        if self._meta.index is None:
            return arr
        return pd.DataFrame(arr, index=self._meta.index if index is None else index, columns=self._columns)

    @property
    def loglike(self):
        ll = np.asarray(self._run.loglike, dtype=float).copy()
        return pd.Series(ll, index=self._columns, name="loglike") if self._meta.index is not None else ll

    @property
    def predicted_obs(self):
        mean = np.array([ss.mean[0] for ss in self.models])
        return self._frame(self._run.predicted_obs[:, :, 0].T + mean)

    @property
    def predicted_obs_variance(self):
        return self._frame(self._run.S[:, :, 0, 0].T.copy())

    predicted_obs_var = renamed("predicted_obs_variance")

    @property
    def innovations(self):
        return self._frame(self._run.innov[:, :, 0].T.copy())

    def forecast(self, steps: int) -> Forecast:
        """Every column's forecast (eqs. 16-17), as one :class:`Forecast` with c channels.

        The columns are independent, so ``cov`` is diagonal in the channels.
        """
        steps = check_order(steps, "steps", minimum=1)
        run = self._run
        mean, cov = forecast_moments(run.F, run.GQG, run.H, run.R, run.x_last, run.P_last, steps)
        mu = np.array([ss.mean[0] for ss in self.models])
        mean = mean[:, :, 0].T + mu
        var = cov[:, :, 0, 0].T.copy()
        index = continue_index(self._meta.index, self._meta.n, steps)
        c = len(self)
        full = np.zeros((steps, c, c))
        full[:, np.arange(c), np.arange(c)] = var
        return Forecast(self._frame(mean, index), self._frame(var, index), full, index)
