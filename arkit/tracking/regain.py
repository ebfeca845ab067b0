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

from .gradient import sample
from .reacquire import grid, grid_search
from .visibility import segment_orientations, visible_points

__all__ = ["RegainSteps"]

log = logging.getLogger(__name__)


class RegainSteps:
    """The frame loop's regain trials and search.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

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
        starts = [forecast, held] + ([forecast + d for d in (-step, step)] if step > 0 else [])
        best = None
        for s0 in starts:
            score, solved = self._trial(q, s0, ks, segs, only, visible, pyramids, memory)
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
        against the limb's remembered appearance, the best few refined by :meth:`_trial`."""
        opt, ids, body = self.opt, self.ids, self.body
        segs, ks, only = self._chain(chain)
        if len(ks) > 2:
            return False
        on_seg = only[body.point_segment_index]
        center = np.array([self._forecast_value(k, t)[0] for k in ks])
        inf = np.full(len(ks), np.inf)
        low, high = (self.limits[0][ks], self.limits[1][ks]) if self.limits is not None else (-inf, inf)
        tau = opt.memory_slack * self._tau

        def score(values):
            q0 = q.copy()
            q0[ids[ks]] = values
            hits = n = 0
            for v, cam in enumerate(self.tr.cameras):
                vis = visible_points(body, q0, cam, self.videos[v].shape[1:3], candidates=on_seg,
                                     min_facing=opt.min_facing)
                idx = np.flatnonzero(vis)
                if idx.size < opt.min_points:
                    continue
                A = self.banks[v].lookup(segment_orientations(body, q0, cam), idx)
                vals, inside = sample(pyramids[v].images[0], cam.project(body.surface_of(q0, idx)[0]))
                I = np.where(inside, vals[:, 0], np.nan)
                ok = np.isfinite(A) & np.isfinite(I)
                hits += int((np.abs(I[ok] - A[ok]) < tau).sum())
                n += int(ok.sum())
            return hits / n if n >= opt.min_points else -1.0

        step = opt.search_step * len(ks)
        found = grid_search(grid(center, low, high, step, 90.0), score,
                            lambda values: self._trial(q, values, ks, segs, only, visible, pyramids, memory),
                            accept=opt.regain_support, apart=2 * step)
        log.debug("frame %d search %s: %s", t, [self.tr.dofs[k] for k in ks],
                  None if found is None else round(found[0], 2))
        if found is None:
            return False
        self._regained_q, self._regained_result, s1, c1 = found[1]
        sup[segs], cnt[segs] = s1[segs], c1[segs]
        return True
