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

import numpy as np

from .gradient import sample

__all__ = ["SilhouetteSteps", "distance_to_foreground"]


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

    on = (np.nan_to_num(foreground, nan=0.0) >= 0.5).astype(np.uint8)
    # a person's silhouette has no holes: fill those of every foreground blob (a limb whose grey
    # level happens to match the background there); then the unknown pixels
    contours, _ = cv2.findContours(on, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(on, contours, -1, 1, thickness=-1)
    on[np.isnan(foreground)] = 1
    D = cv2.distanceTransform(1 - on, cv2.DIST_L2, 5).astype(np.float32)
    dx = cv2.Sobel(D, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / 8.0, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(D, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / 8.0, borderType=cv2.BORDER_REPLICATE)
    return np.dstack([D, dx, dy])


class SilhouetteSteps:
    """The frame loop's silhouette step: fit the starting pose to the frame's foreground.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state;
    the foreground masks are :class:`~arkit.tracking.background.BackgroundSteps`').
    """

    #: pull of points up to this many pixels off the foreground (farther: none)
    silhouette_cap = 12.0
    #: Gauss-Newton steps per frame
    silhouette_steps = 2
    #: share of points off the foreground above which the photometric fit is not trusted
    silhouette_gate = 0.25
    #: the silhouette residual's standard deviation (pixels)
    silhouette_sigma = 2.0

    def _fit_silhouette(self, q: np.ndarray, dofs, visible, hidden, result=None) -> np.ndarray:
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
        body, cap = self.body, self.silhouette_cap
        order = np.asarray(sorted(dofs))
        ids = self.ids[order]
        maps = [distance_to_foreground(self._foreground_mask(v)) for v in range(len(self.tr.cameras))]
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
                and np.mean(r > 0) < self.silhouette_gate:
            P = result.hessian / result.scale ** 2
        w = 1.0 / self.silhouette_sigma ** 2

        def total(x, r):
            d = x - x0
            return float(d @ P @ d + w * (r @ r))

        low = high = None
        if self.limits is not None:
            low, high = self.limits[0][order], self.limits[1][order]
        q_best, cost = q, total(x0, r)
        for _ in range(self.silhouette_steps):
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
