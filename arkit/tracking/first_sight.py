"""Finding a limb that was never seen: by the foreground the rest of the model leaves unexplained.

A segment hidden when the track started (the far leg behind the near one), or one
that turns points into view that were hidden whenever it was tracked, has no
remembered appearance there, so the photometric trials and the appearance search
of :mod:`arkit.tracking.regain` have no template to support it. What needs no
template is the foreground of a static camera (:mod:`arkit.tracking.background`):
the pixels that differ from the learnt background and that no other segment of the
model covers are the ones the lost limb must explain. A pose of the limb is scored
by its visible sample points on that residual foreground, ``(hits - misses) / n``
(``n`` the limb's sample points): high when the limb covers the unexplained
foreground without spilling onto the background; points on pixels that another
segment covers, or whose background is unknown, count neither way (the image
there cannot tell). The pose found is then only a candidate: the frame loop stores
its points' grey levels as the next frame's template, and the limb is tracked again
only if the next frame's photometric trial from there is supported (the
appearance holds over two frames) and not on the background.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._validate import check_positive

__all__ = ["first_sight_foreground", "hit_rates", "median_agreement", "pattern_search", "residual_foreground"]

#: the agreement with the clip's median above which a pixel is stable (:meth:`BackgroundModel.seed`'s)
stable = 0.75


def median_agreement(clip: np.ndarray, median: np.ndarray, samples: int = 31) -> np.ndarray:
    """Per pixel, the share of ``samples`` frames of the clip within the noise of the clip's median.

    Near 1 where the pixel shows the same thing all along (the background, or a person
    who stays put); between a half and 1 where something passes over it less than half
    of the time (then the median is what is behind it); under a half where the median
    is no one thing.

    Examples
    --------
    >>> clip = np.full((4, 1, 6), 50.0); clip[:1, 0, 1] = 200.0; clip[:3, 0, 2] = [90.0, 140.0, 190.0]
    >>> median_agreement(clip, np.median(clip, axis=0)).round(2).tolist()
    [[1.0, 0.75, 0.0, 1.0, 1.0, 1.0]]
    """
    clip = np.asarray(clip)
    rows = np.unique(np.linspace(0, len(clip) - 1, min(samples, len(clip))).astype(int))
    stack = clip[rows].astype(np.float32)
    d = np.abs(np.asarray(clip[0], np.float32) - median)
    thr = max(10.0, 3.0 * 1.4826 * float(np.median(d)))
    return (np.abs(stack - median) <= thr).mean(axis=0)


def first_sight_foreground(background, frame: np.ndarray, agreement: np.ndarray | None = None) -> np.ndarray:
    """The foreground of ``frame`` against a :class:`~arkit.tracking.background.BackgroundModel`,
    where the background is unknown compared with the clip's median instead where that is the
    background (``agreement``, :func:`median_agreement`, at least a half and under ``stable``).

    The running background is unknown where the person has been whenever the model
    did not cover it (the sweep of the legs): exactly where a limb the model has lost
    is. Something that passes over a pixel less than half the time leaves the
    background as the clip's median there. Where the median agrees with nearly every
    frame but the background is unknown, a person stayed put there: no verdict.
    1 foreground, 0 background, NaN where neither is known.

    Examples
    --------
    >>> from arkit.tracking.background import BackgroundModel
    >>> bg = BackgroundModel((6, 8), margin=0)
    >>> bg.median = np.full((6, 8), 50.0)           # as seeded from a clip; the running mean unknown
    >>> frame = np.full((6, 8), 50.0); frame[2:5, 2:5] = 150.0
    >>> first_sight_foreground(bg, frame, np.full((6, 8), 0.6))[3].tolist()
    [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    """
    import cv2  # noqa: PLC0415

    frame = np.asarray(frame, dtype=np.float32)
    ref = background.image
    if background.median is not None and agreement is not None:
        swept = (agreement >= 0.5) & (agreement < stable)
        ref = np.where(np.isfinite(ref) | ~swept, ref, background.median)
    known = np.isfinite(ref)
    diff = np.abs(frame - np.where(known, ref, 0))
    d = diff[known]
    thr = max(background.min_threshold, 3.0 * 1.4826 * float(np.median(d))) if d.size else background.min_threshold
    mask = (known & (diff > thr)).astype(np.uint8)
    # specks removed: an opening by a 2x2 square (complementary anchors: an even kernel's erosion and
    # dilation with one anchor would shift the mask by a pixel)
    square = np.ones((2, 2), np.uint8)
    mask = cv2.dilate(cv2.erode(mask, square, anchor=(0, 0)), square, anchor=(1, 1))
    return np.where(known, mask.astype(np.float32), np.nan)


def hit_rates(on_person: np.ndarray, off_person: np.ndarray, floor: float = 0.01) -> tuple[float, float]:
    """The foreground's hit rates in this frame: the share of foreground at points known to be on the
    person (a tracked limb's), and at pixels known to be off it; clipped to ``[floor, 1 - floor]``.

    Examples
    --------
    >>> hit_rates(np.array([1.0, 1.0, 0.0, np.nan]), np.zeros(50))
    (0.6666666666666666, 0.01)
    """
    def rate(x):
        x = np.asarray(x, float)
        x = x[np.isfinite(x)]
        return float(np.clip(x.mean(), floor, 1 - floor)) if x.size else np.nan
    return rate(on_person), rate(off_person)


def residual_foreground(foreground: np.ndarray, labels: np.ndarray, own: np.ndarray) -> np.ndarray:
    """The foreground that no other segment of the model explains.

    Parameters
    ----------
    foreground : (H, W) array
        1 on the foreground, 0 on the background, NaN where the background is unknown
        (:meth:`~arkit.tracking.background.BackgroundModel.foreground`).
    labels : (H, W) int array
        The model's segment map (-1 where no segment is).
    own : (S,) bool array
        The segments of the limb looked for (their pixels do not count as explained).

    Returns
    -------
    (H, W) float array: 1 unexplained foreground, 0 background, NaN where another segment is
    or the background is unknown.

    Examples
    --------
    >>> fg = np.array([[1.0, 1.0, 0.0, np.nan]])
    >>> labels = np.array([[0, -1, -1, -1]])
    >>> residual_foreground(fg, labels, np.array([False])).tolist()
    [[nan, 1.0, 0.0, nan]]
    """
    labels = np.asarray(labels)
    own = np.asarray(own, dtype=bool)
    other = labels >= 0
    other[other] = ~own[labels[other]]
    return np.where(other, np.nan, np.asarray(foreground, dtype=float))


def pattern_search(score: Callable[[np.ndarray], float], start: np.ndarray, step: float,
                   low: np.ndarray, high: np.ndarray, min_step: float = 1.0) -> tuple[np.ndarray, float]:
    """Maximise ``score`` from ``start`` by compass steps: try +-``step`` on each value in turn, keep
    the best, halve the step when none improves, down to ``min_step``; values stay in ``[low, high]``.

    Returns the best values and their score. ``step`` and ``min_step`` must be positive (an
    arkit error otherwise: the step halves until it is below ``min_step``).

    Examples
    --------
    >>> best, s = pattern_search(lambda x: -abs(x[0] - 7.3), np.array([0.0]), 8.0, np.array([-90.0]),
    ...                          np.array([90.0]), min_step=0.5)
    >>> round(float(best[0]), 1), round(float(s), 1)
    (7.5, -0.2)
    """
    step, min_step = check_positive(step, "step", strict=True), check_positive(min_step, "min_step", strict=True)
    best = np.clip(np.asarray(start, float), low, high)
    best_score = score(best)
    while step >= min_step:
        moved = False
        for k in range(len(best)):
            for sign in (-1.0, 1.0):
                trial = best.copy()
                trial[k] = np.clip(trial[k] + sign * step, low[k], high[k])
                if trial[k] == best[k]:
                    continue
                s = score(trial)
                if s > best_score:
                    best, best_score, moved = trial, s, True
        if not moved:
            step /= 2.0
    return best, best_score
