"""A background model for static cameras, and the test of a fit against it.

A segment can fit its own appearance badly and still be where it is (shading,
motion blur); what tells that it has slid off the person is that the image at
its points is explained by the background at least as well as by the limb. For
a static camera the background is learnt where the model shows no body (a
running mean over the frames, the body's outline widened by a margin first).
"""

from __future__ import annotations

import numpy as np

__all__ = ["BackgroundModel", "BackgroundSteps"]


class BackgroundModel:
    """A running mean of one static camera's background, where the body model is not.

    Parameters
    ----------
    shape : (height, width)
    rate : float
        Weight of a new frame in the running mean.
    margin : int
        Pixels the model's outline is widened by before a pixel counts as background.

    Examples
    --------
    >>> bg = BackgroundModel((4, 4), margin=0)
    >>> labels = np.full((4, 4), -1); labels[:2] = 0
    >>> bg.update(np.full((4, 4), 50.0), labels)
    >>> bg.at(np.array([[1.0, 0.0], [1.0, 3.0]])).tolist()
    [nan, 50.0]
    """

    def __init__(self, shape: tuple[int, int], rate: float = 0.1, margin: int = 4) -> None:
        self.image = np.full(shape, np.nan, dtype=np.float32)
        self.rate = float(rate)
        self.margin = int(margin)

    def update(self, frame: np.ndarray, labels: np.ndarray) -> None:
        """Learn from ``frame`` where the segment map ``labels`` shows no body (-1)."""
        import cv2  # noqa: PLC0415

        body = (labels >= 0).astype(np.uint8)
        if self.margin > 0:
            body = cv2.dilate(body, np.ones((2 * self.margin + 1,) * 2, np.uint8))
        free = body == 0
        frame = np.asarray(frame, dtype=np.float32)
        new = free & np.isnan(self.image)
        old = free & ~new
        self.image[new] = frame[new]
        self.image[old] += self.rate * (frame[old] - self.image[old])

    def at(self, uv: np.ndarray) -> np.ndarray:
        """The background at pixel positions ``uv`` (N, 2), nearest pixel; NaN where unknown or outside."""
        h, w = self.image.shape
        u = np.rint(uv[:, 0])
        v = np.rint(uv[:, 1])
        ok = np.isfinite(u) & np.isfinite(v) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        out = np.full(len(uv), np.nan)
        out[ok] = self.image[v[ok].astype(int), u[ok].astype(int)]
        return out

class BackgroundSteps:
    """The frame loop's background test: learn each static camera's background, and tell a fit that shows it.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

    # -- the background test -----------------------------------------------------------------
    def _learn_background(self, t: int, labels: list[np.ndarray]) -> None:
        """Learn the background where the model (at the frame's starting pose, its outline widened)
        shows no body."""
        if not self.opt.static_cameras:
            return
        for v, bg in enumerate(self.background):
            bg.update(self.videos[v][t], labels[v])

    def _on_background(self, q, result) -> np.ndarray:
        """Per segment, how well the learnt background explains the image at its points, where it
        explains it better than the limb's remembered appearance (else 0).

        Both are normalised correlations over the segment's points (insensitive to
        the gain and offset of shading): a limb in its place covers the background,
        whose texture is then unrelated to the image (correlation near 0); a model
        that slid off the person shows the background itself (near 1).
        """
        out = np.zeros(self.n_seg)
        if not self.opt.static_cameras or result is None:
            return out
        body = self.body
        p = body.surface(q)[0]
        I_all, B_all, A_all, seg_all = [], [], [], []
        for v, (view, res) in enumerate(zip(self._last_views, result.residuals)):
            if view.points.size == 0:
                continue
            I_all.append(result.intensity[v])
            B_all.append(self.background[v].at(self.tr.cameras[v].project(p[view.points])))
            A_all.append(result.intensity[v] - res[1])
            seg_all.append(body.point_segment_index[view.points])
        if not I_all:
            return out
        I, B, A, seg = (np.concatenate(x) for x in (I_all, B_all, A_all, seg_all))
        for s in np.unique(seg):
            m = seg == s
            bg = _ncc(I[m], B[m], self.opt.min_points)
            app = _ncc(I[m], A[m], self.opt.min_points)
            if bg > (app if np.isfinite(app) else -1.0):
                out[s] = bg
        return out

    def _looks_like_background(self, segs, on_bg) -> bool:
        return bool(any(on_bg[s] > 0.5 * self.opt.background_share for s in segs))


def _ncc(a: np.ndarray, b: np.ndarray, min_points: int) -> float:
    """Normalised correlation of two value sets over their common finite entries (NaN if too few)."""
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < min_points:
        return np.nan
    x, y = a[ok] - a[ok].mean(), b[ok] - b[ok].mean()
    den = np.sqrt((x @ x) * (y @ y))
    return float(x @ y / den) if den > 1e-9 else np.nan
