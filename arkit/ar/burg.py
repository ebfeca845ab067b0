"""PARCOR estimation: Burg's lattice.

Burg's method chooses each reflection (PARCOR) coefficient to minimise the sum
of the forward and backward prediction-error powers of the lattice, so it
never forms an autocovariance matrix. It gives every order in one pass,
``|k_m| < 1`` always, and, unlike Yule-Walker, it has no taper bias on very
persistent series such as finely sampled joint angles.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import as_strided

from ._path import OrderPath, floor_variance, step_down_update

__all__ = ["burg_path"]


def burg_path(x: np.ndarray, max_order: int, var_method: int = 1) -> OrderPath:
    """Burg fits of every order 0..max_order of the demeaned series ``x``.

    With forward and backward errors ``f`` and ``b`` of the order-``m-1`` lattice,

    * ``k_m = 2 sum f_t b_{t-1} / sum (f_t^2 + b_{t-1}^2)``,
    * ``f_t <- f_t - k_m b_{t-1}``, ``b_t <- b_{t-1} - k_m f_t``,
    * coefficients by the Levinson order update, and
    * ``v_m = v_{m-1} (1 - k_m^2)`` with ``v_0 = sum x^2 / n`` (``var_method=1``,
      R's default), or the mean of the squared forward and backward errors of
      order ``m`` (``var_method=2``).

    Parameters
    ----------
    x : ndarray, shape (n,) or (c, n)
        The demeaned series; a 2-D input runs ``c`` channels at once.
    max_order : int
        The largest order ``M`` (``M < n``).
    var_method : {1, 2}
        Which innovation variance to report, as R's ``ar.burg(var.method=)``.

    Returns
    -------
    OrderPath

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> e = rng.standard_normal(20000)
    >>> y = np.zeros_like(e)
    >>> for t in range(1, len(e)):
    ...     y[t] = 0.9 * y[t - 1] + e[t]
    >>> path = burg_path(y - y.mean(), 2)
    >>> bool(abs(path.coef[1, 0] - 0.9) < 0.01)
    True
    """
    x = np.asarray(x, dtype=float)
    one_d = x.ndim == 1
    x2 = np.atleast_2d(x)
    c, n = x2.shape
    M = max_order
    lattice = _lattice_single if c == 1 else _lattice_batch
    k_all, power = lattice(x2, M, var_method == 2)   # (c, M) reflections, (c, M) sum f^2 + b^2 after each order
    coef = np.zeros((c, M + 1, M))
    sigma2 = np.empty((c, M + 1))
    sigma2[:, 0] = np.einsum("ct,ct->c", x2, x2) / n
    a = np.zeros((c, 0))
    for m in range(1, M + 1):
        k = k_all[:, m - 1]
        a = step_down_update(a, k)
        coef[:, m, :m] = a
        if var_method == 1:
            sigma2[:, m] = sigma2[:, m - 1] * (1.0 - k * k)
        else:
            sigma2[:, m] = power[:, m - 1] / (2.0 * (n - m))
    sigma2 = floor_variance(sigma2, sigma2[:, 0])
    if one_d:
        return OrderPath(coef[0], sigma2[0], k_all[0], n)
    return OrderPath(coef, sigma2, k_all, n)


def _reflection(num, den):
    return np.divide(num, den, out=np.zeros_like(np.asarray(num, dtype=float)), where=den > 0)


def _lattice_single(x2: np.ndarray, M: int, want_power: bool) -> tuple[np.ndarray, np.ndarray]:
    """One channel. The errors live in a (2, n) buffer, forward row above backward row.

    At order m the forward errors are ``W[0, 1:L+1]`` and the backward ones
    ``W[1, :L]`` (L = n - m): one strided (2, L) view, so the lattice update
    ``[f; b] <- [[1, -k], [-k, 1]] [f; b]`` is a single BLAS pass.
    """
    n = x2.shape[1]
    W = np.vstack([x2[0], x2[0]])
    W2 = np.empty_like(W)
    ks, power = np.empty((1, M)), np.zeros((1, M))
    step = W.strides[0] - W.itemsize
    den = 0.0
    for m in range(1, M + 1):
        L = n - m
        view = as_strided(W[0, 1:], shape=(2, L), strides=(step, W.itemsize))
        f, b = view[0], view[1]
        if m % 8 == 1:  # refresh the recursive denominator exactly, against drift
            den = np.dot(f, f) + np.dot(b, b)
        k = float(_reflection(2.0 * np.dot(f, b), den))
        ks[0, m - 1] = k
        out = np.matmul(np.array([[1.0, -k], [-k, 1.0]]), view, out=W2[:, :L])
        # after the update sum f^2 + b^2 = (1 - k^2) den exactly at Burg's k; the
        # next order drops the first forward and the last backward error
        after = (1.0 - k * k) * den
        if want_power:
            power[0, m - 1] = after
        den = after - out[0, 0] ** 2 - out[1, L - 1] ** 2
        W, W2 = W2, W
    return ks, power


def _lattice_batch(x2: np.ndarray, M: int, want_power: bool) -> tuple[np.ndarray, np.ndarray]:
    """Several channels at once: the same recursion on (c, L) arrays."""
    c, n = x2.shape
    f = x2[:, 1:].copy()
    b = x2[:, :-1].copy()
    ks, power = np.empty((c, M)), np.zeros((c, M))
    for m in range(1, M + 1):
        den = np.einsum("ct,ct->c", f, f) + np.einsum("ct,ct->c", b, b)
        k = _reflection(2.0 * np.einsum("ct,ct->c", f, b), den)
        kc = k[:, None]
        b_next = b - kc * f
        f -= kc * b
        ks[:, m - 1] = k
        if want_power:
            power[:, m - 1] = np.einsum("ct,ct->c", f, f) + np.einsum("ct,ct->c", b_next, b_next)
        f = f[:, 1:]
        b = b_next[:, :-1]
    return ks, power
