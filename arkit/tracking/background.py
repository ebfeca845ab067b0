"""A background model for static cameras, and the test of a fit against it.

A segment can fit its own appearance badly and still be where it is (shading,
motion blur); what tells that it has slid off the person is that the image at
its points is explained by the background at least as well as by the limb. For
a static camera the background is learnt where the model shows no body (a
running mean over the frames, the body's outline widened by a margin first).
"""

from __future__ import annotations

import numpy as np

__all__ = ["BackgroundModel", "BackgroundSteps", "fill_holes", "remove_specks"]


class BackgroundModel:
    """One static camera's background, where the body model is not, and the foreground against it.

    The background is seeded from the clip's median (:meth:`seed`): wherever the
    model does not cover the first frame, and inside it where the median does not
    show the person (he moved over the clip; a person who stays put leaves those
    pixels unknown). It is then a running mean of the pixels the model does not
    cover (its outline widened by ``margin``); a pixel that differs from it by more
    than the noise (a person the model does not cover, someone walking past) is
    learnt only ``slow`` times as fast. An unknown pixel is learnt from the recent
    frames that the model left it free in, once enough of them agree
    (:meth:`_learn_unknown`: what is behind a person who stood still and moved on).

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
        self._recent: list[tuple[np.ndarray, np.ndarray]] = []  # (frame, free) of the last frames
        self._still = np.zeros(shape, dtype=bool)  # unknown because a still person may be the median there
        self._updates = 0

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
        over it half the time makes it unknown). Where the model covers the current frame,
        it is kept if the median does not show the person there. That is asked of each
        segment of the model (a rigid part moves as one): if most of the segment's pixels
        differ from the median, the segment moved over the clip and the median under it is
        the background; otherwise (a limb, or a whole person, who stayed in place is in the
        median) its pixels that look as the median are unknown. The model's widened outline
        takes the verdict of its connected part of the model (where the model overhangs a
        person who moved, the median there is the background). Asking it of the whole
        connected model instead let one swinging leg of a person walking on the spot make
        the median under his still trunk "background", i.e. his own trunk.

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
        import cv2  # noqa: PLC0415

        covered = ~self._free(labels)
        usual = np.abs(frame - median) <= thr  # pixels that look as the median
        # does the median show the person? Per segment on the body, per connected part of the
        # model on its widened outline
        body = (labels >= 0).ravel()
        n, part = cv2.connectedComponents(covered.astype(np.uint8))
        in_median = _mostly(part.ravel()[body], usual.ravel()[body], n)[part]
        seg = labels.ravel()[body].astype(np.intp)
        in_median.ravel()[body] = _mostly(seg, usual.ravel()[body], int(seg.max(initial=-1)) + 1)[seg]
        still = covered & usual & in_median  # perhaps a person who stands still: he is the median
        unknown = ~stable | still
        self._still = still & stable
        self.image[unknown] = np.nan
        self.median = median

    def update(self, frame: np.ndarray, labels: np.ndarray) -> None:
        """Learn from ``frame`` where the segment map ``labels`` shows no body (-1)."""
        free = self._free(labels)
        raw = np.asarray(frame)  # kept as given (a view of the video, not a float copy) for _learn_unknown
        frame = raw.astype(np.float32, copy=False)
        thr = self.threshold(frame)
        old = free & np.isfinite(self.image)
        diff = frame[old] - self.image[old]
        rate = np.where(np.abs(diff) <= thr, self.rate, self.slow).astype(np.float32)
        self.image[old] += rate * diff
        if self.median is None:  # not seeded: an unknown pixel is learnt as soon as it is free
            new = free & np.isnan(self.image)
            self.image[new] = frame[new]
            return
        # seeded: an unknown pixel is learnt from the recent frames in which the model left it free
        self._recent = (self._recent + [(raw, free)])[-self.recent_frames:]
        self._updates += 1
        if self._updates % self.relearn_every == 0:
            self._learn_unknown(thr)

    #: share of agreeing frames for a pixel to be learnt (the seed's default too)
    agree = 0.75
    #: frames kept to learn the unknown pixels from, ...
    recent_frames = 31
    #: ... of which at least this many must have left a pixel free ...
    min_free = 10
    #: ... and this share of those agree (within the noise) with their median; every so many frames
    relearn_every = 5

    def _learn_unknown(self, thr: float) -> None:
        """Learn the unknown pixels that the model left free in at least ``min_free`` of the recent
        frames, where ``agree`` of those frames show the same (the median over the free frames).

        The clip's median is no background where a person stood still; once he moves away,
        the frames in which the model (on him) leaves his old place show what is behind him.
        There (the seed's pixels under the model that looked as the median), a value that is
        the median again is him, not learnt (a model a little beside him leaves him free).
        Pixels never left free stay unknown (nobody can say what is behind a person who never
        moves), as do pixels whose free frames disagree (someone else walking through).
        """
        idx = np.flatnonzero(np.isnan(self.image))
        if idx.size == 0 or len(self._recent) < self.min_free:
            return
        F = np.stack([free.ravel()[idx] for _, free in self._recent])
        enough = F.sum(axis=0) >= self.min_free
        if not enough.any():
            return
        idx, F = idx[enough], F[:, enough]
        S = np.where(F, np.stack([frame.ravel()[idx] for frame, _ in self._recent]), np.nan)
        med = np.nanmedian(S, axis=0)
        agree = (np.abs(S - med) <= thr).sum(axis=0) >= self.agree * F.sum(axis=0)
        # where a person who stood still may be the clip's median, what shows the median is still
        # him (the model beside him leaves him free): only something else is what is behind him
        if self.median is not None:
            agree &= ~(self._still.ravel()[idx] & (np.abs(med - self.median.ravel()[idx]) <= thr))
        self.image.ravel()[idx[agree]] = med[agree]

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
        mask = remove_specks(mask)
        if spread > 0:
            mask = cv2.dilate(mask, np.ones((2 * spread + 1,) * 2, np.uint8))
        return np.where(known, mask.astype(np.float32), np.nan)

    def silhouette(self, frame: np.ndarray, close: int = 2) -> np.ndarray:
        """Where the person is in ``frame``: 1 on the silhouette, 0 off it, NaN where the background is
        unknown (and not inside a silhouette).

        The pixels that differ from the background by more than :meth:`threshold`, gaps of a
        few pixels joined first (a closing with a disc of radius ``close``: a textured limb
        differs from the background only at some of its pixels, and an opening first would
        erase it), then specks removed (an opening) and the holes of every blob filled
        (:func:`fill_holes`). Not widened: the share of a limb's points on it is the share
        of the limb on the person. (A wider closing joins the legs, and hole filling then
        fills the space between them.)

        Examples
        --------
        >>> bg = BackgroundModel((12, 12), margin=0)
        >>> bg.update(np.full((12, 12), 50.0), np.full((12, 12), -1))
        >>> frame = np.full((12, 12), 50.0); frame[3:9, 3:9:2] = 120.0   # a striped limb
        >>> out = bg.silhouette(frame, close=1)
        >>> float(out[5, 4]), float(out[0, 0])
        (1.0, 0.0)
        """
        import cv2  # noqa: PLC0415

        frame = np.asarray(frame, dtype=np.float32)
        known = np.isfinite(self.image)
        # unknown pixels join in as foreground (they are mostly the person's), so that the
        # opening does not erode the person's pixels next to them; they stay unknown after
        mask = (~known | (np.abs(frame - np.where(known, self.image, 0)) > self.threshold(frame))).astype(np.uint8)
        if close > 0:
            disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * int(close) + 1,) * 2)
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, disc)
        mask = remove_specks(mask)
        return fill_holes(np.where(known, mask.astype(np.float32), np.nan))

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

    # -- the background test -----------------------------------------------------------------
    def _learn_background(self, t: int, labels: list[np.ndarray]) -> None:
        """Learn the background where the model (at the frame's starting pose, its outline widened)
        shows no body; frame 0 seeds it from the clip's median (:meth:`BackgroundModel.seed`)."""
        self._bg_frame = t + 1  # the frame the next support tests judge
        self._fg_masks: dict[int, np.ndarray] = {}
        self._person_masks: dict[tuple[int, int], np.ndarray] = {}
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

    def _person_mask(self, v: int, t: int | None = None) -> np.ndarray:
        """Where the person is in view ``v`` in frame ``t`` (default: the frame being judged):
        :meth:`BackgroundModel.silhouette`."""
        t = self._bg_frame if t is None else t
        if (v, t) not in self._person_masks:
            self._person_masks[(v, t)] = self.background[v].silhouette(self.videos[v][t])
        return self._person_masks[(v, t)]

    def _shares(self, p: np.ndarray, points: list, mask) -> tuple[np.ndarray, np.ndarray]:
        """Per segment, the share of the points ``points[v]`` (indices into the surface ``p``) on
        ``mask(v)`` (NaN where the background is known at fewer than ``min_points`` or
        ``known_share`` of them), and how many points had a known background."""
        n_seg, seg_index = self.n_seg, self.body.point_segment_index
        hits, known, seen = np.zeros(n_seg), np.zeros(n_seg), np.zeros(n_seg)
        for v, idx in enumerate(points):
            if idx.size == 0:
                continue
            fg = self.background[v].at(self.tr.cameras[v].project(p[idx]), mask(v))
            ok = np.isfinite(fg)
            seg = seg_index[idx]
            seen += np.bincount(seg, minlength=n_seg)
            known += np.bincount(seg[ok], minlength=n_seg)
            hits += np.bincount(seg[ok], weights=fg[ok], minlength=n_seg)
        # no verdict where the background is known at too few of the segment's points
        enough = (known >= self.opt.min_points) & (known >= self.opt.known_share * seen)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(enough, hits / np.maximum(known, 1), np.nan), known

    def _foreground_share(self, p: np.ndarray, views) -> tuple[np.ndarray, np.ndarray]:
        """Per segment, the share of its visible points (surface ``p``, the points of ``views``) on
        the foreground (widened by 2 px), and how many points had a known background (:meth:`_shares`)."""
        return self._shares(p, [view.points for view in views], self._foreground_mask)

    def _person_share(self, q: np.ndarray, visible: list, t: int | None = None, appearance=None) -> np.ndarray:
        """Per segment, the share of its visible points (``visible[v]`` masks) at pose ``q`` that are
        not seen on the background in frame ``t``: on the person's silhouette (:meth:`_person_mask`)
        or where the background is unknown (no evidence that the limb is not there); NaN for a
        segment with fewer than ``min_points`` points.

        With ``appearance`` (per view, the points' remembered grey levels, NaN where none), a point
        whose remembered grey level is within the noise of the background behind it is left out:
        the limb would not differ from the background there, so the foreground cannot tell whether
        it is there (a limb the colour of the wall it passes, or a rendered texture like the backdrop)."""
        t = self._bg_frame if t is None else t
        p = self.body.surface(q)[0]
        n_seg, seg_index = self.n_seg, self.body.point_segment_index
        off, seen = np.zeros(n_seg), np.zeros(n_seg)
        for v, vis in enumerate(visible):
            idx = np.flatnonzero(vis & self.tr.point_moves)
            if idx.size == 0:
                continue
            bg = self.background[v]
            uv = self.tr.cameras[v].project(p[idx])
            if appearance is not None:
                keep = ~(np.abs(appearance[v][idx] - bg.at(uv)) <= bg.threshold(self.videos[v][t]))  # NaN: kept
                idx, uv = idx[keep], uv[keep]
            fg = bg.at(uv, self._person_mask(v, t))
            seg = seg_index[idx]
            seen += np.bincount(seg, minlength=n_seg)
            off += np.bincount(seg[fg == 0], minlength=n_seg)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(seen >= self.opt.min_points, 1.0 - off / np.maximum(seen, 1), np.nan)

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
        ``(1 - background_share) / foreground_share`` times lower, so that a regain trial must put
        ``foreground_share`` (half) of its points back on the foreground (hysteresis).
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
        bg = _ncc_by_segment(I, B, seg, self.n_seg, self.opt.min_points)
        app = _ncc_by_segment(I, A, seg, self.n_seg, self.opt.min_points)
        wins = np.isfinite(bg) & (bg > np.where(np.isfinite(app), app, -1.0))
        out[wins] = bg[wins]
        # the foreground evidence; a segment of a group that is not tracked must be back on the
        # foreground by foreground_share (hysteresis), a tracked one is lost below 1 - background_share
        bar = np.full(self.n_seg, 1.0)
        for g in np.flatnonzero(self.occluded):
            bar[self.groups[g][0]] = (1.0 - self.opt.background_share) / self.opt.foreground_share
        enough = np.isfinite(share)
        out[enough] = np.maximum(out[enough], 1.0 - bar[enough] * share[enough])
        return out

    def _looks_like_background(self, segs, on_bg) -> bool:
        return bool(any(on_bg[s] > 0.5 * self.opt.background_share for s in segs))


def _mostly(groups: np.ndarray, flag: np.ndarray, n: int) -> np.ndarray:
    """Per group ``0..n-1``: whether more than half of its entries have ``flag``."""
    return np.bincount(groups[flag], minlength=n) > 0.5 * np.bincount(groups, minlength=n)


def remove_specks(mask: np.ndarray) -> np.ndarray:
    """A binary (uint8) mask opened by a 2x2 square, in place: what no 2x2 square of it covers is removed.

    (``cv2.morphologyEx(mask, MORPH_OPEN, ones((2, 2)))`` gives the same shape moved one
    pixel down and right: an even kernel's erosion and dilation share their anchor there.)

    Examples
    --------
    >>> m = np.zeros((6, 6), np.uint8); m[2:5, 2:5] = 1; m[0, 5] = 1
    >>> np.argwhere(remove_specks(m)).min(axis=0).tolist(), np.argwhere(remove_specks(m)).max(axis=0).tolist()
    ([2, 2], [4, 4])
    """
    import cv2  # noqa: PLC0415

    k = np.ones((2, 2), np.uint8)
    return cv2.dilate(cv2.erode(mask, k, anchor=(0, 0)), k, anchor=(1, 1))


def fill_holes(foreground: np.ndarray) -> np.ndarray:
    """The foreground (1, 0, NaN unknown) with the holes of every blob filled: a person's silhouette
    has none (where a limb's grey level happens to match the background, the difference is small).
    Unknown pixels stay NaN unless they fall inside a blob.

    Examples
    --------
    >>> fg = np.zeros((5, 5)); fg[1:4, 1:4] = 1.0; fg[2, 2] = 0.0; fg[0, 4] = np.nan
    >>> out = fill_holes(fg)
    >>> float(out[2, 2]), float(out[0, 0]), bool(np.isnan(out[0, 4]))
    (1.0, 0.0, True)
    """
    import cv2  # noqa: PLC0415

    on = (np.nan_to_num(foreground, nan=0.0) >= 0.5).astype(np.uint8)
    contours, _ = cv2.findContours(on, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(on, contours, -1, 1, thickness=-1)
    return np.where(on > 0, 1.0, foreground).astype(np.float32)


def _ncc_by_segment(a: np.ndarray, b: np.ndarray, seg: np.ndarray, n_seg: int, min_points: int) -> np.ndarray:
    """Per segment, the normalised correlation of two value sets over their common finite entries
    (NaN where fewer than ``min_points`` or either set is constant there); ``seg`` labels the entries.

    Examples
    --------
    >>> a = np.array([1.0, 2.0, 3.0, 1.0, 2.0, 3.0])
    >>> b = np.array([2.0, 4.0, 6.0, 3.0, 2.0, 1.0])
    >>> _ncc_by_segment(a, b, np.array([0, 0, 0, 1, 1, 1]), 3, 3).round(6).tolist()
    [1.0, -1.0, nan]
    """
    ok = np.isfinite(a) & np.isfinite(b)
    a, b, seg = a[ok], b[ok], seg[ok]
    n = np.bincount(seg, minlength=n_seg).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        ma = np.bincount(seg, weights=a, minlength=n_seg) / n
        mb = np.bincount(seg, weights=b, minlength=n_seg) / n
        x, y = a - ma[seg], b - mb[seg]  # centred per segment (as exact as the textbook form)
        xy = np.bincount(seg, weights=x * y, minlength=n_seg)
        den = np.sqrt(np.bincount(seg, weights=x * x, minlength=n_seg) * np.bincount(seg, weights=y * y, minlength=n_seg))
        return np.where((n >= min_points) & (den > 1e-9), xy / den, np.nan)
