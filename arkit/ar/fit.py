"""``fit_ar`` and ``select_order``: the three estimators behind one interface."""

from __future__ import annotations

import logging
import warnings
from collections.abc import Iterable

import numpy as np
import pandas as pd

from .._validate import as_series_1d, check_flag, check_not_constant, check_option, check_order, unit_scale
from ..errors import (InsufficientDataError, IllConditionedWarning, OrderError, UnknownOptionError,
                      UnstableModelWarning)
from ._path import OrderPath
from .burg import burg_path
from .criteria import CRITERIA, _criteria, information_criteria, select
from .levinson import acovf, levinson_durbin
from .lsq import lsq_fit, lsq_path
from .model import ARModel
from .results import ARFit
from .selection import OrderSelection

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


def _path(x: np.ndarray, method: str, max_order: int, var_method: int, acov: np.ndarray | None = None) -> OrderPath:
    if method == "levinson":
        return levinson_durbin(acovf(x, max_order) if acov is None else acov, max_order, x.shape[-1])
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
    lo, hi = float(x.min()), float(x.max())
    if hi - lo <= 1e-13 * max(abs(lo), abs(hi), 1e-300):
        check_not_constant(x, "y")  # raises, with the validator's message
    n = x.size
    M = _check_orders(n, method, order, max_order)
    mu = float(x.mean()) if demean else 0.0
    xs, scale = _scaled(x - mu, lo - mu, hi - mu) if method == "levinson" else unit_scale(x - mu, "y")
    acov = acovf(xs, M) if method == "levinson" else None
    path = _path(xs, method, M, var_method, acov)
    # the order by the criteria of the scaled path (the same order as in the data's units, where
    # the variances of tiny data can underflow to 0)
    path_scaled = np.maximum(path.sigma2, np.finfo(float).tiny)
    p = order if order is not None else select(_criteria(path_scaled, float(path.nobs))[criterion])
    if method == "lsq":
        coef, sigma2, _ = lsq_fit(xs, p)
    else:
        coef, sigma2 = path.coef[p, :p].copy(), float(path.sigma2[p])
    sigma2 = sigma2 * scale**2
    model = ARModel._fitted(coef, sigma2, mu)
    _warn_about(method, acov, p, n, model)
    log.debug("fit_ar: method=%s order=%d sigma2=%g", method, p, sigma2)
    return ARFit(order=p, coef=model.coef, sigma2=sigma2, mean=mu, method=method,
                 reflection=path.reflection[:p].copy(), criterion=None if order is not None else criterion,
                 nobs=path.nobs, model=model, _path_sigma2=path_scaled, _scaled=_frozen(xs), _scale=scale,
                 _index=None if series is None else series.index, _name=None if series is None else series.name)


def _scaled(xc: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, float]:
    """``xc`` itself when its squares are safely representable, else :func:`unit_scale`'s copy.

    Squares (and the lag products) of values between 1e-100 and 1e100 neither
    overflow nor underflow, so for Yule-Walker, whose whole cost is a few passes
    over the data, the extra pass and copy of unit scaling buy nothing. (Burg and
    lsq keep unit scaling: their recursions are where rounding would differ.)
    """
    if 1e-100 < max(-lo, hi) < 1e100:  # lo, hi: the extremes of xc
        return xc, 1.0
    return unit_scale(xc, "y")


def _frozen(x: np.ndarray) -> np.ndarray:
    """Our own (unit-scaled) copy of the data, read-only from here on."""
    x.flags.writeable = False
    return x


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


def _warn_about(method: str, acov: np.ndarray | None, p: int, n: int, model: ARModel) -> None:
    """``acov``: the (unit-scaled) autocovariances the Yule-Walker fit used (levinson only)."""

    def toeplitz_matrix():
        lags = np.arange(p)
        return acov[np.abs(lags[:, None] - lags[None, :])]

    warn_if_unreliable(method, "AR", toeplitz_matrix, p, n, model.roots)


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
        out[method] = information_criteria(path.sigma2 * scale**2, path.nobs)[criterion]
    return out, max_order


def select_order(y, max_order: int | None = None, methods=("levinson", "lsq", "burg"),
                 criterion: str = "aic") -> OrderSelection:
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
    OrderSelection
        A DataFrame: index order; columns one per method, or ``(channel, method)``
        for a DataFrame input. ``.selected`` maps each column key to its chosen
        order (also in ``.attrs["selected"]``, kept for one release), ``.at_max``
        flags orders chosen at the search maximum, ``.table`` is the plain DataFrame.

    Examples
    --------
    >>> y = ARModel([0.5, 0.3], 1.0).simulate(3000, seed=2)
    >>> table = select_order(y, max_order=6)
    >>> table.selected["burg"], table.attrs["selected"]["burg"]
    (2, 2)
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

        return OrderSelection.of(select_order_frame(y, methods, criterion,
                                                    lambda n: _method_orders(n, methods, max_order)))
    x, _ = as_series_1d(y, "y")
    values, M = _select_one(x, methods, max_order, criterion, "y")
    table = pd.DataFrame(values, index=pd.RangeIndex(M + 1, name="order"))
    table.columns.name = "method"
    table.attrs["selected"] = {m: select(v) for m, v in values.items()}
    table.attrs["criterion"] = criterion
    return OrderSelection.of(table)
