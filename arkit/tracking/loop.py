"""The tracker's frame loop: one :meth:`GradientTracker.track` call, frame by frame.

Per frame: a starting pose (the last one extrapolated, or the prediction for an
occluded group), the points each camera sees there, the templates (the previous
frame, and the keyframe closest in orientation, both corrected for shading), the
robust solve of eq. (1) over the tracked DOFs, the support test that declares
groups lost, the attempt to regain occluded groups, the hand-off of the rest to
prediction, and the templates for the next frame.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
import pandas as pd

from ..errors import ArkitValueError
from .appearance import KeyframeBank
from .gradient import Pyramid, ViewTerms, build_pyramid, covariance_diag, gauss_newton, sample
from .handoff import Forecaster
from .light import LightModel
from .background import BackgroundModel, BackgroundSteps
from .capture import CaptureSteps
from .regain import RegainSteps
from .silhouette_fit import SilhouetteSteps
from .support import LOST, PREDICTED, TRACKED, UNOBSERVABLE, SupportSteps
from .render import segment_map
from .result import STATES, TrackResult
from .starts import ARStart, start_hypotheses
from .visibility import segment_orientations, visible_points

__all__ = ["FrameLoop"]

log = logging.getLogger(__name__)



class FrameLoop(CaptureSteps, BackgroundSteps, SilhouetteSteps, SupportSteps, RegainSteps):
    """The state of one :meth:`GradientTracker.track` call; runs the frames on construction.

    Parameters
    ----------
    tracker : GradientTracker
        Body, cameras, tracked DOFs, options, predictor and limits.
    frames : list of (T, H, W) arrays
        One video per camera.
    base : (T, n_channels) array
        Per-frame base poses: the initial pose, with ``known=`` applied.
    rate : float
        Frames per second.
    progress : callable, optional
        ``progress(done, total)`` after each frame.
    limits : (low, high) arrays, optional
        Bounds of the tracked DOFs.
    """

    def __init__(self, tracker, frames: list[np.ndarray], base: np.ndarray, rate: float,
                 progress: Callable[[int, int], None] | None = None, limits=None):
        self.tr = tracker
        self.limits = limits
        self.opt = opt = tracker.options
        self.body = body = tracker.body
        self.videos = frames
        self.base = base
        self.rate = rate
        ids = tracker.channel_ids
        self.ids = ids
        T, K = len(frames[0]), len(ids)
        self.T = T
        n_seg, n_pts = len(body.segments), len(body.local_points)
        self.n_seg = n_seg
        self._tau = opt.min_inlier
        self._noise: float | None = None  # typical robust scale of the residuals of good frames
        # DOFs that share their deciding segments form one group; a group is tracked or predicted
        groups: dict[tuple, list[int]] = {}
        for k, segs in enumerate(tracker.dof_segments):
            groups.setdefault(tuple(sorted(segs)), []).append(k)
        self.groups = [(np.array(segs), np.array(ks)) for segs, ks in groups.items()]
        self.angles = np.zeros((T, K))
        self.variance = np.zeros((T, K))
        self.status = np.zeros((T, K), dtype=int)
        self.support = np.full((T, n_seg), np.nan)
        self.occluded = np.zeros(len(self.groups), dtype=bool)
        self.state = np.full(len(self.groups), TRACKED)
        self.failed = np.zeros(len(self.groups), dtype=int)  # regain trials failed in a row
        self._coarse = np.zeros(n_seg, dtype=bool)  # segments solved from the coarsest level (regain)
        self.group_of = np.zeros(K, dtype=int)
        for g, (_, ks) in enumerate(self.groups):
            self.group_of[ks] = g
        # a group is observable only if its segments are seen and the groups above it are observable
        joint = [body.channel_joint[ids[ks[0]]] for _, ks in self.groups]
        desc = body.descendants
        self.group_above = [[h for h in range(len(self.groups)) if joint[h] != joint[g] and desc[joint[h], joint[g]]]
                            for g in range(len(self.groups))]
        self.group_order = sorted(range(len(self.groups)), key=lambda g: len(self.group_above[g]))
        self.seg_points = np.bincount(body.point_segment_index, minlength=n_seg)
        self.seg_radius = np.zeros(n_seg)
        np.maximum.at(self.seg_radius, body.shape_segment, body.shape_radius)
        self.ar_start = ARStart(K, min_history=opt.min_history)
        self.background = [BackgroundModel(v.shape[1:3]) for v in frames]
        self._n_levels = opt.levels
        self._start_level = self._edges = None
        self._last_views = []
        self._moves: dict[bytes, np.ndarray] = {}
        self._frame_views: dict[bytes, list[ViewTerms]] = {}  # this frame's views, by DOFs and segments
        self._on_bg = np.zeros(n_seg)
        self._sighted: dict[int, tuple] = {}  # group -> (frame, chain, values): first seen on the foreground
        self._frame_labels: list[np.ndarray] = []
        self._agreement: dict[int, np.ndarray | None] = {}  # per camera, agreement with the clip's median
        self.forecast = Forecaster(tracker.predictor, tracker.dofs, rate, opt.min_history, limits)
        self.banks = [KeyframeBank(n_pts, body.point_segment_index, n_seg, capacity=opt.keyframes,
                                   min_points=opt.min_points) for _ in tracker.cameras]
        self.previous = [np.full((n_pts, opt.levels), np.nan) for _ in tracker.cameras]
        # shading: grey level = albedo (1 + light . normal), light estimated from brightness changes
        self.light = LightModel(opt.light_memory)
        self.prev_normals = np.zeros((n_pts, 3))
        q = base[0].copy()  # the initial pose, with known= applied
        self._start(q)
        if progress is not None:
            progress(1, T)
        for t in range(1, T):
            q = self._step(t, q)
            if progress is not None:
                progress(t + 1, T)

    # -- helpers ---------------------------------------------------------------------------
    def _visible(self, q: np.ndarray, labels=None) -> list[np.ndarray]:
        tr = self.tr
        labels = labels or [None] * len(tr.cameras)
        return [visible_points(self.body, q, cam, video.shape[1:3], candidates=tr.point_moves,
                               min_facing=self.opt.min_facing, labels=lab)
                for cam, video, lab in zip(tr.cameras, self.videos, labels)]

    def _sample_levels(self, q: np.ndarray, pyr: Pyramid, idx: np.ndarray) -> np.ndarray:
        p = self.body.surface(q)[0][idx]
        out = np.full((len(idx), pyr.levels), np.nan)
        for level, (image, cam) in enumerate(zip(pyr.images, pyr.cameras)):
            vals, inside = sample(image, cam.project(p))
            out[:, level] = np.where(inside, vals[:, 0], np.nan)
        return out

    def _forecast_value(self, k: int, t: int) -> tuple[float, float]:
        return self.forecast.value(k, t, self.angles)

    # -- frame 0 ---------------------------------------------------------------------------
    def _start(self, q: np.ndarray) -> None:
        tr = self.tr
        pyramids = self._pyramids_at(0)
        visible = self._visible(q)
        seen = sum(int((vis & tr.point_moves).sum()) for vis in visible)
        if seen == 0:
            raise ArkitValueError("no sample point of the tracked segments is visible in the first frame; "
                                  "check the camera (is the body in view?) and the initial pose")
        self._templates = self.previous
        observable = self._observable_groups(visible)
        for g, (segs, ks) in enumerate(self.groups):
            if not observable[g]:  # hidden at the start: predicted (held) until it comes into view
                self._set_state(g, UNOBSERVABLE)
                self.status[0, ks] = UNOBSERVABLE
        self._remember(0, q, pyramids, visible)
        self._learn_background(0, self._labels(q))
        self._check_on_person(0, q)
        self.angles[0] = q[self.ids]

    # -- one frame -------------------------------------------------------------------------
    def _step(self, t: int, q_last: np.ndarray) -> np.ndarray:
        tr, opt, body, ids = self.tr, self.opt, self.body, self.ids
        self._frame_views = {}
        last = self.angles[t - 1]
        before = self.angles[t - 2] if t > 1 else last
        ar = self.ar_start.forecast(self.angles, t) if opt.hypotheses else None
        starts = start_hypotheses(last, before, opt.velocity, ar, self.limits)
        if not opt.hypotheses:
            starts = starts[:1]
        guess = self.base[t].copy()
        guess[ids] = starts[0][1]
        for g in np.flatnonzero(self.occluded):
            for k in self.groups[g][1]:
                guess[ids[k]] = self._forecast_value(k, t)[0]
        pyramids = self._pyramids_at(t)
        labels = self._frame_labels = self._labels(guess)
        visible = self._visible(guess, labels)
        observable = self._observable_groups(visible)
        memory, previous = self._templates_at(guess)
        self._templates = previous
        # tracked groups that no camera can see any longer
        for g in np.flatnonzero(~self.occluded):
            if not observable[g]:
                self._set_state(g, UNOBSERVABLE)
        hidden = self._hidden_segments()
        tracked = [k for g in np.flatnonzero(~self.occluded) for k in self.groups[g][1]]
        self._capture(q_last, guess, visible, labels)
        if len(starts) > 1 and tracked:
            guess = self._best_start(guess, starts, tracked, visible, hidden, pyramids, memory)
        q, result, sup, cnt = self._solve(guess, tracked, visible, hidden, pyramids, memory)
        if tracked:  # the pose pulled into the frame's foreground silhouette (static cameras)
            q = self._fit_silhouette(q, tracked, visible, hidden, result)
        if opt.shading and result is not None and t % 2 == 1:
            self._update_light(q, visible, hidden)
        # groups that are lost now: too little support, or the image there is the background
        lost = self._judge(t, q, result, sup, cnt)
        if lost:
            hidden = self._hidden_segments()
            tracked = [k for g in np.flatnonzero(~self.occluded) for k in self.groups[g][1]]
            if tracked:
                q, result, sup2, cnt2 = self._solve(q, tracked, visible, hidden, pyramids, memory, final_only=True)
                keep = np.isfinite(sup2)
                sup[keep], cnt[keep] = sup2[keep], cnt2[keep]
        if result is not None and tracked:
            diag = covariance_diag(result)
            for j, k in enumerate(sorted(tracked)):
                self.variance[t, k] = diag[j]
        # occluded groups: try to regain them (within a budget), else hold them at the prediction
        budget, searches = opt.regain_budget, 1
        order = np.flatnonzero(self.occluded)
        order = np.roll(order, -(t % max(len(order), 1)))  # lost groups take turns
        for g in order:
            if not self.occluded[g]:  # regained with a group below it
                continue
            if not observable[g]:
                self._set_state(g, UNOBSERVABLE)
            elif self.state[g] == UNOBSERVABLE:
                self._set_state(g, PREDICTED)
            chain = [h for h in self.group_above[g] if self.occluded[h] and observable[h]] + [g]
            regained = False
            if g not in lost and observable[g] and budget > 0:
                budget -= 1
                regained = self._regain_silhouette(t, q, chain, visible, pyramids, memory, sup, cnt) \
                    or self._regain(t, q, chain, visible, pyramids, memory, sup, cnt)
                self.failed[g] = 0 if regained else self.failed[g] + 1
                if not regained and searches > 0 and (self.state[g] == LOST or self.failed[g] >= opt.search_after) \
                        and (self.failed[g] - 1) % opt.search_after == 0:
                    searches -= 1
                    regained = self._search(t, q, chain, visible, pyramids, memory, sup, cnt)
            if regained:
                q = self._regained_q
                diag = covariance_diag(self._regained_result)
                for j, k in enumerate(sorted(np.concatenate([self.groups[h][1] for h in chain]))):
                    self.variance[t, k] = diag[j]
                for h in chain:
                    self._set_state(h, TRACKED)
                    self.failed[h] = 0
        for g in np.flatnonzero(self.occluded):
            for k in self.groups[g][1]:
                value, var = self._forecast_value(k, t)
                q[ids[k]] = value
                self.variance[t, k] = var
        for g, (_, ks) in enumerate(self.groups):
            self.status[t, ks] = self.state[g]
            if not self.occluded[g]:
                for k in ks:
                    self.forecast.drop(k)
        self._check_on_person(t, q, memory)  # a fit off the person's silhouette is not tracked in this frame
        self.support[t] = sup
        if log.isEnabledFor(logging.DEBUG):
            log.debug("frame %d scale %.1f support %s status %s", t, result.scale if result else -1,
                      {body.segments[s]: round(float(sup[s]), 2) for s in range(self.n_seg) if np.isfinite(sup[s])},
                      {tr.dofs[k]: STATES[self.status[t, k]] for k in range(len(ids)) if self.status[t, k]})
        self.angles[t] = q[ids]
        self._remember(t, q, pyramids, visible)
        self._learn_background(t, labels)
        return q

    def _observable_groups(self, visible) -> np.ndarray:
        """Per group: its segments are seen (enough points in some camera) and every tracked
        group above it in the tree is observable too (a forearm on an unseen upper arm is not)."""
        opt = self.opt
        counts = sum(np.bincount(self.body.point_segment_index[vis], minlength=self.n_seg) for vis in visible)
        seen = counts >= np.maximum(opt.min_points, opt.min_visible * self.seg_points)
        out = np.zeros(len(self.groups), dtype=bool)
        for g in self.group_order:
            out[g] = bool(seen[self.groups[g][0]].all()) and all(out[h] for h in self.group_above[g])
        return out

    def _set_state(self, g: int, state: int) -> None:
        if self.state[g] == TRACKED and state != TRACKED:
            for k in self.groups[g][1]:
                self.forecast.drop(k)
        self.state[g] = state
        self.occluded[g] = state != TRACKED

    # -- capture range and starting poses ----------------------------------------------------
    def _labels(self, q: np.ndarray) -> list[np.ndarray]:
        return [segment_map(self.body, q, cam, (video.shape[2], video.shape[1]))
                for cam, video in zip(self.tr.cameras, self.videos)]

    def _templates_at(self, guess: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Per camera, the keyframe templates and the previous frame's, both shaded for ``guess``."""
        tr, opt, body = self.tr, self.opt, self.body
        normals = body.surface(guess)[1]
        shade_now = self.light.shading(normals)
        memory, previous = [], []
        for v, cam in enumerate(tr.cameras):
            mem = np.full((len(body.local_points), opt.levels), np.nan)
            values, key = self.banks[v].lookup(segment_orientations(body, guess, cam), return_index=True)
            n_key = np.zeros_like(normals)
            have = key >= 0
            rot = self.banks[v].rotations[key[have], body.point_segment_index[have]]  # camera frame
            n_key[have] = np.einsum("nij,nj->ni", rot, body.local_normals[have]) @ cam.R
            mem[:, 0] = values * shade_now / self.light.shading(n_key) if opt.shading else values
            memory.append(mem)
            factor = shade_now / self.light.shading(self.prev_normals) if opt.shading else 1.0
            previous.append(self.previous[v] * np.asarray(factor)[..., None] if opt.shading else self.previous[v])
        return memory, previous

    def _pyramids_at(self, t: int) -> list[Pyramid]:
        opt = self.opt
        self._pyramids = [build_pyramid(video[t], cam, opt.levels, opt.sigma)
                          for cam, video in zip(self.tr.cameras, self.videos)]
        return self._pyramids

    def _hidden_segments(self) -> np.ndarray:
        hidden = np.zeros(self.n_seg, dtype=bool)
        for g in np.flatnonzero(self.occluded):
            hidden[self.groups[g][0]] = True
        return hidden

    def _remember(self, t: int, q: np.ndarray, pyramids, visible) -> None:
        """Store the points' grey levels as the next frame's template, and as a keyframe.

        Keyframes keep only segments that fitted well in this frame, so that an
        occluder never becomes a limb's remembered appearance.
        """
        tr, opt, body = self.tr, self.opt, self.body
        hidden = self._hidden_segments()
        self.prev_normals = body.surface(q)[1]
        doubtful = ~(np.nan_to_num(self.support[t], nan=1.0) >= opt.regain_support) \
            | (self._on_bg > 0.5 * opt.background_share)
        for v, pyr in enumerate(pyramids):
            idx = np.flatnonzero(visible[v] & ~hidden[body.point_segment_index])
            self.previous[v][:] = np.nan
            self.previous[v][idx] = self._sample_levels(q, pyr, idx)
            if t % opt.keyframe_every == 0:
                values = self.previous[v][:, 0].copy()
                values[doubtful[body.point_segment_index]] = np.nan
                self.banks[v].add(segment_orientations(body, q, tr.cameras[v]), values)
        for frame, chain, values in self._sighted.values():  # a limb first seen in this frame:
            if frame != t:                                   # its template is the pose found
                continue
            _, ks, only = self._chain(chain)
            q_seen = q.copy()
            q_seen[self.ids[ks]] = values
            normals = body.surface(q_seen)[1]
            self.prev_normals = self.prev_normals.copy()  # the body's memo is read-only
            for v, (pyr, vis) in enumerate(zip(pyramids, self._visible(q_seen))):
                idx = np.flatnonzero(vis & only[body.point_segment_index])
                self.previous[v][idx] = self._sample_levels(q_seen, pyr, idx)
                self.prev_normals[idx] = normals[idx]

    def _update_light(self, q, visible, hidden) -> None:
        """Refine the shading model from the tracked points' brightness changes (:mod:`.light`)."""
        body, tr = self.body, self.tr
        p1, n1 = body.surface(q)
        pairs = []
        for v, cam in enumerate(tr.cameras):
            idx = np.flatnonzero(visible[v] & ~hidden[body.point_segment_index] & tr.point_moves)
            vals, inside = sample(self._pyramids[v].images[0], cam.project(p1[idx]))
            pairs.append((self.prev_normals[idx], n1[idx], self.previous[v][idx, 0],
                          np.where(inside, vals[:, 0], np.nan)))
        self.light.update(pairs)
        log.debug("light %s", np.round(self.light.light, 3))

    def _views(self, active_ids, visible, keep_segments, pyramids, memory):
        body = self.body
        key = np.asarray(active_ids).tobytes()
        frame_key = key + np.asarray(keep_segments).tobytes() + self._coarse.tobytes() \
            + b"".join(np.packbits(vis).tobytes() for vis in visible)
        if frame_key in self._frame_views:  # the same solve set-up earlier in this frame
            return self._frame_views[frame_key]
        if key not in self._moves:
            self._moves[key] = body.moved_points(active_ids)
        moves = self._moves[key]
        views = []
        for v, pyr in enumerate(pyramids):
            idx = np.flatnonzero(visible[v] & moves & keep_segments[body.point_segment_index])
            views.append(ViewTerms(pyr, idx, [self._templates[v][idx], memory[v][idx]],
                                   [self.opt.previous_weight, self.opt.memory_weight],
                                   radius=body.shape_radius[body.point_shape[idx]],
                                   start_level=self._point_levels(v, idx),
                                   capture_level=None if self._start_level is None else self._need_level[v][idx],
                                   edge_distance=None if self._edges is None else self._edge_distance(v, idx)))
        self._frame_views[frame_key] = views
        return views

    def _solve(self, q0, dofs, visible, hidden, pyramids, memory, final_only=False, segments=None,
               iterations=None, update_noise=True, support=True):
        """Gauss-Newton over ``dofs`` (indices into the tracked DOFs); support per segment (NaN
        without ``support``)."""
        opt = self.opt
        if not dofs:
            return q0.copy(), None, np.full(self.n_seg, np.nan), np.zeros(self.n_seg)
        act_ids = self.ids[np.asarray(sorted(dofs))]
        keep = ~hidden if segments is None else segments
        views = self._views(act_ids, visible, keep, pyramids, memory)
        self._last_views = views
        if iterations is None:
            iterations = (2,) if final_only else self._iterations()
        bounds = None
        if self.limits is not None:
            order = np.asarray(sorted(dofs))
            bounds = (self.limits[0][order], self.limits[1][order])
        result = gauss_newton(self.body, q0, act_ids, views, iterations=iterations, loss=opt.loss,
                              min_radius=opt.min_radius, bounds=bounds, dof_levels=self._dof_levels(sorted(dofs)),
                              max_scale=None if self._noise is None else 2.0 * self._noise)
        if segments is None and update_noise:  # the main solve updates the noise level that inliers are judged by
            if self._noise is None:
                self._noise = result.scale
            self._tau = max(opt.inlier * self._noise, opt.min_inlier)
            self._noise = 0.9 * self._noise + 0.1 * min(result.scale, 1.5 * self._noise)
        if not support:
            return result.q, result, np.full(self.n_seg, np.nan), np.zeros(self.n_seg)
        sup, cnt = self._support(result, views)
        return result.q, result, sup, cnt

    def result(self):
        """The :class:`~arkit.tracking.TrackResult` of the run."""
        tr, T = self.tr, self.T
        index = pd.timedelta_range(0, periods=T, freq=pd.Timedelta(seconds=1.0 / self.rate), name="time")
        columns = pd.MultiIndex.from_tuples(tr.dofs, names=["joint", "channel"])
        angles = pd.DataFrame(self.angles, index=index, columns=columns)
        angles.attrs["frame_rate"] = self.rate
        status = pd.DataFrame(np.asarray(STATES, dtype=object)[self.status], index=index, columns=columns)
        variance = pd.DataFrame(self.variance, index=index, columns=columns)
        support = pd.DataFrame(self.support, index=index, columns=pd.Index(self.body.segments, name="segment"))
        return TrackResult(angles, status, variance, support)
