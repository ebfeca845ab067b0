"""Least-squares VAR estimation, every order from one factorisation, with optional ridge.

Every order ``0..M`` is fitted on the *common sample*, the rows ``t = M..n-1``,
from one triangular factor of the augmented lagged design

    Z = [y_{t-1}' ... y_{t-M}' | y_t']      (T rows, k M + k columns)

with the lag-1 block first. Because the models are nested, the leading ``k p``
columns of ``R`` factor the order-``p`` design, so

* ``B_p = R[:kp, :kp]^{-1} R[:kp, kM:]`` (the stacked ``A_1'..A_p'``) and
* ``RSS_p = sum_{i >= kp} r_i r_i'``, with ``r_i = R[i, kM:]``,

with no refitting per order. ``R`` is the Cholesky factor of ``Z'Z``, or, when
that Gram matrix is ill-conditioned, the R of a Householder QR of ``Z``.

**Ridge.** With ``shrinkage = s > 0`` each equation minimises
``||y - X b||^2 + lam sum_j d_j b_j^2`` with ``lam = s T`` and ``d_j`` the
variance of the channel in lag column ``j``: ridge toward zero on standardised
data, i.e. ``s`` is added to the diagonal of the lagged *correlation* matrix.
The penalty enters as ``k M`` extra rows ``sqrt(lam d_j) e_j'`` of ``Z``, which
keeps the nesting: ``B_p`` above is the ridge fit of order ``p``, the residual
cross-product is ``RSS_p = S_p - lam B_p' D_p B_p`` (``S_p`` the augmented one),
and the effective coefficients per equation are
``df_p = tr(X_p (X_p'X_p + lam D_p)^{-1} X_p') = k p - lam tr((R_p'R_p)^{-1} D_p)``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ._path import VAROrderPath

__all__ = ["var_design", "var_lsq_path", "var_residuals"]

#: Cholesky of the Gram matrix is used when its estimated condition number is below this;
#: otherwise a Householder QR of the design (as the univariate lsq does).
GRAM_COND_LIMIT = 1e10


def var_design(X: np.ndarray, order: int, start: int | None = None) -> np.ndarray:
    """The augmented design ``[y_{t-1}', ..., y_{t-order}', y_t']`` for ``t = start..n-1``.

    ``start`` defaults to ``order``. Returns a (T, k order + k) array.

    Examples
    --------
    >>> import numpy as np
    >>> var_design(np.arange(8.0).reshape(4, 2), 1)
    array([[0., 1., 2., 3.],
           [2., 3., 4., 5.],
           [4., 5., 6., 7.]])
    """
    start = order if start is None else start
    n, k = X.shape
    T = n - start
    Z = np.empty((T, k * order + k))
    for j in range(1, order + 1):
        Z[:, (j - 1) * k : j * k] = X[start - j : n - j]
    Z[:, k * order :] = X[start:]
    return Z


def _factor(Z: np.ndarray, pen: np.ndarray) -> np.ndarray:
    """Upper-triangular ``R`` with ``R'R = Z'Z + diag(pen, 0)``."""
    q = pen.size
    G = Z.T @ Z
    G[np.arange(q), np.arange(q)] += pen
    try:
        C = np.linalg.cholesky(G)
        d = np.abs(np.diag(C))
        if d.min() > 0 and (d.min() / d.max()) ** 2 > 1 / GRAM_COND_LIMIT:
            return C.T
    except np.linalg.LinAlgError:
        pass
    if q:
        Z = np.vstack([Z, np.hstack([np.diag(np.sqrt(pen)), np.zeros((q, Z.shape[1] - q))])])
    R = sla.qr(Z, mode="r", check_finite=False)[0][: Z.shape[1]]
    return R


def _solve_upper(Rp: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    diag = np.abs(np.diag(Rp))
    if diag.size and diag.min() <= 1e-13 * diag.max():
        # a numerically rank-deficient design: the minimum-norm solution
        return np.linalg.lstsq(Rp, rhs, rcond=None)[0]
    return sla.solve_triangular(Rp, rhs, check_finite=False)


def var_lsq_path(X: np.ndarray, max_order: int, shrinkage: float = 0.0,
                 scale: np.ndarray | None = None) -> VAROrderPath:
    """Least-squares (or ridge) VAR fits of every order on the common sample ``t >= max_order``.

    Parameters
    ----------
    X : ndarray, shape (n, k)
        The demeaned series.
    max_order : int
        ``M``; the fits use the ``T = n - M`` rows after it.
    shrinkage : float
        The ridge parameter ``s`` (0: ordinary least squares).
    scale : ndarray, shape (k,), optional
        The channel variances ``d`` of the penalty; default ``X.var(axis=0)``.

    Returns
    -------
    VAROrderPath
        ``sigma[p] = RSS_p / T``, ``nobs = T``, ``df`` the (effective) coefficients
        per equation.

    Examples
    --------
    >>> import numpy as np
    >>> from arkit.var.model import VARModel
    >>> A1 = np.array([[0.5, 0.2], [-0.3, 0.6]])
    >>> X = VARModel(A1[None], np.eye(2)).simulate(20000, seed=0)
    >>> path = var_lsq_path(X - X.mean(axis=0), 3)
    >>> bool(np.abs(path.coef[1, 0] - A1).max() < 0.02), path.nobs
    (True, 19997)
    """
    X = np.asarray(X, dtype=float)
    n, k = X.shape
    M = max_order
    T = n - M
    q = k * M
    d = X.var(axis=0) if scale is None else np.asarray(scale, dtype=float)
    lam = float(shrinkage) * T
    pen = np.tile(d, M) * lam
    R = _factor(var_design(X, M), pen)
    tail = R[:, q:]                                    # (q + k, k): r_i = R[i, q:]
    outer = tail[:, :, None] * tail[:, None, :]
    S = np.cumsum(outer[::-1], axis=0)[::-1]           # S[i] = sum_{j >= i} r_j r_j'
    coef = np.zeros((M + 1, M, k, k))
    sigma = np.empty((M + 1, k, k))
    refl = np.empty((M, k, k))
    df = k * np.arange(M + 1, dtype=float)
    sigma[0] = S[0] / T
    if lam > 0 and q:
        W = _solve_upper(R[:q, :q], np.eye(q))          # R11^{-1}, upper triangular
        trace_terms = np.cumsum(np.einsum("ij,i->j", W * W, pen))  # lam tr((R_p'R_p)^-1 D_p), nested
    for p in range(1, M + 1):
        qp = k * p
        Bp = _solve_upper(R[:qp, :qp], R[:qp, q:])     # (k p, k)
        rss = S[qp]
        if lam > 0:
            rss = rss - Bp.T @ (pen[:qp, None] * Bp)
            df[p] = qp - trace_terms[qp - 1]
        coef[p, :p] = Bp.reshape(p, k, k).transpose(0, 2, 1)
        sigma[p] = 0.5 * (rss + rss.T) / T
        refl[p - 1] = coef[p, p - 1]
    return VAROrderPath(coef, sigma, refl, T, df)


def var_residuals(X: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """One-step prediction errors ``x_t - sum_i A_i x_{t-i}`` for ``t = p..n-1``.

    Examples
    --------
    >>> import numpy as np
    >>> var_residuals(np.arange(6.0).reshape(3, 2), 0.5 * np.eye(2)[None])
    array([[2. , 2.5],
           [3. , 3.5]])
    """
    p = coef.shape[0]
    n = X.shape[0]
    E = X[p:].copy()
    for i in range(p):
        E -= X[p - 1 - i : n - 1 - i] @ coef[i].T
    return E
