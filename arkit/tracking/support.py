"""The support test: does a group's fit hold, or has it been lost or covered?

Per segment, the share of its visible points that are inliers (they match the
previous frame and the remembered appearance within the track's noise level),
and per group the verdict of the frame: tracked, occluded (``predicted``) or
``lost`` (the background explains the image at its points, :mod:`.background`).
"""

from __future__ import annotations

import numpy as np

from .result import STATES

__all__ = ["SupportSteps"]

#: group states, indices into arkit.tracking.result.STATES (the frame loop's status codes)
TRACKED, PREDICTED, LOST, UNOBSERVABLE = (STATES.index(s) for s in ("tracked", "predicted", "lost", "unobservable"))


class SupportSteps:
    """The frame loop's support test.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

    def _judge(self, t: int, q: np.ndarray, result, sup: np.ndarray, cnt: np.ndarray) -> list[int]:
        """Declare the tracked groups that are lost or occluded in frame ``t``; returns their indices.

        A group is occluded (``predicted``) when too few of its points are inliers, and
        lost when the background explains the image at its points
        (:meth:`~arkit.tracking.background.BackgroundSteps._on_background`: under 30% of its
        points on the foreground, or the image correlates with the background better than
        with the limb). Hysteresis: a group that stays mostly off the foreground (under
        ``foreground_share`` of its points) for ``foreground_frames`` frames in a row is lost too,
        and those earlier frames are relabelled ``lost`` (a slow slide off the person is
        never reported as tracked). A group regained in the last frame is on probation
        the same way: lost again within ``foreground_frames``, its frames since the regain are
        relabelled too.
        """
        opt = self.opt
        on_bg = self._on_background(q, result) if result is not None else np.zeros(self.n_seg)
        self._on_bg = on_bg
        share = getattr(self, "_fg_share", np.full(self.n_seg, np.nan))
        since = self.__dict__.setdefault("_off_since", np.full(len(self.groups), -1))  # first frame mostly off
        probation = self.__dict__.setdefault("_probation", np.full(len(self.groups), -1))  # frame regained
        lost = []
        for g in range(len(self.groups)):
            segs, ks = self.groups[g]
            if self.occluded[g]:
                since[g] = probation[g] = -1
                continue
            known = np.isfinite(share[segs])
            if known.any():  # no verdict where the background is unknown: the run goes on
                mostly_off = float(np.mean(share[segs][known])) < opt.foreground_share
                since[g] = (t if since[g] < 0 else since[g]) if mostly_off else -1
            if t > 1 and self.status[t - 2, ks[0]] != TRACKED:
                probation[g] = t - 1  # regained in the last frame
            elif t - probation[g] > opt.foreground_frames:
                probation[g] = -1
            run = t - since[g] + 1 if since[g] >= 0 else 0
            bad = all(cnt[s] < opt.min_points or not sup[s] >= opt.lose_support for s in segs)
            off = any(on_bg[s] > opt.background_share for s in segs) or run >= opt.foreground_frames
            if bad or off:
                lost.append(g)
                self._set_state(g, LOST if off or self._looks_like_background(segs, on_bg) else PREDICTED)
                first = min((f for f in (since[g], probation[g]) if f >= 0), default=t)
                if self.state[g] == LOST and first < t:
                    earlier = self.status[first:t][:, ks]
                    earlier[earlier == TRACKED] = LOST
                    self.status[first:t, ks] = earlier
                since[g] = probation[g] = -1
        return lost

    def _check_on_person(self, t: int, q: np.ndarray, memory=None) -> None:
        """Frame ``t``'s status at its final pose ``q``: a tracked group one of whose segments has
        less than ``foreground_share`` of its visible points on the person's silhouette
        (:meth:`~arkit.tracking.background.BackgroundSteps._person_share`, over the points whose
        remembered appearance, ``memory``, differs from the background behind them) is ``lost``
        in this frame. Its track goes on (the next frame judges again), but a fit off the person
        is not reported as tracked, not even for one frame."""
        if not self.opt.static_cameras or not (~self.occluded).any():
            return
        appearance = None if memory is None else [m[:, 0] for m in memory]
        share = self._person_share(q, self._visible(q), t, appearance)
        for g in np.flatnonzero(~self.occluded):
            segs, ks = self.groups[g]
            if np.any(share[segs] < self.opt.foreground_share):  # NaN (no verdict) is not off
                self.status[t, ks] = LOST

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
