"""Re-acquisition by search: find a lost limb again by scoring a coarse grid over its joint range.

A limb whose track was lost is not, in general, near its prediction, so the
local solve started there cannot find it. The search scores every pose on a
coarse grid over the group's joint range by how well the image there matches the
limb's remembered appearance, refines the best few by the solve itself, and
accepts the winner only if it is clear: supported well enough, and better by a
margin than the best refined pose that lies elsewhere in the range (two
comparable answers mean the image does not decide).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

__all__ = ["grid", "grid_search"]


def grid(center: np.ndarray, low: np.ndarray, high: np.ndarray, step: float, span: float,
         most: int = 64) -> np.ndarray:
    """Candidate values (n, K) of K DOFs: every ``step`` over ``[low, high]``, or over ``center +- span``
    where a DOF has no limits; the product over the DOFs, thinned to at most ``most`` rows.

    Examples
    --------
    >>> grid(np.array([0.0]), np.array([-15.0]), np.array([165.0]), 30.0, 90.0)[:, 0].tolist()
    [-15.0, 15.0, 45.0, 75.0, 105.0, 135.0, 165.0]
    """
    axes = []
    for c, lo, hi in zip(center, low, high):
        lo = lo if np.isfinite(lo) else c - span
        hi = hi if np.isfinite(hi) else c + span
        n = max(int(np.floor((hi - lo) / step)) + 1, 2)
        axes.append(np.linspace(lo, hi, n))
    cand = np.array(list(itertools.product(*axes)))
    if len(cand) > most:
        cand = cand[np.linspace(0, len(cand) - 1, most).astype(int)]
    return cand


def grid_search(candidates: np.ndarray, score: Callable[[np.ndarray], float],
                refine: Callable[[np.ndarray], tuple[float, object]], *, keep: int = 3,
                accept: float = 0.75, margin: float = 0.1, apart: float = 20.0):
    """Score ``candidates``, refine the best ``keep`` and return the refined result of a clear winner.

    ``score(values) -> float`` is the cheap test of one candidate (higher is
    better); ``refine(values) -> (support, result)`` the solve from it. The
    winner must reach ``accept`` and beat every refined result more than
    ``apart`` degrees away from it by ``margin``. Returns ``(support, result)`` or None.

    Examples
    --------
    >>> cand = np.arange(0.0, 180.0, 20.0)[:, None]
    >>> score = lambda v: -abs(v[0] - 95.0)
    >>> refine = lambda v: (0.9 if abs(v[0] - 95.0) < 20 else 0.3, float(v[0]))
    >>> grid_search(cand, score, refine)
    (0.9, 100.0)
    """
    scores = np.array([score(c) for c in candidates])
    order = np.argsort(-scores)[:keep]
    refined = [(refine(candidates[i]), candidates[i]) for i in order]
    refined = [(sup, res, c) for (sup, res), c in refined if res is not None]
    if not refined:
        return None
    best = max(range(len(refined)), key=lambda i: refined[i][0])
    sup, res, c = refined[best]
    if sup < accept:
        return None
    for i, (s2, _, c2) in enumerate(refined):
        if i != best and np.max(np.abs(c2 - c)) > apart and s2 > sup - margin:
            return None
    return sup, res
