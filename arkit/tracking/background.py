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
    """One static camera's background, where the body model is not, and the foreground against it.

    The background is seeded from the clip's median (:meth:`seed`): wherever the
    model does not cover the first frame, and inside it where the median shows
    something other than the first frame (the person moved away over the clip; a
    person who stays put leaves those pixels unknown). It is then a running mean
    of the pixels the model does not cover (its outline widened by ``margin``);
    a pixel that differs from it by more than the noise (a person the model does
    not cover, someone walking past) is learnt only ``slow`` times as fast.

    Parameters
    ----------
    shape : (height, width)
    rate : float
        Weight of a new frame in the running mean.
    margin : int
        Pixels the model's outline is widened by before a pixel counts as background.
    slow : float
        Weight of a new frame where it differs from the background (foreground).

    Examples
    --------
    >>> bg = BackgroundModel((4, 4), margin=0)
    >>> labels = np.full((4, 4), -1); labels[:2] = 0
    >>> bg.update(np.full((4, 4), 50.0), labels)
    >>> bg.at(np.array([[1.0, 0.0], [1.0, 3.0]])).tolist()
    [nan, 50.0]
    """

    #: grey levels below which a difference from the background is never foreground
    min_threshold = 10.0

    def __init__(self, shape: tuple[int, int], rate: float = 0.1, margin: int = 4, slow: float = 0.01) -> None:
        self.image = np.full(shape, np.nan, dtype=np.float32)
        self.rate = float(rate)
        self.margin = int(margin)
        self.slow = float(slow)
        self.median: np.ndarray | None = None  # the clip's median, once seeded

    def _free(self, labels: np.ndarray) -> np.ndarray:
        import cv2  # noqa: PLC0415

        body = (labels >= 0).astype(np.uint8)
        if self.margin > 0:
            body = cv2.dilate(body, np.ones((2 * self.margin + 1,) * 2, np.uint8))
        return body == 0

    def threshold(self, frame: np.ndarray) -> float:
        """The grey-level difference from the background that is foreground in ``frame``: three
        robust standard deviations of the difference over the known pixels (at least ``min_threshold``)."""
        frame = np.asarray(frame, dtype=np.float32)
        # a frame is judged and then learnt from with the same background: one median, not two
        key = (frame.shape, frame.tobytes(), self.image.tobytes(), self.min_threshold)
        memo = getattr(self, "_threshold_memo", None)
        if memo is not None and memo[0] == key:
            return memo[1]
        d = np.abs(frame - self.image)
        d = d[np.isfinite(d)]
        value = max(self.min_threshold, 3.0 * 1.4826 * float(np.median(d))) if d.size else self.min_threshold
        self._threshold_memo = (key, value)
        return value

    def seed(self, clip: np.ndarray, labels: np.ndarray, samples: int = 31, agree: float = 0.75) -> None:
        """Start from the median of ``samples`` frames of the clip (``clip[0]`` is the current frame).

        A pixel's median is kept where at least ``agree`` of the samples are within the
        noise of it (the pixel shows the same thing most of the time: a limb that swings
        over it half the time makes it unknown), and where the model covers the
        current frame only if the median shows something else there (the person moved
        away over the clip).

        Examples
        --------
        >>> clip = np.full((5, 4, 6), 50.0); clip[0, :, :2] = 200.0   # someone at the left in frame 0 only
        >>> labels = np.full((4, 6), -1); labels[:, :2] = 0           # and the model there
        >>> bg = BackgroundModel((4, 6), margin=0); bg.seed(clip, labels)
        >>> bg.image[0].tolist()
        [50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
        """
        clip = np.asarray(clip)
        rows = np.unique(np.linspace(0, len(clip) - 1, min(samples, len(clip))).astype(int))
        stack = clip[rows].astype(np.float32)
        median = np.median(stack, axis=0)
        frame = np.asarray(clip[0], dtype=np.float32)
        self.image = median.copy()
        thr = self.threshold(frame)
        stable = (np.abs(stack - median) <= thr).mean(axis=0) >= agree
        covered = ~self._free(labels)
        unknown = ~stable | (covered & (np.abs(frame - median) <= thr))  # the model's pixels look as usual
        self.image[unknown] = np.nan
        self.median = median

    def update(self, frame: np.ndarray, labels: np.ndarray) -> None:
        """Learn from ``frame`` where the segment map ``labels`` shows no body (-1)."""
        free = self._free(labels)
        frame = np.asarray(frame, dtype=np.float32)
        thr = self.threshold(frame)
        new = free & np.isnan(self.image)
        if self.median is not None:  # an unknown pixel is learnt once it shows what the clip usually shows
            new &= np.abs(frame - self.median) <= thr
        old = free & np.isfinite(self.image)
        diff = frame[old] - self.image[old]
        rate = np.where(np.abs(diff) <= thr, self.rate, self.slow).astype(np.float32)
        self.image[new] = frame[new]
        self.image[old] += rate * diff

    def foreground(self, frame: np.ndarray, spread: int = 2) -> np.ndarray:
        """The foreground of ``frame``: 1 where it differs from the background by more than
        :meth:`threshold` (specks removed, widened by ``spread`` pixels), 0 where not, NaN where
        the background is unknown.

        Examples
        --------
        >>> bg = BackgroundModel((8, 8), margin=0)
        >>> bg.update(np.full((8, 8), 50.0), np.full((8, 8), -1))
        >>> frame = np.full((8, 8), 50.0); frame[2:6, 2:6] = 120.0
        >>> fg = bg.foreground(frame, spread=0)
        >>> int(fg[3, 3]), int(fg[0, 7])
        (1, 0)
        """
        import cv2  # noqa: PLC0415

        frame = np.asarray(frame, dtype=np.float32)
        known = np.isfinite(self.image)
        mask = (known & (np.abs(frame - np.where(known, self.image, 0)) > self.threshold(frame))).astype(np.uint8)
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
        if spread > 0:
            mask = cv2.dilate(mask, np.ones((2 * spread + 1,) * 2, np.uint8))
        return np.where(known, mask.astype(np.float32), np.nan)

    def at(self, uv: np.ndarray, image: np.ndarray | None = None) -> np.ndarray:
        """The background (or ``image``) at pixel positions ``uv`` (N, 2), nearest pixel; NaN where
        unknown or outside."""
        image = self.image if image is None else image
        h, w = image.shape
        u = np.rint(uv[:, 0])
        v = np.rint(uv[:, 1])
        ok = np.isfinite(u) & np.isfinite(v) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        out = np.full(len(uv), np.nan)
        out[ok] = image[v[ok].astype(int), u[ok].astype(int)]
        return out


class BackgroundSteps:
    """The frame loop's background test: learn each static camera's background, and tell a fit that shows it.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

    #: the share of a segment's points whose background must be known for the foreground test
    known_share = 0.25

    # -- the background test -----------------------------------------------------------------
    def _learn_background(self, t: int, labels: list[np.ndarray]) -> None:
        """Learn the background where the model (at the frame's starting pose, its outline widened)
        shows no body; frame 0 seeds it from the clip's median (:meth:`BackgroundModel.seed`)."""
        self._bg_frame = t + 1  # the frame the next support tests judge
        self._fg_masks: dict[int, np.ndarray] = {}
        if not self.opt.static_cameras:
            return
        for v, bg in enumerate(self.background):
            if t == 0:
                bg.seed(self.videos[v][t:], labels[v])
            else:
                bg.update(self.videos[v][t], labels[v])

    def _foreground_mask(self, v: int) -> np.ndarray:
        if v not in self._fg_masks:
            self._fg_masks[v] = self.background[v].foreground(self.videos[v][self._bg_frame])
        return self._fg_masks[v]

    def _foreground_share(self, p: np.ndarray, views) -> tuple[np.ndarray, np.ndarray]:
        """Per segment, the share of its visible points (surface ``p``) on the foreground (NaN where
        the background is known at fewer than ``min_points`` or ``known_share`` of them), and how
        many points had a known background."""
        n_seg, seg_index = self.n_seg, self.body.point_segment_index
        hits, known, seen = np.zeros(n_seg), np.zeros(n_seg), np.zeros(n_seg)
        for v, view in enumerate(views):
            if view.points.size == 0:
                continue
            fg = self.background[v].at(self.tr.cameras[v].project(p[view.points]), self._foreground_mask(v))
            ok = np.isfinite(fg)
            seg = seg_index[view.points]
            seen += np.bincount(seg, minlength=n_seg)
            known += np.bincount(seg[ok], minlength=n_seg)
            hits += np.bincount(seg[ok], weights=fg[ok], minlength=n_seg)
        # no verdict where the background is known at too few of the segment's points
        enough = (known >= self.opt.min_points) & (known >= self.known_share * seen)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(enough, hits / np.maximum(known, 1), np.nan), known

    def _on_background(self, q, result) -> np.ndarray:
        """Per segment, the evidence (0 to 1) that the image at its points is the background.

        Two tests, the larger counts. The share of its points off the foreground (the
        frame's difference from the background, :meth:`BackgroundModel.foreground`): a
        limb in its place covers the background, one that slid off the person does
        not (this works on plain clothes too). And the normalised correlation of the
        image at its points with the background, where it is higher than with the
        limb's remembered appearance (insensitive to the gain and offset of shading):
        a model that slid off shows the background's texture itself (near 1).
        Segments whose background is known at too few points have no foreground score. A
        segment of a group that is lost or occluded scores as if its foreground share were
        ``(1 - background_share) / soft_foreground`` times lower, so that a regain trial must put
        ``soft_foreground`` (half) of its points back on the foreground (hysteresis).
        """
        out = np.zeros(self.n_seg)
        self._fg_share = np.full(self.n_seg, np.nan)
        if not self.opt.static_cameras or result is None:
            return out
        body = self.body
        p = body.surface(q)[0]
        share, known = self._foreground_share(p, self._last_views)
        self._fg_share = share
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
        # the foreground evidence; a segment of a group that is not tracked must be back on the
        # foreground by soft_foreground (hysteresis), a tracked one is lost below 1 - background_share
        bar = np.full(self.n_seg, 1.0)
        for g in np.flatnonzero(self.occluded):
            bar[self.groups[g][0]] = (1.0 - self.opt.background_share) / self.soft_foreground
        enough = np.isfinite(share)
        out[enough] = np.maximum(out[enough], 1.0 - bar[enough] * share[enough])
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
