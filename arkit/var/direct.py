"""Direct multi-step linear prediction learned across sequences (a population model).

Instead of iterating a one-step model ``h`` times, regress each future displacement on
the recent velocities directly (Marcellino, Stock and Watson 2006: "direct" forecasts):

    y_{t+h} - y_t = sum_{l=0}^{L-1} B_{h,l} (y_{t-l} - y_{t-l-1}) + e_{t+h},   h = 1..H,

one ridge regression (:func:`arkit.var.ridge.ridge_solve`) for all ``h`` and channels at
once, fitted on many training sequences. The penalty and the number of lags ``L`` are
chosen by leave-one-sequence-out inside the training corpus
(:func:`arkit.var.ridge.group_cv_scores`), so that nothing is tuned on a sequence that is
later predicted. Velocities make the model invariant to each channel's level: a pose it
never saw is continued, not pulled toward the training poses.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ArkitValueError, InsufficientDataError, ShapeError
from .ridge import PENALTY_GRID, group_cv_scores, ridge_solve

__all__ = ["DirectModel", "direct_design", "fit_direct"]


def direct_design(y: np.ndarray, lags: int, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``t = lags..n-1-horizon``: the last ``lags`` velocities (newest first, channels
    inner) and the next ``horizon`` displacements from ``y_t`` (steps outer, channels inner).

    Examples
    --------
    >>> X, Y = direct_design(np.arange(6.0)[:, None] ** 2, 2, 2)
    >>> X.tolist(), Y.tolist()
    ([[3.0, 1.0], [5.0, 3.0]], [[5.0, 12.0], [7.0, 16.0]])
    """
    y = np.asarray(y, dtype=float)
    if y.ndim != 2:
        raise ShapeError(f"y must be (frames, channels), got shape {y.shape}")
    n, k = y.shape
    rows = n - lags - horizon
    if lags < 1 or horizon < 1 or rows < 1:
        raise InsufficientDataError(f"{n} frames are too few for {lags} lags and {horizon} steps")
    v = np.diff(y, axis=0)                                  # v[t-1] = y_t - y_{t-1}
    t = np.arange(lags, lags + rows)
    X = np.concatenate([v[t - 1 - l] for l in range(lags)], axis=1)
    Y = np.concatenate([y[t + h] - y[t] for h in range(1, horizon + 1)], axis=1)
    return X, Y


@dataclass(frozen=True, eq=False)
class DirectModel:
    """A fitted direct model: ``coef`` (lags * k, horizon * k), its ``lags``, ``penalty`` and
    the leave-one-sequence-out ``scores`` (mean squared displacement error) of the choice."""

    coef: np.ndarray
    lags: int
    horizon: int
    penalty: float
    scores: dict = field(repr=False)

    def predict(self, seed: np.ndarray, steps: int) -> np.ndarray:
        """The next ``steps`` frames after ``seed`` (frames, k), ``steps <= horizon``."""
        seed = np.asarray(seed, dtype=float)
        k = self.coef.shape[1] // self.horizon
        if seed.ndim != 2 or seed.shape[1] != k or len(seed) <= self.lags:
            raise ShapeError(f"seed must be (more than {self.lags} frames, {k}), got {seed.shape}")
        if not 1 <= steps <= self.horizon:
            raise ArkitValueError(f"steps must be in 1..{self.horizon}, got {steps}")
        v = np.diff(seed[-self.lags - 1:], axis=0)[::-1].ravel()
        return seed[-1] + (v @ self.coef).reshape(self.horizon, k)[:steps]


def fit_direct(sequences, horizon: int, lags=(1, 2, 4, 8), penalties=PENALTY_GRID, *, folds: int | None = 5
               ) -> DirectModel:
    """Fit a :class:`DirectModel` on ``sequences`` (each (frames, k)), choosing ``lags`` and the
    ridge penalty by the mean squared error over all steps and channels of sequences left
    out (``folds`` folds of whole sequences, dealt round-robin; ``None``: one per sequence).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> seqs = [np.cumsum(np.sin(np.arange(200) / 5 + rng.uniform(0, 6))[:, None], axis=0) for _ in range(3)]
    >>> m = fit_direct(seqs, horizon=5, lags=(2,))
    >>> test = np.cumsum(np.sin(np.arange(60) / 5 + 1.0))[:, None]
    >>> bool(np.abs(m.predict(test[:50], 5) - test[50:55]).max() < 0.05)
    True
    """
    seqs = [np.asarray(s, dtype=float) for s in sequences]
    if len(seqs) < 2:
        raise ArkitValueError("fit_direct needs at least two sequences (the penalty is chosen across them)")
    lags = tuple(int(L) for L in np.atleast_1d(lags))
    best, scores = None, {}
    for L in lags:
        designs = [direct_design(s, L, horizon) for s in seqs if len(s) > L + horizon]
        if len(designs) < 2:
            continue
        cv = group_cv_scores([d[0] for d in designs], [d[1] for d in designs], penalties, folds=folds)
        for lam, sc in zip(penalties, cv):
            scores[(L, float(lam))] = float(sc)
        j = int(np.argmin(cv))
        if best is None or cv[j] < best[0]:
            best = (cv[j], L, float(penalties[j]), designs)
    if best is None:
        raise InsufficientDataError(f"no two sequences are longer than {min(lags)} + {horizon} frames")
    _, L, lam, designs = best
    X = np.concatenate([d[0] for d in designs])
    Y = np.concatenate([d[1] for d in designs])
    return DirectModel(ridge_solve(X, Y, lam, intercept=False), L, horizon, lam, scores)
