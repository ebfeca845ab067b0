"""The result shared by the three VAR estimators, and the small linear algebra they share."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

from ..errors import CollinearChannelsError

__all__ = ["VAROrderPath", "block_update", "solve_spd"]


class VAROrderPath(NamedTuple):
    """VAR fits of every order 0..M in k channels, from one order-recursive pass.

    Attributes
    ----------
    coef : ndarray, shape (M + 1, M, k, k)
        ``coef[p, i]`` is ``A_{i+1}`` of the order-``p`` model (zero for ``i >= p``), in
        the paper's sign, row = equation: ``y_n = sum_i A_i y_{n-i} + v_n``.
    sigma : ndarray, shape (M + 1, k, k)
        The innovation covariance ``V_p`` of each order, as the estimator defines it.
    reflection : ndarray, shape (M, k, k)
        ``K_m = A_{m,m}``, the last coefficient matrix of the order-``m`` model (the
        lag-``m`` partial autoregression matrix; R's ``partialacf``).
    nobs : int
        The ``n`` that enters the information criteria.
    df : ndarray, shape (M + 1,)
        Coefficients per equation of each order: ``k p``, or the effective degrees of
        freedom of a ridge fit.
    """

    coef: np.ndarray
    sigma: np.ndarray
    reflection: np.ndarray
    nobs: int
    df: np.ndarray


def solve_spd(S: np.ndarray, rhs: np.ndarray, what: str) -> np.ndarray:
    """``S^{-1} rhs`` for a symmetric positive-definite ``S``, or an arkit error naming ``what``.

    A singular prediction-error covariance means the channels are (at that order)
    exactly predictable from each other; that is reported, never a LinAlgError.
    """
    try:
        c = sla.cho_factor(S, check_finite=False)
    except (np.linalg.LinAlgError, ValueError):
        c = None
    if c is not None:
        d = np.abs(np.diag(c[0]))
        if d.min() > 1e-7 * d.max():  # cond(S) below about 1e14
            return sla.cho_solve(c, rhs, check_finite=False)
    raise CollinearChannelsError(
        f"the {what} is singular: the channels are linearly dependent or exactly predictable at "
        "this order. Drop the redundant channels, or lower max_order")


def block_update(A: np.ndarray, B: np.ndarray, Kf: np.ndarray, Kb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whittle's order update of the forward and backward coefficient matrices.

    With ``A`` and ``B`` of shape (m, k, k) (``A_{m,1..m}``, ``B_{m,1..m}``) and the
    forward and backward reflection matrices ``K_f``, ``K_b`` of order ``m + 1``:

    * ``A_{m+1,i} = A_{m,i} - K_f B_{m,m+1-i}``, ``A_{m+1,m+1} = K_f``,
    * ``B_{m+1,i} = B_{m,i} - K_b A_{m,m+1-i}``, ``B_{m+1,m+1} = K_b``.

    For k = 1 and ``K_f = K_b = k_m`` it is the Levinson update
    ``a_{m,i} = a_{m-1,i} - k_m a_{m-1,m-i}``.
    """
    m, k = A.shape[0], Kf.shape[0]
    A_new = np.empty((m + 1, k, k))
    B_new = np.empty((m + 1, k, k))
    A_new[:m] = A - np.matmul(Kf, B[::-1])
    B_new[:m] = B - np.matmul(Kb, A[::-1])
    A_new[m] = Kf
    B_new[m] = Kb
    return A_new, B_new
