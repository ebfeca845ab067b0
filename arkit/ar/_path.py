"""The result shared by the three estimators: every order 0..max_order from one pass."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class OrderPath(NamedTuple):
    """AR fits of every order 0..M, as produced by one order-recursive pass.

    Attributes
    ----------
    coef : ndarray, shape (M + 1, M)
        Row ``k`` holds ``a_1..a_k`` of the order-``k`` model (zero-padded), in the
        paper's sign: ``y_n = sum_i a_i y_{n-i} + v_n``.
    sigma2 : ndarray, shape (M + 1,)
        The innovation variance ``v_k`` of each order, as the estimator defines it.
    reflection : ndarray, shape (M,)
        ``k_m``, the last coefficient of the order-``m`` model (the lag-``m`` PARCOR).
    nobs : int
        The ``n`` that enters the information criteria.
    """

    coef: np.ndarray
    sigma2: np.ndarray
    reflection: np.ndarray
    nobs: int


def step_down_update(a_prev: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Order update shared by Levinson and Burg.

    ``a_{m,i} = a_{m-1,i} - k_m a_{m-1,m-i}`` for ``i < m`` and ``a_{m,m} = k_m``.
    Works on a leading batch axis: ``a_prev`` is (..., m-1), ``k`` is (...).
    """
    k = np.asarray(k)
    new = np.empty(a_prev.shape[:-1] + (a_prev.shape[-1] + 1,))
    new[..., :-1] = a_prev - k[..., None] * a_prev[..., ::-1]
    new[..., -1] = k
    return new


def floor_variance(v: np.ndarray, v0) -> np.ndarray:
    """Keep innovation variances positive, so that log(v) in the criteria stays finite.

    An exactly predictable series (a pure sinusoid, say) drives ``v_k`` to
    rounding level or below zero; it is floored at ``v_0 * 1e-30``.
    """
    return np.maximum(v, np.asarray(v0)[..., None] * 1e-30 if np.ndim(v) > 1 else v0 * 1e-30)
