"""A background model for static cameras, and the test of a fit against it.

A segment can fit its own appearance badly and still be where it is (shading,
motion blur); what tells that it has slid off the person is that the image at
its points is explained by the background at least as well as by the limb. For
a static camera the background is learnt where the model shows no body (a
running mean over the frames, the body's outline widened by a margin first).
"""

from __future__ import annotations

import numpy as np

__all__ = ["BackgroundModel"]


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
