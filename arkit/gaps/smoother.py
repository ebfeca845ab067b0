"""Linear models of joint angles observed exactly, and their fixed-interval smoother.

Two model families fill gaps offline (:mod:`arkit.gaps.offline`):

* the **integrated VAR** of the angular velocities ``v_t = y_t - y_{t-1}`` of a hidden channel and
  its visible donors,

      v_t - mu = A_1 (v_{t-1} - mu) + ... + A_p (v_{t-p} - mu) + e_t,   e_t ~ N(0, Sigma),

  VARIMA(p, 1, 0). In levels this is the VAR(p + 1) with a unit root
  ``y_t = B_1 y_{t-1} + ... + B_{p+1} y_{t-p-1} + mu + e_t`` with ``B_1 = I + A_1``,
  ``B_i = A_i - A_{i-1}`` and ``B_{p+1} = -A_p`` (:func:`levels_coef`). With ``p = 0`` and no donor
  its smoothed mean is the straight line between the gap's ends (the bridge of a random walk);
  with a donor it bends like the donor (a pattern fill); persistent velocities give smooth,
  spline-like bridges;
* the **stationary AR** of the angles of one channel (the paper's model, as
  ``predict_gaps(causal=False)`` fits it), which returns to the motion's own mean and cycle
  where an integrated model drifts.

Both are VARs in levels; :func:`smooth_exact` runs their block-companion form (eqs. 5-9) through
the Kalman filter with exact observations (R = 0, the paper's ``w_n = 0``) and the
Rauch-Tung-Striebel smoother back, so each hidden frame is estimated from every frame: before
the gap, after it, and the visible channels in it.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import InsufficientDataError, UnstableModelWarning
from ..kalman._recursions import backward, forward
from ..statespace import companion

__all__ = ["runs", "fit_velocity_var", "fit_stationary_var", "levels_coef", "smooth_integrated", "smooth_exact",
           "fit_stationary_ar"]


def runs(complete: np.ndarray) -> list[tuple[int, int]]:
    """The maximal runs ``[a, b)`` of True in a boolean vector.

    Examples
    --------
    >>> runs(np.array([True, True, False, True]))
    [(0, 2), (3, 4)]
    """
    d = np.diff(np.r_[0, complete.astype(int), 0])
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def _regression(v_runs: list[np.ndarray], p: int, skip: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``(v_t, [v_{t-1} ... v_{t-p}])`` whose lags lie in one run; the first ``skip - p`` rows
    of each run are dropped so that every order is fitted on the same targets."""
    ys, xs = [], []
    for v in v_runs:
        if len(v) <= skip:
            continue
        ys.append(v[skip:])
        lags = [v[skip - i - 1:len(v) - i - 1] for i in range(p)]  # v_{t-1}, ..., v_{t-p}
        xs.append(np.concatenate(lags, axis=1) if p else np.zeros((len(v) - skip, 0)))
    k = v_runs[0].shape[1]
    if not ys:
        return np.zeros((0, k)), np.zeros((0, k * p))
    return np.concatenate(ys), np.concatenate(xs)


def fit_velocity_var(Y: np.ndarray, max_order: int = 6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares VAR(p) of the velocities of ``Y`` over every run of complete frames.

    The order (0 to ``max_order``, clipped to what the data support) has the least AICc,
    ``log det Sigma + 2 k q / (n - q - 1)`` with ``q = k p + 1`` coefficients per equation, every
    order fitted on the same ``n`` targets; orders whose model is explosive are passed over.

    Parameters
    ----------
    Y : (n, k)
        The channels, NaN where hidden.
    max_order : int

    Returns
    -------
    A : (p, k, k), Sigma : (k, k), mu : (k,)
        The coefficients, the innovation covariance (maximum likelihood) and the mean velocity.

    Examples
    --------
    A random walk with drift 0.5 has no persistence in its velocities:

    >>> y = np.cumsum(0.5 + np.random.default_rng(0).standard_normal(500))[:, None]
    >>> A, sigma, mu = fit_velocity_var(y, 4)
    >>> A.shape[0], round(float(mu[0]), 1), round(float(sigma[0, 0]), 1)
    (0, 0.5, 1.0)
    """
    complete = np.isfinite(Y).all(axis=1)
    return _fit_runs([np.diff(Y[a:b], axis=0) for a, b in runs(complete) if b - a >= 2], Y.shape[1],
                     max_order, "velocities")


def fit_stationary_var(Y: np.ndarray, max_order: int = 9) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares stationary VAR(p) of the levels of ``Y`` over every run of complete frames.

    As :func:`fit_velocity_var`, on the angles themselves: ``Y_t - mu = B_1 (Y_{t-1} - mu) + ...``,
    order by AICc, orders whose model is not stationary passed over. Unlike
    :func:`fit_stationary_ar` (Burg on the longest observed run) it uses every observed run, so a
    gap's two sides both count, and so do the frames between pseudo-gaps.

    Parameters
    ----------
    Y : (n, k)
        The channels, NaN where hidden.
    max_order : int

    Returns
    -------
    B : (p, k, k), Sigma : (k, k), mu : (k,)
        The coefficients (as :func:`smooth_exact` takes them), the innovation covariance and the mean.

    Examples
    --------
    >>> from arkit import ARModel
    >>> y = ARModel([0.8], 1.0, 5.0).simulate(2000, seed=1)[:, None]
    >>> y[900:950] = np.nan
    >>> B, sigma, mu = fit_stationary_var(y, 4)
    >>> bool(abs(B[:, 0, 0].sum() - 0.8) < 0.05), round(float(mu[0]))
    (True, 5)
    """
    complete = np.isfinite(Y).all(axis=1)
    return _fit_runs([Y[a:b] for a, b in runs(complete)], Y.shape[1], max_order, "frames")


def _fit_runs(v_runs: list, k: int, max_order: int, what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The least-squares VAR of the series ``v_runs`` (order by AICc, stable orders only)."""
    n_v = sum(len(v) for v in v_runs)
    if n_v < k + 2:
        raise InsufficientDataError(f"{n_v} {what} in complete frames; at least {k + 2} are needed "
                                    f"to fit {k} channel(s)")
    mu = np.concatenate(v_runs).mean(axis=0)
    v_runs = [v - mu for v in v_runs]
    cap = max_order
    while cap > 0 and sum(max(len(v) - cap, 0) for v in v_runs) < 2 * (k * cap + 1) + 2:
        cap -= 1
    best = None
    for p in range(cap + 1):
        A, sigma, n = _least_squares(v_runs, p, cap, k)
        sign, logdet = np.linalg.slogdet(sigma)
        q = k * p + 1
        if sign <= 0 or (p and np.max(np.abs(np.linalg.eigvals(companion(A)))) >= 1):
            continue
        aicc = logdet + 2 * k * q / (n - q - 1)
        if best is None or aicc < best[0]:
            best = (aicc, p)
    if best is None:
        raise InsufficientDataError(f"no stable model of the {what} could be fitted to the complete frames")
    A, sigma, _ = _least_squares(v_runs, best[1], best[1], k)  # the chosen order on all its targets
    return A, sigma, mu


def _least_squares(v_runs, p: int, skip: int, k: int) -> tuple[np.ndarray, np.ndarray, int]:
    target, lags = _regression(v_runs, p, skip)
    if p:
        coef, *_ = np.linalg.lstsq(lags, target, rcond=None)
        resid = target - lags @ coef
        A = coef.reshape(p, k, k).transpose(0, 2, 1)  # A[i] maps v_{t-i-1} to v_t
    else:
        resid, A = target, np.zeros((0, k, k))
    sigma = resid.T @ resid / len(target)
    # a floor far below any measurement's precision keeps Sigma invertible when a channel moves
    # deterministically (a straight line: its velocity never changes), whose fill is then exact
    floor = 1e-12 * max(1.0, float(np.mean(np.diag(sigma))))
    return A, sigma + floor * np.eye(k), len(target)


def levels_coef(A: np.ndarray) -> np.ndarray:
    """The VAR(p + 1) coefficients of the levels of an integrated VAR(p) of velocities.

    Examples
    --------
    >>> levels_coef(np.array([[[0.5]]]))[:, 0, 0].tolist()  # (1 - L)(1 - 0.5 L) = 1 - 1.5 L + 0.5 L^2
    [1.5, -0.5]
    """
    p = A.shape[0]
    k = A.shape[-1]
    B = np.zeros((p + 1, k, k))
    B[0] = np.eye(k)
    B[:p] += A
    B[1:] -= A
    return B


def smooth_integrated(Y: np.ndarray, A: np.ndarray, sigma: np.ndarray, mu: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed mean and variance of every entry of ``Y`` (NaN where hidden) under the integrated
    VAR ``(A, sigma, mu)`` of :func:`fit_velocity_var`: :func:`smooth_exact` of its levels model
    (:func:`levels_coef`), the drift ``t mu`` removed.

    Returns
    -------
    mean, var : (n, k)
        ``Y`` with its hidden entries filled, and their variance (0 where observed).
    """
    t = np.arange(len(Y), dtype=float)[:, None]
    return smooth_exact(Y, levels_coef(A), sigma, t * mu)


def smooth_exact(Y: np.ndarray, B: np.ndarray, sigma: np.ndarray, offset) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed mean and variance of every entry of ``Y`` (NaN where hidden) under the VAR
    ``Y_t - o_t = B_1 (Y_{t-1} - o_{t-1}) + ... + B_s (Y_{t-s} - o_{t-s}) + e_t``, ``e_t ~ N(0, sigma)``,
    observed exactly where finite (R = 0, the paper's ``w_n = 0``), ``o`` the ``offset``.

    The block-companion form (eqs. 5-9) is run forward by the Kalman filter and back by the
    Rauch-Tung-Striebel smoother. Observations are exact, so ``s`` complete frames fix the state:
    the frames before and after a gap that matter are its ``s`` neighbours on either side (and
    the visible channels in it). Each *episode* (gaps closer than ``s`` frames merged) is smoothed
    on that stretch alone, the filter started from the exact state before it; this gives the
    same values as running through the whole series, in a fraction of the time. An episode
    without ``s`` complete frames before it keeps its NaN.

    Parameters
    ----------
    Y : (n, k)
    B : (s, k, k)
        ``B[i]`` maps ``Y_{t-i-1}`` to ``Y_t``; ``s = 0`` is white noise around the offset.
    sigma : (k, k)
    offset : (n, k), (k,) or scalar
        The mean (or drift) removed before filtering and added back.

    Returns
    -------
    mean, var : (n, k)
        ``Y`` with its hidden entries filled, and their variance (0 where observed).

    Examples
    --------
    An AR(1) around 10 hidden for one frame between 12 and 12: the mean is ``10 + a (2 + 2) / (1 + a^2)``.

    >>> y = np.array([[12.0], [np.nan], [12.0]])
    >>> m, v = smooth_exact(y, np.array([[[0.5]]]), np.eye(1), 10.0)
    >>> float(m[1, 0]), float(v[1, 0])
    (11.6, 0.8)
    """
    n, k = Y.shape
    s = B.shape[0]  # state lags
    Z = Y - np.broadcast_to(offset, Y.shape)
    complete = np.isfinite(Z).all(axis=1)
    mean, var = Y.copy(), np.zeros((n, k))
    if s == 0:  # white noise: every hidden entry is its offset, with the innovation variance
        hidden = ~np.isfinite(Y)
        mean[hidden] = np.broadcast_to(offset, Y.shape)[hidden]
        var[hidden] = np.broadcast_to(np.diag(sigma), Y.shape)[hidden]
        return mean, var
    F = companion(B)
    G = np.zeros((F.shape[0], k))
    G[:k] = np.eye(k)
    GQG = G @ sigma @ G.T
    H = G.T.copy()
    spans = [(a, b, min(b + s, n)) for a, b in _episodes(complete, s) if a >= s and complete[a - s:a].all()]
    if not spans:
        return mean, var
    # every episode is one instance of a batched filter, started from its own exact state
    b_n, T = len(spans), max(stop - a for a, _, stop in spans)
    Zb = np.full((b_n, T, k), np.nan)
    x0 = np.empty((b_n, F.shape[0]))
    for i, (a, _, stop) in enumerate(spans):
        Zb[i, :stop - a] = Z[a:stop]
        x0[i] = F @ Z[a - s:a][::-1].ravel()  # (y_{a-1}, ..., y_{a-s}) are known exactly
    lengths = np.array([stop - a for a, _, stop in spans])
    rep = lambda m: np.repeat(m[None], b_n, axis=0)  # noqa: E731
    fw = forward(rep(F), rep(GQG), H, np.zeros((b_n, k, k)), x0, rep(GQG), Zb, lengths,
                 keep_cov=True, r_zero=True, companion=True)
    xs, Vs = backward(F, H, fw)
    back = np.broadcast_to(offset, Y.shape)
    for i, (a, b, _) in enumerate(spans):
        filled = xs[i, :b - a, :k] + back[a:b]
        fvar = np.maximum(np.diagonal(Vs[i, :b - a, :k, :k], axis1=1, axis2=2), 0.0)
        hidden = ~np.isfinite(Y[a:b])
        mean[a:b][hidden] = filled[hidden]
        var[a:b][hidden] = fvar[hidden]
    return mean, var


def _episodes(complete: np.ndarray, s: int) -> list[tuple[int, int]]:
    """Runs of incomplete frames, merged when fewer than ``s`` complete frames separate them."""
    out: list[list[int]] = []
    for a, b in runs(~complete):
        if out and a - out[-1][1] < s:
            out[-1][1] = b
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def fit_stationary_ar(y: np.ndarray, method: str = "burg") -> tuple[np.ndarray, float, float]:
    """The AR model of the angles of one channel (:func:`arkit.fit_ar`, order by AIC) on its
    longest observed run, as ``predict_gaps(causal=False)`` fits it.

    Returns
    -------
    B : (p, 1, 1), sigma2, mean
        The coefficients as :func:`smooth_exact` takes them, the innovation variance and the mean.
    """
    from ..ar.fit import fit_ar

    lengths = [(b - a, a, b) for a, b in runs(np.isfinite(y))]
    if not lengths:
        raise InsufficientDataError("no observed frame")
    n, a, b = max(lengths)
    if n < 3:
        raise InsufficientDataError(f"the longest observed run has {n} frames")
    if np.ptp(y[a:b]) == 0:
        raise InsufficientDataError("the longest observed run is constant")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UnstableModelWarning)
        model = fit_ar(y[a:b], method=method).model
    if any(issubclass(w.category, UnstableModelWarning) for w in caught):
        raise InsufficientDataError("the AR fitted to the longest observed run is not stationary")
    # a floor far below any measurement's precision, as for the velocity VAR: a channel the AR
    # predicts (almost) exactly keeps a positive innovation variance
    sigma2 = max(float(model.sigma2), 1e-10 * max(1.0, float(np.var(y[a:b]))))
    return model.coef[:, None, None].copy(), sigma2, float(model.mean)
