"""Multivariate Yule-Walker estimation through Whittle's recursion.

Whittle (1963) generalised the Levinson-Durbin recursion to vector series: a
forward model ``y_t = sum_i A_i y_{t-i} + e_t`` and a backward model
``y_t = sum_i B_i y_{t+i} + b_t`` are raised one order at a time, each order
from the previous one, on the **biased** sample autocovariance matrices
(divisor ``n``) of the demeaned series. The block-Toeplitz matrix they form is
positive definite, so every fitted model is stable. Every order ``0..M`` comes
from one pass, as in the univariate case; for one channel it is Durbin's
recursion exactly.
"""

from __future__ import annotations

import numpy as np

from ._path import VAROrderPath, block_update, solve_spd

__all__ = ["acov_matrices", "whittle", "whittle_path"]


def acov_matrices(X: np.ndarray, max_lag: int) -> np.ndarray:
    """Biased sample autocovariance matrices ``Gamma(h) = (1/n) sum_t x_{t+h} x_t'``.

    ``X`` is the demeaned (n, k) series; the result is (max_lag + 1, k, k) with
    ``Gamma(h)[i, j] = cov(x_i[t + h], x_j[t])``, the convention of R's ``acf`` and
    statsmodels' ``VARProcess.acf``; ``Gamma(-h) = Gamma(h)'``.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.array([[1.0, 2.0], [-1.0, 0.0], [0.0, -2.0]])
    >>> acov_matrices(X, 1)[1]
    array([[-0.33333333, -0.66666667],
           [ 0.66666667,  0.        ]])
    """
    n = X.shape[0]
    G = np.empty((max_lag + 1, X.shape[1], X.shape[1]))
    for h in range(max_lag + 1):
        G[h] = X[h:].T @ X[: n - h]
    return G / n


def whittle(G: np.ndarray, max_order: int, nobs: int) -> VAROrderPath:
    """Solve the multivariate Yule-Walker equations of every order 0..max_order.

    With ``V_0 = U_0 = Gamma(0)`` and, for ``m = 0..M-1``,

    * ``D_m = Gamma(m+1) - sum_{i=1}^m A_{m,i} Gamma(m+1-i)``, the covariance of the
      forward error with the lagged backward error,
    * ``K_f = D_m U_m^{-1}``, ``K_b = D_m' V_m^{-1}`` (the reflection matrices),
    * the order update of :func:`~arkit.var._path.block_update`,
    * ``V_{m+1} = V_m - K_f D_m'``, ``U_{m+1} = U_m - K_b D_m``,

    ``V_p`` is the forward innovation covariance of order ``p``.

    Parameters
    ----------
    G : ndarray, shape (M + 1, k, k)
        Autocovariance matrices ``Gamma(0)..Gamma(M)``.
    max_order : int
        The largest order ``M``.
    nobs : int
        The series length, the ``n`` of the information criteria.

    Raises
    ------
    CollinearChannelsError
        If a prediction-error covariance is singular.

    Examples
    --------
    The exact autocovariances of the VAR(1) ``y_t = 0.5 y_{t-1} + v_t`` in two
    independent channels with unit noise give back its coefficient:

    >>> import numpy as np
    >>> G = np.array([np.eye(2) * 4 / 3, np.eye(2) * 2 / 3])
    >>> path = whittle(G, 1, nobs=100)
    >>> np.round(path.coef[1, 0], 12), np.round(path.sigma[1], 12)
    (array([[0.5, 0. ],
           [0. , 0.5]]), array([[1., 0.],
           [0., 1.]]))
    """
    G = np.asarray(G, dtype=float)
    M, k = max_order, G.shape[1]
    coef = np.zeros((M + 1, M, k, k))
    sigma = np.empty((M + 1, k, k))
    refl = np.empty((M, k, k))
    V = G[0].copy()
    U = G[0].copy()
    sigma[0] = V
    A = np.zeros((0, k, k))
    B = np.zeros((0, k, k))
    for m in range(M):
        D = G[m + 1] - np.einsum("iab,ibc->ac", A, G[m:0:-1]) if m else G[m + 1].copy()
        Kf = solve_spd(U, D.T, f"order-{m} backward prediction-error covariance").T
        Kb = solve_spd(V, D, f"order-{m} forward prediction-error covariance").T
        A, B = block_update(A, B, Kf, Kb)
        V = V - Kf @ D.T
        U = U - Kb @ D
        V = 0.5 * (V + V.T)
        U = 0.5 * (U + U.T)
        coef[m + 1, : m + 1] = A
        sigma[m + 1] = V
        refl[m] = Kf
    df = k * np.arange(M + 1, dtype=float)
    return VAROrderPath(coef, sigma, refl, nobs, df)


def whittle_path(X: np.ndarray, max_order: int) -> VAROrderPath:
    """Whittle (multivariate Yule-Walker) fits of every order of the demeaned (n, k) series."""
    return whittle(acov_matrices(X, max_order), max_order, X.shape[0])
