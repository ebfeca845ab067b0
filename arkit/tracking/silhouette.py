"""Silhouettes for the pose initialiser (steps 1-4 of :mod:`arkit.tracking.initialise`).

The foreground of a static camera against its median background, the edges inside it
and their distance transform, the model's filled silhouette (every segment's ellipsoid
projected to an ellipse), and the cost of a pose over the views: ``1 - IoU`` of the
two silhouettes plus ``edge_weight`` times the mean chamfer distance of the model's
outline, in units of the body's image height.
"""

from __future__ import annotations

import numpy as np

from ..errors import ShapeError
from .background import remove_specks
from .body import Body
from .camera import Camera


def foreground_masks(frames, *, index: int = 0, samples: int = 31, threshold: float | None = None,
                     background: np.ndarray | None = None) -> np.ndarray:
    """Foreground of frame ``index`` of a static camera: where it differs from the median background.

    Parameters
    ----------
    frames : array (T, H, W) or (T, H, W, 3)
        The clip (grey or BGR).
    index : int
        The frame whose foreground is returned.
    samples : int
        How many frames, evenly spread over the clip, make the median background.
    background : array (H, W) or (H, W, 3), optional
        The background, if already known (default: the median of ``samples`` frames).
    threshold : float, optional
        Grey-level difference for foreground; default 3 robust standard deviations of
        the frame's difference from the background (at least 10).

    Returns
    -------
    (H, W) uint8 array, 255 on the foreground.

    Examples
    --------
    >>> clip = np.full((9, 40, 40), 100, np.uint8)
    >>> clip[0, 10:20, 10:20] = 200
    >>> mask = foreground_masks(clip, index=0)
    >>> int(mask[15, 15]), int(mask[30, 30])
    (255, 0)
    """
    import cv2  # noqa: PLC0415

    frames = np.asarray(frames)
    if frames.ndim not in (3, 4) or len(frames) < 3:
        raise ShapeError(f"frames must be a clip (T, H, W) or (T, H, W, 3) of at least 3 frames, got {frames.shape}")
    if background is None:
        rows = np.unique(np.linspace(0, len(frames) - 1, min(samples, len(frames))).astype(int))
        background = np.median(frames[rows], axis=0)
    background = np.asarray(background, dtype=np.float32)
    if background.shape != frames.shape[1:]:
        raise ShapeError(f"background must have a frame's shape {frames.shape[1:]}, got {background.shape}")
    diff = np.abs(frames[index].astype(np.float32) - background)
    if diff.ndim == 3:
        diff = diff.max(axis=2)
    if threshold is None:
        threshold = max(10.0, 3.0 * 1.4826 * float(np.median(diff)))
    mask = (diff > threshold).astype(np.uint8) * 255
    k = max(1, int(round(min(mask.shape) / 60)))
    mask = remove_specks(mask)  # not MORPH_OPEN with a 2x2 kernel: that moves the mask by a pixel
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * k + 1, 2 * k + 1)))
    # fill the holes inside each blob (a shirt the colour of the wall behind it)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    big = [c for c in contours if cv2.contourArea(c) >= 4 * k * k]
    filled = np.zeros_like(mask)
    cv2.drawContours(filled, big, -1, 255, thickness=-1)
    return filled


class _Views:
    """The views at the working resolution: foreground, edge distance, and the model's rendering."""

    def __init__(self, cameras, masks, edges_dt):
        self.cameras, self.masks, self.dt = cameras, masks, edges_dt
        self.fg = [m > 0 for m in masks]


_PHI = np.linspace(0, 2 * np.pi, 16, endpoint=False)
_CIRCLE = np.column_stack([np.cos(_PHI), np.sin(_PHI)])


def _draw_model(body: Body, q: np.ndarray, cam: Camera, shape, ellipsoids=None) -> tuple[np.ndarray, np.ndarray, float]:
    """The model's filled silhouette (bool), its outline points (n, 2) and its image height (pixels)."""
    import cv2  # noqa: PLC0415

    centres, E = body.ellipsoids(q) if ellipsoids is None else ellipsoids
    x0, S, valid = cam.project_ellipsoids(centres, E)
    h, w = shape
    lam, vec = np.linalg.eigh(S)
    axes = np.sqrt(np.clip(lam, 0, None))
    ok = valid & np.all(np.isfinite(x0), axis=1) & (axes[:, 1] < 4 * max(h, w))
    mask = np.zeros((h, w), np.uint8)
    if not ok.any():
        return mask.astype(bool), np.empty((0, 2)), 1.0
    # outline: x0 + V diag(axes) (cos, sin), 16 points per ellipse, all at once
    rims = x0[ok, None, :] + np.einsum("pk,sjk->spj", _CIRCLE, vec[ok] * axes[ok, None, :])
    for rim in np.round(rims * 4).astype(np.int32):  # 2 fractional bits (shift=2)
        cv2.fillConvexPoly(mask, rim, 1, cv2.LINE_8, 2)
    pts = rims.reshape(-1, 2)
    height = float(max(pts[:, 1].max() - pts[:, 1].min(), 1.0))
    return mask.astype(bool), pts, height


class _Objective:
    """The cost of a pose (see the module description), with a count of evaluations."""

    def __init__(self, body: Body, views: _Views, edge_weight: float, margin: float = 0.25):
        self.body, self.views, self.edge_weight, self.margin = body, views, edge_weight, margin
        self.evaluations = 0

    def __call__(self, q: np.ndarray, *, details: bool = False):
        self.evaluations += 1
        total, ious = 0.0, []
        ellipsoids = self.body.ellipsoids(q)
        for cam, fg, dt in zip(self.views.cameras, self.views.fg, self.views.dt):
            model, outline, height = _draw_model(self.body, q, cam, fg.shape, ellipsoids)
            lo, hi = (outline.min(axis=0), outline.max(axis=0)) if len(outline) else (None, None)
            if lo is None or hi[0] < 0 or hi[1] < 0 or lo[0] >= fg.shape[1] or lo[1] >= fg.shape[0]:
                total += 2.0  # out of this view
                ious.append(0.0)
                continue
            pad = int(self.margin * height) + 2
            y0, y1 = max(int(lo[1]) - pad, 0), min(int(hi[1]) + pad + 1, fg.shape[0])
            x0, x1 = max(int(lo[0]) - pad, 0), min(int(hi[0]) + pad + 1, fg.shape[1])
            m, f = model[y0:y1, x0:x1], fg[y0:y1, x0:x1]
            inter = np.count_nonzero(m & f)
            union = np.count_nonzero(m | f)
            iou = inter / union if union else 0.0
            ious.append(iou)
            total += 1.0 - iou
            if self.edge_weight > 0 and len(outline):
                u = np.clip(np.round(outline[:, 0]).astype(int), 0, fg.shape[1] - 1)
                v = np.clip(np.round(outline[:, 1]).astype(int), 0, fg.shape[0] - 1)
                total += self.edge_weight * float(np.mean(np.minimum(dt[v, u], 0.25 * height))) / height
        cost = total / len(self.views.cameras)
        return (cost, ious) if details else cost


def _working_views(cameras, frames, indices, height: int) -> list[_Views]:
    """The views of frames ``indices`` at the working resolution (one median background per camera)."""
    import cv2  # noqa: PLC0415

    out = [([], [], []) for _ in indices]
    for cam, clip in zip(cameras, frames):
        h, w = clip.shape[1:3]
        factor = min(1.0, height / h)
        size = (max(8, int(round(w * factor))), max(8, int(round(h * factor))))
        rows = np.unique(np.append(np.linspace(0, len(clip) - 1, min(31, len(clip))).astype(int), indices))
        small = np.stack([cv2.resize(clip[r], size, interpolation=cv2.INTER_AREA) for r in rows])
        background = np.median(small, axis=0)
        cam_small = cam.scaled(size) if cam.size is not None else cam.scaled(factor)
        cam_small = cam_small.pinhole() if cam_small.distorted else cam_small
        for (views_c, masks, dts), index in zip(out, indices):
            at = int(np.flatnonzero(rows == index)[0])
            mask = foreground_masks(small, index=at, background=background)
            grey = small[at] if small.ndim == 3 else cv2.cvtColor(small[at], cv2.COLOR_BGR2GRAY)
            edges = cv2.Canny(cv2.GaussianBlur(grey, (3, 3), 0), 40, 100)
            edges[cv2.dilate(mask, np.ones((5, 5), np.uint8)) == 0] = 0
            views_c.append(cam_small)
            masks.append(mask)
            dts.append(cv2.distanceTransform((edges == 0).astype(np.uint8), cv2.DIST_L2, 3))
    return [_Views(*parts) for parts in out]
