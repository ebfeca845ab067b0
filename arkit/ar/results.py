"""``ARFit``: the result of :func:`arkit.fit_ar`.

The fit itself (order, coefficients, variance, model) is computed by ``fit_ar``;
everything derived from it -- the per-order criteria table, residuals, standard
errors, tables -- is built on first access and then kept (``cached_property``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pandas as pd

from .criteria import criteria_table
from .model import ARModel

__all__ = ["ARFit"]


@dataclass(frozen=True, eq=False)
class ARFit:
    """The result of :func:`fit_ar`.

    Attributes
    ----------
    order : int
        The selected (or given) order p.
    coef : ndarray
        ``a_1..a_p``, paper's sign: ``y_n = sum a_i y_{n-i} + v_n``.
    sigma2 : float
        The innovation variance at order p (levinson: ``v_p``; burg: ``v_p`` of the
        chosen ``var_method``; lsq: ``RSS / (n - p)`` of the final refit).
    mean : float
        The mean subtracted before fitting (0 with ``demean=False``).
    method : str
        ``"levinson"``, ``"lsq"`` or ``"burg"``.
    reflection : ndarray
        ``k_1..k_p``, the PARCOR coefficients (for lsq: the last coefficient of
        each nested fit on the common sample).
    criterion : str
        The criterion the order was selected by (``None`` when the order was given).
    nobs : int
        The ``n`` that enters the criteria.
    model : ARModel
        The fitted model, with its mean.
    criteria : DataFrame
        Indexed by order 0..max_order: ``sigma2, aic, bic, fpe, aicc`` (built on
        first access).
    resid : ndarray or Series
        One-step residuals ``y_t - mean - sum a_i (y_{t-i} - mean)``, ``t >= p``
        (built on first access).
    """

    order: int
    coef: np.ndarray
    sigma2: float
    mean: float
    method: str
    reflection: np.ndarray
    criterion: str | None
    nobs: int
    model: ARModel
    _path_sigma2: np.ndarray = field(repr=False)  # orders 0..M, in units of the data / _scale
    _scaled: np.ndarray = field(repr=False)    # (y - mean) / _scale, read-only
    _scale: float = field(default=1.0, repr=False)
    _index: pd.Index | None = field(default=None, repr=False)
    _name: object = field(default=None, repr=False)

    @property
    def is_stable(self) -> bool:
        """Whether the fitted model is stationary (all roots inside the unit circle)."""
        return self.model.is_stable

    @cached_property
    def criteria(self) -> pd.DataFrame:
        """Every order's ``sigma2, aic, bic, fpe, aicc`` (index ``order``, 0..max_order)."""
        return criteria_table(self._path_sigma2, self.nobs, self._scale)

    @cached_property
    def resid(self) -> np.ndarray | pd.Series:
        """One-step residuals for ``t >= p``: an FIR filter of the demeaned data."""
        x = self._scaled
        r = (np.convolve(x, np.r_[1.0, -self.coef], mode="valid") if self.order else x.copy()) * self._scale
        if self._index is not None:
            return pd.Series(r, index=self._index[self.order:], name=self._name)
        return r

    # -- statsmodels / R names ---------------------------------------------------------------
    def _info(self, name: str) -> float:
        return float(self.criteria[name].iloc[self.order])

    @property
    def aic(self) -> float:
        """``n log v_p + 2p`` at the fitted order (R's ``ar()`` convention; see :mod:`arkit.ar.criteria`)."""
        return self._info("aic")

    @property
    def bic(self) -> float:
        """``n log v_p + p log n``."""
        return self._info("bic")

    @property
    def aicc(self) -> float:
        """The AIC with Hurvich and Tsai's small-sample correction."""
        return self._info("aicc")

    @property
    def fpe(self) -> float:
        """Akaike's final prediction error ``v_p (n + p) / (n - p)``."""
        return self._info("fpe")

    @property
    def hqic(self) -> float:
        """Hannan-Quinn: ``n log v_p + 2p log log n`` (same constants dropped as the AIC)."""
        n = float(self.nobs)
        logv = np.log(self._path_sigma2[self.order]) + 2.0 * np.log(self._scale)
        return float(n * logv + 2.0 * self.order * np.log(np.log(n)))

    @property
    def param_names(self) -> list[str]:
        """``["ar.L1", ..., "ar.Lp"]``, as statsmodels names AR lags."""
        return [f"ar.L{i}" for i in range(1, self.order + 1)]

    def _out(self, values: np.ndarray, name=None):
        """A Series on the parameter names when the data were pandas, else the array."""
        return pd.Series(values, index=self.param_names, name=name) if self._index is not None else values

    @property
    def params(self):
        """The coefficients ``a_1..a_p``: a Series named ``ar.L1..`` for pandas input, else ``coef``."""
        return self._out(self.coef.copy(), self._name)

    @cached_property
    def _cov(self) -> np.ndarray:
        from .inference import coefficient_cov

        return coefficient_cov(self)

    def cov_params(self):
        """The asymptotic covariance of the coefficients (see :attr:`bse`)."""
        cov = self._cov.copy()
        return pd.DataFrame(cov, index=self.param_names, columns=self.param_names) if self._index is not None \
            else cov

    @property
    def bse(self):
        """Asymptotic standard errors of the coefficients.

        * levinson and burg: R's ``asy.var.coef``, ``var.pred / n * T_p^{-1}`` with
          ``T_p`` the Toeplitz matrix of the biased sample autocovariances
          ``r_0..r_{p-1}`` and ``var.pred`` R's reported innovation variance
          (Yule-Walker: ``v_p n / (n - p - 1)``; Burg: ``v_p``);
        * lsq: the OLS standard errors of statsmodels ``AutoReg(trend="n")``,
          ``sigma2 (X'X)^{-1}`` with ``sigma2 = RSS / (n - p)``.
        """
        return self._out(np.sqrt(np.diag(self._cov)), "bse")

    @property
    def tvalues(self):
        """``params / bse`` (z statistics)."""
        return self._out(self.coef / np.sqrt(np.diag(self._cov)), "tvalues")

    @property
    def pvalues(self):
        """Two-sided normal p-values of :attr:`tvalues`."""
        from math import erfc, sqrt

        z = np.abs(self.coef / np.sqrt(np.diag(self._cov)))
        return self._out(np.array([erfc(v / sqrt(2.0)) for v in z]), "pvalues")

    def conf_int(self, alpha: float = 0.05):
        """Normal ``1 - alpha`` intervals of the coefficients: ``params -/+ z bse``.

        A DataFrame with columns ``lower``, ``upper`` on the parameter names for
        pandas input, else an array of shape (p, 2), lower bound first.
        """
        from .._validate import two_sided_z

        z = two_sided_z(alpha)
        se = np.sqrt(np.diag(self._cov))
        out = np.column_stack([self.coef - z * se, self.coef + z * se])
        return pd.DataFrame(out, index=self.param_names, columns=["lower", "upper"]) if self._index is not None \
            else out

    @property
    def fittedvalues(self):
        """One-step in-sample predictions ``mean + sum a_i (y_{t-i} - mean)``, ``t >= p``."""
        y = self._scaled[self.order:] * self._scale + self.mean
        r = self.resid
        if isinstance(r, pd.Series):
            return pd.Series(y - r.to_numpy(), index=r.index, name=self._name)
        return y - r

    @property
    def data(self):
        """The fitted series, in its units (a Series for pandas input)."""
        y = self._scaled * self._scale + self.mean
        return pd.Series(y, index=self._index, name=self._name) if self._index is not None else y

    def to_statespace(self):
        """The companion form of :attr:`model` (eqs. 5-9)."""
        return self.model.to_statespace()

    def forecast(self, steps: int = 1):
        """Forecast ``steps`` ahead through the Kalman filter (eqs. 10-17), from the end of the data.

        Returns the :class:`arkit.Forecast` of ``KalmanFilter(fit).filter(data).forecast(steps)``:
        its index continues the data's.

        Examples
        --------
        >>> from arkit import fit_ar
        >>> fit = fit_ar(ARModel([0.6], 1.0, mean=2.0).simulate(400, seed=3), order=1)
        >>> fc = fit.forecast(3)
        >>> fc.mean.shape, bool(fc.variance[0] < fc.variance[2])
        ((3,), True)
        """
        from .inference import kalman_forecast

        return kalman_forecast(self, steps)

    def predict(self, start=None, end=None):
        """In-sample one-step predictions from ``start``, then forecasts up to ``end``.

        ``start`` and ``end`` are positions (or labels of a pandas index; ``end``
        may lie beyond the data, as in statsmodels' ``AutoReg.predict``). Defaults:
        ``start = p`` (the first row with a full history), ``end = n - 1``. The
        predictions come from one Kalman filter run (its one-step predictions),
        the part beyond the data from its forecast; returns a :class:`arkit.Forecast`.
        """
        from .inference import kalman_predict

        return kalman_predict(self, start, end)

    def ljung_box(self, lags: int = 10, model_df: int = 0) -> pd.DataFrame:
        """Ljung-Box tests of the residuals at lags ``1..lags`` (columns ``lb_stat``, ``lb_pvalue``)."""
        from .diagnostics import ljung_box

        return ljung_box(np.asarray(self.resid, dtype=float), lags, model_df)

    def plot_diagnostics(self, lags: int = 20, fig=None):
        """Residuals, their ACF, a normal Q-Q plot and Ljung-Box p-values, in one figure (matplotlib)."""
        from .diagnostics import plot_diagnostics

        return plot_diagnostics(self, lags, fig)

    # -- display -------------------------------------------------------------------------
    def __repr__(self) -> str:
        head = ", ".join(f"{v:.4g}" for v in self.coef[:6]) + (", ..." if self.order > 6 else "")
        how = f"chosen by {self.criterion.upper()} over 0..{len(self._path_sigma2) - 1}" if self.criterion \
            else "given"
        at_max = " (the search maximum)" if self.criterion and self.order == len(self._path_sigma2) - 1 \
            and self.order > 0 else ""
        return (f"ARFit(method={self.method!r}, order={self.order}, nobs={self.nobs})\n"
                f"  order {how}{at_max}\n"
                f"  coef  [{head}]\n"
                f"  sigma2={self.sigma2:.6g}  mean={self.mean:.6g}  aic={self.aic:.6g}  stable={self.is_stable}")

    def _repr_html_(self) -> str:
        return self.summary().as_html()

    def summary(self, alpha: float = 0.05):
        """A :class:`~arkit.ar._summary.Summary`: facts, coefficients with standard errors, criteria.

        Examples
        --------
        >>> import numpy as np
        >>> from arkit import fit_ar
        >>> fit = fit_ar(ARModel([0.6], 1.0).simulate(500, seed=1), order=1)
        >>> print(fit.summary().splitlines()[0])
        AR(1) fit by burg
        """
        from ._summary import Summary

        info = {"method": self.method, "order": self.order, "nobs": self.nobs, "mean": self.mean,
                "sigma2": self.sigma2, "aic": self.aic, "bic": self.bic, "aicc": self.aicc, "hqic": self.hqic,
                "stable": self.is_stable}
        if self.criterion:
            M = len(self._path_sigma2) - 1
            info["order chosen by"] = (f"{self.criterion.upper()} over 0..{M}"
                                       + (" -- at the search maximum: try a larger max_order" if self.order == M
                                          and M > 0 else ""))
        tables = {}
        if self.order:
            ci = np.asarray(self.conf_int(alpha))
            lo, hi = f"[{alpha / 2:g}", f"{1 - alpha / 2:g}]"
            se = np.sqrt(np.diag(self._cov))
            tables["coefficients"] = pd.DataFrame(
                {"coef": self.coef, "std err": se, "z": self.coef / se, "P>|z|": np.asarray(self.pvalues),
                 lo: ci[:, 0], hi: ci[:, 1], "reflection": self.reflection}, index=self.param_names)
        tables["criteria by order"] = self.criteria
        notes = ("Criteria drop the likelihood's constants (n log v_k + penalty), as R's ar(); compare them "
                 "across orders of one estimator, not across estimators.",)
        return Summary.build(f"AR({self.order}) fit by {self.method}", info, tables, notes)
