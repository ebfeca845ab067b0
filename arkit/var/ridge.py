"""Ridge (shrinkage) regression for vector autoregressions, and the choice of its penalty.

A VAR(p) of ``k`` channels, ``y_t = c + sum_i A_i y_{t-i} + v_t``, has ``k^2 p`` coefficients;
fitted on a two-second history of a few channels it overfits (the cross-lags mostly). Ridge
shrinks the coefficients toward a prior ``B0`` (zero, or a population estimate):

    B = argmin ||Y - X B||^2 + lam ||D (B - B0)||^2 = (X'X + lam D^2)^{-1} (X'Y + lam D^2 B0),

with ``D`` the diagonal of the regressors' standard deviations (the penalty is scale-free)
and the intercept never shrunk. ``lam = 0`` is ordinary least squares (statsmodels' VAR);
``lam -> inf`` is ``B0``. The penalty is chosen by honest out-of-sample scores: rolling
one-step forecasts inside one history (:func:`rolling_one_step_errors`) or leave-one-group-out
over sequences (:func:`group_cv_scores`), both from running Gram sums, not refits.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..errors import ArkitValueError, InsufficientDataError, ShapeError

__all__ = ["ridge_solve", "var_design", "ridge_var", "rolling_one_step_errors", "loo_errors", "group_cv_scores",
           "PENALTY_GRID"]

#: Penalties tried by default: ``lam`` per row of data, from almost OLS to almost the prior.
PENALTY_GRID = tuple(10.0 ** np.arange(-4.0, 1.01, 1.0))


def _penalty_matrix(G: np.ndarray, n: int, lam: float, intercept: bool) -> np.ndarray:
    """``lam * n * D^2``: D^2 the diagonal of the centred Gram over n (the regressors' variances)."""
    d = np.diag(G) / max(n, 1)
    d = np.where(d > 0, d, 1.0)
    if intercept:
        d[0] = 0.0
    return lam * n * np.diag(d)


def ridge_solve(X: np.ndarray, Y: np.ndarray, penalty: float, prior: np.ndarray | None = None, *,
                intercept: bool = True) -> np.ndarray:
    """``(X'X + lam n D^2)^{-1} (X'Y + lam n D^2 B0)``: ridge toward ``prior``, scale-free.

    ``D^2`` holds the regressors' mean squares (column 0, the intercept when ``intercept``, is
    not shrunk). ``penalty`` is ``lam``, per row of data.

    Examples
    --------
    >>> X = np.c_[np.ones(4), [0.0, 1.0, 2.0, 3.0]]
    >>> ridge_solve(X, 2 * X[:, 1:] + 1, 0.0).ravel().round(6).tolist()
    [1.0, 2.0]
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    if X.ndim != 2 or Y.ndim != 2 or len(X) != len(Y):
        raise ShapeError(f"X and Y must be 2-D with the same rows, got {X.shape} and {Y.shape}")
    if not penalty >= 0:
        raise ArkitValueError(f"penalty must be >= 0, got {penalty}")
    G = X.T @ X
    P = _penalty_matrix(G, len(X), penalty, intercept)
    rhs = X.T @ Y
    if prior is not None:
        rhs = rhs + P @ np.asarray(prior, dtype=float)
    try:
        return sla.cho_solve(sla.cho_factor(G + P), rhs)
    except np.linalg.LinAlgError:  # singular (collinear regressors, lam = 0): the minimum-norm solution
        return np.linalg.lstsq(G + P, rhs, rcond=None)[0]


def var_design(y: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """The regression of a VAR(p): rows ``t = p..n-1`` of ``[1, y_{t-1}, ..., y_{t-p}]`` and ``y_t``.

    Examples
    --------
    >>> X, Y = var_design(np.arange(8.0).reshape(4, 2), 1)
    >>> X.tolist(), Y[:, 0].tolist()
    ([[1.0, 0.0, 1.0], [1.0, 2.0, 3.0], [1.0, 4.0, 5.0]], [2.0, 4.0, 6.0])
    """
    y = np.asarray(y, dtype=float)
    if y.ndim != 2:
        raise ShapeError(f"y must be (frames, channels), got shape {y.shape}")
    n, k = y.shape
    if order < 0 or n <= order:
        raise InsufficientDataError(f"a VAR({order}) needs more than {order} frames, got {n}")
    lags = [y[order - i:n - i] for i in range(1, order + 1)]
    X = np.column_stack([np.ones(n - order)] + lags) if lags else np.ones((n - order, 1))
    return X, y[order:]


def ridge_var(y: np.ndarray, order: int, penalty: float, prior: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A ridge VAR(p): ``(intercept (k,), coef (p, k, k), sigma (k, k))``.

    ``coef[i - 1]`` is ``A_i`` in ``y_t = c + sum_i A_i y_{t-i} + v_t``; ``sigma`` is the
    residual covariance over the ``n - p`` rows, divided by ``n - p - (1 + k p)`` (OLS's
    unbiased divisor, floored at 1). ``prior`` is a ``(p, k, k)`` array of coefficients to
    shrink toward (default zero). ``penalty=0`` is statsmodels' ``VAR(y).fit(p)``.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> y = np.zeros((5000, 2))
    >>> for t in range(1, 5000):
    ...     y[t] = [[0.5, 0.2], [0.0, 0.8]] @ y[t - 1] + rng.standard_normal(2)
    >>> c, A, S = ridge_var(y, 1, 0.0)
    >>> np.round(A[0], 1).tolist()
    [[0.5, 0.2], [0.0, 0.8]]
    """
    X, Y = var_design(y, order)
    k = Y.shape[1]
    B0 = None
    if prior is not None:
        prior = np.asarray(prior, dtype=float)
        if prior.shape != (order, k, k):
            raise ShapeError(f"prior must be ({order}, {k}, {k}), got {prior.shape}")
        B0 = np.vstack([np.zeros((1, k))] + [prior[i].T for i in range(order)])
    B = ridge_solve(X, Y, penalty, B0)
    resid = Y - X @ B
    dof = max(len(Y) - X.shape[1], 1)
    coef = np.stack([B[1 + i * k:1 + (i + 1) * k].T for i in range(order)]) if order else np.zeros((0, k, k))
    return B[0], coef, resid.T @ resid / dof


def rolling_one_step_errors(X: np.ndarray, Y: np.ndarray, penalties, start: int,
                            prior: np.ndarray | None = None, *, intercept: bool = True) -> np.ndarray:
    """One-step forecast errors of ridge fits on the rows before each row ``t >= start``.

    Row ``t`` is predicted by the ridge fit on rows ``0..t-1`` for each penalty: an honest,
    causal score inside one history (the fit never sees the row it predicts). The Gram
    sums are updated a row at a time. ``intercept``: column 0 is an unshrunk intercept.

    Returns
    -------
    ndarray, shape (len(penalties), rows - start, outputs)

    Examples
    --------
    >>> X = np.c_[np.ones(6), np.arange(6.0)]
    >>> e = rolling_one_step_errors(X, 3 * X[:, 1:], [0.0], start=3)
    >>> bool(np.abs(e).max() < 1e-9)
    True
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    penalties = np.atleast_1d(np.asarray(penalties, dtype=float))
    if not 0 < start < len(X):
        raise ArkitValueError(f"start must be in 1..{len(X) - 1}, got {start}")
    G = X[:start].T @ X[:start]
    R = X[:start].T @ Y[:start]
    out = np.empty((len(penalties), len(X) - start, Y.shape[1]))
    for t in range(start, len(X)):
        for j, lam in enumerate(penalties):
            P = _penalty_matrix(G, t, lam, intercept)
            rhs = R if prior is None else R + P @ prior
            B = np.linalg.lstsq(G + P, rhs, rcond=None)[0]
            out[j, t - start] = Y[t] - X[t] @ B
        G += np.outer(X[t], X[t])
        R += np.outer(X[t], Y[t])
    return out


def loo_errors(X: np.ndarray, Y: np.ndarray, penalties, *, intercept: bool = False) -> np.ndarray:
    """Leave-one-out residuals of the ridge fit, for each penalty, from one SVD (PRESS):
    ``e_i / (1 - H_ii)`` with ``H`` the ridge hat matrix; each row is predicted by the fit
    on all the other rows, with no refit. The penalty matrix ``lam n D^2`` is that of all the
    rows, held fixed while a row is left out (so the identity is exact).

    Returns
    -------
    ndarray, shape (len(penalties), rows, outputs)

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> X, Y = rng.standard_normal((8, 2)), rng.standard_normal((8, 1))
    >>> e = loo_errors(X, Y, [0.5])[0]
    >>> P = 0.5 * np.diag((X ** 2).sum(0))                     # lam n D^2 of all 8 rows
    >>> Xo, Yo = np.delete(X, 3, 0), np.delete(Y, 3, 0)
    >>> B = np.linalg.solve(Xo.T @ Xo + P, Xo.T @ Yo)
    >>> bool(np.allclose(e[3], Y[3] - X[3] @ B))
    True
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    n = len(X)
    d = np.diag(_penalty_matrix(X.T @ X, n, 1.0, intercept)) / n   # the penalty's scale D^2
    free = d == 0
    S = 1.0 / np.sqrt(np.where(free, 1.0, d))
    U, sv, _ = np.linalg.svd(X * S, full_matrices=False)
    UtY = U.T @ Y
    out = np.empty((len(penalties), n, Y.shape[1]))
    for j, lam in enumerate(penalties):
        if np.any(free) and lam > 0:   # an unshrunk column: solve directly (rare; small problems)
            P = _penalty_matrix(X.T @ X, n, lam, intercept)
            Hm = X @ np.linalg.solve(X.T @ X + P, X.T)
            h, fit = np.diag(Hm), Hm @ Y
        else:
            f = sv ** 2 / (sv ** 2 + lam * n)
            h = np.einsum("ij,j,ij->i", U, f, U)
            fit = U @ (f[:, None] * UtY)
        out[j] = (Y - fit) / np.maximum(1.0 - h, 1e-12)[:, None]
    return out


def group_cv_scores(Xs, Ys, penalties, *, intercept: bool = False, folds: int | None = None) -> np.ndarray:
    """Leave-groups-out mean squared error of ridge fits, for each penalty.

    Each group (a sequence) is predicted by the fit on the groups outside its fold, from the
    Gram sums ``X'X`` and ``X'Y`` minus the fold's own: never by a fit that saw it. With
    ``folds=None`` every group is its own fold (leave-one-group-out); else groups are dealt
    round-robin into ``folds`` folds.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> Xs = [rng.standard_normal((50, 3)) for _ in range(4)]
    >>> Ys = [x @ [[1.0], [0.0], [-1.0]] + 0.1 * rng.standard_normal((50, 1)) for x in Xs]
    >>> s = group_cv_scores(Xs, Ys, [1e-4, 10.0])
    >>> bool(s[0] < s[1])
    True
    """
    if len(Xs) < 2 or len(Xs) != len(Ys):
        raise ArkitValueError("group_cv_scores needs at least two groups, as many X as Y")
    nf = len(Xs) if folds is None else max(2, min(int(folds), len(Xs)))
    members = [list(range(f, len(Xs), nf)) for f in range(nf)]
    Gs = [sum(Xs[i].T @ Xs[i] for i in m) for m in members]
    Rs = [sum(Xs[i].T @ Ys[i] for i in m) for m in members]
    Ns = [sum(len(Xs[i]) for i in m) for m in members]
    Ts = [sum(float(np.sum(Ys[i] ** 2)) for i in m) for m in members]
    G, R, n = sum(Gs), sum(Rs), sum(Ns)
    sse = np.zeros(len(penalties))
    for Gf, Rf, nfold, Tf in zip(Gs, Rs, Ns, Ts):
        # one eigendecomposition per fold serves every penalty: with D the penalty's diagonal
        # and S = D^{-1/2}, (Gi + c D)^{-1} = S V diag(1 / (w + c)) V' S for S Gi S = V w V'
        Gi, Ri, ni = G - Gf, R - Rf, n - nfold
        d = np.diag(_penalty_matrix(Gi, ni, 1.0, intercept)) / max(ni, 1)
        free = d == 0                                   # the unshrunk intercept: a tiny ridge
        d = np.where(free, 1e-12 * max(d.max(), 1.0), d)
        S = 1.0 / np.sqrt(d)
        w, V = np.linalg.eigh(S[:, None] * Gi * S[None, :])
        SV = S[:, None] * V
        Z, Zf = SV.T @ Ri, SV.T @ Rf
        H = SV.T @ Gf @ SV
        for j, lam in enumerate(penalties):
            C = Z / np.maximum(w + lam * ni, 1e-300)[:, None]     # B = S V C
            # ||Y_f - X_f B||^2 from the fold's sums: tr(Y'Y) - 2 tr(B'X'Y) + tr(B'X'X B)
            sse[j] += Tf - 2.0 * float(np.sum(C * Zf)) + float(np.sum(C * (H @ C)))
    return sse / sum(y.size for y in Ys)
