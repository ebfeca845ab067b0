"""Regaining occluded and lost limbs: trial solves from the prediction, and the search over the joint range.

Each frame the tracker tries (within a budget, the groups in turn) to track an
occluded group again: a group together with the occluded groups above it in the
tree, solved alone from every pyramid level, from its prediction, its last
tracked values and the prediction plus and minus ``regain_step``. A trial is
accepted when its inlier support reaches ``regain_support`` and the background
does not explain it. A lost group, and an occluded one whose trials keep failing,
is also searched for over its joint range (:mod:`arkit.tracking.reacquire`).
"""

from __future__ import annotations

import logging

import numpy as np

from .first_sight import first_sight_foreground, hit_rates, median_agreement, pattern_search, residual_foreground
from .gradient import sample
from .reacquire import grid, grid_search
from .visibility import segment_orientations, visible_points

__all__ = ["RegainSteps"]

log = logging.getLogger(__name__)


class RegainSteps:
    """The frame loop's regain trials and search.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

    #: first sight (:mod:`.first_sight`): the compass search's last step (degrees) ...
    sight_step = 1.0
    #: ... a pose elsewhere scoring within this share of the best leaves no clear winner ...
    sight_margin = 0.2
    #: ... and every segment of the winner shows at least this share of its points where the
    #: foreground is known
    sight_share = 0.1

    def _chain(self, chain) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        segs = np.concatenate([self.groups[h][0] for h in chain])
        ks = np.concatenate([self.groups[h][1] for h in chain])
        only = np.zeros(self.n_seg, dtype=bool)
        only[segs] = True
        return segs, ks, only

    def _trial(self, q, q_values, ks, segs, only, visible, pyramids, memory):
        """A solve of the DOFs ``ks`` alone from ``q_values``, every level, judged on ``segs``."""
        opt = self.opt
        q0 = q.copy()
        q0[self.ids[ks]] = q_values
        self._coarse = only
        try:
            q1, result, s1, c1 = self._solve(q0, list(ks), visible, None, pyramids, memory, segments=only,
                                             iterations=tuple(max(1, i - 1) for i in opt.iterations))
        finally:
            self._coarse = np.zeros(self.n_seg, dtype=bool)
        if result is None:
            return 0.0, None
        score = min(float(np.nan_to_num(s1[s])) if c1[s] >= opt.min_points else 0.0 for s in segs)
        on_bg = self._on_background(q1, result)
        if any(on_bg[s] > opt.background_share for s in segs):  # it fits, but the background
            score = 0.0
        else:
            self._on_bg[segs] = on_bg[segs]
        return score, (q1, result, s1, c1)

    def _regain(self, t, q, chain, visible, pyramids, memory, sup, cnt) -> bool:
        """Try to track occluded groups again (a group with the occluded groups above it), from
        their prediction, the last tracked values and the prediction plus and minus ``regain_step``."""
        tr, opt = self.tr, self.opt
        segs, ks, only = self._chain(chain)
        forecast = np.array([self._forecast_value(k, t)[0] for k in ks])
        held = np.array([self.angles[max(self.forecast.start(k) or t, 1) - 1, k] for k in ks])
        step = opt.regain_step
        starts = [(forecast, visible), (held, visible)]
        starts += [(forecast + d, visible) for d in (-step, step)] if step > 0 else []
        sighted = self._sighted.pop(chain[-1], None)
        if sighted is not None and sighted[0] == t - 1 and sighted[1] == tuple(chain):
            # first seen on the foreground in the last frame (its grey levels there are the
            # previous frame's template): the trial from there sees what that pose shows
            q0 = q.copy()
            q0[self.ids[ks]] = sighted[2]
            starts.insert(0, (sighted[2], self._visible(q0)))
        best = None
        for s0, vis in starts:
            score, solved = self._trial(q, s0, ks, segs, only, vis, pyramids, memory)
            if solved is not None and (best is None or score > best[0]):
                best = (score, solved)
        log.debug("frame %d regain %s: best support %s", t, [tr.dofs[k] for k in ks],
                  None if best is None else round(best[0], 2))
        if best is None or best[0] < opt.regain_support:
            return False
        self._regained_q, self._regained_result, s1, c1 = best[1]
        sup[segs], cnt[segs] = s1[segs], c1[segs]
        return True

    def _search(self, t, q, chain, visible, pyramids, memory, sup, cnt) -> bool:
        """Look for lost groups over their joint range (:mod:`.reacquire`): a coarse grid scored
        against the limb's remembered appearance, the best few refined by :meth:`_trial`. Where
        no pose of the grid shows ``min_points`` of the limb with a remembered appearance (it was
        never seen), the same grid is scored on the frame's unexplained foreground
        (:mod:`.first_sight`)."""
        opt, ids = self.opt, self.ids
        segs, ks, only = self._chain(chain)
        if len(ks) > 2:
            return False
        on_seg = only[self.body.point_segment_index]
        center = np.array([self._forecast_value(k, t)[0] for k in ks])
        inf = np.full(len(ks), np.inf)
        low, high = (self.limits[0][ks], self.limits[1][ks]) if self.limits is not None else (-inf, inf)
        residual, rates = self._residual_foreground(only, ks, q, visible) if opt.static_cameras else (None, None)
        looks = {}

        def look(values):
            key = np.round(values, 6).tobytes()
            if key not in looks:
                q0 = q.copy()
                q0[ids[ks]] = values
                looks[key] = self._look(q0, on_seg, pyramids, residual)
            return looks[key]

        def score(values):
            hits, n = look(values)[:2]
            return hits / n if n >= opt.min_points else -1.0

        step = opt.search_step * len(ks)
        candidates = grid(center, low, high, step, 90.0)
        scores = [score(c) for c in candidates]
        found = None
        if max(scores) >= 0:  # some pose shows enough of the limb's remembered appearance
            found = grid_search(candidates, score,
                                lambda values: self._trial(q, values, ks, segs, only, visible, pyramids, memory),
                                accept=opt.regain_support, apart=2 * step)
        log.debug("frame %d search %s: %s", t, [self.tr.dofs[k] for k in ks],
                  None if found is None else round(found[0], 2))
        if found is None:
            if residual is not None and max(scores) < 0:  # no pose shows the limb's appearance: unseen
                self._sight(t, chain, candidates, look, segs, low, high, step, rates)
            return False
        self._regained_q, self._regained_result, s1, c1 = found[1]
        sup[segs], cnt[segs] = s1[segs], c1[segs]
        return True

    def _look(self, q0, on_seg, pyramids, residual):
        """At pose ``q0``, over the cameras, for the points ``on_seg``: the inliers against the
        remembered appearance and the points compared (cameras that see ``min_points``), and per
        segment the residual-foreground hits and misses, the points with a remembered appearance
        and the points seen."""
        opt, body, n_seg = self.opt, self.body, self.n_seg
        tau = opt.memory_slack * self._tau
        hits = n = 0
        fg = np.zeros((2, n_seg))
        known, seen = np.zeros(n_seg), np.zeros(n_seg)
        for v, cam in enumerate(self.tr.cameras):
            vis = visible_points(body, q0, cam, self.videos[v].shape[1:3], candidates=on_seg,
                                 min_facing=opt.min_facing)
            idx = np.flatnonzero(vis)
            if idx.size == 0:
                continue
            seg = body.point_segment_index[idx]
            uv = cam.project(body.surface_of(q0, idx)[0])
            A = self.banks[v].lookup(segment_orientations(body, q0, cam), idx)
            known += np.bincount(seg[np.isfinite(A)], minlength=n_seg)
            seen += np.bincount(seg, minlength=n_seg)
            if residual is not None:
                r = self.background[v].at(uv, residual[v])  # nearest pixel, NaN outside
                fg[0] += np.bincount(seg[r == 1.0], minlength=n_seg)
                fg[1] += np.bincount(seg[r == 0.0], minlength=n_seg)
            if idx.size < opt.min_points:
                continue
            vals, inside = sample(pyramids[v].images[0], uv)
            I = np.where(inside, vals[:, 0], np.nan)
            ok = np.isfinite(A) & np.isfinite(I)
            hits += int((np.abs(I[ok] - A[ok]) < tau).sum())
            n += int(ok.sum())
        return hits, n, fg, known, seen

    def _agreement_of(self, v: int):
        """Camera ``v``'s agreement with its clip's median (:func:`.first_sight.median_agreement`), once."""
        if v not in self._agreement:
            median = self.background[v].median
            self._agreement[v] = None if median is None else median_agreement(self.videos[v], median)
        return self._agreement[v]

    def _residual_foreground(self, only, ks, q, visible):
        """Per camera, the frame's foreground (:func:`.first_sight.first_sight_foreground`) that no
        segment covers in the model at the frame's starting pose but those the DOFs ``ks`` move
        (:func:`.first_sight.residual_foreground`); and the foreground's hit rates on the person (the
        visible points of the other tracked segments at ``q``) and off it (pixels 8 or more from the
        model)."""
        import cv2  # noqa: PLC0415

        body = self.body
        moved = np.zeros(self.n_seg, dtype=bool)
        moved[body.point_segment_index[body.moved_points(self.ids[ks])]] = True
        tracked = ~self._hidden_segments() & ~moved
        maps, on, off = [], [], []
        for v, cam in enumerate(self.tr.cameras):
            fg = first_sight_foreground(self.background[v], self.videos[v][self._bg_frame], self._agreement_of(v))
            labels = self._frame_labels[v]
            maps.append(residual_foreground(fg, labels, moved))
            idx = np.flatnonzero(visible[v] & tracked[body.point_segment_index] & self.tr.point_moves)
            on.append(self.background[v].at(cam.project(body.surface_of(q, idx)[0]), fg))
            free = cv2.erode((labels < 0).astype(np.uint8), np.ones((17, 17), np.uint8)) > 0
            off.append(fg[free])
        return maps, hit_rates(np.concatenate(on), np.concatenate(off))

    def _sight(self, t, chain, candidates, look, segs, low, high, step, rates) -> None:
        """The first sight of a limb whose appearance is unknown (:mod:`.first_sight`): the grid's
        best few poses on the unexplained foreground, refined by compass steps; a clear winner
        that shows the limb as the tracked limbs show on the foreground is kept as next frame's
        candidate (``self._sighted``).

        A pose is scored by the log likelihood ratio of its points' foreground hits and misses,
        limb against background, with the hit rates ``rates = (p_on, p_off)`` measured in this
        frame (per hit ``log(p_on / p_off)``, per miss ``log((1 - p_on) / (1 - p_off))``)."""
        opt = self.opt
        p_on, p_off = rates
        if not np.isfinite(p_on) or not np.isfinite(p_off) or p_on < p_off + 0.2:
            log.debug("frame %d sight %s: foreground uninformative (hit rates %.2f, %.2f)", t, segs, p_on, p_off)
            return  # the foreground does not tell the person from the background here
        w_hit, w_miss = np.log(p_on / p_off), np.log((1 - p_on) / (1 - p_off))
        total = float(self.seg_points[segs].sum()) * w_hit

        def objective(values):
            fg = look(values)[2]
            return float(w_hit * fg[0, segs].sum() + w_miss * fg[1, segs].sum()) / total

        coarse = np.array([objective(c) for c in candidates])
        refined = [pattern_search(objective, candidates[i], step / 2, low, high, min_step=self.sight_step)
                   for i in np.argsort(-coarse)[:3] if coarse[i] > 0]
        if not refined:
            log.debug("frame %d sight %s: no pose on the foreground (best %.2f)", t, segs, coarse.max())
            return
        best = max(range(len(refined)), key=lambda i: refined[i][1])
        values, value = refined[best]
        for i, (other, s2) in enumerate(refined):
            if i != best and np.max(np.abs(other - values)) > 2 * step and s2 > (1 - self.sight_margin) * value:
                log.debug("frame %d sight %s: no clear winner", t, segs)
                return
        _, _, fg, known, seen = look(values)
        hits, misses = fg[0, segs], fg[1, segs]
        n = np.maximum(hits + misses, 1)
        shows = (hits >= opt.min_points) & (hits + misses >= self.sight_share * self.seg_points[segs])
        # each segment's hit rate as the tracked limbs': no lower than two binomial deviations
        precise = hits / n >= p_on - 2 * np.sqrt(p_on * (1 - p_on) / n)
        unseen = known[segs].sum() < 0.5 * max(seen[segs].sum(), 1)
        log.debug("frame %d sight %s: %s score %.2f rates %.2f %.3f hit %s shows %s precise %s unseen %s", t, segs,
                  np.round(values, 1), value, p_on, p_off, np.round(hits / n, 2).tolist(), shows.tolist(),
                  precise.tolist(), unseen)
        if shows.all() and precise.all() and unseen:
            self._sighted[chain[-1]] = (t, tuple(chain), values)
