"""Order-selection criteria, as functions of the innovation variances ``v_k``.

With ``n`` the number of observations the estimator used and ``k`` the order:

========  ==========================================  ==============================
name      formula                                     reference
========  ==========================================  ==============================
``aic``   ``n log v_k + 2 k``                         Akaike (1974); R ``ar()``
``bic``   ``n log v_k + k log n``                     Schwarz (1978)
``fpe``   ``v_k (n + k) / (n - k)``                   Akaike (1969); MATLAB ``fpe``
``aicc``  ``aic + 2 k (k + 1) / (n - k - 1)``         Hurvich and Tsai (1989)
========  ==========================================  ==============================

These drop the constants of the Gaussian log-likelihood, so they differ from
statsmodels' llf-based ``aic`` (``-2 llf + 2 (k + 1)``, with
``-2 llf = n (log 2 pi + log v_k + 1)``) by a constant for a given sample:
the selected order is the same. R's ``ar()$aic`` reports the same AIC less its
minimum. ``aicc`` is ``inf`` when ``n - k - 1 <= 0``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._validate import _numeric_array, check_finite, check_order
from ..errors import ArkitValueError, ShapeError

__all__ = ["CRITERIA", "criteria_table", "information_criteria", "select"]

CRITERIA = ("aic", "bic", "fpe", "aicc")


def information_criteria(sigma2: np.ndarray, nobs: int) -> dict[str, np.ndarray]:
    """Every criterion for orders ``0..len(sigma2)-1``.

    Examples
    --------
    >>> import numpy as np
    >>> c = information_criteria(np.array([2.0, 1.0, 0.99]), nobs=100)
    >>> int(np.argmin(c["aic"]))
    1
    """
    v = _variances(sigma2, allow_zero=False)
    return _criteria(v, float(check_order(nobs, "nobs", minimum=1)))


def _variances(sigma2, *, allow_zero: bool) -> np.ndarray:
    """``sigma2`` checked as the innovation variances of orders 0..M: numeric, 1-D (or 2-D per
    channel), finite, and positive (or, with ``allow_zero``, non-negative)."""
    v = _numeric_array(sigma2, "sigma2")
    if v.ndim not in (1, 2) or v.shape[-1] == 0:
        raise ShapeError(f"sigma2 must hold the variances of orders 0..M (1-D, or 2-D per channel), got shape {v.shape}")
    check_finite(v, "sigma2")
    if allow_zero and np.any(v < 0):
        raise ArkitValueError("sigma2 must be >= 0 (innovation variances); got a negative value")
    if not allow_zero and np.any(v <= 0):
        raise ArkitValueError("sigma2 must be positive (innovation variances); got a value <= 0")
    return v


def _criteria(v: np.ndarray, n: float, log_scale2: float = 0.0) -> dict[str, np.ndarray]:
    """:func:`information_criteria` without the input checks (``v`` positive and finite).

    ``v`` may be in the units of data divided by a scale ``s`` (``log_scale2 = log s^2``): the
    criteria are then those of the data's own units, without forming ``v s^2``, which can
    underflow to 0 for tiny data (the order chosen does not depend on ``s``)."""
    k = np.arange(v.shape[-1], dtype=float)
    logv = np.log(v) + log_scale2
    aic = n * logv + 2.0 * k
    with np.errstate(divide="ignore"):
        fpe = np.where(n - k > 0, v * (n + k) / np.maximum(n - k, 1e-300), np.inf) * np.exp(log_scale2)
        aicc = np.where(n - k - 1 > 0, aic + 2.0 * k * (k + 1) / np.maximum(n - k - 1, 1e-300), np.inf)
    return {"aic": aic, "bic": n * logv + k * np.log(n), "fpe": fpe, "aicc": aicc}


def criteria_table(sigma2: np.ndarray, nobs: int, scale: float = 1.0) -> pd.DataFrame:
    """The per-order table of ``ARFit.criteria``: ``sigma2, aic, bic, fpe, aicc``.

    ``sigma2`` are the innovation variances of the data divided by ``scale`` (the fit's
    internal units); the table is in the data's units. A variance that is 0 in those units (an
    exact fit) is taken as the smallest positive double, so that every criterion stays finite.
    """
    v = np.maximum(_variances(sigma2, allow_zero=True), np.finfo(float).tiny)
    crit = _criteria(v, float(check_order(nobs, "nobs", minimum=1)), 2.0 * float(np.log(scale)))
    table = pd.DataFrame({"sigma2": v * scale**2, **crit})
    table.index.name = "order"
    return table


def select(values: np.ndarray) -> int:
    """The order at the global minimum of a criterion (the smallest such order on ties)."""
    return int(np.argmin(values))
