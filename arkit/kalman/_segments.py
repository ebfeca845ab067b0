"""Segments between known or steady states: the bookkeeping the fast engines share.

Both fast engines (:mod:`arkit.kalman._exact` for exact observations,
:mod:`arkit.kalman._steady` for noisy ones) split each series into *trivial*
steps, where the filter is in a state it has reached before (known exactly, or
at its steady state), and *segments* of non-trivial steps in between. A state
counts as settled after ``p`` consecutive fully observed rows (``p`` is the
order for exact observations, the convergence length of the Riccati
recursion for noisy ones); a step is trivial when the state before and after
it is settled. Segments are independent given the data, so the engines run
all segments of all series together as one batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Segments", "step_masks", "lag_windows"]


def step_masks(Y: np.ndarray, p: np.ndarray):
    """Which states are settled and which steps are trivial, per series and time.

    A state is settled after ``p`` consecutive fully observed rows (``p`` per series);
    a step is trivial when the states before and after it are settled. Returns the
    observed entries ``W`` (c, n, k), ``settled`` and ``trivial`` (c, n).
    """
    c, n, k = Y.shape
    W = np.isfinite(Y)
    full = W[:, :, 0] if k == 1 else W.all(axis=2)
    tt = np.arange(n)
    last_bad = np.maximum.accumulate(np.where(full, -1, tt[None, :]), axis=1)
    settled = (tt[None, :] - last_bad) >= p[:, None]
    trivial = np.zeros_like(settled)
    trivial[:, 1:] = settled[:, 1:] & settled[:, :-1]
    return W, settled, trivial


@dataclass(eq=False)
class Segments:
    """The segments of every series: the maximal runs of non-trivial steps, cut after settled states.

    Segment ``i`` belongs to series ``series[i]`` and covers its times
    ``start[i] .. start[i] + length[i] - 1``; ``Y[i]`` holds those rows (NaN beyond its
    length). The engines fill in ``x0`` and ``P0``, each segment's predicted state and
    covariance at its first step.
    """

    series: np.ndarray  # (b,)
    start: np.ndarray  # (b,)
    length: np.ndarray  # (b,)
    Y: np.ndarray  # (b, T, k)
    x0: np.ndarray | None = None  # (b, M)
    P0: np.ndarray | None = None  # (b, M, M)

    @classmethod
    def between(cls, settled: np.ndarray, trivial: np.ndarray, Y: np.ndarray) -> "Segments":
        """The segments of the series ``Y`` (c, n, k), given :func:`step_masks`' ``settled`` and ``trivial``."""
        c, n = settled.shape
        tt = np.arange(n)
        nt = ~trivial
        prev = np.zeros_like(settled)
        prev[:, 1:] = settled[:, :-1]
        start = nt & (prev | (tt == 0)[None, :])
        end = nt & (settled | (tt == n - 1)[None, :])
        sj, st = np.nonzero(start)
        ej, et = np.nonzero(end)
        if not (np.array_equal(sj, ej) and np.all(et >= st)):
            raise AssertionError("segment bookkeeping failed")  # pragma: no cover
        L = et - st + 1
        T = int(L.max(initial=0))
        taus = np.arange(T)
        valid = taus[None, :] < L[:, None]
        rows = np.minimum(st[:, None] + taus[None, :], n - 1)
        return cls(sj, st, L, np.where(valid[:, :, None], Y[sj[:, None], rows], np.nan))

    @property
    def head(self) -> np.ndarray:
        """(b,) True for a segment that starts its series (from the prior)."""
        return self.start == 0

    @property
    def valid(self) -> np.ndarray:
        """(b, T) True on each segment's own steps."""
        return np.arange(self.Y.shape[1])[None, :] < self.length[:, None]

    def of(self, j: int) -> np.ndarray:
        """The segments of series j."""
        return np.flatnonzero(self.series == j)

    def steps(self, idx: np.ndarray):
        """(instance, tau, time) of every step of the segments ``idx``: instance indexes ``idx``."""
        L = self.length[idx]
        inst = np.repeat(np.arange(idx.size), L)
        tau = np.arange(L.sum()) - np.repeat(np.cumsum(L) - L, L)
        return inst, tau, self.start[idx][inst] + tau


def lag_windows(Yz: np.ndarray, p: int, shift: int) -> np.ndarray:
    """(n, p k): block i of row t is y_{t-shift-i} (0 before the start)."""
    n, k = Yz.shape
    pad = np.concatenate([np.zeros((p + shift, k)), Yz])
    out = np.empty((n, p, k))
    for i in range(p):
        out[:, i] = pad[p - i: p - i + n]
    return out.reshape(n, p * k)

