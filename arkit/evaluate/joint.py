"""A joint predictor that earns its cross-channel terms: a ridge ARX on angular velocities.

The hidden limb's ``k`` channels ``y`` (its angular velocities ``dy``, a vector) follow

    dy_t = sum_{i=1}^{p} A_i dy_{t-i} + gamma (y_{t-1} - mu) + c + sum_{l=0}^{m} B_l dx_{t-l} + v_t

(``d``: first difference) with ``x`` the visible channels, observed during the gap (a live tracker
still sees them). This is the hidden block of a VAR conditioned on the visible channels (the
Kalman update of eqs. 13-15 with the visible channels observed), written in error-correction form:
the velocities' own lags, the angles' level ``y_{t-1} - mu`` (``mu`` their mean over the history)
and an intercept, and the visible velocities (by default only the current one, ``m = 0``: a two-
second history cannot estimate ``p + 1`` lags of every visible channel). Joint angles are bounded:
over a long history an angle returns toward its usual range, which a model of velocities alone
forgets (``level=False``). Shrinkage replaces order selection: the ridge
(:func:`arkit.var.ridge.ridge_solve`'s scale-free penalty ``lam n D^2``) shrinks every coefficient
toward a prior, either zero (a huge penalty holds the angle) or each hidden channel's own
least-squares model fitted on the same rows, its AR(p + 1) on its angle with intercept (its
ARIMA(p, 1, 0) with ``level=False``), zero for the rest. A huge penalty gives back the univariate
models, a small one the full conditional VAR.

The prior and the penalty are chosen the way the predictor is used: by blocked cross-validation of
the *integrated multi-step* error (:func:`blocked_errors`). The last ``blocks`` blocks of
``length`` rows of the history are each predicted through, like a gap, by the fit on the other
rows (the own velocities and the level from the model, the visible ones as observed), integrated
to angles, and scored by the mean squared angle error. A one-step score (leave-one-out) picks
penalties that are right one frame ahead and drift through a gap. The out-of-block one-step errors
are also the innovation covariance of the intervals (they include the parameter uncertainty that
in-sample residuals miss). An explosive recursion is replaced by the stable one of next-best
score; nothing is tuned on the windows the predictor is scored on.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_flag, check_option, check_order
from ..errors import ArkitTypeError, ArkitValueError, NonFiniteError, ShapeError
from .window import Window

__all__ = ["RidgeARX", "ARXFit", "arx_design", "blocked_errors", "integrated_variance", "JOINT_PENALTIES"]

#: The penalties the blocked score chooses from: from almost least squares (``1e-4``) to almost
#: the univariate prior (``100``), a decade apart.
JOINT_PENALTIES = tuple(10.0 ** np.arange(-4.0, 2.01, 1.0))

#: What :class:`RidgeARX` shrinks toward.
PRIORS = ("choose", "zero", "own")


def arx_design(dy: np.ndarray, dx: np.ndarray, p: int, level: np.ndarray | None = None,
               visible_lags: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``t = p..n-1``: ``[dy_{t-1}, ..., dy_{t-p}, dx_t, dx_{t-1}, ..., dx_{t-p}]`` and ``dy_t``.

    ``dy`` is one channel (1-D) or several (frames, channels); each lag block holds every channel.
    With ``level`` (the hidden angles before each velocity, ``level[t] = y_t`` for ``dy_t = y_{t+1}
    - y_t``, less their mean; same shape as ``dy``), the rows are ``[dy_{t-1}, ..., dy_{t-p},
    level_t, 1, dx_t, ..., dx_{t-p}]``: the error-correction form of a VAR in levels.
    ``visible_lags`` (default ``p``) ends the visible block at ``dx_{t-visible_lags}``.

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
    blocks = [dy[p - i:n - i] for i in range(1, p + 1)]
    if level is not None:
        level = np.asarray(level, dtype=float).reshape(dy.shape)
        blocks += [level[p:], np.ones((n - p, 1))]
    m = p if visible_lags is None else min(int(visible_lags), p)
    blocks += [dx[p - l:n - l] for l in range(m + 1)]
    return np.hstack(blocks), dy[p:]


def integrated_variance(a: np.ndarray, sigma2, steps: int, gamma: np.ndarray | None = None) -> np.ndarray:
    """Variance of the angle ``h = 1..steps`` frames on when the velocity follows the AR (or VAR)
    ``a`` with innovation variance (covariance) ``sigma2``, the visible channels known.

    The angle error ``h`` steps on is ``sum_{j=1}^{h} C_{h-j} v_{n+j}``, ``C_m = sum_{i<=m} Psi_i``
    with ``Psi`` the MA weights of the velocity recursion, so its covariance is
    ``sum_{m<h} C_m Sigma C_m'``. ``a``: ``(p,)`` with a scalar ``sigma2`` (returns ``(steps,)``),
    or ``(p, k, k)`` with a ``(k, k)`` ``sigma2`` (returns the diagonals, ``(steps, k)``).
    With the error-correction term ``gamma`` (``(k, k)``, or a scalar for ``(p,)``: ``dy_t = gamma
    y_{t-1} + sum_i a_i dy_{t-i}``), ``C_m`` are the MA weights of the angles' VAR(p + 1),
    ``Phi_1 = I + gamma + a_1``, ``Phi_i = a_i - a_{i-1}``, ``Phi_{p+1} = -a_p`` (the same as the
    cumulated ones when ``gamma = 0``).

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
    if gamma is None:
        psi = [np.eye(k)]
        for j in range(1, steps):
            psi.append(sum((A[i] @ psi[j - 1 - i] for i in range(min(p, j))), np.zeros((k, k))))
        cum = np.cumsum(np.stack(psi), axis=0)                   # C_m, m = 0..steps-1
    else:
        Phi = _levels_var(A, np.asarray(gamma, dtype=float).reshape(k, k))
        cum = [np.eye(k)]
        for j in range(1, steps):
            cum.append(sum((Phi[i] @ cum[j - 1 - i] for i in range(min(p + 1, j))), np.zeros((k, k))))
        cum = np.stack(cum)
    var = np.cumsum(np.einsum("mab,bc,mac->ma", cum, S, cum), axis=0)
    return var[:, 0] if scalar else var


def _levels_var(A: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """The angles' VAR(p + 1) coefficients ``Phi`` (p + 1, k, k) of the error-correction form
    ``dy_t = gamma y_{t-1} + sum_i A_i dy_{t-i}``."""
    k = gamma.shape[0]
    Ap = np.concatenate([A, np.zeros((1, k, k))])
    Phi = Ap - np.concatenate([np.zeros((1, k, k)), A])
    Phi[0] += np.eye(k) + gamma
    return Phi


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


def _own_prior(G: np.ndarray, R: np.ndarray, p: int, k: int, level: bool = False) -> np.ndarray:
    """Each hidden channel's least-squares AR(p) on its own velocity, from the Gram sums, placed
    at its own lags; zero elsewhere (a tiny ridge, ``1e-12`` of the trace, keeps it defined).
    With ``level``, its own level and the intercept join its own lags: the channel's own
    least-squares AR(p + 1) on its angle, with intercept, in error-correction form."""
    own = np.arange(p)[None, :] * k + np.arange(k)[:, None]            # (k, p): channel c's own lags
    if level:
        own = np.hstack([own, p * k + np.arange(k)[:, None], np.full((k, 1), p * k + k)])
    q = own.shape[1]
    g = G[own[:, :, None], own[:, None, :]]                            # (k, q, q)
    r = R[own, np.arange(k)[:, None]]                                  # (k, q)
    g = g + 1e-12 * np.trace(g, axis1=1, axis2=2)[:, None, None] * np.eye(q) + 1e-300 * np.eye(q)
    B0 = np.zeros_like(R)
    B0[own, np.arange(k)[:, None]] = np.linalg.solve(g, r[:, :, None])[:, :, 0]
    return B0


def _ridge_path(G: np.ndarray, R: np.ndarray, scale: np.ndarray, penalties: np.ndarray,
                p: int, k: int, level: bool = False) -> np.ndarray:
    """The ridge fits toward both priors (zero, then :func:`_own_prior`) for every penalty:
    ``B = (G + lam diag(scale))^{-1} (R + lam diag(scale) B0)``, from one eigendecomposition:
    with ``S = diag(scale)^{-1/2}`` and ``S G S = V w V'``, ``B = B0 + S V diag(1 / (w + lam))
    V' S (R - G B0)``. Shape ``(2 * penalties, q, k)``, zero prior first."""
    S = 1.0 / np.sqrt(scale)
    w, V = np.linalg.eigh(S[:, None] * G * S[None, :])
    SV = S[:, None] * V
    f = 1.0 / np.maximum(w[None, :] + penalties[:, None], 1e-300)
    out = []
    for B0 in (np.zeros_like(R), _own_prior(G, R, p, k, level)):
        Z = SV.T @ (R - G @ B0)
        out.append(B0[None] + SV[None] @ (f[:, :, None] * Z[None]))
    return np.concatenate(out)


def _simulate(A: np.ndarray, start: np.ndarray, cross: np.ndarray, gamma: np.ndarray | None = None,
              level: np.ndarray | None = None) -> np.ndarray:
    """Run the velocity recursion ``dy_t = sum_i A_i dy_{t-i} + cross_t`` for ``cross`` (L, J, k)
    with each of the ``J`` models ``A`` (J, p, k, k) from the true ``start`` (p, k; oldest first).
    With ``gamma`` (J, k, k), ``+ gamma level_t``: the angle level (k,) at the start, moved on by
    each predicted velocity."""
    J, p, k, _ = A.shape
    lev = None if gamma is None else np.broadcast_to(np.asarray(level, dtype=float), (J, k)).copy()
    F = np.concatenate(list(np.moveaxis(A, 1, 0)), axis=2) if p else np.zeros((J, k, 0))  # (J, k, p k)
    state = np.broadcast_to(start[::-1].reshape(-1), (J, p * k)).copy()  # [dy_{t-1}, ..., dy_{t-p}]
    out = np.empty(cross.shape)
    for h in range(cross.shape[0]):
        v = (F @ state[:, :, None])[:, :, 0] + cross[h]
        if lev is not None:
            v = v + (gamma @ lev[:, :, None])[:, :, 0]
            lev = lev + v
        out[h] = v
        state = np.concatenate([v, state[:, :-k]], axis=1) if p else state
    return out


def _split(B: np.ndarray, p: int, k: int, level: bool = False):
    """Coefficients ``(q, k)`` -> own lags ``A`` (p, k, k; ``A[i][a, b]``: lag ``i + 1`` of channel
    ``b`` in the equation of ``a``), the level block ``gamma`` (k, k; None without ``level``) and
    the block of the known regressors (the intercept with ``level``, then the visible ones)."""
    A = np.stack([B[i * k:(i + 1) * k].T for i in range(p)]) if p else np.zeros((0, k, k))
    if not level:
        return A, None, B[p * k:]
    return A, B[p * k:p * k + k].T, B[p * k + k:]


#: Roots of the angles' recursion within this of the unit circle count as on it (the velocity
#: model's unit root, ``gamma = 0``, is computed as ``1 +- 1e-15``): ``sqrt(eps)``.
_ROOT_TOLERANCE = float(np.sqrt(np.finfo(float).eps))


def _companion_radius(Phi: np.ndarray) -> float:
    p, k, _ = Phi.shape
    F = np.zeros((p * k, p * k))
    F[:k] = np.hstack(list(Phi))
    F[k:, :-k] = np.eye((p - 1) * k)
    return float(np.abs(np.linalg.eigvals(F)).max())


def _explosive(A: np.ndarray, gamma: np.ndarray | None = None) -> bool:
    """Without ``gamma``: whether the velocity recursion has a root on or outside the unit circle
    (on it, the angle drifts without bound). With ``gamma``: whether the angles' recursion has one
    outside it by more than :data:`_ROOT_TOLERANCE` (a persistent oscillation, roots on the circle,
    stays bounded)."""
    p = A.shape[0]
    if gamma is not None:
        return _companion_radius(_levels_var(A, gamma)) > 1.0 + _ROOT_TOLERANCE
    return bool(p and _companion_radius(A) >= 1.0)


def blocked_errors(X: np.ndarray, Y: np.ndarray, p: int, penalties, blocks: int, length: int, *,
                   level: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Blocked multi-step cross-validation of the ridge ARX, for both priors and every penalty.

    Design rows (:func:`arx_design`) are cut into up to ``blocks`` blocks of ``L = min(length,
    rows // 3)`` rows from the end, while a third of the rows stays before the earliest. Block
    ``b`` is predicted by the ridge fit on every other row (the penalty scale ``diag(X'X)`` of all
    rows held fixed), run as a gap: its own velocities from the model after ``p`` true ones, the
    visible regressors as observed; the velocity errors are integrated to angle errors. With
    ``level`` (``X`` from :func:`arx_design` with ``level``), the level regressors move with the
    predicted velocities from their true value at the block's start.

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
        Bs = _ridge_path(G - Xb.T @ Xb, R - Xb.T @ Yb, scale, penalties, p, k, level)
        parts = [_split(B, p, k, level) for B in Bs]
        A = np.stack([a for a, _, _ in parts])
        known = p * k + (k if level else 0)                                      # the intercept, dx
        cross = np.swapaxes(Xb[None, :, known:] @ Bs[:, known:], 0, 1)          # (L, J, k)
        gamma = np.stack([g for _, g, _ in parts]) if level else None
        pred = _simulate(A, Y[r0 - p:r0], cross, gamma, Xb[0, p * k:p * k + k] if level else None)
        sse += np.sum(np.cumsum(Yb[:, None, :] - pred, axis=0) ** 2, axis=(0, 2))
        one_step.append(Yb[:, None, :] - np.swapaxes(Xb[None] @ Bs, 0, 1))
    return sse, (np.concatenate(one_step) if one_step else np.zeros((0, 2 * len(penalties), k)))


class ARXFit(tuple):
    """What :meth:`RidgeARX.fit` returns: unpacks as ``(A, C, sigma)``; ``gamma`` (the level
    block, or None), ``penalty``, ``prior`` (``"zero"`` or ``"own"``) and ``visible_lags`` (the
    design chosen) are attributes."""

    def __new__(cls, A, C, sigma, gamma=None, penalty: float = float("nan"), prior: str = "own",
                visible_lags: int = 0):
        self = super().__new__(cls, (A, C, sigma))
        self.gamma, self.penalty, self.prior, self.visible_lags = gamma, penalty, prior, visible_lags
        return self

    def __getnewargs__(self):
        return (*self, self.gamma, self.penalty, self.prior, self.visible_lags)

    A = property(lambda self: self[0])
    C = property(lambda self: self[1])
    sigma = property(lambda self: self[2])


class RidgeARX:
    """Ridge ARX on the hidden limb's velocities, with the visible channels as regressors.

    Parameters
    ----------
    order : int
        Lags ``p`` of the hidden velocities (2: second-order dynamics, position, velocity and
        acceleration).
    penalties : sequence of float
        The ridge penalties the blocked multi-step score chooses from.
    blocks, length : int
        Blocks of the history scored (:func:`blocked_errors`) and their length in frames (30:
        one second at 30 fps, the longest gap of the occlusion protocol).
    prior : {"choose", "zero", "own"}
        What the coefficients shrink toward: zero (a huge penalty holds the angle), each hidden
        channel's own AR(p) on its velocity (a huge penalty is the univariate ARIMA(p, 1, 0)),
        or the one of the two with the better blocked score, penalty by penalty.
    level : bool
        Add the hidden angles' levels (less their mean over the history) and an intercept to the
        regressors: the error-correction form of a VAR in angles, ``dy_t = gamma (y_{t-1} - mu)
        + ...``. Joint angles are bounded, and over a long history an angle returns toward its
        usual range; a velocity model forgets where it is. The own-AR prior is then each channel's
        least-squares AR(p + 1) on its angle, with intercept; the penalty shrinks ``gamma`` with
        the rest, so a short history keeps the velocity model.
    visible_lags : int or sequence of int
        The visible velocities ``dx_t, ..., dx_{t-m}`` in the regressors (capped by ``order``): 0,
        the default, keeps only the current one; a sequence lets the blocked score choose.

    .. versionchanged:: session 4
       The defaults became ``level=True`` and ``visible_lags=0`` (before: the velocity model
       alone, with the visible velocities at every lag up to ``order``), which changes the
       forecasts of ``RidgeARX()`` and the blocks of :meth:`fit`'s ``C``; pass ``level=False,
       visible_lags=order`` for the earlier model.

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
                 prior: str = "choose", level: bool = True, visible_lags=0):
        self.order = check_order(order, "order", minimum=1)
        self.penalties = tuple(float(v) for v in _penalties(penalties))
        self.blocks = check_order(blocks, "blocks", minimum=1)
        self.length = check_order(length, "length", minimum=1)
        self.prior = check_option(prior, "prior", PRIORS)
        self.level = check_flag(level, "level")
        if isinstance(visible_lags, (int, np.integer)) and not isinstance(visible_lags, bool):
            self.visible_lags = check_order(visible_lags, "visible_lags")
        elif isinstance(visible_lags, (tuple, list)) and visible_lags:
            self.visible_lags = tuple(check_order(v, "visible_lags") for v in visible_lags)
        else:
            raise ArkitTypeError(f"visible_lags must be an int or a non-empty sequence of ints, got {visible_lags!r}")

    @property
    def _designs(self) -> tuple:
        """The visible lags the blocked score chooses from (capped by the order)."""
        v = (self.visible_lags,) if isinstance(self.visible_lags, int) else self.visible_lags
        return tuple(dict.fromkeys(min(int(m), self.order) for m in v))

    def __repr__(self) -> str:
        extra = "" if self.prior == "choose" else f", prior={self.prior!r}"
        extra += "" if self.level else ", level=False"
        extra += "" if self.visible_lags == 0 else f", visible_lags={self.visible_lags!r}"
        return f"RidgeARX(order={self.order}{extra})"

    def __setstate__(self, state: dict) -> None:
        # pickles made before ``level`` and ``visible_lags`` existed: the model of then
        self.__dict__.update({"level": False, "visible_lags": state.get("order", 2), **state})

    def fit(self, dy: np.ndarray, dx: np.ndarray, level: np.ndarray | None = None) -> ARXFit:
        """Choose the prior and the penalty by :func:`blocked_errors` and fit on every row.

        Parameters
        ----------
        dy : ndarray (frames, k)
            The hidden channels' velocities.
        dx : ndarray (frames, visible)
            The visible channels' velocities, same frames.
        level : ndarray (frames, k), optional
            The hidden angles before each velocity, less their mean (``level[t] = y_t - mu`` for
            ``dy_t = y_{t+1} - y_t``): the error-correction regressors (``RidgeARX(level=True)``
            passes them; without them the fit is of velocities only).

        Returns
        -------
        ARXFit
            Unpacks as ``A, C, sigma``: the own-lag coefficients (p, k, k), the block of the known
            regressors (the intercept when ``level`` is given, then the rows ``dx_t, ..., dx_{t-p}``
            of the design; by k) and the innovation covariance (k, k) of the out-of-block one-step
            errors. ``.gamma`` is the level block (k, k; None without ``level``), ``.penalty`` and
            ``.prior`` the choice.

        Examples
        --------
        A velocity that is 0.8 times the visible one:

        >>> rng = np.random.default_rng(1)
        >>> dx = rng.standard_normal((200, 1))
        >>> dy = 0.8 * dx + 0.01 * rng.standard_normal((200, 1))
        >>> A, C, sigma = fit = RidgeARX(order=1).fit(dy, dx)
        >>> round(float(C[0, 0]), 2), A.shape, sigma.shape, fit.gamma
        (0.8, (1, 1, 1), (1, 1), None)
        """
        p = self.order
        if np.ndim(dy) != 2 or np.ndim(dx) != 2 or len(dy) != len(dx):
            raise ShapeError(f"dy and dx must be 2-D (frames, channels) of equal length, got shapes "
                             f"{np.shape(dy)} and {np.shape(dx)}")
        if level is not None and np.shape(level) != np.shape(dy):
            raise ShapeError(f"level must have the shape of dy, {np.shape(dy)}, got {np.shape(level)}")
        dy, dx = np.asarray(dy, dtype=float), np.asarray(dx, dtype=float)
        level = None if level is None else np.asarray(level, dtype=float)
        for name, arr in (("dy", dy), ("dx", dx), ("level", level)):
            if arr is not None and not np.isfinite(arr).all():
                raise NonFiniteError(f"RidgeARX.fit: {name} has NaN or inf values; fit on complete rows")
        k, lev = dy.shape[1], level is not None
        lams = np.asarray(self.penalties)
        grid = np.r_[lams, lams]                         # zero prior, then the own-AR prior
        allowed = {"choose": [0, 1], "zero": [0], "own": [1]}[self.prior]
        cand = np.flatnonzero(np.isin(np.repeat([0, 1], len(lams)), allowed))
        designs, ranked = [], []
        for d, m in enumerate(self._designs):        # the rows (and blocks) do not depend on m
            X, Y = arx_design(dy, dx, p, level, m)
            sse, e1 = blocked_errors(X, Y, p, lams, self.blocks, self.length, level=lev)
            designs.append((m, X, Y, e1))
            score = sse[cand] if len(e1) else -grid[cand]  # no block fits: the most shrunk first
            ranked += [(sc, d, j) for sc, j in zip(score, cand)]
        ranked.sort(key=lambda r: r[0])                # stable: the fewest visible lags first on a tie
        paths = {}

        def path(d):
            if d not in paths:
                X = designs[d][1]
                G, R = X.T @ X, X.T @ designs[d][2]
                scale = np.diag(G).copy()
                scale[scale <= 0] = 1.0
                paths[d] = _ridge_path(G, R, scale, lams, p, k, lev)
            return paths[d]

        for _, d, j in ranked:  # an explosive recursion diverges through a gap: the best stable one
            A, gamma, C = _split(path(d)[j], p, k, lev)
            if not _explosive(A, gamma):
                break
        else:                   # none: the known terms of the most shrunk fit, own velocities and level dropped
            d, j = 0, int(cand[np.argmax(grid[cand])])
            A, C = np.zeros((p, k, k)), _split(path(d)[j], p, k, lev)[2].copy()
            gamma = np.zeros((k, k)) if lev else None
            if lev:
                C[0] = 0.0      # and the intercept: without the level it would be a drift
        m, X, Y, e1 = designs[d]
        resid = e1[:, j] if len(e1) else Y - X @ path(d)[j]   # no block fits: in-sample residuals
        return ARXFit(A, C, resid.T @ resid / max(len(resid), 1), gamma, float(grid[j]),
                      PRIORS[1 + j // len(lams)], m)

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
        mu = y.mean(axis=0)
        fit = self.fit(dy, dx_all[:n], y[:-1] - mu if self.level else None)
        A, C, sigma = fit
        rows = np.hstack([dx_all[n - l:n - l + steps] for l in range(fit.visible_lags + 1)]) if dx_all.shape[1] else np.zeros((steps, 0))
        if self.level:
            rows = np.hstack([np.ones((steps, 1)), rows])
            v = _simulate(A[None], dy[n - p:n], (rows @ C)[:, None, :], fit.gamma[None], y[-1] - mu)[:, 0, :]
        else:
            v = _simulate(A[None], dy[n - p:n], (rows @ C)[:, None, :])[:, 0, :]
        return y[-1] + np.cumsum(v, axis=0), integrated_variance(A, sigma, steps, fit.gamma)
