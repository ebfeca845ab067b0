"""Order-selection criteria of vector AR models, from the innovation covariances ``Sigma_p``.

With ``n`` the observations the estimator used, ``k`` channels, and
``m = k p`` coefficients per equation at order ``p`` (``df`` for a ridge fit,
see :mod:`arkit.var.lsq`):

========  ===================================================  ===============================
name      formula                                              reference
========  ===================================================  ===============================
``aic``   ``n log det Sigma_p + 2 k m``                        Akaike (1974); R ``ar()``
``bic``   ``n log det Sigma_p + k m log n``                    Schwarz (1978); R ``SC(n)``
``hq``    ``n log det Sigma_p + 2 k m log log n``              Hannan and Quinn (1979)
``fpe``   ``det Sigma_p ((n + m) / (n - m))^k``                Akaike (1971); Lutkepohl 4.3
``aicc``  ``n log det Sigma_p + n k (n + m) / (n - m - k - 1)``  Hurvich and Tsai (1993)
========  ===================================================  ===============================

For ``k = 1`` ``aic``, ``bic`` and ``fpe`` are :mod:`arkit.ar.criteria`'s formulas.
``aicc`` is the vector AICc of Hurvich and Tsai (1993), ``inf`` when
``n - m - k - 1 <= 0``. It counts the noise covariance too, so for ``k = 1`` it is
their 1989 form ``n log v + n (n + p) / (n - p - 2)``, not ``fit_ar``'s
``aic + 2 p (p + 1) / (n - p - 1)``; the two may pick different orders. Its
penalty grows without bound as ``k p`` nears ``n``, which is what a short seed of
many channels needs: there ``aic``, ``bic`` and ``hq`` keep picking the largest
order allowed.

How this relates to the peers (for ``Sigma_p`` the maximum-likelihood ``RSS / T``
of least squares on the common sample of ``T = n - max_order`` rows):

* statsmodels ``VAR(y).select_order(maxlags, trend="n")`` reports ``aic``, ``bic``
  and ``hqic`` divided by ``T`` (``log det(sigma_u_mle) + 2 k^2 p / T``, ...), and
  the same ``fpe``; it starts at order 1 for ``trend="n"``.
* R ``vars::VARselect(y, lag.max, type="none")`` reports the same ``AIC(n)``,
  ``HQ(n)``, ``SC(n)`` divided by ``T``, and the same ``FPE(n)``; orders ``1..lag.max``.
* R ``ar(x, method="yule-walker")`` on a multivariate series reports
  ``n log det V_p + 2 p k^2`` minus its minimum, with ``V_p`` Whittle's covariance
  and ``n`` the series length: arkit's ``levinson`` AIC exactly.

The determinant enters through ``logdet``, floored (as the univariate
variances are) at ``1e-30`` times the largest eigenvalue of ``Sigma_0`` per
eigenvalue, so an exactly predictable channel gives a large negative, finite value.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._validate import _numeric_array, check_finite, check_order
from ..errors import ShapeError

__all__ = ["VAR_CRITERIA", "logdet_path", "var_criteria", "var_criteria_table"]

VAR_CRITERIA = ("aic", "bic", "hq", "fpe", "aicc")


def logdet_path(sigma: np.ndarray) -> np.ndarray:
    """``log det Sigma_p`` of each order, from eigenvalues floored at ``1e-30 max eig Sigma_0``.

    Examples
    --------
    >>> import numpy as np
    >>> logdet_path(np.array([np.eye(2) * 2.0, np.eye(2)]))
    array([1.38629436, 0.        ])
    """
    ev = np.linalg.eigvalsh(np.asarray(sigma, dtype=float))
    floor = max(float(ev[0].max()), 1e-300) * 1e-30
    return np.log(np.maximum(ev, floor)).sum(axis=-1)


def var_criteria(logdet: np.ndarray, nobs: int, k: int, df: np.ndarray) -> dict[str, np.ndarray]:
    """Every criterion for orders ``0..len(logdet)-1``.

    Parameters
    ----------
    logdet : ndarray
        ``log det Sigma_p``.
    nobs : int
        The ``n`` of the formulas.
    k : int
        The number of channels.
    df : ndarray
        Coefficients per equation ``m`` (``k p`` for a plain fit).

    Examples
    --------
    >>> import numpy as np
    >>> c = var_criteria(np.array([1.0, 0.5, 0.49]), nobs=100, k=2, df=np.array([0.0, 2.0, 4.0]))
    >>> int(np.argmin(c["aic"])), float(c["aic"][1])
    (1, 58.0)
    """
    ld = _numeric_array(logdet, "logdet")
    m = _numeric_array(df, "df")
    if ld.ndim != 1 or ld.size == 0 or m.shape != ld.shape:
        raise ShapeError(f"logdet and df must be 1-D of one length (orders 0..M), got shapes {ld.shape} and {m.shape}")
    check_finite(ld, "logdet")
    check_finite(m, "df")
    n = float(check_order(nobs, "nobs", minimum=1))
    k = check_order(k, "k", minimum=1)
    pen = k * m
    aic = n * ld + 2.0 * pen
    bic = n * ld + np.log(n) * pen
    hq = n * ld + 2.0 * np.log(np.log(n)) * pen if n > 1 else aic.copy()
    with np.errstate(over="ignore", divide="ignore"):
        ratio = np.where(n - m > 0, (n + m) / np.maximum(n - m, 1e-300), np.inf)
        fpe = np.exp(ld) * ratio ** k
        den = n - m - k - 1
        aicc = np.where(den > 0, n * ld + n * k * (n + m) / np.maximum(den, 1e-300), np.inf)
    return {"aic": aic, "bic": bic, "hq": hq, "fpe": fpe, "aicc": aicc}


def var_criteria_table(sigma: np.ndarray, nobs: int, df: np.ndarray, log_scale: float = 0.0) -> pd.DataFrame:
    """The per-order table of ``VARFit.criteria``: ``logdet, nparams, aic, bic, hq, fpe, aicc``.

    ``nparams`` is ``k m``, the number of (effective) coefficients of the model.
    ``log_scale`` is added to every ``logdet``: ``fit_var`` estimates on channels
    divided by their largest magnitudes ``d``, where ``Sigma = D Sigma_scaled D``, so
    ``log det Sigma = log det Sigma_scaled + 2 sum log d`` without forming the
    unscaled matrix (whose determinant may not be representable). ``fpe``, a
    determinant itself, is ``inf`` when it overflows float64.
    """
    sigma = _numeric_array(sigma, "sigma")
    if sigma.ndim != 3 or sigma.shape[1] != sigma.shape[2] or sigma.shape[0] == 0:
        raise ShapeError(f"sigma must stack the (k, k) covariances of orders 0..M, shape (M + 1, k, k); got {sigma.shape}")
    check_finite(sigma, "sigma")
    k = sigma.shape[-1]
    ld = logdet_path(sigma) + float(log_scale)
    table = pd.DataFrame({"logdet": ld, "nparams": k * np.asarray(df, dtype=float),
                          **var_criteria(ld, nobs, k, df)})
    table.index.name = "order"
    return table
