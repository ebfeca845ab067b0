"""The support test: does a group's fit hold, or has it been lost or covered?

Per segment, the share of its visible points that are inliers (they match the
previous frame and the remembered appearance within the track's noise level),
and per group the verdict of the frame: tracked, occluded (``predicted``) or
``lost`` (the background explains the image at its points, :mod:`.background`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["SupportSteps"]

#: group states, indices into arkit.tracking.result.STATES
TRACKED, PREDICTED, LOST, UNOBSERVABLE = range(4)


class SupportSteps:
    """The frame loop's support test.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

    def _judge(self, t: int, q: np.ndarray, result, sup: np.ndarray, cnt: np.ndarray) -> list[int]:
        """Declare the tracked groups that are lost in frame ``t`` (too little support, or the
        image at their points is the background); returns their indices."""
        opt = self.opt
        on_bg = self._on_background(q, result) if result is not None else np.zeros(self.n_seg)
        self._on_bg = on_bg
        lost = []
        for g in np.flatnonzero(~self.occluded):
            segs = self.groups[g][0]
            bad = all(cnt[s] < opt.min_points or not sup[s] >= opt.lose_support for s in segs)
            off = any(on_bg[s] > opt.background_share for s in segs)
            if bad or off:
                lost.append(g)
                self._set_state(g, LOST if off or self._looks_like_background(segs, on_bg) else PREDICTED)
        return lost

    def _support(self, result, views):
        """Per segment: the fraction of its visible points that are inliers, and their count.

        A point is an inlier when its grey level matches both the previous frame
        (consecutive frames differ little, so an occluder shows at once) and its
        remembered appearance (so that an occluder that slipped in is not taken for
        the limb), whichever of the two is known.
        """
        body, opt, n_seg = self.body, self.opt, self.n_seg
        inl = np.zeros(n_seg)
        cnt = np.zeros(n_seg)
        tau = self._tau
        for view, res in zip(views, result.residuals):
            if view.points.size == 0:
                continue
            r_prev, r_mem = res
            known = np.isfinite(r_prev) | np.isfinite(r_mem)
            good = (known & ~(np.abs(np.nan_to_num(r_prev)) >= tau)
                    & ~(np.abs(np.nan_to_num(r_mem)) >= opt.memory_slack * tau))
            seg = body.point_segment_index[view.points]
            cnt += np.bincount(seg[known], minlength=n_seg)
            inl += np.bincount(seg[good], minlength=n_seg)
        with np.errstate(invalid="ignore", divide="ignore"):
            sup = np.where(cnt > 0, inl / np.maximum(cnt, 1), np.nan)
        return sup, cnt
