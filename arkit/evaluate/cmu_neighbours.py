"""Forecasts by nearest neighbours in a training corpus (the method of analogues).

For the CMU-Mocap protocol (:mod:`arkit.evaluate.cmu_mocap`): the seed's last ``L`` frames of
every used channel, as displacements from the last seed frame, together with that frame's pose,
are compared with every window of the training sequences (stride 1); the forecast is the last
seed frame plus the mean future displacement of the ``k`` nearest training windows (Lorenz 1969,
"the method of analogues"; Farmer and Sidorowich 1987, nonlinear prediction by nearest
neighbours). Distances are Euclidean over features scaled to unit standard deviation on the
training windows. The number of neighbours ``k`` is chosen by grouped cross-validation over
whole sequences (5 folds), by the protocol's kind of loss: the mean over windows and steps of the
Euclidean norm of the error (here of the exponential maps), not its square, which favours
averaging over more neighbours than the protocol rewards. Nonparametric and nonlinear where the direct ridge models are
linear, so that their errors differ and an equal-weight mean of the two gains.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import ArkitValueError, InsufficientDataError, ShapeError

__all__ = ["NearestNeighbours"]


def _features(x: np.ndarray, t: np.ndarray, frames: int) -> np.ndarray:
    """Rows for last-seed indices ``t``: ``[x_{t-1} - x_t, ..., x_{t-L+1} - x_t, x_t]``."""
    return np.concatenate([x[t - lag] - x[t] for lag in range(1, frames)] + [x[t]], axis=1)


def _nearest(Q: np.ndarray, F: np.ndarray, k: int) -> np.ndarray:
    """Indices of the ``k`` rows of ``F`` nearest to each row of ``Q``, nearest first."""
    d = (Q ** 2).sum(1)[:, None] + (F ** 2).sum(1)[None, :] - 2.0 * Q @ F.T
    k = min(k, len(F))
    part = np.argpartition(d, k - 1, axis=1)[:, :k]
    order = np.argsort(np.take_along_axis(d, part, axis=1), axis=1, kind="stable")
    return np.take_along_axis(part, order, axis=1)


class NearestNeighbours:
    """Mean future of the ``k`` nearest training windows (module docstring).

    Parameters
    ----------
    frames : int
        Frames of each window compared (``L``).
    neighbours : sequence of int
        The ``k`` tried; one is chosen by grouped cross-validation inside the training set.
    horizon : int
        Steps predicted (the protocol's 25).
    folds : int
        Folds of whole sequences for the choice of ``k`` (at most one per sequence).

    Examples
    --------
    >>> t = np.arange(300)
    >>> def seq(phase):
    ...     s = np.zeros((300, 117)); s[:, 6] = np.sin(t / 7 + phase); s[:, 9] = np.cos(t / 7 + phase)
    ...     return s
    >>> model = NearestNeighbours(neighbours=(1, 30)).fit([seq(0.0), seq(0.3), seq(0.6)])
    >>> model.k
    1
    >>> test = seq(0.9)
    >>> bool(np.abs(model(test[:50], 25)[:, 6] - test[50:75, 6]).max() < 0.05)
    True
    """

    def __init__(self, frames: int = 10, neighbours: Sequence[int] = (5, 10, 20, 40), horizon: int = 25,
                 folds: int = 5):
        self.neighbours = tuple(int(k) for k in np.atleast_1d(neighbours))
        if frames < 1 or not self.neighbours or min(self.neighbours) < 1 or horizon < 1 or folds < 2:
            raise ArkitValueError(f"frames, every neighbour count and horizon must be >= 1 and folds >= 2; got "
                                  f"{frames}, {neighbours!r}, {horizon}, {folds}")
        self.frames, self.horizon, self.folds = int(frames), int(horizon), int(folds)
        self.k: int | None = None
        self.used = self.channels = self.scale = self.F = self.Y = None

    def __repr__(self) -> str:
        state = f", k={self.k} over {len(self.F)} windows" if self.k else ""
        return f"NearestNeighbours(frames={self.frames}{state})"

    def _design(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.arange(self.frames - 1, len(s) - self.horizon)
        Y = np.stack([s[t + h] - s[t] for h in range(1, self.horizon + 1)], axis=1)
        return _features(s, t, self.frames), Y

    def fit(self, sequences) -> "NearestNeighbours":
        """A fitted copy holding every window of ``sequences`` (each (frames, 117), down-sampled
        by the protocol; the first row, the converter's T-pose frame, dropped). The root and
        the channels :func:`~arkit.evaluate.cmu_mocap.used_channels` leaves out are held."""
        from .cmu_mocap import WIDTH, used_channels

        full = [np.asarray(s, dtype=float) for s in sequences]
        if any(s.ndim != 2 or s.shape[1] != WIDTH for s in full):
            raise ShapeError(f"every training sequence must be (frames, {WIDTH})")
        used = used_channels(full)
        ch = np.flatnonzero(used)
        designs = [self._design(s[1:, ch]) for s in full if len(s) - 1 >= self.frames + self.horizon]
        if len(designs) < 2:
            raise InsufficientDataError(f"need at least 2 training sequences longer than "
                                        f"{self.frames + self.horizon + 1} frames, got {len(designs)}")
        scale = np.concatenate([d[0] for d in designs]).std(axis=0)
        scale = np.where(scale > 1e-12, scale, 1.0)
        Fs = [d[0] / scale for d in designs]
        Ys = [d[1] for d in designs]
        nf = min(self.folds, len(designs))
        sse = np.zeros(len(self.neighbours))
        for f in range(nf):                 # whole sequences out, dealt round-robin
            val = set(range(f, len(designs), nf))
            Ft = np.concatenate([F for i, F in enumerate(Fs) if i not in val])
            Yt = np.concatenate([Y for i, Y in enumerate(Ys) if i not in val])
            Fv = np.concatenate([Fs[i] for i in sorted(val)])
            Yv = np.concatenate([Ys[i] for i in sorted(val)])
            idx = _nearest(Fv, Ft, max(self.neighbours))
            sse[np.array(self.neighbours) > len(Ft)] = np.inf   # more neighbours than windows
            total = np.zeros_like(Yv)
            for r in range(idx.shape[1]):   # running sums over the neighbours, nearest first
                total += Yt[idx[:, r]]
                for j in np.flatnonzero(np.array(self.neighbours) == r + 1):
                    sse[j] += float(np.sqrt(((total / (r + 1) - Yv) ** 2).sum(axis=2)).sum())
        out = NearestNeighbours(self.frames, self.neighbours, self.horizon, self.folds)
        out.k = self.neighbours[int(np.argmin(sse))]
        out.used, out.channels, out.scale = used, ch, scale
        out.F, out.Y = np.concatenate(Fs), np.concatenate(Ys)
        return out

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        if self.k is None:
            raise ArkitValueError("NearestNeighbours must be fitted first (fit(sequences))")
        seed = np.asarray(seed, dtype=float)
        if seed.ndim != 2 or len(seed) < self.frames or seed.shape[1] != len(self.used):
            raise ShapeError(f"seed must be (at least {self.frames} frames, {len(self.used)}), got {seed.shape}")
        if not 1 <= steps <= self.horizon:
            raise ArkitValueError(f"steps must be in 1..{self.horizon}, got {steps}")
        x = seed[:, self.channels]
        q = _features(x, np.array([len(x) - 1]), self.frames) / self.scale
        idx = _nearest(q, self.F, self.k)[0]
        out = np.repeat(seed[-1:], steps, axis=0)
        out[:, self.channels] = x[-1] + self.Y[idx].mean(axis=0)[:steps]
        return out
