"""A joint predictor that earns its cross-channel terms: a ridge ARX on angular velocities.

For each hidden channel ``y`` and the visible channels ``x`` (observed during the gap: a live
tracker still sees them), the velocity equation

    dy_t = sum_{i=1}^{p} a_i dy_{t-i} + sum_{l=0}^{p} b_l' dx_{t-l} + v_t        (d: first difference)

is fitted on the history by ridge regression (:func:`arkit.var.ridge.ridge_solve`; the
penalty scale-free, on every coefficient), and run through the gap with the observed
``dx`` and its own predicted ``dy``, integrated from the last seen angle. This is the VAR's
row for the hidden channel conditioned on the visible ones (the Kalman update of eqs. 13-15
with the visible channels observed), with shrinkage instead of order selection: on a two-
second history the ``k^2 p`` cross-lags of a full VAR are mostly noise, and ridge keeps only
what the history supports.

An explosive own-velocity recursion (possible with little shrinkage) is replaced by the
stable one of next-best score. The penalty is chosen inside the history by leave-one-out one-step errors (each row of the
history predicted by the fit on the other rows, exactly and without refits:
:func:`arkit.var.ridge.loo_errors`), so no setting is tuned on the windows it is scored on.
Those out-of-sample one-step errors are also the innovation variance of the intervals: they
include the parameter uncertainty that the in-sample residuals miss.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_order
from ..var.ridge import PENALTY_GRID, loo_errors, ridge_solve
from .window import Window

__all__ = ["RidgeARX", "arx_design", "integrated_variance"]


def arx_design(dy: np.ndarray, dx: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``t = p..n-1``: ``[dy_{t-1..t-p}, dx_t, dx_{t-1..t-p}]`` and ``dy_t``.

    Examples
    --------
    >>> X, Y = arx_design(np.arange(4.0), 10 + np.arange(4.0)[:, None], 1)
    >>> X.tolist(), Y.ravel().tolist()
    ([[0.0, 11.0, 10.0], [1.0, 12.0, 11.0], [2.0, 13.0, 12.0]], [1.0, 2.0, 3.0])
    """
    n = len(dy)
    own = [dy[p - i:n - i] for i in range(1, p + 1)]
    cross = [dx[p - l:n - l] for l in range(0, p + 1)]
    X = np.column_stack(own + cross) if dx.shape[1] else np.column_stack(own)
    return X, dy[p:, None]


def integrated_variance(a: np.ndarray, sigma2: float, steps: int) -> np.ndarray:
    """Variance of the angle ``h`` steps on when the velocity is the AR ``a`` with innovation
    variance ``sigma2`` (the visible channels known): ``sigma2 sum_{j=1}^{h} (sum_{i<=h-j} psi_i)^2``,
    ``psi`` the MA weights of ``1 / (1 - sum a_i L^i)``.

    Examples
    --------
    >>> integrated_variance(np.array([]), 1.0, 3).tolist()   # a random walk: h sigma2
    [1.0, 2.0, 3.0]
    """
    psi = np.zeros(steps)
    psi[0] = 1.0
    for j in range(1, steps):
        psi[j] = sum(a[i] * psi[j - 1 - i] for i in range(min(len(a), j)))
    cum = np.cumsum(psi)                                   # weights of the integrated process
    return sigma2 * np.cumsum(cum ** 2)


class RidgeARX:
    """Ridge ARX on velocities, per hidden channel, with the visible channels as regressors.

    Parameters
    ----------
    order : int
        Lags ``p`` of the hidden velocity and of the visible ones (2: second-order dynamics,
        position, velocity and acceleration).
    penalties : sequence of float
        The ridge penalties the rolling one-step score chooses from.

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

    def __init__(self, order: int = 2, penalties=PENALTY_GRID):
        self.order = check_order(order, "order", minimum=1)
        self.penalties = tuple(float(v) for v in penalties)

    def __repr__(self) -> str:
        return f"RidgeARX(order={self.order})"

    def _one(self, y: np.ndarray, Xh: np.ndarray, Xg: np.ndarray, steps: int):
        p = self.order
        dy = np.diff(y)
        dx_all = np.diff(np.vstack([Xh, Xg]), axis=0)       # velocities through the gap
        nh = len(dy)
        dx = dx_all[:nh]
        keep = np.ptp(dx, axis=0) > 0 if dx.size else np.zeros(0, bool)
        dx, dx_all = dx[:, keep], dx_all[:, keep]
        X, Y = arx_design(dy, dx, p)
        mse = np.mean(loo_errors(X, Y, self.penalties)[..., 0] ** 2, axis=1)
        for j in np.argsort(mse, kind="stable"):
            # an explosive velocity recursion diverges through the gap: take the best stable one
            B = ridge_solve(X, Y, self.penalties[j], intercept=False)[:, 0]
            roots = np.roots(np.r_[1.0, -B[:p]])
            if not roots.size or np.abs(roots).max() < 1.0:
                break
        else:
            B = np.r_[np.zeros(p), ridge_solve(X[:, p:], Y, self.penalties[-1], intercept=False)[:, 0]]
        s2 = float(mse[j])
        a, b = B[:p], B[p:].reshape(p + 1, -1)
        hist = list(dy[-p:])
        out = np.empty(steps)
        level = y[-1]
        for h in range(steps):
            t = nh + h                                        # index of dx at this gap frame
            v = float(np.dot(a, hist[::-1][:p])) + sum(float(b[l] @ dx_all[t - l]) for l in range(p + 1))
            hist.append(v)
            level += v
            out[h] = level
        return out, integrated_variance(a, s2, steps)

    def __call__(self, window: Window):
        visible = [c for c in window.visible.columns if c in window.history.columns]
        Xh = window.history[visible].to_numpy(dtype=float)
        Xg = window.visible[visible].to_numpy(dtype=float)
        means, variances = [], []
        for col in window.hidden:
            y = window.history[col].to_numpy(dtype=float)
            m, v = self._one(y, Xh, Xg, window.steps)
            means.append(m)
            variances.append(v)
        return np.column_stack(means), np.column_stack(variances)
