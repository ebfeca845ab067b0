"""The first offline filler: velocity VARs with donors chosen by pseudo-gaps.

:func:`fill_velocity` is the work of the deprecated :func:`arkit.gaps.offline.fill_channel` in its
first form, kept for one release; the offline filler of today is
:func:`arkit.gaps.offline.fill_channels` (several candidate families, stacked).
"""

from __future__ import annotations

import numpy as np

from ..errors import InsufficientDataError
from .smoother import fit_velocity_var, runs, smooth_integrated
from .stacking import pseudo_gaps, rank_donors

__all__ = ["fill_velocity"]


def fill_velocity(Y: np.ndarray, target: int, donors: list[int], *, max_order: int = 8, max_donors: int = 2,
                  n_pseudo: int = 8) -> tuple[np.ndarray, np.ndarray, dict]:
    """The integrated-VAR fill of one channel as the first offline filler made it.

    The model is the target with its ``d`` best donors (:func:`~arkit.gaps.stacking.rank_donors`),
    ``d`` from 0 to ``max_donors`` chosen by the least squared error on pseudo-gaps (``d = 1``, or
    0 without donors, where none fits). Use :func:`~arkit.gaps.offline.fill_channels` (stacked
    candidates, an :class:`~arkit.gaps.offline.OfflineFit` per channel; ``candidates=("velocity",)``
    for the velocity family alone).

    Returns
    -------
    mean, var : (n,)
        The target's values with its gaps filled, and the fill's variance (0 where observed).
    info : dict
        ``donors`` (positions used), ``order``, ``scores`` (pseudo-gap MSE per ``d``) and
        ``pseudo_gaps`` (how many).

    Examples
    --------
    >>> y = np.r_[np.arange(10.0), np.nan, np.nan, np.arange(12.0, 30.0)]
    >>> mean, var, info = fill_velocity(y[:, None], 0, [])
    >>> mean[10:12].round(6).tolist(), info["donors"]
    ([10.0, 11.0], [])
    """
    observed = np.isfinite(Y[:, target])
    length = max((b - a for a, b in runs(~observed)), default=0)
    ranked = rank_donors(Y, target, donors)[:max_donors]
    scores = {}
    cv = pseudo_gaps(observed, length, max_order + 2, n_pseudo) if length and ranked else []
    if cv:
        hide = np.zeros(len(Y), bool)
        for a, b in cv:
            hide[a:b] = True
        for d in range(len(ranked) + 1):
            Ycv = Y[:, [target] + ranked[:d]].copy()
            Ycv[hide, 0] = np.nan
            try:
                A, sigma, mu = fit_velocity_var(Ycv, max_order)
            except InsufficientDataError:
                continue
            err = smooth_integrated(Ycv, A, sigma, mu)[0][hide, 0] - Y[hide, target]
            if np.all(np.isfinite(err)):
                scores[d] = float(np.mean(err**2))
    d = min(scores, key=scores.get) if scores else min(1, len(ranked))
    cols = [target] + ranked[:d]
    A, sigma, mu = fit_velocity_var(Y[:, cols], max_order)
    mean, var = smooth_integrated(Y[:, cols], A, sigma, mu)
    return mean[:, 0], var[:, 0], {"donors": ranked[:d], "order": A.shape[0], "scores": scores,
                                   "pseudo_gaps": len(cv)}
