"""``fit_ar`` and ``select_order``: the three estimators behind one interface."""

from __future__ import annotations

import logging
import warnings
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._validate import as_series_1d, check_flag, check_not_constant, check_option, check_order, unit_scale
from ..errors import (InsufficientDataError, IllConditionedWarning, OrderError, UnknownOptionError,
                      UnstableModelWarning)
from ._path import OrderPath
from .burg import burg_path
from .criteria import CRITERIA, criteria_table, select
from .levinson import levinson_path
from .lsq import lsq_fit, lsq_path
from .model import ARModel

__all__ = ["ARFit", "fit_ar", "select_order", "default_max_order", "METHODS"]

log = logging.getLogger(__name__)

METHODS = {
    "levinson": "levinson", "yule-walker": "levinson", "yule_walker": "levinson", "yw": "levinson",
    "lsq": "lsq", "ols": "lsq", "least-squares": "lsq",
    "burg": "burg", "parcor": "burg",
}
_CRITERIA = {c: c for c in CRITERIA}

#: Yule-Walker is flagged when ``cond(T_p) * p / n`` exceeds this, where
#: ``T_p`` is the p x p Toeplitz matrix of sample autocovariances and ``p / n``
#: the relative size of the biased autocovariance's taper, the perturbation that
#: the condition number amplifies. Measured on synthetic AR(4) and AR(8) models
#: (docs/conventions.md): above 8 the Yule-Walker coefficients were off by 25% to
#: over 100% of their size, below it by at most 8%, while Burg's stayed within 3%.
YW_BIAS_THRESHOLD = 8.0


def default_max_order(n: int) -> int:
    """R's default ``order.max``: ``min(n - 1, floor(10 log10 n))``.

    Examples
    --------
    >>> default_max_order(1000)
    30
    """
    n = check_order(n, "n", minimum=1)
    return int(min(n - 1, np.floor(10 * np.log10(n))))


@dataclass(frozen=True)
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
    criteria : DataFrame
        Indexed by order 0..max_order: ``sigma2, aic, bic, fpe, aicc``.
    criterion : str
        The criterion the order was selected by (``None`` when the order was given).
    nobs : int
        The ``n`` that enters the criteria.
    model : ARModel
        The fitted model, with its mean.
    resid : ndarray or Series
        One-step residuals ``y_t - mean - sum a_i (y_{t-i} - mean)``, ``t >= p``.
    """

    order: int
    coef: np.ndarray
    sigma2: float
    mean: float
    method: str
    reflection: np.ndarray
    criteria: pd.DataFrame
    criterion: str | None
    nobs: int
    model: ARModel
    resid: np.ndarray | pd.Series

    @property
    def is_stable(self) -> bool:
        """Whether the fitted model is stationary (all roots inside the unit circle)."""
        return self.model.is_stable

    def summary(self) -> str:
        """A readable text table of the fit.

        Examples
        --------
        >>> import numpy as np
        >>> fit = fit_ar(ARModel([0.6], 1.0).simulate(500, seed=1), order=1)
        >>> print(fit.summary().splitlines()[0])
        AR(1) fit by burg
        """
        lines = [f"AR({self.order}) fit by {self.method}",
                 f"  nobs = {self.nobs}, mean = {self.mean:.6g}, sigma2 = {self.sigma2:.6g}, "
                 f"stable = {self.is_stable}"]
        if self.criterion:
            lines.append(f"  order chosen by {self.criterion.upper()} over 0..{len(self.criteria) - 1}")
        lines.append(f"  {'lag':>4}  {'coef':>12}  {'reflection':>12}")
        for i, a in enumerate(self.coef, 1):
            lines.append(f"  {i:>4}  {a:>12.6f}  {self.reflection[i - 1]:>12.6f}")
        lines.append("")
        lines.append(self.criteria.to_string(float_format=lambda v: f"{v:.6g}"))
        return "\n".join(lines)


def _path(x: np.ndarray, method: str, max_order: int, var_method: int) -> OrderPath:
    if method == "levinson":
        return levinson_path(x, max_order)
    if method == "burg":
        return burg_path(x, max_order, var_method=var_method)
    return lsq_path(x, max_order)


def _check_orders(n: int, method: str, order: int | None, max_order: int | None) -> int:
    """Resolve max_order and refuse orders the data cannot support."""
    given = max_order is not None
    if max_order is None:
        max_order = order if order is not None else default_max_order(n)
        if method == "lsq" and order is None:
            max_order = min(max_order, (n - 1) // 2)
    if order is not None and order > max_order:
        raise OrderError(f"order={order} is larger than max_order={max_order}")
    if max_order >= n:
        raise OrderError(f"max_order={max_order} must be less than the series length n={n}")
    if method == "lsq" and n - max_order <= max_order:
        what = "max_order" if given or order is None else "order"
        raise InsufficientDataError(
            f"lsq with {what}={max_order} needs at least {2 * max_order + 1} samples (it fits on the "
            f"{n - max_order} rows after the largest lag); got n={n}")
    if method != "lsq" and n < 2:
        raise InsufficientDataError(f"need at least 2 samples, got n={n}")
    return max_order


def _residuals(x: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """One-step prediction errors ``x_t - sum a_i x_{t-i}`` for ``t >= p`` (an FIR filter)."""
    from scipy.signal import lfilter

    return lfilter(np.r_[1.0, -coef], [1.0], x)[coef.size:]


def fit_ar(y, order: int | None = None, *, method: str = "burg", max_order: int | None = None,
           criterion: str = "aic", demean: bool = True, var_method: int = 1) -> ARFit:
    """Fit an AR model by Levinson-Durbin (Yule-Walker), least squares or Burg (PARCOR).

    Parameters
    ----------
    y : array-like or Series
        A 1-D, finite, non-constant series.
    order : int, optional
        A fixed order. With ``None`` the order minimising ``criterion`` over
        ``0..max_order`` is chosen (the global minimum).
    method : {"burg", "levinson", "lsq"}
        Aliases: ``"parcor"``; ``"yule-walker"``, ``"yw"``; ``"ols"``.
    max_order : int, optional
        Largest order considered. Default: R's ``min(n - 1, floor(10 log10 n))``
        (for lsq, also at most ``(n - 1) // 2``); with a fixed ``order``, that order.
    criterion : {"aic", "bic", "fpe", "aicc"}
    demean : bool
        Subtract the sample mean first (no intercept is fitted).
    var_method : {1, 2}
        Burg only: R's ``var.method``; 1 is the recursion ``v_p = v_{p-1}(1 - k_p^2)``,
        2 the mean squared forward and backward errors.

    Returns
    -------
    ARFit

    Examples
    --------
    >>> import numpy as np
    >>> y = ARModel([1.2, -0.5], 1.0).simulate(2000, seed=0)
    >>> fit = fit_ar(y, method="burg", criterion="bic")
    >>> fit.order, np.round(fit.coef, 1)
    (2, array([ 1.2, -0.5]))
    """
    x, series = as_series_1d(y, "y")
    method = check_option(method, "method", METHODS)
    criterion = check_option(criterion, "criterion", _CRITERIA)
    order = check_order(order, "order", allow_none=True)
    max_order = check_order(max_order, "max_order", allow_none=True)
    if isinstance(var_method, (bool, np.bool_)) or not isinstance(var_method, (int, np.integer)) \
            or var_method not in (1, 2):
        raise UnknownOptionError(f"var_method must be the integer 1 or 2 (R's var.method), got {var_method!r}")
    demean = check_flag(demean, "demean")
    check_not_constant(x, "y")
    n = x.size
    M = _check_orders(n, method, order, max_order)
    mu = float(x.mean()) if demean else 0.0
    xs, scale = unit_scale(x - mu, "y")
    path = _path(xs, method, M, var_method)
    table = criteria_table(path.sigma2 * scale**2, path.nobs)
    p = order if order is not None else select(table[criterion].to_numpy())
    if method == "lsq":
        coef, sigma2, resid = lsq_fit(xs, p)
    else:
        coef, sigma2 = path.coef[p, :p].copy(), float(path.sigma2[p])
        resid = _residuals(xs, coef)
    sigma2, resid = sigma2 * scale**2, resid * scale
    model = ARModel(coef, sigma2, mu)
    _warn_about(method, xs, p, n, model)
    if series is not None:
        resid = pd.Series(resid, index=series.index[p:], name=series.name)
    log.debug("fit_ar: method=%s order=%d sigma2=%g", method, p, sigma2)
    return ARFit(order=p, coef=model.coef, sigma2=sigma2, mean=mu, method=method,
                 reflection=path.reflection[:p].copy(), criteria=table,
                 criterion=None if order is not None else criterion, nobs=path.nobs,
                 model=model, resid=resid)


def warn_if_unreliable(method: str, label: str, toeplitz_matrix, p: int, n: int, roots: np.ndarray) -> None:
    """The two fit warnings shared by ``fit_ar`` and ``fit_var``.

    * Yule-Walker (``method == "levinson"``): when ``cond(T_p) * p / n`` exceeds
      :data:`YW_BIAS_THRESHOLD`, with ``toeplitz_matrix()`` the order-p (block)
      Toeplitz matrix of sample autocovariances (built only when needed).
    * Any method: when a root has modulus >= 1.
    """
    if method == "levinson" and p > 0:
        eig = np.linalg.eigvalsh(toeplitz_matrix())
        cond = eig[-1] / max(eig[0], eig[-1] * 1e-300)
        if cond * p / n > YW_BIAS_THRESHOLD:
            warnings.warn(
                f"Yule-Walker is unreliable on this data: the autocovariance matrix of order {p} has "
                f"condition number {cond:.3g}, which amplifies the biased autocovariance's taper "
                f"(about p/n = {p / n:.2g}) into coefficient errors that can be as large as the coefficients. "
                "Use method='burg' (or 'lsq') instead.", IllConditionedWarning, stacklevel=4)
    if roots.size and np.abs(roots).max() >= 1.0:
        warnings.warn(f"the fitted {method} {label}({p}) model is not stable: a root has modulus "
                      f"{np.abs(roots).max():.6g} >= 1; it is kept, but stationary quantities "
                      "(P0, long-range forecasts) are undefined", UnstableModelWarning, stacklevel=4)


def _warn_about(method: str, xc: np.ndarray, p: int, n: int, model: ARModel) -> None:
    from scipy.linalg import toeplitz

    from .levinson import acovf

    warn_if_unreliable(method, "AR", lambda: toeplitz(acovf(xc, p - 1)), p, n, model.roots)


def _method_orders(n: int, methods: tuple[str, ...], max_order: int | None) -> tuple[int, dict[str, int]]:
    """The largest order of a ``select_order`` table (one default for all methods, so that the
    rows line up) and each method's checked largest order."""
    if max_order is None:
        max_order = default_max_order(n)
        if "lsq" in methods:
            max_order = min(max_order, (n - 1) // 2)
    return max_order, {m: _check_orders(n, m, None, max_order) for m in methods}


def _select_one(x: np.ndarray, methods: tuple[str, ...], max_order: int | None, criterion: str,
                name: str) -> tuple[dict[str, np.ndarray], int]:
    check_not_constant(x, name)
    n = x.size
    xs, scale = unit_scale(x - x.mean(), name)
    max_order, orders = _method_orders(n, methods, max_order)
    out = {}
    for method in methods:
        path = _path(xs, method, orders[method], 1)
        out[method] = criteria_table(path.sigma2 * scale**2, path.nobs)[criterion].to_numpy()
    return out, max_order


def select_order(y, max_order: int | None = None, methods=("levinson", "lsq", "burg"),
                 criterion: str = "aic") -> pd.DataFrame:
    """Compare estimators by an information criterion over orders 0..max_order.

    Parameters
    ----------
    y : array-like, Series or DataFrame
        One series, or a DataFrame of channels (each one handled alone).
    max_order : int, optional
        As in :func:`fit_ar` (one default for all methods, so the rows line up).
    methods : sequence of str
        Estimators to compare (aliases accepted).
    criterion : {"aic", "bic", "fpe", "aicc"}

    Returns
    -------
    DataFrame
        Index: order. Columns: one per method, or ``(channel, method)`` for a
        DataFrame. ``.attrs["selected"]`` maps each column key to its chosen order.

    Examples
    --------
    >>> y = ARModel([0.5, 0.3], 1.0).simulate(3000, seed=2)
    >>> table = select_order(y, max_order=6)
    >>> table.attrs["selected"]["burg"]
    2
    """
    if isinstance(methods, str):
        methods = (methods,)
    if not isinstance(methods, Iterable):
        raise UnknownOptionError(f"methods must be a method name or a sequence of them "
                                 f"(levinson, lsq, burg), got {methods!r}")
    methods = tuple(dict.fromkeys(check_option(m, "method", METHODS) for m in methods))
    if not methods:
        raise OrderError("methods is empty; name at least one of levinson, lsq, burg")
    criterion = check_option(criterion, "criterion", _CRITERIA)
    max_order = check_order(max_order, "max_order", allow_none=True)
    if isinstance(y, pd.DataFrame):
        from .batch import select_order_frame

        return select_order_frame(y, methods, criterion, lambda n: _method_orders(n, methods, max_order))
    x, _ = as_series_1d(y, "y")
    values, M = _select_one(x, methods, max_order, criterion, "y")
    table = pd.DataFrame(values, index=pd.RangeIndex(M + 1, name="order"))
    table.columns.name = "method"
    table.attrs["selected"] = {m: select(v) for m, v in values.items()}
    table.attrs["criterion"] = criterion
    return table
