"""The foreground silhouette as a second cost for the tracker's pose (static cameras).

The gradient method of eq. (1) follows texture; on plain clothes only the
outlines carry gradients, and a model that has slipped a few pixels has nothing
to pull it back. The foreground (the frame's difference from the learnt
background, :mod:`arkit.tracking.background`) says where the person is. Each
frame, before the photometric solve, the starting pose is moved so that the
model's visible sample points fall inside the foreground: a few damped
Gauss-Newton steps on ``r_i = min(D(u_i), cap)``, where ``D`` is the distance
(pixels) from a point's projection ``u_i`` to the nearest foreground pixel. The
rows have the form of eq. (1) with the gradient of ``D`` in place of the
image's: ``(dD/du) (du/dX) J_i`` (eq. 3 for ``J``). Points inside the foreground
(``D = 0``) and points further than ``cap`` from it give no pull, so a person
covered by someone else (also foreground) or a limb far off the silhouette does
not drag the body; pixels whose background is unknown count as foreground.
"""

from __future__ import annotations

import logging

import numpy as np

from .background import fill_holes
from .gradient import sample
from .reacquire import grid, grid_search
from .render import segment_map
from .support import LOST
from .visibility import visible_points

__all__ = ["SilhouetteSteps", "distance_to_foreground"]

log = logging.getLogger(__name__)


def distance_to_foreground(foreground: np.ndarray) -> np.ndarray:
    """Per pixel, the distance to the nearest foreground pixel, and its x and y derivatives: (H, W, 3).

    ``foreground`` is 1 on the foreground, 0 on the background and NaN where
    unknown (counted as foreground); holes inside a foreground blob count as foreground.

    Examples
    --------
    >>> fg = np.zeros((5, 7)); fg[:, :2] = 1.0
    >>> D = distance_to_foreground(fg)
    >>> D[2, :5, 0].round(2).tolist(), float(D[2, 3, 1])
    ([0.0, 0.0, 1.0, 2.0, 3.0], 1.0)
    """
    import cv2  # noqa: PLC0415

    on = (np.nan_to_num(fill_holes(foreground), nan=1.0) >= 0.5).astype(np.uint8)
    D = cv2.distanceTransform(1 - on, cv2.DIST_L2, 5).astype(np.float32)
    dx = cv2.Sobel(D, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / 8.0, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(D, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / 8.0, borderType=cv2.BORDER_REPLICATE)
    return np.dstack([D, dx, dy])


class SilhouetteSteps:
    """The frame loop's silhouette step: fit the starting pose to the frame's foreground.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state;
    the foreground masks are :class:`~arkit.tracking.background.BackgroundSteps`').
    """

    #: the silhouette residual's standard deviation (pixels)
    silhouette_sigma = 2.0
    #: a lost limb re-fitted to the silhouette: the pull reaches this many times ``silhouette_cap``
    refit_reach = 3.0
    #: ... the Gauss-Newton steps of each refinement
    refit_steps = 4
    #: ... weight of a point that falls on the rest of the body's pixels (explains no new foreground)
    refit_overlap = 0.5
    #: ... the cost (0 = every point on foreground nothing else explains, 1 = all far off) it must reach
    refit_accept = 0.2
    #: ... and the cost by which it must beat a refined pose further than twice the grid step away
    refit_margin = 0.1

    def _fit_silhouette(self, q: np.ndarray, dofs, visible, hidden, result=None, cap: float | None = None,
                        steps: int | None = None) -> np.ndarray:
        """``q`` moved (over the tracked ``dofs``, within the limits) so that the visible points of the
        segments not ``hidden`` fall inside the foreground; ``q`` itself where that does not help.

        With the photometric solve's ``result``, the two are fused: the silhouette residuals
        (``silhouette_sigma`` pixels each) against the photometric solution's information
        ``G^T W G / s^2`` (its normal matrix and robust scale), so that a fit that agrees with
        the silhouette moves little. Where more than ``silhouette_gate`` of the points are off the
        foreground the photometric fit has slipped (its templates follow it, so its residuals
        cannot tell) and the silhouette alone decides."""
        if not self.opt.static_cameras or not dofs:
            return q
        body = self.body
        cap = self.opt.silhouette_cap if cap is None else cap
        order = np.asarray(sorted(dofs))
        ids = self.ids[order]
        maps = self._distance_maps()
        points = [np.flatnonzero(vis & ~hidden[body.point_segment_index] & self.tr.point_moves) for vis in visible]
        if sum(p.size for p in points) < self.opt.min_points:
            return q

        def rows(q_now, need_rows=True):
            Rg, pg, axes = body.kinematics(q_now)
            res, G = [], []
            for v, cam in enumerate(self.tr.cameras):
                idx = points[v]
                if idx.size == 0:
                    continue
                p = body.point_positions(Rg, pg, idx)
                Xc = cam.to_camera(p)
                front = Xc[:, 2] > 1e-9
                vals, inside = sample(maps[v], cam.project(p))
                r = np.where(inside & front, np.minimum(vals[:, 0], cap), 0.0)
                res.append(r)
                if need_rows:
                    grad = np.where(((vals[:, 0] < cap) & inside & front)[:, None], vals[:, 1:3], 0.0)
                    Xc[~front, 2] = 1.0
                    w = np.einsum("ni,nij->nj", grad, cam.projection_jacobian(Xc))
                    G.append(body.jacobian_rows(w, p, idx, pg, axes, ids))
            r = np.concatenate(res)
            return (r, np.vstack(G)) if need_rows else (r, None)

        r, G = rows(q)
        if not r.any():
            return q
        x0 = q[ids].copy()
        # the photometric solve's information about the DOFs: its normal matrix over the squared scale
        P = np.zeros((len(order), len(order)))
        if result is not None and result.hessian.shape == P.shape and result.scale > 0 \
                and np.mean(r > 0) < self.opt.silhouette_gate:
            P = result.hessian / result.scale ** 2
        w = 1.0 / self.silhouette_sigma ** 2

        def total(x, r):
            d = x - x0
            return float(d @ P @ d + w * (r @ r))

        low = high = None
        if self.limits is not None:
            low, high = self.limits[0][order], self.limits[1][order]
        q_best, cost = q, total(x0, r)
        for _ in range(self.opt.silhouette_steps if steps is None else steps):
            x = q_best[ids]
            H = w * (G.T @ G)
            damping = 0.1 * np.diag(H) + 1e-6 * (np.trace(H + P) / len(order) + 1e-12)  # Marquardt
            step = np.linalg.solve(P + H + np.diag(damping), -P @ (x - x0) - w * (G.T @ r))
            x = x + step
            if low is not None:
                x = np.clip(x, low, high)
            q_try = q_best.copy()
            q_try[ids] = x
            r_try, G_try = rows(q_try)
            c_try = total(x, r_try)
            if not c_try < cost:
                break
            q_best, r, G, cost = q_try, r_try, G_try, c_try
        return q_best

    def _distance_maps(self) -> list[np.ndarray]:
        """Per camera, :func:`distance_to_foreground` of the frame being judged (made once a frame)."""
        if self.__dict__.get("_maps_at") != self._bg_frame:
            self._maps = [distance_to_foreground(self._foreground_mask(v)) for v in range(len(self.tr.cameras))]
            self._maps_at = self._bg_frame
        return self._maps

    # -- lost limbs found again on the silhouette --------------------------------------------------
    def _silhouette_cost(self, q: np.ndarray, on_seg: np.ndarray, rest: list, cap: float) -> tuple[float, int]:
        """How badly the visible points ``on_seg`` at pose ``q`` fall on foreground that the rest of the
        body (``rest``, per view) does not explain: per point ``min(D, cap) / cap`` off the foreground,
        ``refit_overlap`` on the rest's pixels, 0 elsewhere; the mean, and the number of points."""
        body, maps = self.body, self._distance_maps()
        total, n = 0.0, 0
        for v, cam in enumerate(self.tr.cameras):
            idx = np.flatnonzero(visible_points(body, q, cam, self.videos[v].shape[1:3], candidates=on_seg,
                                                min_facing=self.opt.min_facing))
            if idx.size == 0:
                continue
            uv = cam.project(body.surface_of(q, idx)[0])
            vals, inside = sample(maps[v], uv)
            d = np.where(inside, np.minimum(vals[:, 0], cap) / cap, 1.0)
            u = np.clip(np.rint(uv[:, 0]).astype(int), 0, rest[v].shape[1] - 1)
            w = np.clip(np.rint(uv[:, 1]).astype(int), 0, rest[v].shape[0] - 1)
            d = np.where((d <= 0) & rest[v][w, u], self.refit_overlap, d)
            total += float(d.sum())
            n += idx.size
        return (total / n if n else 1.0), n

    def _regain_silhouette(self, t, q, chain, visible, pyramids, memory, sup, cnt) -> bool:
        """Find a lost group (with the occluded groups above it) again on the frame's foreground silhouette.

        A group of more than three DOFs (the root) is refined from its prediction alone, judged on
        the points that it moves and no other tracked group does (the trunk and head). Otherwise
        candidates on a grid over the group's joint range (:func:`~arkit.tracking.reacquire.grid`) are
        scored by :meth:`_silhouette_cost`; the best few are refined by Gauss-Newton on the silhouette
        residuals (:meth:`_fit_silhouette`, pull up to ``refit_reach`` times ``silhouette_cap``) and
        the winner must be clear (:func:`~arkit.tracking.reacquire.grid_search`: cost at most
        ``refit_accept``, better by ``refit_margin`` than any refined pose elsewhere). Then it must be
        supported: a photometric trial solve from it (:meth:`_trial`) with inlier support of at least
        ``lose_support``, whose points are on the person (:meth:`_person_share` at least
        ``foreground_share``). The silhouette alone is not enough: unknown background (behind a
        person who stands still) and other people count as foreground.
        """
        opt, ids, body = self.opt, self.ids, self.body
        if not opt.static_cameras or self.state[chain[-1]] != LOST:
            return False
        segs, ks, only = self._chain(chain)
        on_seg = only[body.point_segment_index] & self.tr.point_moves
        many = len(ks) > 3  # a root (or another group of many DOFs): refined from its prediction only
        if many:
            if len(chain) > 1:
                return False
            # judged on the points it moves that no other tracked group moves (the trunk and head)
            others = np.setdiff1d(np.arange(len(ids)), ks)
            on_seg = body.moved_points(ids[ks]) & self.tr.point_moves
            if others.size:
                on_seg &= ~body.moved_points(ids[others])
        labels = [segment_map(body, q, cam, (video.shape[2], video.shape[1]))
                  for cam, video in zip(self.tr.cameras, self.videos)]
        judged = np.unique(body.point_segment_index[on_seg])
        rest = [(lab >= 0) & ~np.isin(lab, judged) for lab in labels]
        cap = self.refit_reach * opt.silhouette_cap
        center = q[ids[ks]].copy()
        inf = np.full(len(ks), np.inf)
        low, high = (self.limits[0][ks], self.limits[1][ks]) if self.limits is not None else (-inf, inf)
        step = opt.search_step * len(ks)

        def pose(values):
            q0 = q.copy()
            q0[ids[ks]] = values
            return q0

        def score(values):
            return -self._silhouette_cost(pose(values), on_seg, rest, cap)[0]

        def refine(values):
            q0 = pose(values)
            vis = [visible_points(body, q0, cam, video.shape[1:3], candidates=on_seg, min_facing=opt.min_facing)
                   for cam, video in zip(self.tr.cameras, self.videos)]
            q1 = self._fit_silhouette(q0, list(ks), vis, np.zeros(self.n_seg, dtype=bool), cap=cap,
                                      steps=self.refit_steps)
            cost, n = self._silhouette_cost(q1, on_seg, rest, cap)
            return (1.0 - cost, q1) if n >= opt.min_points else (0.0, None)

        candidates = center[None] if many else np.vstack([center, grid(center, low, high, step, 90.0, most=32)])
        found = grid_search(candidates, score, refine, accept=1.0 - self.refit_accept, margin=self.refit_margin,
                            apart=2 * step)
        names = [self.tr.dofs[k] for k in ks]
        if found is None:
            log.debug("frame %d silhouette regain %s: no clear winner", t, names)
            return False
        q1 = found[1]
        visible = self._visible(q1)
        support, solved = self._trial(q1, q1[ids[ks]], ks, segs, only, visible, pyramids, memory)
        if solved is None or support < opt.lose_support:
            log.debug("frame %d silhouette regain %s: silhouette cost %.2f, support %.2f too low", t, names,
                      1.0 - found[0], support)
            return False
        share = self._person_share(solved[0], visible)[segs]
        if not np.all(np.nan_to_num(share, nan=1.0) >= opt.foreground_share) or np.isnan(share).all():
            log.debug("frame %d silhouette regain %s: off the person after the solve (%s)", t, names, share)
            return False
        log.debug("frame %d silhouette regain %s: regained (support %.2f)", t, names, support)
        self._regained_q, self._regained_result, s1, c1 = solved
        sup[segs], cnt[segs] = s1[segs], c1[segs]
        return True
