"""Yule-Walker estimation through the Levinson-Durbin recursion.

The autocovariance is the biased one (divisor ``n``) of the demeaned series,
which makes the Toeplitz system positive definite and every fitted model
stable. The recursion gives every order ``0..M`` in one pass.
"""

from __future__ import annotations

import numpy as np

from ._path import OrderPath, floor_variance, step_down_update

__all__ = ["acovf", "levinson_durbin", "levinson_path", "use_fft"]


def acovf(x: np.ndarray, max_lag: int) -> np.ndarray:
    """Biased sample autocovariance ``r_k = (1/n) sum_t x_t x_{t+k}``, k = 0..max_lag.

    ``x`` is already demeaned; a 2-D ``x`` of shape (c, n) gives (c, max_lag + 1),
    one row per channel. The lags are summed directly (one BLAS dot per lag)
    (``np.correlate``) unless two FFTs of length ``2n`` are cheaper, which :func:`use_fft` decides.

    Examples
    --------
    >>> import numpy as np
    >>> acovf(np.array([1.0, -1.0, 1.0, -1.0]), 1)
    array([ 1.  , -0.75])
    """
    one_d = np.ndim(x) == 1
    x = np.atleast_2d(x)
    c, n = x.shape
    if not use_fft(n, max_lag):
        M = min(max_lag, n - 1)
        r = np.zeros((c, max_lag + 1))
        for j in range(c):
            # lags 0..M of the first n - M products in one call, then the last products of each lag
            r[j, : M + 1] = np.correlate(x[j], x[j, : n - M], "valid")
            if M:
                tail = x[j, n - M :]
                r[j, :M] += np.correlate(tail, tail, "full")[M - 1 :]
    else:
        nfft = 1 << max(2 * n - 2, 1).bit_length()
        spec = np.fft.rfft(x, nfft, axis=-1)
        r = np.fft.irfft(spec * spec.conj(), nfft, axis=-1)[:, : max_lag + 1]
    r = r / n
    return r[0] if one_d else r


def use_fft(n: int, max_lag: int) -> bool:
    """Whether the FFT autocovariance is cheaper than ``max_lag + 1`` direct dot products.

    The cost model was measured on the development machine
    (benchmarks/bench_order_selection.py prints the crossover): a dot product of
    length ``n`` costs about ``0.1 (n + 15000)`` ns (the constant is the call
    overhead), and a real FFT pair of length ``N = 2^ceil(log2(2n - 1))`` about
    ``3 N log2 N`` ns. For n = 1e3 the crossover is near 40 lags, for n = 1e5
    above 1000, so the direct sums win for every order search arkit runs by default.

    Examples
    --------
    >>> use_fft(100_000, 40), use_fft(1000, 500)
    (False, True)
    """
    bits = max(2 * n - 2, 1).bit_length()  # nfft = 2^bits >= 2n - 1
    return (max_lag + 1) * 0.1 * (n + 15_000) > 3.0 * (1 << bits) * bits


def levinson_durbin(r: np.ndarray, max_order: int, nobs: int) -> OrderPath:
    """Solve the Yule-Walker equations of every order 0..max_order from autocovariances.

    The recursion (Durbin 1960): ``v_0 = r_0``, and for ``m = 1..M``

    * ``k_m = (r_m - sum_{i<m} a_{m-1,i} r_{m-i}) / v_{m-1}``,
    * ``a_{m,i} = a_{m-1,i} - k_m a_{m-1,m-i}``, ``a_{m,m} = k_m``,
    * ``v_m = v_{m-1} (1 - k_m^2)``.

    Parameters
    ----------
    r : ndarray, shape (M + 1,) or (c, M + 1)
        Autocovariances ``r_0..r_M`` (a leading axis runs over independent channels).
    max_order : int
        The largest order ``M``.
    nobs : int
        The series length, the ``n`` of the information criteria.

    Returns
    -------
    OrderPath
        With a leading channel axis when ``r`` is 2-D.

    Examples
    --------
    The exact autocovariance of the AR(1) ``y_n = 0.5 y_{n-1} + v_n`` (unit
    innovation variance) gives back its coefficient and variance:

    >>> import numpy as np
    >>> r = np.array([4 / 3, 2 / 3, 1 / 3])
    >>> path = levinson_durbin(r, 2, nobs=100)
    >>> np.round(path.coef[1], 12), np.round(path.sigma2[1], 12)
    (array([0.5, 0. ]), np.float64(1.0))
    """
    r = np.asarray(r, dtype=float)
    if r.ndim == 1:
        return _levinson_single(r, max_order, nobs)
    batch = r.shape[:-1]
    M = max_order
    coef = np.zeros(batch + (M + 1, M))
    sigma2 = np.empty(batch + (M + 1,))
    refl = np.empty(batch + (M,))
    sigma2[..., 0] = r[..., 0]
    a = np.zeros(batch + (0,))
    v = r[..., 0].copy()
    for m in range(1, M + 1):
        num = r[..., m] - np.einsum("...i,...i->...", a, r[..., m - 1 : 0 : -1])
        k = np.divide(num, v, out=np.zeros_like(v), where=v > 0)
        k = np.clip(k, -1.0, 1.0)  # rounding on a singular Toeplitz matrix only
        a = step_down_update(a, k)
        v = v * (1.0 - k * k)
        coef[..., m, :m] = a
        sigma2[..., m] = v
        refl[..., m - 1] = k
    return OrderPath(coef, floor_variance(sigma2, r[..., 0]), refl, nobs)


def _levinson_single(r: np.ndarray, M: int, nobs: int) -> OrderPath:
    """The same recursion for one channel: scalars in Python floats, and per order one dot
    product and one in-place row update of the coefficient table (no temporaries)."""
    coef = np.zeros((M + 1, M))
    sigma2 = np.empty(M + 1)
    refl = np.empty(M)
    rl = r.tolist()
    v = rl[0]
    sigma2[0] = v
    rev = r[::-1]  # rev[M - j] = r_j, so r_{m-1}..r_1 is rev[M - m + 1 : M]
    dot, multiply = np.dot, np.multiply
    for m in range(1, M + 1):
        prev = coef[m - 1, : m - 1]
        k = (rl[m] - float(dot(prev, rev[M - m + 1 : M]))) / v if v > 0 else 0.0
        k = 1.0 if k > 1.0 else (-1.0 if k < -1.0 else k)  # rounding on a singular Toeplitz matrix only
        row = coef[m]
        multiply(prev[::-1], -k, out=row[: m - 1])
        row[: m - 1] += prev
        row[m - 1] = k
        v *= 1.0 - k * k
        sigma2[m] = v
        refl[m - 1] = k
    return OrderPath(coef, floor_variance(sigma2, rl[0]), refl, nobs)


def levinson_path(x: np.ndarray, max_order: int) -> OrderPath:
    """Yule-Walker fits of every order of the demeaned series ``x`` (1-D, or (c, n))."""
    return levinson_durbin(acovf(x, max_order), max_order, x.shape[-1])
