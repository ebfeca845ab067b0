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

import numpy as np

__all__ = ["step_masks", "segments", "segment_steps", "lag_windows"]


def step_masks(Y: np.ndarray, p: np.ndarray):
    """Which states are known (``collapsed``) and which steps are trivial, per series and time."""
    c, n, k = Y.shape
    W = np.isfinite(Y)
    full = W[:, :, 0] if k == 1 else W.all(axis=2)
    tt = np.arange(n)
    last_bad = np.maximum.accumulate(np.where(full, -1, tt[None, :]), axis=1)
    collapsed = (tt[None, :] - last_bad) >= p[:, None]
    trivial = np.zeros_like(collapsed)
    trivial[:, 1:] = collapsed[:, 1:] & collapsed[:, :-1]
    return W, collapsed, trivial


def segments(collapsed: np.ndarray, trivial: np.ndarray):
    """(series, start, length) of the maximal runs of non-trivial steps, cut after known states."""
    c, n = collapsed.shape
    tt = np.arange(n)
    nt = ~trivial
    prev_c = np.zeros_like(collapsed)
    prev_c[:, 1:] = collapsed[:, :-1]
    start = nt & (prev_c | (tt == 0)[None, :])
    end = nt & (collapsed | (tt == n - 1)[None, :])
    sj, st = np.nonzero(start)
    ej, et = np.nonzero(end)
    if not (np.array_equal(sj, ej) and np.all(et >= st)):
        raise AssertionError("segment bookkeeping failed")  # pragma: no cover
    return sj, st, et - st + 1


def lag_windows(Yz: np.ndarray, p: int, shift: int) -> np.ndarray:
    """(n, p k): block i of row t is y_{t-shift-i} (0 before the start)."""
    n, k = Yz.shape
    pad = np.concatenate([np.zeros((p + shift, k)), Yz])
    out = np.empty((n, p, k))
    for i in range(p):
        out[:, i] = pad[p - i: p - i + n]
    return out.reshape(n, p * k)


def segment_steps(start: np.ndarray, length: np.ndarray):
    """(instance, tau, time) of every step of the segments with the given starts and lengths."""
    inst = np.repeat(np.arange(length.size), length)
    tau = np.arange(length.sum()) - np.repeat(np.cumsum(length) - length, length)
    return inst, tau, start[inst] + tau
