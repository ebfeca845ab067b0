"""``fit_var``: the three VAR estimators behind one interface, as ``fit_ar`` is for one channel."""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._validate import (as_frame_2d, check_flag, check_not_constant, check_option, check_order, check_positive,
                         unit_scale)
from ..ar.criteria import select
from ..ar.fit import METHODS, default_max_order, warn_if_unreliable
from ..errors import (
    ArkitValueError,
    CollinearChannelsError,
    IllConditionedWarning,
    InsufficientDataError,
    OrderError,
)
from ._path import VAROrderPath
from .burg import nuttall_strand_path
from .criteria import var_criteria_table
from .lsq import var_lsq_path, var_residuals
from .model import VARModel
from .whittle import acov_matrices, whittle_path

__all__ = ["VARFit", "fit_var", "default_var_max_order", "max_var_order"]

log = logging.getLogger(__name__)

CRITERIA = {"aic": "aic", "bic": "bic", "sc": "bic", "sic": "bic", "hq": "hq", "hqic": "hq", "fpe": "fpe", "aicc": "aicc"}

#: The correlation matrix of the channels is singular (an error) below this smallest
#: eigenvalue, and nearly so (a warning) below the next; the real CMU walk's 12
#: right-side channels have 4e-5.
COLLINEAR_ERROR = 1e-10
COLLINEAR_WARN = 1e-6


def max_var_order(n: int, k: int, method: str) -> int:
    """The largest order ``n`` samples of ``k`` channels support (``-1``: not even order 0).

    * lsq: each equation fits ``k M`` coefficients on the ``n - M`` rows after the
      largest lag, and the residual covariance needs ``k`` more rows:
      ``n - M - k M >= k`` (statsmodels' ``max_estimable``; ``(n - 1) // 2`` for k = 1).
    * levinson, burg: ``n - 1`` for one channel (as ``fit_ar``); for ``k > 1``
      ``n - k (M + 1) >= 1``, which keeps the block-Toeplitz matrix of full rank and
      R's small-sample factor ``n / (n - k (M + 1))`` finite.

    Examples
    --------
    >>> max_var_order(60, 12, "lsq"), max_var_order(60, 12, "burg"), max_var_order(343, 1, "burg")
    (3, 3, 342)
    """
    n = check_order(n, "n", minimum=1)
    k = check_order(k, "k", minimum=1)
    method = check_option(method, "method", METHODS)
    if method == "lsq":
        return (n - k) // (k + 1)
    return n - 1 if k == 1 else (n - 1) // k - 1


def default_var_max_order(n: int, k: int, method: str) -> int:
    """R's ``min(n - 1, floor(10 log10 n))``, capped by :func:`max_var_order`.

    Examples
    --------
    >>> default_var_max_order(343, 4, "levinson"), default_var_max_order(60, 12, "lsq")
    (25, 3)
    """
    return min(default_max_order(n), max_var_order(n, k, method))


@dataclass(frozen=True, eq=False)
class VARFit:
    """The result of :func:`fit_var`.

    Attributes
    ----------
    order : int
        The selected (or given) order p.
    coef : ndarray, shape (p, k, k)
        ``coef[i]`` is ``A_{i+1}`` of ``y_n = sum_i A_i y_{n-i} + v_n`` (row = equation).
    sigma2 : ndarray, shape (k, k)
        The innovation covariance at order p (``sigma`` before, deprecated), the one that enters the criteria
        and the model: levinson, burg: the recursion's ``V_p``; lsq: the
        maximum-likelihood ``RSS / T`` of the final refit on its ``T = n - p`` rows.
    sigma_df : ndarray, shape (k, k)
        The small-sample-corrected covariance: lsq: ``RSS / (T - k p)``,
        statsmodels' ``VARResults.sigma_u`` (with ridge, ``T - df``); levinson, burg:
        ``V_p n / (n - k (p + 1))``, R's ``ar()$var.pred``.
    mean : ndarray, shape (k,)
        The means subtracted before fitting (zeros with ``demean=False``).
    method : str
        ``"levinson"``, ``"lsq"`` or ``"burg"``.
    reflection : ndarray, shape (p, k, k)
        ``K_1..K_p``: the last coefficient matrix of each order's model (R's ``partialacf``).
    criteria : DataFrame
        Indexed by order 0..max_order: ``logdet, nparams, aic, bic, hq, fpe, aicc``.
    criterion : str or None
        The criterion the order was selected by (``None`` when it was given).
    nobs : int
        The ``n`` of the criteria (series length; lsq: the common sample's rows).
    shrinkage : float
        The ridge parameter (lsq only; 0 for a plain fit).
    channels : tuple
        The channel names (the DataFrame's columns, else 0..k-1).
    model : VARModel
        The fitted model, with its mean.
    resid : ndarray or DataFrame, shape (n - p, k)
        One-step residuals for ``t >= p``.
    """

    order: int
    coef: np.ndarray
    sigma2: np.ndarray
    sigma_df: np.ndarray
    mean: np.ndarray
    method: str
    reflection: np.ndarray
    criteria: pd.DataFrame
    criterion: str | None
    nobs: int
    shrinkage: float
    channels: tuple
    model: VARModel
    resid: np.ndarray | pd.DataFrame
    _data: object = field(default=None, repr=False)  # the fitted frame or array, for forecast()

    @property
    def k(self) -> int:
        """The number of channels."""
        return self.model.k

    @property
    def is_stable(self) -> bool:
        """Whether the fitted model is stationary (all roots inside the unit circle)."""
        return self.model.is_stable

    @property
    def coef_frame(self) -> pd.DataFrame:
        """``coef`` as a DataFrame: rows ``(lag, equation)``, columns the regressor channel.

        Examples
        --------
        >>> import numpy as np, pandas as pd
        >>> Y = VARModel(0.5 * np.eye(2)[None], np.eye(2)).simulate(500, seed=0)
        >>> lag, channel = fit_var(pd.DataFrame(Y, columns=["hip", "knee"]), order=1).coef_frame.index[0]
        >>> int(lag), channel
        (1, 'hip')
        """
        p, k = self.order, self.k
        index = pd.MultiIndex.from_product([range(1, p + 1), list(self.channels)], names=["lag", "equation"])
        return pd.DataFrame(self.coef.reshape(p * k, k), index=index,
                            columns=pd.Index(list(self.channels), name="regressor"))

    @property
    def sigma_frame(self) -> pd.DataFrame:
        """``sigma`` with the channel names on both axes."""
        names = list(self.channels)
        return pd.DataFrame(self.sigma2, index=names, columns=names)

    # -- statsmodels / R names ---------------------------------------------------------------
    @property
    def sigma(self) -> np.ndarray:
        """Deprecated: the old name of :attr:`sigma2` (one name for the innovation variance, as ARFit)."""
        import warnings

        warnings.warn("VARFit.sigma is deprecated and will be removed in the next release; use "
                      "VARFit.sigma2 (the name ARFit uses)", DeprecationWarning, stacklevel=2)
        return self.sigma2

    def _info(self, name: str) -> float:
        return float(self.criteria[name].iloc[self.order])

    @property
    def aic(self) -> float:
        """R's ``n log det sigma_p + 2 k^2 p`` at the fitted order."""
        return self._info("aic")

    @property
    def bic(self) -> float:
        return self._info("bic")

    @property
    def hqic(self) -> float:
        return self._info("hq")

    @property
    def fpe(self) -> float:
        return self._info("fpe")

    @property
    def aicc(self) -> float:
        return self._info("aicc")

    @property
    def params(self) -> pd.DataFrame:
        """The coefficients as statsmodels' ``VARResults.params`` (no intercept): rows
        ``L{lag}.{regressor}``, one column per equation."""
        names = [str(c) for c in self.channels]
        rows = [f"L{i}.{c}" for i in range(1, self.order + 1) for c in names]
        data = self.coef.transpose(0, 2, 1).reshape(self.order * self.k, self.k)
        return pd.DataFrame(data, index=rows, columns=list(self.channels))

    def forecast(self, steps: int = 1):
        """Forecast ``steps`` ahead through the Kalman filter (eqs. 10-17), from the end of the data.

        Returns the :class:`arkit.Forecast` of ``KalmanFilter(fit.model).filter(data).forecast(steps)``
        (the filter is a layer above the estimators: it is reached through the public top level).
        """
        import arkit

        return arkit.KalmanFilter(self.model).filter(self._data).forecast(steps)

    def __repr__(self) -> str:
        how = f"chosen by {self.criterion.upper()} over 0..{len(self.criteria) - 1}" if self.criterion else "given"
        at_max = " (the search maximum)" if self.criterion and self.order == len(self.criteria) - 1 \
            and self.order > 0 else ""
        names = ", ".join(map(str, self.channels[:6])) + (", ..." if self.k > 6 else "")
        return (f"VARFit(method={self.method!r}, order={self.order}, k={self.k}, nobs={self.nobs})\n"
                f"  order {how}{at_max}\n"
                f"  channels [{names}]\n"
                f"  aic={self.aic:.6g}  stable={self.is_stable}  "
                f"max |root|={np.abs(self.model.roots).max(initial=0.0):.4f}")

    def _repr_html_(self) -> str:
        return self.summary().as_html()

    def summary(self):
        """A :class:`~arkit.ar._summary.Summary` (text, HTML) of the fit.

        Examples
        --------
        >>> import numpy as np
        >>> Y = VARModel(0.5 * np.eye(2)[None], np.eye(2)).simulate(500, seed=0)
        >>> print(fit_var(Y, method="lsq", max_order=4).summary().splitlines()[0])
        VAR(1) in 2 channels, fit by lsq
        """
        from ..ar._summary import Summary

        title = (f"VAR({self.order}) in {self.k} channels, fit by {self.method}"
                 + (f" (ridge shrinkage {self.shrinkage:g})" if self.shrinkage else ""))
        info = {"method": self.method, "order": self.order, "channels": self.k, "nobs": self.nobs,
                "aic": self.aic, "bic": self.bic, "hqic": self.hqic, "stable": self.is_stable,
                "max |root|": float(np.abs(self.model.roots).max(initial=0.0))}
        if self.criterion:
            M = len(self.criteria) - 1
            info["order chosen by"] = (f"{self.criterion.upper()} over 0..{M}"
                                       + (" -- at the search maximum" if self.order == M and M > 0 else ""))
        tables = {"mean": pd.DataFrame({"mean": self.mean}, index=list(self.channels))}
        if self.order:
            tables["coefficients A_i (row = equation)"] = self.coef_frame
        tables["innovation covariance sigma2"] = self.sigma_frame
        tables["criteria by order"] = self.criteria
        return Summary.build(title, info, tables)


def _readonly(X: np.ndarray) -> np.ndarray:
    X = np.array(X, dtype=float)
    X.flags.writeable = False
    return X


def _check_orders(n: int, k: int, method: str, order: int | None, max_order: int | None) -> int:
    """Resolve max_order and refuse orders the data cannot support."""
    if n < k + 1 or n < 2:
        raise InsufficientDataError(f"frame: need more samples than channels to fit a VAR: got n={n} samples "
                                    f"of k={k} channels (at least {max(k + 1, 2)})")
    cap = max_var_order(n, k, method)
    given = max_order is not None
    if max_order is None:
        max_order = order if order is not None else min(default_max_order(n), cap)
    if order is not None and order > max_order:
        raise OrderError(f"order={order} is larger than max_order={max_order}")
    if max_order > cap:
        what = "max_order" if given or order is None else "order"
        if method == "lsq":
            need = (k + 1) * max_order + k
            why = (f"each equation fits k*{what} = {k * max_order} coefficients on the rows after the "
                   f"largest lag, and the noise covariance needs {k} more rows")
        elif k == 1:
            raise OrderError(f"{what}={max_order} must be less than the series length n={n}")
        else:
            need = k * (max_order + 1) + 1
            why = "the block-Toeplitz autocovariance matrix of that order must have full rank"
        raise InsufficientDataError(f"{method} with {what}={max_order} in k={k} channels needs at "
                                    f"least {need} samples ({why}); got n={n}. The largest order "
                                    f"these data support is {cap}")
    return max_order


def _check_channels(X: np.ndarray, names: list) -> None:
    """Linearly dependent channels are errors; nearly dependent ones a warning."""
    if X.shape[1] < 2:
        return
    Xc = X - X.mean(axis=0)
    C = np.corrcoef(Xc, rowvar=False)
    w, U = np.linalg.eigh(C)
    if w[0] >= COLLINEAR_WARN:
        return
    v = np.abs(U[:, 0])
    involved = [names[j] for j in np.flatnonzero(v >= 0.1 * v.max())]
    if w[0] < COLLINEAR_ERROR:
        raise CollinearChannelsError(
            f"the channels {involved} are linearly dependent (the smallest eigenvalue of their "
            f"correlation matrix is {w[0]:.2g}): a duplicated channel, or one that is a combination "
            "of others. Drop one of them before fitting a VAR")
    warnings.warn(
        f"the channels {involved} are nearly collinear (the smallest eigenvalue of the correlation "
        f"matrix is {w[0]:.2g}): the VAR noise covariance is nearly singular and its coefficients "
        "poorly determined. Consider dropping a channel, or method='lsq' with shrinkage > 0",
        IllConditionedWarning, stacklevel=3)


def _path(Xc: np.ndarray, method: str, M: int, shrinkage: float, scale: np.ndarray) -> VAROrderPath:
    if method == "levinson":
        return whittle_path(Xc, M)
    if method == "burg":
        return nuttall_strand_path(Xc, M)
    return var_lsq_path(Xc, M, shrinkage, scale)


def fit_var(frame, order: int | None = None, *, method: str = "burg", max_order: int | None = None,
            criterion: str = "aic", demean: bool = True, shrinkage: float = 0.0) -> VARFit:
    """Fit a vector AR model by Whittle (multivariate Yule-Walker), least squares or Nuttall-Strand Burg.

    The conventions are those of :func:`arkit.fit_ar`: the sample means are removed
    and no intercept is fitted; every order ``0..max_order`` comes from one pass;
    lsq selects on the common sample (the rows after ``max_order``) and refits the
    chosen order on all the rows after it. With one channel the result equals
    ``fit_ar``'s.

    Parameters
    ----------
    frame : DataFrame or array-like, shape (n, k)
        Finite, non-constant, linearly independent channels (time along rows).
    order : int, optional
        A fixed order. With ``None`` the order minimising ``criterion`` over
        ``0..max_order`` is chosen (the global minimum; the smallest order on ties).
    method : {"burg", "levinson", "lsq"}
        Aliases: ``"parcor"``; ``"yule-walker"``, ``"yw"``; ``"ols"``.
    max_order : int, optional
        Largest order considered. Default: R's ``min(n - 1, floor(10 log10 n))``,
        capped by what the data support (:func:`max_var_order`); with a fixed
        ``order``, that order. On short seeds a small cap is the first defence
        against overfitting: a VAR has ``k^2`` coefficients per lag.
    criterion : {"aic", "bic", "hq", "fpe", "aicc"}
        ``aic = n log det Sigma_p + 2 k^2 p``; see :mod:`arkit.var.criteria`.
        Aliases ``"sc"`` (bic) and ``"hqic"`` (hq). On short seeds of many channels
        only ``"aicc"`` (Hurvich and Tsai's vector AICc) resists the largest order.
    demean : bool
        Subtract the sample means first.
    shrinkage : float
        lsq only: ridge toward zero on standardised lags, adding ``shrinkage`` to
        the diagonal of the lagged correlation matrix (penalty ``shrinkage * T *
        var(channel)`` per coefficient). The criteria then count the effective
        degrees of freedom ``tr(hat matrix)`` instead of ``k p`` per equation.
        Values around 0.01-0.1 tame short, persistent seeds.

    Returns
    -------
    VARFit

    Raises
    ------
    NonFiniteError, ConstantSeriesError, CollinearChannelsError, InsufficientDataError,
    OrderError, UnknownOptionError
        On bad input (all are ``ValueError``).

    Examples
    --------
    >>> import numpy as np
    >>> A1 = np.array([[0.5, 0.2], [-0.3, 0.6]])
    >>> Y = VARModel(A1[None], np.eye(2)).simulate(5000, seed=0)
    >>> fit = fit_var(Y, method="lsq", criterion="bic")
    >>> fit.order, np.round(fit.coef[0], 1)
    (1, array([[ 0.5,  0.2],
           [-0.3,  0.6]]))
    """
    X, df_in = as_frame_2d(frame, "frame")
    method = check_option(method, "method", METHODS)
    criterion = check_option(criterion, "criterion", CRITERIA)
    order = check_order(order, "order", allow_none=True)
    max_order = check_order(max_order, "max_order", allow_none=True)
    shrinkage = check_positive(shrinkage, "shrinkage")
    if shrinkage and method != "lsq":
        raise ArkitValueError(f"shrinkage is implemented for method='lsq' only, got method={method!r} "
                              "(levinson and burg are stable by construction; use lsq to shrink)")
    n, k = X.shape
    names = list(df_in.columns) if df_in is not None else list(range(k))
    demean = check_flag(demean, "demean")
    M = _check_orders(n, k, method, order, max_order)
    for j, name in enumerate(names):
        check_not_constant(X[:, j], f"channel {name!r}")
    mu = X.mean(axis=0) if demean else np.zeros(k)
    # estimate on channels divided by their largest magnitudes d (as fit_ar does), so that
    # products and determinants neither overflow nor underflow: y = D z gives A_i = D B_i D^-1
    # and Sigma = D S D, with S and B_i the estimates on z
    Xs, d = unit_scale((X - mu).T.copy(), "frame")
    Xs, d = Xs.T.copy(), d[:, 0]
    _check_channels(Xs, names)
    scale = Xs.var(axis=0)
    path = _path(Xs, method, M, shrinkage, scale)
    # every criterion of the scaled fit differs from the unscaled one by the same constant
    # (logdet by 2 sum log d), so the orders compare the same way
    table_s = var_criteria_table(path.sigma, path.nobs, path.df)
    table = var_criteria_table(path.sigma, path.nobs, path.df, log_scale=2.0 * np.log(d).sum())
    p = order if order is not None else select(table_s[criterion].to_numpy())
    DD = np.outer(d, d)
    if method == "lsq":
        final = var_lsq_path(Xs, p, shrinkage, scale) if p != M else path
        coef = final.coef[p, :p].copy()
        resid = var_residuals(Xs, coef)
        T = n - p
        sigma = resid.T @ resid / T * DD
        sigma_df = sigma * T / (T - final.df[p])
    else:
        coef = path.coef[p, :p].copy()
        sigma = path.sigma[p] * DD
        resid = var_residuals(Xs, coef)
        denom = n - k * (p + 1)
        sigma_df = sigma * n / denom if denom > 0 else np.full((k, k), np.inf)
    ratio = d[:, None] / d[None, :]
    coef, resid = coef * ratio, resid * d
    model = VARModel(coef, sigma, mu)
    _warn_about(method, Xs, p, n, model)
    if df_in is not None:
        resid = pd.DataFrame(resid, index=df_in.index[p:], columns=df_in.columns)
    log.debug("fit_var: method=%s k=%d order=%d logdet=%g", method, k, p, table["logdet"].iloc[p])
    return VARFit(order=p, coef=model.coef, sigma2=model.sigma, sigma_df=sigma_df, mean=model.mean,
                  method=method, reflection=path.reflection[:p] * ratio, criteria=table,
                  criterion=None if order is not None else criterion, nobs=path.nobs,
                  shrinkage=shrinkage, channels=tuple(names), model=model, resid=resid,
                  _data=df_in if df_in is not None else _readonly(X))


def _warn_about(method: str, Xc: np.ndarray, p: int, n: int, model: VARModel) -> None:
    def block_toeplitz() -> np.ndarray:
        k = Xc.shape[1]
        G = acov_matrices(Xc, p - 1)
        T = np.empty((p * k, p * k))
        for i in range(p):
            for j in range(p):
                T[i * k : (i + 1) * k, j * k : (j + 1) * k] = G[j - i] if j >= i else G[i - j].T
        return T

    warn_if_unreliable(method, "VAR", block_toeplitz, p, n, np.asarray(model.roots))