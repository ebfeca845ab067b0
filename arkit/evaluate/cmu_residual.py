"""A learned predictor corrected by the errors it made on the most similar training windows.

For the CMU-Mocap protocol (:mod:`arkit.evaluate.cmu_mocap`). A global model (by default the
per-joint direct ridge model, :class:`~arkit.evaluate.cmu_learned.PerJointDirect`) is linear and
the same for every motion; its errors are not: they depend on what the body is doing. So the
errors are learned locally, by the method of analogues (as in
:class:`~arkit.evaluate.cmu_neighbours.NearestNeighbours`): the forecast is

    x_hat_{t+h} = f(seed)_{h} + (1/k) sum_{i in N_k(seed)} (x^{(i)}_{t_i+h} - f(seed_i)_{h}),

with ``N_k(seed)`` the ``k`` training windows nearest to the seed (its last ``L`` frames of every
used channel as displacements from the last frame, and that frame's pose, scaled to unit standard
deviation) and ``f(seed_i)`` the base model's forecast of training window ``i`` made **out of
fold**: by the base refitted without the fold of whole sequences that window belongs to, so that
the errors in the bank are the errors of a model that had not seen the motion, as at prediction
time. A global model with a local correction (Cleveland 1979's local regression in spirit; the
two-stage "boosting" of a parametric fit by a nonparametric one, e.g. Hjort and Glad 1995). The
number of neighbours ``k`` is chosen by a second grouped cross-validation over the bank's folds,
by the mean Euclidean norm of the corrected error (the protocol's kind of loss).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._validate import check_seed
from ..errors import ArkitTypeError, ArkitValueError, InsufficientDataError, ShapeError
from .cmu_neighbours import _features, _nearest

__all__ = ["ResidualNeighbours"]


class ResidualNeighbours:
    """A base predictor plus the mean out-of-fold error of its ``k`` nearest training windows
    (module docstring).

    Parameters
    ----------
    base : predictor, optional
        A callable ``(seed, steps) -> (steps, 117)`` with ``fit(sequences)``, or without one (used
        as it is); default :class:`~arkit.evaluate.cmu_learned.PerJointDirect`.
    frames : int
        Frames of each window compared (``L``).
    neighbours : sequence of int
        The ``k`` tried, one chosen by grouped cross-validation.
    horizon : int
        Steps predicted (the protocol's 25).
    folds : int
        Folds of whole sequences, dealt round-robin (at most one per sequence).
    seed_frames : int
        Frames of each training window given to the base (the default base reads the last 20;
        give a base that reads more, such as an AR fitted on the seed, the protocol's 50).
        A base with ``forecast_windows(x, last, steps)`` forecasts a sequence's windows at once.

    Examples
    --------
    >>> from arkit.evaluate.cmu_mocap import zero_velocity
    >>> t = np.arange(300)
    >>> def seq(phase):
    ...     s = np.zeros((300, 117)); s[:, 6] = np.sin(t / 7 + phase); s[:, 9] = np.cos(t / 7 + phase)
    ...     return s
    >>> model = ResidualNeighbours(zero_velocity, neighbours=(1, 30), folds=3).fit(
    ...     [seq(0.0), seq(0.3), seq(0.6)])
    >>> model.k
    1
    >>> test = seq(0.9)
    >>> bool(np.abs(model(test[:50], 25)[:, 6] - test[50:75, 6]).max() < 0.05)
    True
    """

    def __init__(self, base=None, frames: int = 10, neighbours: Sequence[int] = (5, 10, 20, 40),
                 horizon: int = 25, folds: int = 5, seed_frames: int = 20):
        if base is None:
            from .cmu_learned import PerJointDirect
            base = PerJointDirect(horizon=horizon)
        if not callable(base):
            raise ArkitTypeError(f"base must be a callable (seed, steps) -> prediction, got {type(base).__name__}")
        self.neighbours = tuple(int(k) for k in np.atleast_1d(neighbours))
        if (frames < 1 or not self.neighbours or min(self.neighbours) < 1 or horizon < 1 or folds < 2
                or seed_frames < frames):
            raise ArkitValueError(f"frames, every neighbour count and horizon must be >= 1, folds >= 2 and "
                                  f"seed_frames >= frames; got {frames}, {neighbours!r}, {horizon}, {folds}, "
                                  f"{seed_frames}")
        self.base, self.frames, self.horizon = base, int(frames), int(horizon)
        self.folds, self.seed_frames = int(folds), int(seed_frames)
        self.k: int | None = None
        self.fitted_base = self.used = self.channels = self.scale = self.F = self.R = None

    def __repr__(self) -> str:
        state = f", k={self.k} over {len(self.F)} windows" if self.k else ""
        return f"ResidualNeighbours({self.base!r}, frames={self.frames}{state})"

    def _bank(self, seqs: list, fold_of: list, nf: int) -> tuple[list, list, list]:
        """Features, out-of-fold errors (windows, horizon, used channels) and fold labels."""
        F, R, G = [], [], []
        for f in range(nf):
            inside = [k for k in range(len(seqs)) if fold_of[k] == f]
            train = [s for k, s in enumerate(seqs) if fold_of[k] != f]
            base = self.base.fit(train) if hasattr(self.base, "fit") else self.base
            for k in inside:
                s = seqs[k][1:]                            # the converter's T-pose row dropped
                t = np.arange(self.seed_frames - 1, len(s) - self.horizon)
                if hasattr(base, "forecast_windows"):     # every window at once, as calls would give
                    pred = np.asarray(base.forecast_windows(s, t, self.horizon), dtype=float)
                else:
                    pred = np.stack([np.asarray(base(s[i + 1 - self.seed_frames:i + 1].copy(), self.horizon),
                                                dtype=float) for i in t])
                truth = np.stack([s[i + 1:i + 1 + self.horizon] for i in t])
                if pred.shape != truth.shape or not np.all(np.isfinite(pred)):
                    raise ArkitValueError(f"the base returned shape {pred.shape[1:]} or non-finite values; "
                                          f"expected finite {truth.shape[1:]}")
                F.append(_features(s[:, self.channels], t, self.frames))
                R.append((truth - pred)[:, :, self.channels])
                G.append(np.full(len(t), f))
        return F, R, G

    def fit(self, sequences) -> "ResidualNeighbours":
        """A fitted copy: the bank of out-of-fold errors of ``sequences`` (each (frames, 117),
        down-sampled by the protocol), ``k`` by cross-validation, and the base fitted on all of them.
        The root and the channels :func:`~arkit.evaluate.cmu_mocap.used_channels` leaves out are
        left as the base predicts them."""
        from .cmu_mocap import WIDTH, used_channels

        full = [np.asarray(s, dtype=float) for s in sequences]
        if any(s.ndim != 2 or s.shape[1] != WIDTH for s in full):
            raise ShapeError(f"every training sequence must be (frames, {WIDTH})")
        eligible = [k for k, s in enumerate(full) if len(s) - 1 >= self.seed_frames + self.horizon]
        nf = min(self.folds, len(eligible))
        if nf < 2:
            raise InsufficientDataError(f"need at least 2 training sequences longer than "
                                        f"{self.seed_frames + self.horizon + 1} frames, got {len(eligible)}")
        out = ResidualNeighbours(self.base, self.frames, self.neighbours, self.horizon, self.folds,
                                 self.seed_frames)
        out.used = used_channels(full)
        out.channels = np.flatnonzero(out.used)
        fold_of = [-1] * len(full)                         # short sequences: always training, never banked
        for r, k in enumerate(eligible):
            fold_of[k] = r % nf
        F, R, G = out._bank(full, fold_of, nf)
        F, R, G = np.concatenate(F), np.concatenate(R), np.concatenate(G)
        scale = F.std(axis=0)
        out.scale = np.where(scale > 1e-12, scale, 1.0)
        out.F, out.R = F / out.scale, R
        out.k = out._choose_k(G, nf)
        out.fitted_base = self.base.fit(full) if hasattr(self.base, "fit") else self.base
        return out

    def _choose_k(self, G: np.ndarray, nf: int) -> int:
        """The ``k`` of least mean Euclidean norm of the corrected error, over the bank's folds."""
        ks = np.array(self.neighbours)
        loss = np.zeros(len(ks))
        for f in range(nf):
            val, ref = G == f, G != f
            loss[ks > ref.sum()] = np.inf              # more neighbours than windows
            idx = _nearest(self.F[val], self.F[ref], int(ks.max()))
            Rv, Rt = self.R[val], self.R[ref]
            total = np.zeros_like(Rv)
            for r in range(idx.shape[1]):              # running sums over the neighbours, nearest first
                total += Rt[idx[:, r]]
                for j in np.flatnonzero(ks == r + 1):
                    loss[j] += float(np.sqrt(((Rv - total / (r + 1)) ** 2).sum(axis=2)).sum())
        return int(ks[int(np.argmin(loss))])

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        if self.k is None:
            raise ArkitValueError("ResidualNeighbours must be fitted first (fit(sequences))")
        seed, steps = check_seed(seed, steps, horizon=self.horizon, frames=self.frames, width=len(self.used),
                                 name="ResidualNeighbours")
        out = np.array(self.fitted_base(seed.copy(), steps), dtype=float)
        q = _features(seed[:, self.channels], np.array([len(seed) - 1]), self.frames) / self.scale
        idx = _nearest(q, self.F, self.k)[0]
        out[:, self.channels] += self.R[idx].mean(axis=0)[:steps]
        return out
