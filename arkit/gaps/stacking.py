"""Choosing between candidate gap fills inside the data: pseudo-gaps, stacking weights, interval scale.

Offline filling (:mod:`arkit.gaps.offline`) has several candidate fills per hidden channel and no
truth to choose between them. The choice is made inside the visible data, never on the gap:

* :func:`rank_donors` ranks the visible channels by how well their velocities follow the hidden one's;
* :func:`pseudo_gaps` hides gaps as long as the real one in the channel's own observed frames;
* every candidate is refitted without them and fills them; :func:`stack_weights` finds the convex
  combination of the candidates with the least squared error there (stacking in Breiman's sense:
  non-negative least squares, normalised);
* the channels hidden together (a limb) share their motion, so :func:`pooled_weights` stacks them
  with one set of weights over all their pseudo-gap frames, and shrinks it toward equal weights
  in proportion to how few pseudo-gaps there are (equal weights are the combination to beat when
  the evidence is thin, the "forecast combination puzzle");
* :func:`interval_scale` widens the intervals so that they cover the pseudo-gaps' errors.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_positive, two_sided_z
from .smoother import runs

__all__ = ["rank_donors", "pseudo_gaps", "stack_weights", "pooled_weights", "interval_scale", "PRIOR_GAPS"]

#: The strength of the equal-weight prior of :func:`pooled_weights`, in pseudo-gaps: with ``m``
#: pseudo-gaps the weights are ``(m w + PRIOR_GAPS u) / (m + PRIOR_GAPS)``, ``u`` equal weights.
#: One pseudo-gap's worth: with none the fill is the equal combination, with one it is half
#: that; with 8 (the most :func:`pseudo_gaps` is asked for) the data carry 8/9 of the weight.
PRIOR_GAPS = 1.0


def rank_donors(Y: np.ndarray, target: int, candidates: list[int]) -> list[int]:
    """Candidates ordered by the absolute correlation of their velocities with the target's,
    over the frames where both are observed (ties keep the given order).

    Parameters
    ----------
    Y : (n, k)
        The channels, NaN where hidden.
    target : int
        The column to find donors for.
    candidates : list of int
        The columns that may donate.

    Returns
    -------
    list of int
        ``candidates``, best first.

    Examples
    --------
    >>> t = np.arange(50.0)
    >>> Y = np.column_stack([np.sin(t / 4), np.cos(t), np.sin(t / 4) * 3 + 1])
    >>> rank_donors(Y, 0, [1, 2])
    [2, 1]
    """
    dv = np.diff(Y, axis=0)
    ok = np.isfinite(dv[:, target])
    scores = []
    for c in candidates:
        both = ok & np.isfinite(dv[:, c])
        x, y = dv[both, c], dv[both, target]
        sx, sy = x.std(), y.std()
        scores.append(abs(float(np.mean((x - x.mean()) * (y - y.mean())) / (sx * sy))) if both.sum() > 2 and sx * sy > 0 else 0.0)
    order = np.argsort(-np.asarray(scores), kind="stable")
    return [candidates[i] for i in order]


def pseudo_gaps(observed: np.ndarray, length: int, guard: int, count: int) -> list[tuple[int, int]]:
    """Up to ``count`` gaps of ``length`` frames inside the observed frames, each with ``guard``
    observed frames on either side, spread evenly over the places where one fits.

    Parameters
    ----------
    observed : (n,) bool
    length, guard, count : int

    Returns
    -------
    list of (start, stop)
        The pseudo-gaps, frames ``start:stop``, in time order.

    Examples
    --------
    >>> pseudo_gaps(np.r_[np.ones(30, bool), np.zeros(5, bool), np.ones(30, bool)], 4, 3, 2)
    [(3, 7), (58, 62)]
    """
    fits = []
    for a, b in runs(observed):
        fits += list(range(a + guard, b - guard - length + 1))
    if not fits:
        return []
    picks = np.unique(np.linspace(0, len(fits) - 1, count).round().astype(int))
    out, last = [], -np.inf
    for i in picks:  # keep them apart: a pseudo-gap's guard never overlaps another
        if fits[i] >= last:
            out.append((fits[i], fits[i] + length))
            last = fits[i] + length + 2 * guard
    return out


def stack_weights(fills: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Convex weights of candidate fills (columns of ``fills``) with the least squared error
    against ``truth``: non-negative least squares, normalised to sum to 1 (Breiman's stacking).

    Parameters
    ----------
    fills : (m, c)
        Each candidate's fill of the same ``m`` values.
    truth : (m,)

    Returns
    -------
    (c,) ndarray
        Non-negative weights summing to 1.

    Examples
    --------
    >>> t = np.linspace(0, 1, 20)
    >>> stack_weights(np.column_stack([t, t ** 2, np.ones(20)]), 0.3 * t + 0.7 * t ** 2).round(6).tolist()
    [0.3, 0.7, 0.0]
    """
    from scipy.optimize import nnls

    w, _ = nnls(fills, truth)
    if w.sum() <= 0:  # no positive combination helps: the best single candidate
        w = np.zeros(fills.shape[1])
        w[int(np.argmin(((fills - truth[:, None]) ** 2).mean(axis=0)))] = 1.0
    return w / w.sum()


def pooled_weights(fills: np.ndarray, truth: np.ndarray, n_gaps: int, prior: float = PRIOR_GAPS) -> np.ndarray:
    """One set of stacking weights for several channels, shrunk toward equal weights.

    ``fills`` and ``truth`` hold the pseudo-gap frames of every channel of the group, one row per
    channel and frame (so the weights minimise the group's total squared error, the loss a limb's
    RMSE measures); :func:`stack_weights` gives ``w``, and the result is
    ``(n_gaps w + prior u) / (n_gaps + prior)`` with ``u`` the equal weights: the evidence of
    ``n_gaps`` pseudo-gaps against a prior worth ``prior`` of them (:data:`PRIOR_GAPS`).

    Parameters
    ----------
    fills : (m, c)
    truth : (m,)
    n_gaps : int
        How many pseudo-gaps the rows come from (0: equal weights, whatever the rows say).
    prior : float
        The prior's strength in pseudo-gaps (>= 0; 0 is plain stacking).

    Returns
    -------
    (c,) ndarray
        Non-negative weights summing to 1.

    Examples
    --------
    Two channels' pseudo-gap frames; the first candidate is exact on both. With 8 pseudo-gaps it
    carries 8/9 of the weight plus its half of the prior's 1/9:

    >>> truth = np.r_[np.linspace(0, 1, 10), np.linspace(5, 3, 10)]
    >>> fills = np.column_stack([truth, truth + 1.0])
    >>> pooled_weights(fills, truth, 8).round(4).tolist()
    [0.9444, 0.0556]
    >>> pooled_weights(fills, truth, 0).tolist()
    [0.5, 0.5]
    """
    prior = check_positive(prior, "prior")
    c = fills.shape[1]
    equal = np.full(c, 1.0 / c)
    if n_gaps <= 0 or len(truth) == 0:
        return equal
    w = stack_weights(fills, truth)
    return (n_gaps * w + prior * equal) / (n_gaps + prior)


def interval_scale(errors: np.ndarray, variances: np.ndarray, alpha: float = 0.05) -> float:
    """The factor (>= 1) on the standard deviation that makes the ``1 - alpha`` Gaussian interval
    cover ``1 - alpha`` of ``errors``: the conformal quantile of the standardised errors (on
    pseudo-gaps that also chose the stacking weights, so not a split-conformal guarantee).

    Parameters
    ----------
    errors, variances : (m,)
        Errors of a fill and the variances it stated for them (entries with variance 0 are skipped).
    alpha : float

    Returns
    -------
    float
        The factor, never below 1 (intervals are widened, never narrowed).

    Examples
    --------
    >>> e = np.random.default_rng(0).normal(0, 2, 4000)  # errors twice the stated deviation
    >>> round(interval_scale(e, np.ones(4000)), 1)
    2.0
    """
    ok = variances > 0
    if not ok.any():
        return 1.0
    z = np.abs(errors[ok]) / np.sqrt(variances[ok])
    n = z.size
    q = np.quantile(z, min(1.0, np.ceil((n + 1) * (1 - alpha)) / n), method="higher")
    return float(max(1.0, q / two_sided_z(alpha)))
