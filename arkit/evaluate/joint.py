"""A joint predictor that earns its cross-channel terms: a ridge ARX on angular velocities.

The hidden limb's ``k`` channels ``y`` (its angular velocities ``dy``, a vector) follow

    dy_t = sum_{i=1}^{p} A_i dy_{t-i} + sum_{l=0}^{p} B_l dx_{t-l} + v_t        (d: first difference)

with ``x`` the visible channels, observed during the gap (a live tracker still sees them). This
is the hidden block of a VAR of velocities conditioned on the visible channels (the Kalman
update of eqs. 13-15 with the visible channels observed), with shrinkage instead of order
selection: on a two-second history the cross-lags of a full VAR are mostly noise. The ridge
(:func:`arkit.var.ridge.ridge_solve`'s scale-free penalty ``lam n D^2``) shrinks every
coefficient toward a prior: each hidden channel's own least-squares AR(p) on its velocity (the
univariate ARIMA(p, 1, 0), fitted on the same rows) for its own lags, zero for the rest. A huge
penalty gives back the univariate models, a small one the full conditional VAR.

The penalty is chosen the way the predictor is used: by blocked cross-validation of the
*integrated multi-step* error (:func:`blocked_errors`). The last ``blocks`` blocks of ``length``
rows of the history are each predicted through, like a gap, by the fit on the other rows (the
own velocities from the model, the visible ones as observed), integrated to angles, and scored
by the mean squared angle error. A one-step score (leave-one-out) picks penalties that are right
one frame ahead and drift through a gap. The out-of-block one-step errors are also the innovation
covariance of the intervals (they include the parameter uncertainty that in-sample residuals
miss). An explosive velocity recursion is replaced by the stable one of next-best score; nothing
is tuned on the windows the predictor is scored on.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_option, check_order
from ..errors import ArkitTypeError, ArkitValueError, NonFiniteError, ShapeError
from .window import Window

__all__ = ["RidgeARX", "arx_design", "blocked_errors", "integrated_variance", "JOINT_PENALTIES"]

#: The penalties the blocked score chooses from: from almost least squares (``1e-4``) to almost
#: the univariate prior (``100``), a decade apart.
JOINT_PENALTIES = tuple(10.0 ** np.arange(-4.0, 2.01, 1.0))

#: What :class:`RidgeARX` shrinks toward.
PRIORS = ("choose", "zero", "own")


def arx_design(dy: np.ndarray, dx: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``t = p..n-1``: ``[dy_{t-1}, ..., dy_{t-p}, dx_t, dx_{t-1}, ..., dx_{t-p}]`` and ``dy_t``.

    ``dy`` is one channel (1-D) or several (frames, channels); each lag block holds every channel.

    Examples
    --------
    >>> X, Y = arx_design(np.arange(4.0), 10 + np.arange(4.0)[:, None], 1)
    >>> X.tolist(), Y.ravel().tolist()
    ([[0.0, 11.0, 10.0], [1.0, 12.0, 11.0], [2.0, 13.0, 12.0]], [1.0, 2.0, 3.0])
    """
    dy = np.asarray(dy, dtype=float)
    dy = dy[:, None] if dy.ndim == 1 else dy
    dx = np.asarray(dx, dtype=float).reshape(len(dx), -1)
    n = len(dy)
    blocks = [dy[p - i:n - i] for i in range(1, p + 1)] + [dx[p - l:n - l] for l in range(p + 1)]
    return np.hstack(blocks), dy[p:]


def integrated_variance(a: np.ndarray, sigma2, steps: int) -> np.ndarray:
    """Variance of the angle ``h = 1..steps`` frames on when the velocity follows the AR (or VAR)
    ``a`` with innovation variance (covariance) ``sigma2``, the visible channels known.

    The angle error ``h`` steps on is ``sum_{j=1}^{h} C_{h-j} v_{n+j}``, ``C_m = sum_{i<=m} Psi_i``
    with ``Psi`` the MA weights of the velocity recursion, so its covariance is
    ``sum_{m<h} C_m Sigma C_m'``. ``a``: ``(p,)`` with a scalar ``sigma2`` (returns ``(steps,)``),
    or ``(p, k, k)`` with a ``(k, k)`` ``sigma2`` (returns the diagonals, ``(steps, k)``).

    Examples
    --------
    >>> integrated_variance(np.array([]), 1.0, 3).tolist()   # a random walk: h sigma2
    [1.0, 2.0, 3.0]
    """
    a = np.asarray(a, dtype=float)
    scalar = a.ndim == 1
    A = a.reshape(-1, 1, 1) if scalar else a
    S = np.atleast_2d(np.asarray(sigma2, dtype=float))
    p, k = A.shape[0], S.shape[0]
    psi = [np.eye(k)]
    for j in range(1, steps):
        psi.append(sum((A[i] @ psi[j - 1 - i] for i in range(min(p, j))), np.zeros((k, k))))
    cum = np.cumsum(np.stack(psi), axis=0)                       # C_m, m = 0..steps-1
    var = np.cumsum(np.einsum("mab,bc,mac->ma", cum, S, cum), axis=0)
    return var[:, 0] if scalar else var


def _penalties(values) -> np.ndarray:
    """The ridge penalties as a 1-D float array: a non-empty sequence of numbers > 0 (a penalty of
    0 leaves the null directions of a collinear design unbounded)."""
    if isinstance(values, (str, bytes)):
        raise ArkitTypeError(f"penalties must be a sequence of numbers > 0, got a string {values!r}")
    try:
        lams = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ArkitTypeError(f"penalties must be a sequence of numbers > 0, got {values!r}") from None
    if lams.ndim != 1 or not lams.size or not np.all(np.isfinite(lams) & (lams > 0)):
        raise ArkitValueError(f"penalties must be a non-empty sequence of finite numbers > 0, got {values!r}")
    return lams


def _own_prior(G: np.ndarray, R: np.ndarray, p: int, k: int) -> np.ndarray:
    """Each hidden channel's least-squares AR(p) on its own velocity, from the Gram sums, placed
    at its own lags; zero elsewhere (a tiny ridge, ``1e-12`` of the trace, keeps it defined)."""
    own = np.arange(p)[None, :] * k + np.arange(k)[:, None]            # (k, p): channel c's own lags
    g = G[own[:, :, None], own[:, None, :]]                            # (k, p, p)
    r = R[own, np.arange(k)[:, None]]                                  # (k, p)
    g = g + 1e-12 * np.trace(g, axis1=1, axis2=2)[:, None, None] * np.eye(p) + 1e-300 * np.eye(p)
    B0 = np.zeros_like(R)
    B0[own, np.arange(k)[:, None]] = np.linalg.solve(g, r[:, :, None])[:, :, 0]
    return B0


def _ridge_path(G: np.ndarray, R: np.ndarray, scale: np.ndarray, penalties: np.ndarray,
                p: int, k: int) -> np.ndarray:
    """The ridge fits toward both priors (zero, then :func:`_own_prior`) for every penalty:
    ``B = (G + lam diag(scale))^{-1} (R + lam diag(scale) B0)``, from one eigendecomposition:
    with ``S = diag(scale)^{-1/2}`` and ``S G S = V w V'``, ``B = B0 + S V diag(1 / (w + lam))
    V' S (R - G B0)``. Shape ``(2 * penalties, q, k)``, zero prior first."""
    S = 1.0 / np.sqrt(scale)
    w, V = np.linalg.eigh(S[:, None] * G * S[None, :])
    SV = S[:, None] * V
    f = 1.0 / np.maximum(w[None, :] + penalties[:, None], 1e-300)
    out = []
    for B0 in (np.zeros_like(R), _own_prior(G, R, p, k)):
        Z = SV.T @ (R - G @ B0)
        out.append(B0[None] + SV[None] @ (f[:, :, None] * Z[None]))
    return np.concatenate(out)


def _simulate(A: np.ndarray, start: np.ndarray, cross: np.ndarray) -> np.ndarray:
    """Run the velocity recursion ``dy_t = sum_i A_i dy_{t-i} + cross_t`` for ``cross`` (L, J, k)
    with each of the ``J`` models ``A`` (J, p, k, k) from the true ``start`` (p, k; oldest first)."""
    J, p, k, _ = A.shape
    F = np.concatenate(list(np.moveaxis(A, 1, 0)), axis=2) if p else np.zeros((J, k, 0))  # (J, k, p k)
    state = np.broadcast_to(start[::-1].reshape(-1), (J, p * k)).copy()  # [dy_{t-1}, ..., dy_{t-p}]
    out = np.empty(cross.shape)
    for h in range(cross.shape[0]):
        v = (F @ state[:, :, None])[:, :, 0] + cross[h]
        out[h] = v
        state = np.concatenate([v, state[:, :-k]], axis=1) if p else state
    return out


def _split(B: np.ndarray, p: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients ``(q, k)`` -> own lags ``A`` (p, k, k; ``A[i][a, b]``: lag ``i + 1`` of channel
    ``b`` in the equation of ``a``) and the visible block (q - p k, k)."""
    return np.stack([B[i * k:(i + 1) * k].T for i in range(p)]) if p else np.zeros((0, k, k)), B[p * k:]


def _explosive(A: np.ndarray) -> bool:
    p, k, _ = A.shape
    if not p:
        return False
    F = np.zeros((p * k, p * k))
    F[:k] = np.hstack(list(A))
    F[k:, :-k] = np.eye((p - 1) * k)
    return bool(np.abs(np.linalg.eigvals(F)).max() >= 1.0)


def blocked_errors(X: np.ndarray, Y: np.ndarray, p: int, penalties, blocks: int, length: int):
    """Blocked multi-step cross-validation of the ridge ARX, for both priors and every penalty.

    Design rows (:func:`arx_design`) are cut into up to ``blocks`` blocks of ``L = min(length,
    rows // 3)`` rows from the end, while a third of the rows stays before the earliest. Block
    ``b`` is predicted by the ridge fit on every other row (the penalty scale ``diag(X'X)`` of all
    rows held fixed), run as a gap: its own velocities from the model after ``p`` true ones, the
    visible regressors as observed; the velocity errors are integrated to angle errors.

    Returns
    -------
    sse : ndarray (2 * penalties,)
        Sum over blocks, rows and channels of the squared angle errors; the zero prior's
        penalties first, then the own-AR prior's (:func:`_ridge_path`).
    one_step : ndarray (rows scored, 2 * penalties, k)
        The out-of-block one-step errors ``Y_b - X_b B``.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> dy, dx = rng.standard_normal((120, 1)), rng.standard_normal((120, 2))
    >>> X, Y = arx_design(dy, dx, 2)
    >>> sse, e1 = blocked_errors(X, Y, 2, [0.1, 10.0], blocks=3, length=30)
    >>> sse.shape, e1.shape
    ((4,), (60, 4, 1))
    """
    penalties = _penalties(penalties)
    if np.ndim(X) != 2 or np.ndim(Y) != 2 or len(X) != len(Y):
        raise ShapeError(f"X and Y must be 2-D with one row per frame, got shapes {np.shape(X)} and {np.shape(Y)}")
    m, k = Y.shape
    G, R = X.T @ X, X.T @ Y
    scale = np.diag(G).copy()
    scale[scale <= 0] = 1.0
    L = min(int(length), m // 3)
    sse = np.zeros(2 * len(penalties))
    one_step = []
    for b in range(1, int(blocks) + 1):
        r0 = m - b * L
        if L < 1 or r0 < m // 3 or r0 < p:
            break
        Xb, Yb = X[r0:r0 + L], Y[r0:r0 + L]
        Bs = _ridge_path(G - Xb.T @ Xb, R - Xb.T @ Yb, scale, penalties, p, k)
        A = np.stack([_split(B, p, k)[0] for B in Bs])
        cross = np.swapaxes(Xb[None, :, p * k:] @ Bs[:, p * k:], 0, 1)          # (L, J, k)
        pred = _simulate(A, Y[r0 - p:r0], cross)
        sse += np.sum(np.cumsum(Yb[:, None, :] - pred, axis=0) ** 2, axis=(0, 2))
        one_step.append(Yb[:, None, :] - np.swapaxes(Xb[None] @ Bs, 0, 1))
    return sse, (np.concatenate(one_step) if one_step else np.zeros((0, 2 * len(penalties), k)))


class RidgeARX:
    """Ridge ARX on the hidden limb's velocities, with the visible channels as regressors.

    Parameters
    ----------
    order : int
        Lags ``p`` of the hidden velocities and of the visible ones (2: second-order dynamics,
        position, velocity and acceleration).
    penalties : sequence of float
        The ridge penalties the blocked multi-step score chooses from.
    blocks, length : int
        Blocks of the history scored (:func:`blocked_errors`) and their length in frames (30:
        one second at 30 fps, the longest gap of the occlusion protocol).
    prior : {"choose", "zero", "own"}
        What the coefficients shrink toward: zero (a huge penalty holds the angle), each hidden
        channel's own AR(p) on its velocity (a huge penalty is the univariate ARIMA(p, 1, 0)),
        or the one of the two with the better blocked score, penalty by penalty.

    Examples
    --------
    A hidden channel that follows a visible one:

    >>> import numpy as np, pandas as pd, pickle
    >>> rng = np.random.default_rng(0)
    >>> x = np.cumsum(rng.standard_normal(120))
    >>> frame = pd.DataFrame({"hidden": 2 * x + 0.1 * rng.standard_normal(120), "seen": x})
    >>> w = Window(frame.iloc[:90], ["hidden"], frame[["seen"]].iloc[90:], 30)
    >>> mean, var = RidgeARX()(w)
    >>> bool(np.abs(mean[:, 0] - frame["hidden"].to_numpy()[90:]).max() < 1.5), var.shape
    (True, (30, 1))
    >>> pickle.loads(pickle.dumps(RidgeARX()))
    RidgeARX(order=2)
    """

    def __init__(self, order: int = 2, penalties=JOINT_PENALTIES, *, blocks: int = 6, length: int = 30,
                 prior: str = "choose"):
        self.order = check_order(order, "order", minimum=1)
        self.penalties = tuple(float(v) for v in _penalties(penalties))
        self.blocks = check_order(blocks, "blocks", minimum=1)
        self.length = check_order(length, "length", minimum=1)
        self.prior = check_option(prior, "prior", PRIORS)

    def __repr__(self) -> str:
        extra = "" if self.prior == "choose" else f", prior={self.prior!r}"
        return f"RidgeARX(order={self.order}{extra})"

    def fit(self, dy: np.ndarray, dx: np.ndarray):
        """Choose the penalty by :func:`blocked_errors` and fit on every row.

        ``dy`` (frames, k) hidden velocities, ``dx`` (frames, visible) visible ones. Returns the
        own-lag coefficients ``A`` (p, k, k), the visible block ``C`` (rows ``dx_t, ..., dx_{t-p}``
        of the design, k) and the innovation covariance (k, k) of the out-of-block one-step errors.
        """
        p = self.order
        if np.ndim(dy) != 2 or np.ndim(dx) != 2 or len(dy) != len(dx):
            raise ShapeError(f"dy and dx must be 2-D (frames, channels) of equal length, got shapes "
                             f"{np.shape(dy)} and {np.shape(dx)}")
        k = dy.shape[1]
        X, Y = arx_design(dy, dx, p)
        lams = np.asarray(self.penalties)
        grid = np.r_[lams, lams]                         # zero prior, then the own-AR prior
        sse, e1 = blocked_errors(X, Y, p, lams, self.blocks, self.length)
        G, R = X.T @ X, X.T @ Y
        scale = np.diag(G).copy()
        scale[scale <= 0] = 1.0
        Bs = _ridge_path(G, R, scale, lams, p, k)
        allowed = {"choose": [0, 1], "zero": [0], "own": [1]}[self.prior]
        cand = np.flatnonzero(np.isin(np.repeat([0, 1], len(lams)), allowed))
        score = sse[cand] if len(e1) else -grid[cand]         # no block fits: the most shrunk first
        ranked = cand[np.argsort(score, kind="stable")]
        for j in ranked:        # an explosive velocity recursion diverges through a gap: the best stable one
            A, C = _split(Bs[j], p, k)
            if not _explosive(A):
                break
        else:                   # none: the visible terms of the most shrunk fit, own velocities dropped
            j = int(cand[np.argmax(grid[cand])])
            A, C = np.zeros((p, k, k)), _split(Bs[j], p, k)[1]
        resid = e1[:, j] if len(e1) else Y - X @ Bs[j]     # no block fits: in-sample residuals
        return A, C, resid.T @ resid / max(len(resid), 1)

    def __call__(self, window: Window):
        p, steps = self.order, window.steps
        visible = [c for c in window.visible.columns if c in window.history.columns]
        y = window.history[list(window.hidden)].to_numpy(dtype=float)
        x = np.vstack([window.history[visible].to_numpy(dtype=float), window.visible[visible].to_numpy(dtype=float)])
        bad = [c for c, ok in zip(list(window.hidden) + visible, np.r_[np.isfinite(y).all(axis=0),
                                                                          np.isfinite(x).all(axis=0)]) if not ok]
        if bad:
            raise NonFiniteError(f"RidgeARX needs finite history and visible values; channel {bad[0]!r} has NaN "
                                 "or inf (fill or drop it first)")
        dy, dx_all = np.diff(y, axis=0), np.diff(x, axis=0).reshape(len(x) - 1, -1)   # visible: through the gap
        n = len(dy)
        if n < 2 * p + 2:
            raise ArkitValueError(f"RidgeARX(order={p}) needs at least {2 * p + 3} frames of history, got {len(y)}")
        dx_all = dx_all[:, np.ptp(dx_all[:n], axis=0) > 0] if dx_all.size else dx_all
        A, C, sigma = self.fit(dy, dx_all[:n])
        rows = np.hstack([dx_all[n - l:n - l + steps] for l in range(p + 1)]) if dx_all.shape[1] else np.zeros((steps, 0))
        v = _simulate(A[None], dy[n - p:n], (rows @ C)[:, None, :])[:, 0, :]
        return y[-1] + np.cumsum(v, axis=0), integrated_variance(A, sigma, steps)
