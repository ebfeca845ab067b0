"""A convex combination of CMU-Mocap predictors with weights for each step ahead, chosen by
grouped cross-validation inside the training sequences.

For the CMU-Mocap protocol (:mod:`arkit.evaluate.cmu_mocap`). The members' strengths change with
the horizon (a direct ridge model is best one or two frames ahead, the analogues of
:class:`~arkit.evaluate.cmu_neighbours.NearestNeighbours` a second ahead), so one set of weights
per target step ``h`` is chosen,

    x_hat_{t+h} = sum_m w_{h,m} x_hat^{(m)}_{t+h},   w_{h,m} >= 0,   sum_m w_{h,m} = 1,

from a lattice on the simplex (spacing ``step``), by the protocol's own loss: the mean over
windows of the Euclidean norm of the Euler-angle error (:func:`~arkit.evaluate.cmu_mocap.euler_error`).
The windows scored are the protocol's windows (:func:`~arkit.evaluate.cmu_mocap.protocol_windows`)
of the training sequences, each predicted by members refitted without the fold of sequences it
belongs to (stacking, Wolpert 1992; Breiman 1996, "stacked regressions", with non-negative weights),
so the weights never see a sequence that is later predicted, and the sequence being evaluated in a
leave-one-sequence-out run is outside every fit. Afterwards each member is fitted on all the
training sequences.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

import numpy as np

from .._validate import check_seed
from ..errors import ArkitTypeError, ArkitValueError, InsufficientDataError, ShapeError

__all__ = ["HorizonWeighted", "simplex_grid"]


def simplex_grid(members: int, step: float) -> np.ndarray:
    """Every weight vector of ``members`` non-negative multiples of ``step`` summing to one.

    Examples
    --------
    >>> simplex_grid(2, 0.5).tolist()
    [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]]
    """
    if members < 1:
        raise ArkitValueError(f"members must be >= 1, got {members}")
    n = round(1.0 / step) if step > 0 else 0
    if n < 1 or abs(n * step - 1.0) > 1e-9:
        raise ArkitValueError(f"step must be 1/n for a whole n >= 1, got {step}")
    rows = [c for c in itertools.product(range(n + 1), repeat=members - 1) if sum(c) <= n]
    return np.array([list(c) + [n - sum(c)] for c in rows], dtype=float) / n


class HorizonWeighted:
    """Per-step convex weights over member predictors, chosen by grouped cross-validation
    (module docstring).

    Parameters
    ----------
    members : mapping name -> predictor
        Callables ``(seed, steps) -> (steps, 117)``; those with ``fit(sequences)`` are refitted
        on every inner fold and on all the training sequences.
    step : float
        The lattice spacing of the weights (``1/n``).
    folds : int
        Folds of whole sequences, dealt round-robin (at most one per sequence).
    horizon : int
        Steps weighted (the protocol's 25).

    Examples
    --------
    >>> from arkit.evaluate.cmu_mocap import zero_velocity
    >>> t = np.arange(120.0)[:, None]
    >>> seqs = [np.tile(0.004 * k * t, 117) for k in (1, 2, 3)]          # constant velocities
    >>> double = lambda seed, steps: seed[-1] + 2 * (seed[-1] - seed[-2]) * np.arange(1, steps + 1)[:, None]
    >>> model = HorizonWeighted({"hold": zero_velocity, "double": double}, folds=3).fit(seqs)
    >>> model.weights[[0, 24]].tolist()          # the mean of the two is the exact extrapolation
    [[0.5, 0.5], [0.5, 0.5]]
    >>> bool(np.allclose(model(seqs[0][:50], 25), seqs[0][50:75]))
    True
    """

    def __init__(self, members: Mapping[str, object], step: float = 0.1, folds: int = 5, horizon: int = 25):
        if not isinstance(members, Mapping) or not members:
            raise ArkitTypeError("members must be a non-empty mapping name -> predictor")
        if not all(callable(m) for m in members.values()):
            raise ArkitTypeError("every member must be a callable (seed, steps) -> prediction")
        from .cmu_mocap import TARGET_FRAMES  # noqa: PLC0415 (the protocol module imports the predictors)
        if folds < 2 or not 1 <= horizon <= TARGET_FRAMES:
            raise ArkitValueError(f"folds must be >= 2 and horizon in 1..{TARGET_FRAMES} (the protocol's target "
                                  f"frames), got {folds} and {horizon}")
        self.grid = simplex_grid(len(members), step)
        self.members, self.step, self.folds, self.horizon = dict(members), float(step), int(folds), int(horizon)
        self.weights: np.ndarray | None = None      # (horizon, members) once fitted
        self.fitted: dict | None = None

    def __repr__(self) -> str:
        return f"HorizonWeighted({list(self.members)}, step={self.step:g}{', fitted' if self.fitted else ''})"

    def _oof(self, full: list) -> tuple[np.ndarray, np.ndarray]:
        """Out-of-fold forecasts (members, windows, horizon, 117) of the protocol windows and the truth,
        the channels the protocol copies from the truth already copied."""
        from .cmu_mocap import SEED_FRAMES, TARGET_FRAMES, protocol_windows, used_channels

        span = SEED_FRAMES + max(TARGET_FRAMES, self.horizon)
        eligible = [k for k, s in enumerate(full) if len(s) > span]
        nf = min(self.folds, len(eligible))
        if nf < 2:
            raise InsufficientDataError(f"need at least 2 training sequences longer than {span} frames, "
                                        f"got {len(eligible)}")
        preds, truth = [], []
        for f in range(nf):
            fold = eligible[f::nf]
            train = [s for k, s in enumerate(full) if k not in fold]
            fitted = {n: (m.fit(train) if hasattr(m, "fit") else m) for n, m in self.members.items()}
            unused = ~used_channels(train)
            for k in fold:
                for i in protocol_windows(len(full[k])):
                    seed = full[k][i:i + SEED_FRAMES]
                    y = full[k][i + SEED_FRAMES:i + SEED_FRAMES + self.horizon]
                    p = np.stack([_forecast(m, seed, self.horizon, n) for n, m in fitted.items()])
                    p[:, :, unused] = y[:, unused]
                    preds.append(p)
                    truth.append(y)
        return np.stack(preds, axis=1), np.stack(truth)

    def fit(self, sequences) -> "HorizonWeighted":
        """A fitted copy: weights from the out-of-fold forecasts of ``sequences`` (each
        (frames, 117), down-sampled by the protocol), then every member fitted on all of them."""
        from .cmu_mocap import WIDTH, expmap_to_euler

        full = [np.asarray(s, dtype=float) for s in sequences]
        if any(s.ndim != 2 or s.shape[1] != WIDTH for s in full):
            raise ShapeError(f"every training sequence must be (frames, {WIDTH})")
        P, T = self._oof(full)
        P[..., :6] = T[..., :6] = 0.0                   # the protocol zeroes the root in both
        weights = np.empty((self.horizon, len(self.members)))
        for h in range(self.horizon):
            # the protocol's error (euler_error) of every lattice point, the truth converted once
            truth = expmap_to_euler(T[:, h].reshape(len(T), WIDTH // 3, 3)).reshape(len(T), WIDTH)
            combos = np.einsum("gm,mwc->gwc", self.grid, P[:, :, h])      # (grid, windows, 117)
            euler = expmap_to_euler(combos.reshape(combos.shape[:2] + (WIDTH // 3, 3))).reshape(combos.shape)
            loss = np.linalg.norm(euler - truth, axis=-1).mean(axis=1)
            weights[h] = self.grid[int(np.argmin(loss))]
        out = HorizonWeighted(self.members, self.step, self.folds, self.horizon)
        out.weights = weights
        out.fitted = {n: (m.fit(full) if hasattr(m, "fit") else m) for n, m in self.members.items()}
        return out

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        if self.fitted is None:
            raise ArkitValueError("HorizonWeighted must be fitted first (fit(sequences))")
        seed, steps = check_seed(seed, steps, horizon=self.horizon, name="HorizonWeighted")
        out = 0.0
        for w, (name, m) in zip(self.weights[:steps].T, self.fitted.items()):
            if np.any(w > 0):
                out = out + w[:, None] * _forecast(m, seed, steps, name)
        return out


def _forecast(member, seed: np.ndarray, steps: int, name: str) -> np.ndarray:
    out = np.asarray(member(seed.copy(), steps), dtype=float)
    if out.shape != (steps, seed.shape[1]) or not np.all(np.isfinite(out)):
        raise ArkitValueError(f"member {name!r} returned shape {out.shape} or non-finite values; expected "
                              f"finite ({steps}, {seed.shape[1]})")
    return out
