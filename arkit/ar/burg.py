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
from .levinson import acovf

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
    k_all = _fast_reflections(x2[0], M) if c == 1 and var_method == 1 and n >= FAST_BURG_MIN_N else None
    if k_all is not None:
        power = None
    else:
        lattice = _lattice_single if c == 1 else _lattice_batch
        k_all, power = lattice(x2, M, var_method == 2)  # (c, M) reflections, (c, M) sum f^2 + b^2 after each order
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


#: The autocovariance form of the recursion is used only while its estimated
#: relative rounding error, ``eps * max_m r_0 (1 + sum_i |a_{m,i}|)^2 / v_m``, stays
#: below this; beyond it (persistent series such as finely sampled joint angles)
#: the lattice runs instead. Measured against the lattice on the CMU 02_01
#: channels and synthetic AR(8) series: the actual error of ``v_m`` was 0.05 to
#: 0.2 times the estimate, so 1e-13 keeps ``v_m`` (and the criteria) within
#: about 2e-14 of the lattice's.
FAST_BURG_TOLERANCE = 1e-13

#: The autocovariance form costs about 45 us per order in small numpy calls and
#: one pass of lag products; the lattice about 18 us + 3 ns * n per order
#: (measured on the development machine, M = 10 and 40): the form pays from
#: about n = 10 000 on, so shorter series run the lattice.
FAST_BURG_MIN_N = 10_000


def _fast_reflections(x: np.ndarray, M: int) -> np.ndarray | None:
    """Burg's reflections from the autocovariances, without running the lattice.

    At order m the lattice's errors are FIR filters of ``x``: with the
    prediction-error filter ``alpha = [1, -a_1, ..., -a_{m-1}]`` the forward
    errors are ``y = alpha * x`` and the backward ones ``z = reverse(alpha) * x``
    (full convolutions of the zero-padded series). Over all ``t`` their sums are
    autocovariance sums (the idea of Vos, "A fast implementation of Burg's
    method", 2013):

    * ``sum y_t^2 = sum z_t^2 = sum_d c_|d| rho_d``, ``rho`` the autocorrelation of ``alpha``;
    * ``sum y_t z_{t-1} = sum_s w_s c_|m - s|``, ``w = alpha * alpha``;

    and the lattice's sums (``t = m..n-1``) are these less the few edge errors,
    computed from the first and last ``m`` samples. One pass of ``M + 1`` dot
    products over the data and O(M^2) small arithmetic replace the ``M`` passes
    of the lattice. Returns ``None`` when these differences would lose too many
    digits (:data:`FAST_BURG_TOLERANCE`), so that the caller runs the lattice.
    """
    n = x.size
    if n < 2 * M + 2:
        return None
    c = acovf(x, M) * n
    ks = np.empty(M)
    alpha = np.ones(1)
    v, limit = c[0] / n, FAST_BURG_TOLERANCE / np.finfo(float).eps
    for m in range(1, M + 1):
        head, tail = x[:m], x[n - m :]
        rev = alpha[::-1]
        rho = np.correlate(alpha, alpha, "full")[m - 1 :]          # rho_0..rho_{m-1}
        total = c[0] * rho[0] + 2.0 * np.dot(c[1:m], rho[1:])
        w = np.convolve(alpha, alpha)                               # w_0..w_{2m-2}
        cross = np.dot(w, c[np.abs(m - np.arange(2 * m - 1))])
        y_head, y_tail = np.convolve(alpha, head)[:m], np.convolve(alpha, tail)[m:]
        z_head, z_tail = np.convolve(rev, head)[:m], np.convolve(rev, tail)[m - 1 :]
        # t = m..n-1: drop y_t for t < m and t >= n; z_{t-1} for t - 1 < m - 1 and t - 1 >= n - 1
        den = (2.0 * total - np.dot(y_head, y_head) - np.dot(y_tail, y_tail)
               - np.dot(z_head[:-1], z_head[:-1]) - np.dot(z_tail, z_tail))
        num = cross - np.dot(y_head[1:], z_head[:-1]) - np.dot(y_tail, z_tail[:-1])
        k = 2.0 * num / den if den > 0 else 0.0
        ks[m - 1] = k
        alpha = np.r_[alpha, 0.0] - k * np.r_[0.0, rev]
        v *= 1.0 - k * k
        if not (v > 0) or c[0] / n * np.abs(alpha).sum() ** 2 / v > limit:
            return None
    return ks[None, :]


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
