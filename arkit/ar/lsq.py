"""Least-squares AR estimation: the forward-prediction covariance method.

Every order 0..M is fitted on the *common sample*, the rows ``t = M..n-1``,
from a single QR factorisation of the lagged design matrix augmented with the
target, ``Z = [y_{t-1} ... y_{t-M} | y_t] = Q R``. Because the models are
nested, the leading ``k`` columns of ``R`` are the factorisation of the order-k
design, so

* ``RSS_k = sum_{i >= k} R[i, M]^2`` and
* ``a^(k) = R[:k, :k]^{-1} R[:k, M]``,

with no refitting per order. ``R`` comes from the Cholesky factor of ``Z'Z``,
formed in O(n M) from the design's shift structure (see :func:`lagged_gram`),
or from a Householder QR of ``Z`` when that Gram matrix is ill-conditioned.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from ._path import OrderPath, floor_variance

__all__ = ["lagged_design", "lagged_gram", "lsq_path", "lsq_fit"]


def lagged_design(x: np.ndarray, order: int, start: int | None = None) -> np.ndarray:
    """The augmented design ``[y_{t-1}, ..., y_{t-order}, y_t]`` for ``t = start..n-1``.

    ``start`` defaults to ``order``. Returns a new C-contiguous (T, order + 1) array.

    Examples
    --------
    >>> import numpy as np
    >>> lagged_design(np.arange(5.0), 2)
    array([[1., 0., 2.],
           [2., 1., 3.],
           [3., 2., 4.]])
    """
    start = order if start is None else start
    win = sliding_window_view(x, order + 1)[start - order:]  # row t: x[t-order..t]
    Z = np.empty((win.shape[0], order + 1))
    Z[:, :order] = win[:, order - 1 :: -1] if order else win[:, :0]
    Z[:, order] = win[:, order]
    return Z


def lsq_path(x: np.ndarray, max_order: int) -> OrderPath:
    """Least-squares fits of every order 0..max_order on the common sample ``t >= max_order``.

    ``sigma2[k] = RSS_k / T`` with ``T = n - max_order`` rows; ``reflection[m-1]``
    is the last coefficient of the order-m fit (the sample PACF by regression).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> y = np.zeros(5000)
    >>> for t in range(2, 5000):
    ...     y[t] = 1.2 * y[t - 1] - 0.5 * y[t - 2] + rng.standard_normal()
    >>> path = lsq_path(y - y.mean(), 4)
    >>> np.round(path.coef[2, :2], 1)
    array([ 1.2, -0.5])
    """
    M = max_order
    T = x.shape[0] - M
    R = _triangular_factor(x, M)
    tail = R[:, M] ** 2
    rss = np.cumsum(tail[::-1])[::-1]          # rss[k] = sum_{i >= k} R[i, M]^2
    coef = np.zeros((M + 1, M))
    refl = np.empty(M)
    for k in range(1, M + 1):
        coef[k, :k] = _solve_upper(R[:k, :k], R[:k, M])
        refl[k - 1] = coef[k, k - 1]
    sigma2 = floor_variance(rss / T, rss[0] / T)
    return OrderPath(coef, sigma2, refl, T)


def lagged_gram(x: np.ndarray, M: int) -> np.ndarray:
    """``Z'Z`` of the augmented design in O(n M) time, from its shift structure.

    Column ``j`` of Z (j = 0..M-1) is lag ``j + 1``; column ``M`` is lag 0, the
    target. Entries along a diagonal differ only by the end terms that enter
    and leave the window: ``G[i+1, j+1] = G[i, j] + x_{M-1-i} x_{M-1-j}
    - x_{n-1-i} x_{n-1-j}`` (in lag indexing), so one row of dot products and
    O(M^2) corrections give the whole matrix.
    """
    n = x.shape[0]
    target = x[M:]
    # by lag: L[i, j] = sum_{t=M}^{n-1} x_{t-i} x_{t-j}, i, j = 0..M
    first = np.array([np.dot(target, x[M - d : n - d]) for d in range(M + 1)])
    L = np.empty((M + 1, M + 1))
    for d in range(M + 1):
        i = np.arange(M - d)   # steps from (i, i+d) to (i+1, i+1+d)
        corr = x[M - 1 - i] * x[M - 1 - i - d] - x[n - 1 - i] * x[n - 1 - i - d]
        diag = first[d] + np.concatenate(([0.0], np.cumsum(corr)))
        L[np.arange(M + 1 - d), np.arange(d, M + 1)] = diag
        L[np.arange(d, M + 1), np.arange(M + 1 - d)] = diag
    perm = np.r_[1 : M + 1, 0]
    return L[np.ix_(perm, perm)]


def _triangular_factor(x: np.ndarray, M: int) -> np.ndarray:
    """The R of ``Z = QR`` (up to row signs), by Cholesky of the structured Gram.

    Cholesky of ``Z'Z`` loses accuracy where Householder QR of ``Z`` does not,
    in the nested coefficients of very ill-conditioned designs (the residual
    sums of squares keep an absolute error of about ``eps * ||y||^2``). When the
    Gram matrix is too ill-conditioned (an estimated condition number above
    1e12) or not numerically positive definite, the Householder QR of the
    explicit design is used instead.
    """
    G = lagged_gram(x, M)
    try:
        C = np.linalg.cholesky(G)
        d = np.abs(np.diag(C))
        if d[:M].size == 0 or (d[:M].min() / d[:M].max()) ** 2 > 1e-12:
            return C.T
    except np.linalg.LinAlgError:
        pass
    Z = lagged_design(x, M)
    import scipy.linalg as sla  # lazy, as everywhere in arkit.ar: import arkit stays cheap

    return sla.qr(Z, mode="r", overwrite_a=True, check_finite=False)[0][: M + 1]


def lsq_fit(x: np.ndarray, order: int) -> tuple[np.ndarray, float, np.ndarray]:
    """Fit one order on all the rows after it (``t = order..n-1``).

    Returns ``(coef, sigma2, residuals)`` with ``sigma2 = RSS / (n - order)``,
    the convention of statsmodels ``AutoReg(trend="n")``.
    """
    Z = lagged_design(x, order)
    X, y = Z[:, :order], Z[:, order]
    if order == 0:
        return np.zeros(0), float(y @ y / len(y)), y
    import scipy.linalg as sla  # lazy, as everywhere in arkit.ar: import arkit stays cheap

    coef = sla.lstsq(X, y, check_finite=False, lapack_driver="gelsy")[0]
    resid = y - X @ coef
    return coef, float(resid @ resid / len(y)), resid


def _solve_upper(Rk: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    diag = np.abs(np.diag(Rk))
    if diag.min() <= 1e-14 * max(diag.max(), 1e-300):
        # a rank-deficient design (a perfectly predictable series): minimum-norm solution
        return np.linalg.lstsq(Rk, rhs, rcond=None)[0]
    import scipy.linalg as sla  # lazy, as everywhere in arkit.ar: import arkit stays cheap

    return sla.solve_triangular(Rk, rhs, check_finite=False)
