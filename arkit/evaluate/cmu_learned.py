"""A direct multi-step ridge model per joint, learned across a corpus of exponential-map sequences.

For the CMU-Mocap protocol (:mod:`arkit.evaluate.cmu_mocap`): each joint's future displacement
from the last seed frame ``t`` is regressed directly (Marcellino, Stock and Watson 2006: "direct"
forecasts) on that joint's own recent frames and its pose,

    x_{t+h} - x_t = c_h + sum_{l=1}^{L-1} B_{h,l} (x_{t-l} - x_t) + A_h x_t + e_{t+h},  h = 1..25,

with ``x`` the joint's used exponential-map components (up to 3). One ridge regression per joint
(:func:`arkit.var.ridge.ridge_solve`: regressors scaled by their mean squares, the intercept
never shrunk) is fitted on every window of every training sequence (stride 1, not only the
protocol's 8 windows a file); the window length ``L`` and the penalty are chosen per joint by
grouped cross-validation over whole sequences (:func:`arkit.var.ridge.group_cv_scores`, 5
folds), so nothing is tuned on a sequence that is later predicted. A joint sees only its own
channels: a model of all 64 channels at once needs so much shrinkage across 26 sequences that
it predicts worse (leave-one-sequence-out, see docs/prediction.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._validate import check_seed
from ..errors import ArkitValueError, InsufficientDataError, ShapeError

__all__ = ["PerJointDirect", "joint_design"]

#: Penalties tried (``lam`` per row of data, on regressors scaled to unit mean square).
PENALTIES = tuple(10.0 ** np.arange(-4.0, 1.01, 0.5))


def _features(x: np.ndarray, t: np.ndarray, frames: int) -> np.ndarray:
    """Rows for last-seed indices ``t``: ``[1, x_{t-1} - x_t, ..., x_{t-L+1} - x_t, x_t]``."""
    cols = [np.ones((len(t), 1))] + [x[t - lag] - x[t] for lag in range(1, frames)] + [x[t]]
    return np.concatenate(cols, axis=1)


def joint_design(x: np.ndarray, frames: int, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """The regression of one joint on one sequence ``x`` (frames, g): rows ``t = L-1 .. n-1-horizon``.

    ``X`` is ``[1, x_{t-1} - x_t, ..., x_{t-L+1} - x_t, x_t]`` (lags outer, channels inner) and
    ``Y`` the displacements ``x_{t+h} - x_t`` for ``h = 1..horizon`` (steps outer).

    Examples
    --------
    >>> X, Y = joint_design(np.arange(5.0)[:, None] ** 2, frames=2, horizon=2)
    >>> X.tolist(), Y.tolist()
    ([[1.0, -1.0, 1.0], [1.0, -3.0, 4.0]], [[3.0, 8.0], [5.0, 12.0]])
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 2:
        raise ShapeError(f"x must be (frames, channels), got shape {x.shape}")
    if frames < 1 or horizon < 1:
        raise ArkitValueError(f"frames and horizon must be >= 1, got {frames} and {horizon}")
    t = np.arange(frames - 1, len(x) - horizon)
    if len(t) < 1:
        raise InsufficientDataError(f"{len(x)} frames are too few for a {frames}-frame input and {horizon} steps")
    Y = np.concatenate([x[t + h] - x[t] for h in range(1, horizon + 1)], axis=1)
    return _features(x, t, frames), Y


class PerJointDirect:
    """Per-joint direct ridge forecasts learned on a training corpus (module docstring).

    Parameters
    ----------
    frames : sequence of int
        The input window lengths ``L`` tried for each joint (chosen by grouped cross-validation).
    horizon : int
        Steps predicted (the protocol's 25).
    folds : int
        Folds of whole sequences for the choice of ``L`` and the penalty (at most one per sequence).

    Examples
    --------
    >>> from arkit.evaluate.cmu_mocap import used_channels
    >>> t = np.arange(400)
    >>> def seq(phase):
    ...     s = np.zeros((400, 117)); s[:, 6] = np.sin(t / 9 + phase); s[:, 7] = np.cos(t / 9 + phase)
    ...     return s
    >>> model = PerJointDirect(frames=(4,)).fit([seq(0.0), seq(1.0), seq(2.0)])
    >>> test = seq(0.5)
    >>> bool(np.abs(model(test[:50], 25)[:, 6:8] - test[50:75, 6:8]).max() < 1e-3)
    True
    """

    def __init__(self, frames: Sequence[int] = (10, 20), horizon: int = 25, folds: int = 5):
        self.frames = tuple(int(f) for f in np.atleast_1d(frames))
        if not self.frames or min(self.frames) < 1:
            raise ArkitValueError(f"frames must be positive integers, got {frames!r}")
        if horizon < 1 or folds < 2:
            raise ArkitValueError(f"horizon must be >= 1 and folds >= 2, got {horizon} and {folds}")
        self.horizon, self.folds = int(horizon), int(folds)
        self.joints: list = []       # (channel indices, L, penalty, coef) per joint, once fitted
        self.used: np.ndarray | None = None

    def __repr__(self) -> str:
        state = f", {len(self.joints)} joints fitted" if self.joints else ""
        return f"PerJointDirect(frames={self.frames}, horizon={self.horizon}{state})"

    def fit(self, sequences) -> "PerJointDirect":
        """A fitted copy, learned on ``sequences`` (each (frames, 117), down-sampled by the
        protocol). The first row of each (the converter's T-pose frame) is dropped; the
        root and the channels :func:`~arkit.evaluate.cmu_mocap.used_channels` leaves out
        are held at the last seed frame."""
        from ..var.ridge import group_cv_scores, ridge_solve
        from .cmu_mocap import WIDTH, used_channels

        full = [np.asarray(s, dtype=float) for s in sequences]
        if any(s.ndim != 2 or s.shape[1] != WIDTH for s in full):
            raise ShapeError(f"every training sequence must be (frames, {WIDTH})")
        seqs = [s[1:] for s in full if len(s) - 1 >= max(self.frames) + self.horizon]
        if len(seqs) < 2:
            raise InsufficientDataError(f"need at least 2 training sequences longer than "
                                        f"{max(self.frames) + self.horizon + 1} frames, got {len(seqs)}")
        used = used_channels(full)
        out = PerJointDirect(self.frames, self.horizon, self.folds)
        out.used = used
        for j in range(WIDTH // 3):
            ch = np.flatnonzero(used[3 * j:3 * j + 3]) + 3 * j
            if not len(ch):
                continue
            best = None
            for L in self.frames:
                designs = [joint_design(s[:, ch], L, self.horizon) for s in seqs]
                cv = group_cv_scores([d[0] for d in designs], [d[1] for d in designs], PENALTIES,
                                     intercept=True, folds=min(self.folds, len(seqs)))
                cv = np.where(np.isfinite(cv), cv, np.inf)   # an ill-conditioned fold's overflow is no score
                k = int(np.argmin(cv))
                if best is None or cv[k] < best[0]:
                    best = (cv[k], L, PENALTIES[k], designs)
            _, L, lam, designs = best
            coef = ridge_solve(np.concatenate([d[0] for d in designs]), np.concatenate([d[1] for d in designs]),
                               lam, intercept=True)
            out.joints.append((ch, L, float(lam), coef))
        return out

    def forecast_windows(self, x: np.ndarray, last: np.ndarray, steps: int) -> np.ndarray:
        """The forecasts of many windows of one sequence at once: for each index ``t`` of ``last``,
        the forecast from the seed ``x[..t]`` (the same as calling the model on that seed).

        Parameters
        ----------
        x : array, shape (frames, 117)
        last : array of int
            Last seed frames, each at least the longest input window minus one.
        steps : int

        Returns
        -------
        ndarray, shape (len(last), steps, 117)

        Examples
        --------
        >>> t = np.arange(300)
        >>> s = np.zeros((300, 117)); s[:, 6] = np.sin(t / 9)
        >>> model = PerJointDirect(frames=(4,)).fit([s, np.roll(s, 5, axis=0)])
        >>> many = model.forecast_windows(s, np.array([49, 120]), 25)
        >>> bool(np.allclose(many[1], model(s[71:121], 25)))
        True
        """
        if not self.joints:
            raise ArkitValueError("PerJointDirect must be fitted first (fit(sequences))")
        x = np.asarray(x, dtype=float)
        last = np.asarray(last, dtype=int)
        need = max(L for _, L, _, _ in self.joints)
        if x.ndim != 2 or x.shape[1] != len(self.used):
            raise ShapeError(f"x must be (frames, {len(self.used)}), got {x.shape}")
        if last.ndim != 1 or (len(last) and (last.min() < need - 1 or last.max() >= len(x))):
            raise ArkitValueError(f"last must be indices in {need - 1}..{len(x) - 1}")
        if not 1 <= steps <= self.horizon:
            raise ArkitValueError(f"steps must be in 1..{self.horizon}, got {steps}")
        out = np.repeat(x[last][:, None, :], steps, axis=1)
        for ch, L, _, coef in self.joints:
            d = (_features(x[:, ch], last, L) @ coef).reshape(len(last), self.horizon, len(ch))
            out[:, :, ch] = x[last][:, None, ch] + d[:, :steps]
        return out

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        if not self.joints:
            raise ArkitValueError("PerJointDirect must be fitted first (fit(sequences))")
        seed, steps = check_seed(seed, steps, horizon=self.horizon, frames=max(L for _, L, _, _ in self.joints),
                                 width=len(self.used), name="PerJointDirect")
        out = np.repeat(seed[-1:], steps, axis=0)
        last = np.array([len(seed) - 1])
        for ch, L, _, coef in self.joints:
            x = seed[:, ch]
            d = (_features(x, last, L) @ coef).reshape(self.horizon, len(ch))
            out[:, ch] = x[-1] + d[:steps]
        return out
