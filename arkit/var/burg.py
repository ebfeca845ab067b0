"""Multivariate Burg estimation: the Nuttall-Strand lattice.

Like Burg's univariate method it never forms an autocovariance matrix: at each
order it chooses the partial-correlation matrix ``D`` that minimises the
forward and backward prediction-error powers of the lattice, each weighted by
the inverse of its (recursive) covariance (Nuttall 1976; Strand 1977; Marple,
*Digital Spectral Analysis*, ch. 15). That gives every order in one pass, a
stable model at every order, and no taper bias on persistent series. For one
channel it is Burg's method exactly.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..errors import CollinearChannelsError
from ._path import VAROrderPath, block_update, solve_spd

__all__ = ["nuttall_strand_path"]


def _sylvester(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    try:
        x = sla.solve_sylvester(a, b, q)
    except (np.linalg.LinAlgError, ValueError):
        x = None
    if x is None or not np.all(np.isfinite(x)):
        raise CollinearChannelsError(
            "the Burg partial-correlation equation is singular: the channels are linearly dependent "
            "or exactly predictable at this order. Drop the redundant channels, or lower max_order")
    return x


def nuttall_strand_path(X: np.ndarray, max_order: int) -> VAROrderPath:
    """Nuttall-Strand (multivariate Burg) fits of every order 0..max_order.

    With forward errors ``f_t`` and lagged backward errors ``b_{t-1}`` of the
    order-``m-1`` lattice, their sums of products ``S_ff = sum f f'``,
    ``S_bb = sum b b'``, ``S_fb = sum f b'``, and the recursive forward and backward
    error covariances ``V``, ``U`` (both ``Gamma(0) = X'X / n`` at order 0):

    * ``D`` solves ``S_ff V^{-1} D + D U^{-1} S_bb = 2 S_fb`` (a Sylvester equation;
      it minimises ``tr(V^{-1} sum f'f') + tr(U^{-1} sum b'b')`` after the update),
    * ``K_f = D U^{-1}``, ``K_b = D' V^{-1}``,
    * ``f_t <- f_t - K_f b_{t-1}``, ``b_t <- b_{t-1} - K_b f_t``,
    * ``V <- V - K_f D'``, ``U <- U - K_b D``, and the coefficient matrices by
      Whittle's order update.

    For k = 1 this is ``k_m = 2 sum f b / sum (f^2 + b^2)`` and
    ``v_m = v_{m-1} (1 - k_m^2)``: univariate Burg with R's ``var.method = 1``.

    Parameters
    ----------
    X : ndarray, shape (n, k)
        The demeaned series.
    max_order : int
        The largest order ``M`` (``M < n``).

    Returns
    -------
    VAROrderPath
        ``nobs = n``.

    Examples
    --------
    >>> import numpy as np
    >>> from arkit.var.model import VARModel
    >>> A1 = np.array([[0.5, 0.2], [-0.3, 0.6]])
    >>> X = VARModel(A1[None], np.eye(2)).simulate(20000, seed=0)
    >>> path = nuttall_strand_path(X - X.mean(axis=0), 2)
    >>> bool(np.abs(path.coef[1, 0] - A1).max() < 0.02)
    True
    """
    X = np.asarray(X, dtype=float)
    n, k = X.shape
    M = max_order
    coef = np.zeros((M + 1, M, k, k))
    sigma = np.empty((M + 1, k, k))
    refl = np.empty((M, k, k))
    Xt = X.T
    V = Xt @ X / n
    U = V.copy()
    sigma[0] = V
    f = Xt[:, 1:].copy()
    b = Xt[:, :-1].copy()
    A = np.zeros((0, k, k))
    B = np.zeros((0, k, k))
    for m in range(1, M + 1):
        Sff, Sbb, Sfb = f @ f.T, b @ b.T, f @ b.T
        Vi_Sff = solve_spd(V, Sff, f"order-{m - 1} forward prediction-error covariance")
        Ui_Sbb = solve_spd(U, Sbb, f"order-{m - 1} backward prediction-error covariance")
        D = _sylvester(Vi_Sff.T, Ui_Sbb, 2.0 * Sfb)   # Sff V^-1 = (V^-1 Sff)'
        Kf = solve_spd(U, D.T, "backward prediction-error covariance").T
        Kb = solve_spd(V, D, "forward prediction-error covariance").T
        b_next = b - Kb @ f
        f -= Kf @ b
        A, B = block_update(A, B, Kf, Kb)
        V = V - Kf @ D.T
        U = U - Kb @ D
        V = 0.5 * (V + V.T)
        U = 0.5 * (U + U.T)
        coef[m, :m] = A
        sigma[m] = V
        refl[m - 1] = Kf
        f = f[:, 1:]
        b = b_next[:, :-1]
    df = k * np.arange(M + 1, dtype=float)
    return VAROrderPath(coef, sigma, refl, n, df)
