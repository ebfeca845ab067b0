"""The gradient tracker, with the occlusion hand-off to AR prediction.

Per frame, :class:`GradientTracker` solves eq. (1) for the tracked DOFs (see
:mod:`arkit.tracking.gradient`) from the previous pose, extrapolated at constant
velocity. A segment whose visible, inlier support falls below a threshold is
declared occluded: the DOFs of its joint switch to prediction from AR models
fitted, causally, on the track so far (``predict_gaps``, with the Kalman filter
of the paper), and are held at the predicted values while the rest of the body
is still tracked. Every frame the tracker tries to regain an occluded segment
from its predicted pose; once its support is back it is tracked again.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import check_finite, check_flag, check_option, check_order, check_positive
from ..errors import ArkitError, ArkitTypeError, ArkitValueError, ShapeError
from ..gaps import predict_gaps
from .body import Body
from .camera import Camera
from .frames import read_frames
from .appearance import KeyframeBank
from .gradient import LOSSES, Pyramid, ViewTerms, build_pyramid, gauss_newton, robust_weights, sample
from .render import SyntheticVideo, segment_map

__all__ = ["GradientTracker", "TrackResult", "Predictor"]

log = logging.getLogger(__name__)

#: ``predictor(history, horizon) -> (values, variance)``: ``history`` is a DataFrame of
#: the DOFs' values so far (TimedeltaIndex), the result two arrays (horizon, k) for
#: the next ``horizon`` frames.
Predictor = Callable[[pd.DataFrame, int], tuple[np.ndarray, np.ndarray]]

TRACKED, PREDICTED = "tracked", "predicted"


@dataclass(frozen=True, eq=False)
class TrackResult:
    """The output of :meth:`GradientTracker.track`.

    Attributes
    ----------
    angles : DataFrame
        The tracked DOFs per frame, columns (joint, channel), on a TimedeltaIndex.
    status : DataFrame
        ``"tracked"`` or ``"predicted"`` per frame and DOF.
    variance : DataFrame
        Variance of each value: the predictor's where predicted, the least-squares
        estimate ``s^2 (G^T W G)^{-1}`` where tracked.
    support : DataFrame
        Per frame and segment, the fraction of the segment's visible sample points
        that fit (inliers); NaN where the model shows no points of it.
    """

    angles: pd.DataFrame
    status: pd.DataFrame
    variance: pd.DataFrame
    support: pd.DataFrame

    def to_frame(self) -> pd.DataFrame:
        """Angles, status and variance side by side (a column level ``field``)."""
        return pd.concat({"angle": self.angles, "status": self.status, "variance": self.variance},
                         axis=1, names=["field"])

    def summary(self) -> str:
        """One line per DOF: frames tracked and predicted."""
        lines = [f"{len(self.angles)} frames"]
        for col in self.status.columns:
            n_pred = int((self.status[col] == PREDICTED).sum())
            lines.append(f"  {col[0]} {col[1]}: {len(self.status) - n_pred} tracked, {n_pred} predicted")
        return "\n".join(lines)


def _fraction(value, name: str) -> float:
    """A share between 0 and 1."""
    value = check_positive(value, name)
    if value > 1:
        raise ArkitValueError(f"{name} is a fraction of a segment's points, between 0 and 1; got {value:g}")
    return value


class GradientTracker:
    """Track an articulated body through video by the spatio-temporal gradient method.

    Per frame the tracked DOFs are solved from eq. (1) written for every visible
    sample point (:func:`arkit.tracking.gradient.gauss_newton`), starting from the
    previous pose extrapolated at constant velocity. The grey levels each point is
    matched to are its grey level in the previous frame and in a keyframe where its
    segment was seen at a similar orientation, both corrected for shading by a
    Lambertian light fitted along the way. A segment whose visible inlier support
    falls below ``lose_support`` is declared occluded and the DOFs of its joint
    switch to prediction (``predictor``, causal, from the track so far); every
    frame the tracker tries to regain it from the prediction.

    Parameters
    ----------
    body : Body
        The body model (shapes and kinematics).
    camera : Camera or list of Camera
        The calibrated camera(s). With several, ``track`` takes one video per camera
        and every view's rows enter the same least squares.
    dofs : list of (joint, channel), optional
        The DOFs to track; default ``body.dofs``. The others are held at the
        initial pose unless ``known=`` gives them per frame.
    predictor : {"burg", "levinson", "lsq"} or callable
        How occluded DOFs are predicted: ``arkit.predict_gaps`` with that AR
        estimator (causal, on the track so far), or a function
        ``predictor(history, horizon) -> (values, variance)`` taking a DataFrame of
        the DOFs' values so far and returning two (horizon, k) arrays.
    levels : int
        Gaussian pyramid levels (coarse to fine).
    iterations : int or sequence of int
        Gauss-Newton iterations per level, coarsest first.
    loss : {"huber", "tukey", "l2"}
        Robust loss of the iteratively reweighted least squares.
    lose_support, regain_support : float
        A segment is declared occluded when the fraction of its visible points that
        are inliers falls below ``lose_support``; an occluded one is tracked again
        once a trial solve reaches ``regain_support``.
    min_points : int
        A segment with fewer visible sample points than this counts as occluded.
    inlier, min_inlier : float
        A point is an inlier when its residual is within ``inlier`` times the typical
        noise level of the track (but at least ``min_inlier`` grey levels).
    previous_weight, memory_weight : float
        Weights of the rows against the previous frame and against the keyframes.
    keyframe_every, keyframes : int
        Every ``keyframe_every`` frames the points' grey levels are kept as a keyframe
        (at most ``keyframes`` of them; see :mod:`arkit.tracking.appearance`).
    velocity : float
        Share of the last frame's change used to extrapolate the starting pose.
    sigma : float
        Gaussian smoothing (pixels) of the finest pyramid level.
    min_radius : float
        A segment's points give rows on a pyramid level only if its radius spans at
        least this many pixels there.
    min_facing : float
        Points whose normal makes a cosine below this with the line of sight (the
        rims of the limbs) are not used.
    min_history : int
        With fewer tracked frames than this, an occluded DOF is extrapolated at its
        last velocity instead of asking ``predictor``.
    regain_step : float
        The trial solves to regain a segment start from the prediction, the last
        tracked value, and the prediction plus and minus this.
    shading : bool
        Correct the templates for Lambertian shading with a light fitted to the
        tracked points' brightness changes.
    light_memory : float
        Forgetting factor per frame of that fit.
    memory_slack : float
        Keyframe residuals are inliers within ``memory_slack`` times the threshold.
    limits : dict, optional
        ``{(joint, channel): (low, high)}``: joint limits of tracked DOFs (the
        estimates and the predictions are clipped to them).

    Examples
    --------
    >>> from arkit.tracking import Body
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> tracker = GradientTracker(body, cam, dofs=[("RightLeg", "Xrotation")])
    >>> tracker.dofs
    (('RightLeg', 'Xrotation'),)
    """

    def __init__(self, body: Body, camera: Camera, dofs=None, predictor="burg", *, levels: int = 2,
                 iterations=(2, 3), loss: str = "huber", lose_support: float = 0.5,
                 regain_support: float = 0.75, min_points: int = 10, inlier: float = 3.0,
                 min_inlier: float = 12.0, previous_weight: float = 1.0, memory_weight: float = 1.0,
                 keyframe_every: int = 2, keyframes: int = 240, velocity: float = 0.8, sigma: float = 0.0,
                 min_radius: float = 2.0, min_facing: float = 0.3, min_history: int = 30,
                 regain_step: float = 8.0, shading: bool = True, light_memory: float = 0.97,
                 memory_slack: float = 2.0, limits: dict | None = None) -> None:
        if not isinstance(body, Body):
            raise ArkitTypeError(f"body must be an arkit.tracking.Body, got {type(body).__name__}")
        cameras = [camera] if isinstance(camera, Camera) else list(camera) if isinstance(camera, (list, tuple)) \
            else None
        if not cameras or not all(isinstance(c, Camera) for c in cameras):
            raise ArkitTypeError("camera must be an arkit.tracking.Camera (or a list of them)")
        self.body = body
        self.cameras = cameras
        self.dofs = body._check_dofs(dofs) if dofs is not None else body.dofs
        self.channel_ids = body.channel_ids(self.dofs)
        if isinstance(predictor, str):
            self.predictor_name = check_option(predictor, "predictor", ("burg", "levinson", "lsq"))
            self.predictor: Predictor = _ar_predictor(self.predictor_name)
        elif callable(predictor):
            self.predictor_name = getattr(predictor, "__name__", "custom")
            self.predictor = predictor
        else:
            raise ArkitTypeError(f"predictor must be 'burg', 'levinson', 'lsq' or a function, got {predictor!r}")
        self.levels = check_order(levels, "levels", minimum=1)
        if isinstance(iterations, (str, bytes)):
            raise ArkitTypeError(f"iterations must be a count or one count per level, got {iterations!r}")
        its = [check_order(iterations, "iterations", minimum=1)] * self.levels if np.isscalar(iterations) \
            else [check_order(i, "iterations", minimum=1) for i in iterations]
        if len(its) != self.levels:
            raise ArkitValueError(f"iterations must give one count per level ({self.levels}), got {iterations!r}")
        self.iterations = tuple(its)
        self.loss = check_option(loss, "loss", LOSSES)
        self.lose_support = _fraction(lose_support, "lose_support")
        self.regain_support = _fraction(regain_support, "regain_support")
        self.min_points = check_order(min_points, "min_points", minimum=1)
        self.inlier = check_positive(inlier, "inlier", strict=True)
        self.min_inlier = check_positive(min_inlier, "min_inlier")
        self.keyframe_every = check_order(keyframe_every, "keyframe_every", minimum=1)
        self.keyframes = check_order(keyframes, "keyframes", minimum=2)
        self.previous_weight = check_positive(previous_weight, "previous_weight")
        self.memory_weight = check_positive(memory_weight, "memory_weight")
        self.velocity = check_positive(velocity, "velocity")
        self.sigma = check_positive(sigma, "sigma")
        self.min_radius = check_positive(min_radius, "min_radius")
        self.min_facing = check_positive(min_facing, "min_facing")
        self.min_history = check_order(min_history, "min_history", minimum=1)
        self.regain_step = check_positive(regain_step, "regain_step")
        self.shading = check_flag(shading, "shading")
        self.light_memory = check_positive(light_memory, "light_memory")
        self.memory_slack = check_positive(memory_slack, "memory_slack", strict=True)
        self.limits = self._check_limits(limits)
        # segments that decide each DOF's status, and the DOF groups per segment
        self._dof_segments = []
        for dof in self.dofs:
            segs = body.dof_segments(dof)
            if not segs:
                raise ArkitValueError(f"DOF {dof} moves no segment with a shape; it cannot be tracked")
            self._dof_segments.append([body.segments.index(s) for s in segs])
        # sample points whose position depends on a tracked DOF
        self._segment_joint = np.array([body._index[s] for s in body.segments])
        jmask = body._descendants[body.channel_joint[self.channel_ids]]  # (K, J)
        self._point_moves = jmask[:, body.point_joint].any(axis=0)

    def _check_limits(self, limits) -> tuple[np.ndarray, np.ndarray] | None:
        """Per tracked DOF (low, high) bounds from a {(joint, channel): (low, high)} dict."""
        if limits is None:
            return None
        if not isinstance(limits, dict):
            raise ArkitTypeError("limits must be a dict {(joint, channel): (low, high)}")
        low = np.full(len(self.dofs), -np.inf)
        high = np.full(len(self.dofs), np.inf)
        for key, bounds in limits.items():
            key = tuple(key)
            if key not in self.dofs:
                raise ArkitValueError(f"limits: {key} is not a tracked DOF")
            lo, hi = (float(b) for b in bounds)
            if not lo < hi:
                raise ArkitValueError(f"limits for {key}: low ({lo}) must be below high ({hi})")
            k = self.dofs.index(key)
            low[k], high[k] = lo, hi
        return low, high

    # -- input handling --------------------------------------------------------------------
    def _frames(self, frames, frame_rate) -> tuple[list[np.ndarray], float]:
        """One (T, H, W) array per camera, and the frame rate."""
        if len(self.cameras) > 1:
            if isinstance(frames, (str, Path, SyntheticVideo)) or not isinstance(frames, (list, tuple)) \
                    or len(frames) != len(self.cameras):
                raise ShapeError(f"with {len(self.cameras)} cameras, frames must be a list of "
                                 f"{len(self.cameras)} videos, one per camera")
            out = [self._one_video(f, frame_rate) for f in frames]
            if len({len(f) for f, _ in out}) != 1:
                raise ShapeError("the cameras' videos have different numbers of frames")
            return [f for f, _ in out], out[0][1]
        data, rate = self._one_video(frames, frame_rate)
        return [data], rate

    def _one_video(self, frames, frame_rate):
        if isinstance(frames, SyntheticVideo):
            return frames.frames, frames.frame_rate if frame_rate is None else frame_rate
        if isinstance(frames, (str, Path)):
            data, rate = read_frames(frames)
            return data, rate if frame_rate is None else frame_rate
        arr = np.asarray(frames)
        if arr.ndim == 4 and arr.shape[-1] == 3:
            import cv2  # noqa: PLC0415

            arr = np.stack([cv2.cvtColor(np.asarray(f, np.uint8), cv2.COLOR_BGR2GRAY) for f in arr])
        if arr.ndim != 3 or arr.shape[0] < 1:
            raise ShapeError(f"frames must be (T, H, W) greyscale (or (T, H, W, 3) BGR), got shape {arr.shape}")
        if arr.dtype.kind not in "uif":
            raise ArkitTypeError(f"frames must be numeric images, got dtype {arr.dtype}")
        if arr.dtype.kind == "f":
            check_finite(arr, "frames")
        return arr, 30.0 if frame_rate is None else frame_rate

    def _check_size(self, videos: list[np.ndarray]) -> None:
        for cam, frames in zip(self.cameras, videos):
            h, w = frames.shape[1:3]
            if cam.size is not None and cam.size != (w, h):
                raise ShapeError(f"frames are {w}x{h} but the camera was made for {cam.size[0]}x{cam.size[1]}; "
                                 "resize the frames (arkit.tracking.track_video does) or use camera.scaled()")
            if not (0 <= cam.cx < w and 0 <= cam.cy < h):
                raise ShapeError(f"the camera's principal point ({cam.cx:g}, {cam.cy:g}) is outside the "
                                 f"{w}x{h} frames")

    def _poses(self, initial, known, n_frames: int) -> np.ndarray:
        """Per-frame base poses (T, n_channels): initial, overridden by known, for every channel."""
        body = self.body
        if isinstance(initial, pd.DataFrame):
            if len(initial) != 1:
                raise ShapeError("initial must be one pose (a Series or a one-row DataFrame)")
            initial = initial.iloc[0]
        if not isinstance(initial, (pd.Series, dict)):
            raise ArkitTypeError("initial must be a pose: a Series (or dict) on (joint, channel) pairs")
        series = initial if isinstance(initial, pd.Series) else pd.Series(initial)
        have = {k if isinstance(k, tuple) else (k,) for k in series.index}
        missing_tracked = [d for d in self.dofs if d not in have]
        if missing_tracked:
            raise ArkitValueError(f"initial pose lacks {len(missing_tracked)} tracked DOF(s): {missing_tracked[:6]}")
        known_cols = []
        if known is not None:
            if not isinstance(known, pd.DataFrame):
                raise ArkitTypeError("known must be a DataFrame with (joint, channel) columns, one row per frame")
            if len(known) < n_frames:
                raise ShapeError(f"known has {len(known)} rows but there are {n_frames} frames")
            tracked = set(self.dofs)
            unknown = [c for c in known.columns if not isinstance(c, tuple) or tuple(c) not in body._channel_index]
            if unknown:
                raise ShapeError(f"known has column(s) that are not channels of the body: {unknown[:4]}")
            known_cols = [c for c in known.columns if tuple(c) not in tracked]
        given = have | {tuple(c) for c in known_cols}
        missing = [c for c in body.channels if c not in given]
        if missing:
            more = f" and {len(missing) - 6} more" if len(missing) > 6 else ""
            raise ArkitValueError(f"initial pose lacks {len(missing)} channel(s) that are neither tracked nor "
                                  f"given by known=: {missing[:6]}{more}")
        base = np.zeros((n_frames, body.n_channels))
        lookup = {(k if isinstance(k, tuple) else (k,)): v for k, v in series.items()}
        for i, c in enumerate(body.channels):
            if c in lookup:
                base[:, i] = float(lookup[c])
        if known_cols:
            values = known[known_cols].to_numpy(dtype=float)[:n_frames]
            if not np.all(np.isfinite(values)):
                raise ArkitValueError("known contains NaN or inf")
            for k, c in enumerate(known_cols):
                base[:, body._channel_index[tuple(c)]] = values[:, k]
        if not np.all(np.isfinite(base[0])):
            raise ArkitValueError("initial pose contains NaN or inf")
        return base

    # -- tracking --------------------------------------------------------------------------
    def track(self, frames, initial, known: pd.DataFrame | None = None, *,
              frame_rate: float | None = None, progress: Callable[[int, int], None] | None = None) -> TrackResult:
        """Track ``frames`` from the pose ``initial``.

        Parameters
        ----------
        frames : array (T, H, W), SyntheticVideo, or path to a video
            Greyscale frames (BGR is converted); a path is read with ``cv2.VideoCapture``.
        initial : Series
            The pose in the first frame, on (joint, channel) pairs. It must give every
            tracked DOF, and every other channel unless ``known`` does.
        known : DataFrame, optional
            Per-frame values of DOFs that are not tracked (for example the root).
        frame_rate : float, optional
            Frames per second (default: the video's, else 30).
        progress : callable, optional
            Called as ``progress(done, total)`` after each frame (for a progress bar).

        Returns
        -------
        TrackResult
        """
        if frame_rate is not None:
            frame_rate = check_positive(frame_rate, "frame_rate", strict=True)
        frames, rate = self._frames(frames, frame_rate)
        rate = check_positive(rate, "frame_rate", strict=True)
        self._check_size(frames)
        if progress is not None and not callable(progress):
            raise ArkitTypeError("progress must be a function progress(done, total)")
        run = _Run(self, frames, self._poses(initial, known, len(frames[0])), rate, progress)
        return run.result()

    # -- pieces ----------------------------------------------------------------------------
    def _visible(self, q: np.ndarray, camera: Camera, shape) -> np.ndarray:
        """Sample points in view: facing the camera and not hidden by another segment."""
        body = self.body
        h, w = shape
        labels = segment_map(body, q, camera, (w, h))
        idx = np.flatnonzero(self._point_moves)  # only points that a tracked DOF moves are ever used
        p_all, n_all = body._surface(q)
        p, n = p_all[idx], n_all[idx]
        view = camera.center - p
        facing = np.einsum("ij,ij->i", n, view) > self.min_facing * np.linalg.norm(view, axis=1)
        uv = camera.project(p)
        u = np.rint(uv[:, 0])
        v = np.rint(uv[:, 1])
        inside = np.isfinite(u) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        lab = np.full(len(p), -2)
        lab[inside] = labels[v[inside].astype(int), u[inside].astype(int)]
        out = np.zeros(len(p_all), dtype=bool)
        out[idx] = facing & inside & (lab == body.point_segment_index[idx])
        return out

    def _orientations(self, q: np.ndarray, camera: Camera) -> np.ndarray:
        """Every segment's rotation in camera coordinates (S, 3, 3)."""
        Rg, _ = self.body.transforms(q)
        return camera.R @ Rg[self._segment_joint]

    def _sample_levels(self, q: np.ndarray, pyr: Pyramid, idx: np.ndarray) -> np.ndarray:
        p = self.body._surface(q)[0][idx]
        out = np.full((len(idx), pyr.levels), np.nan)
        for level, (image, cam) in enumerate(zip(pyr.images, pyr.cameras)):
            vals, inside = sample(image, cam.project(p))
            out[:, level] = np.where(inside, vals[:, 0], np.nan)
        return out


class _Run:
    """The state of one :meth:`GradientTracker.track` call, frame by frame."""

    def __init__(self, tracker: GradientTracker, frames: list[np.ndarray], base: np.ndarray, rate: float,
                 progress: Callable[[int, int], None] | None = None):
        self.tr = tracker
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
        self._tau = tracker.min_inlier
        self._noise: float | None = None  # typical robust scale of the residuals of good frames
        # DOFs that share their deciding segments form one group; a group is tracked or predicted
        groups: dict[tuple, list[int]] = {}
        for k, segs in enumerate(tracker._dof_segments):
            groups.setdefault(tuple(sorted(segs)), []).append(k)
        self.groups = [(np.array(segs), np.array(ks)) for segs, ks in groups.items()]
        self.angles = np.zeros((T, K))
        self.variance = np.zeros((T, K))
        self.predicted = np.zeros((T, K), dtype=bool)
        self.support = np.full((T, n_seg), np.nan)
        self.occluded = np.zeros(len(self.groups), dtype=bool)
        self.forecast: dict[int, tuple[int, np.ndarray, np.ndarray]] = {}
        self.banks = [KeyframeBank(n_pts, body.point_segment_index, n_seg, capacity=tracker.keyframes,
                                   min_points=tracker.min_points) for _ in tracker.cameras]
        self.previous = [np.full((n_pts, tracker.levels), np.nan) for _ in tracker.cameras]
        # shading: grey level = albedo (1 + light . normal), light estimated from brightness changes
        self.light = np.zeros(3)
        self._light_H = np.zeros((3, 3))
        self._light_g = np.zeros(3)
        self.prev_normals = np.zeros((n_pts, 3))
        q = base[0].copy()  # the initial pose, with known= applied
        self._start(q)
        if progress is not None:
            progress(1, T)
        for t in range(1, T):
            q = self._step(t, q)
            if progress is not None:
                progress(t + 1, T)

    # -- frame 0 ---------------------------------------------------------------------------
    def _start(self, q: np.ndarray) -> None:
        tr, body = self.tr, self.body
        pyramids = self._pyramids_at(0)
        visible = [tr._visible(q, cam, video.shape[1:3]) for cam, video in zip(tr.cameras, self.videos)]
        seen = sum(int((vis & tr._point_moves).sum()) for vis in visible)
        if seen == 0:
            raise ArkitValueError("no sample point of the tracked segments is visible in the first frame; "
                                  "check the camera (is the body in view?) and the initial pose")
        self._templates = self.previous
        self._remember(0, q, pyramids, visible)
        self.angles[0] = q[self.ids]

    # -- one frame -------------------------------------------------------------------------
    def _step(self, t: int, q_last: np.ndarray) -> np.ndarray:
        tr, body, ids = self.tr, self.body, self.ids
        guess = self.base[t].copy()
        last = self.angles[t - 1]
        before = self.angles[t - 2] if t > 1 else last
        guess[ids] = last + tr.velocity * (last - before)
        for g in np.flatnonzero(self.occluded):
            for k in self.groups[g][1]:
                guess[ids[k]] = self._forecast_value(k, t)[0]
        pyramids = self._pyramids_at(t)
        visible = [tr._visible(guess, cam, video.shape[1:3]) for cam, video in zip(tr.cameras, self.videos)]
        counts = sum(np.bincount(body.point_segment_index[vis], minlength=self.n_seg) for vis in visible)
        normals = body._surface(guess)[1]
        shade_now = 1.0 + normals @ self.light
        memory, previous = [], []
        for v, cam in enumerate(tr.cameras):
            mem = np.full((len(body.local_points), tr.levels), np.nan)
            values, key = self.banks[v].lookup(tr._orientations(guess, cam), return_index=True)
            n_key = np.zeros_like(normals)
            have = key >= 0
            rot = self.banks[v].rotations[key[have], body.point_segment_index[have]]  # camera frame
            n_key[have] = np.einsum("nij,nj->ni", rot, body.local_normals[have]) @ cam.R
            mem[:, 0] = values * shade_now / (1.0 + n_key @ self.light) if self.tr.shading else values
            memory.append(mem)
            factor = shade_now / (1.0 + self.prev_normals @ self.light) if self.tr.shading else 1.0
            previous.append(self.previous[v] * np.asarray(factor)[..., None] if self.tr.shading else self.previous[v])
        self._templates = previous
        hidden = self._hidden_segments()
        tracked = [k for g in np.flatnonzero(~self.occluded) for k in self.groups[g][1]]
        q, result, sup, cnt = self._solve(guess, tracked, visible, hidden, pyramids, memory)
        if tr.shading and result is not None and t % 2 == 1:
            self._update_light(q, result, visible, hidden)
        # groups that are lost now
        lost = []
        for g in np.flatnonzero(~self.occluded):
            segs = self.groups[g][0]
            if all(cnt[s] < tr.min_points or not sup[s] >= tr.lose_support for s in segs):
                lost.append(g)
        for g in lost:
            self.occluded[g] = True
            for k in self.groups[g][1]:
                self.forecast.pop(k, None)
        if lost:
            hidden = self._hidden_segments()
            tracked = [k for g in np.flatnonzero(~self.occluded) for k in self.groups[g][1]]
            if tracked:
                q, result, sup2, cnt2 = self._solve(q, tracked, visible, hidden, pyramids, memory, final_only=True)
                keep = np.isfinite(sup2)
                sup[keep], cnt[keep] = sup2[keep], cnt2[keep]
        if result is not None:
            diag = _covariance_diag(result)
            for j, k in enumerate(sorted(tracked)):
                self.variance[t, k] = diag[j]
        # occluded groups: try to regain them, else hold them at the prediction
        for g in np.flatnonzero(self.occluded):
            segs, ks = self.groups[g]
            regained = False
            if g not in lost and all(counts[s] >= tr.min_points for s in segs):
                regained = self._regain(t, q, g, visible, pyramids, memory, sup, cnt)
            if regained:
                self.occluded[g] = False
                q = self._regained_q
                diag = _covariance_diag(self._regained_result)
                for j, k in enumerate(sorted(ks)):
                    self.variance[t, k] = diag[j]
            else:
                for k in ks:
                    value, var = self._forecast_value(k, t)
                    q[ids[k]] = value
                    self.variance[t, k] = var
                    self.predicted[t, k] = True
        for g in np.flatnonzero(~self.occluded):
            for k in self.groups[g][1]:
                self.forecast.pop(k, None)
        self.support[t] = sup
        if log.isEnabledFor(logging.DEBUG):
            log.debug("frame %d scale %.1f support %s predicted %s", t, result.scale if result else -1,
                      {body.segments[s]: round(float(sup[s]), 2) for s in range(self.n_seg) if np.isfinite(sup[s])},
                      [tr.dofs[k] for k in np.flatnonzero(self.predicted[t])])
        self.angles[t] = q[ids]
        self._remember(t, q, pyramids, visible)
        return q

    def _pyramids_at(self, t: int) -> list[Pyramid]:
        tr = self.tr
        self._pyramids = [build_pyramid(video[t], cam, tr.levels, tr.sigma)
                          for cam, video in zip(tr.cameras, self.videos)]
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
        tr, body = self.tr, self.body
        hidden = self._hidden_segments()
        self.prev_normals = body._surface(q)[1]
        doubtful = ~(np.nan_to_num(self.support[t], nan=1.0) >= tr.regain_support)
        for v, pyr in enumerate(pyramids):
            idx = np.flatnonzero(visible[v] & ~hidden[body.point_segment_index])
            self.previous[v][:] = np.nan
            self.previous[v][idx] = tr._sample_levels(q, pyr, idx)
            if t % tr.keyframe_every == 0:
                values = self.previous[v][:, 0].copy()
                values[doubtful[body.point_segment_index]] = np.nan
                self.banks[v].add(tr._orientations(q, tr.cameras[v]), values)

    def _update_light(self, q, result, visible, hidden) -> None:
        """Refine the shading model from the tracked points' brightness changes.

        A point's grey level is ``rho (1 + l . n)`` for its (unknown) albedo ``rho``
        and normal ``n``: from the previous frame to this one its log grey level
        changes by ``log(1 + l . n1) - log(1 + l . n0)``, whatever its albedo. The
        light ``l`` is fitted to these changes (robust Gauss-Newton) over the recent
        frames' samples (running normal equations, forgetting ``light_memory`` per frame).
        """
        body, tr = self.body, self.tr
        p1, n1 = body._surface(q)
        rng = np.random.default_rng(int(self._light_H[0, 0] * 1000) % 1000)
        for v, cam in enumerate(tr.cameras):
            idx = np.flatnonzero(visible[v] & ~hidden[body.point_segment_index] & tr._point_moves)
            T = self.previous[v][idx, 0]
            vals, inside = sample(self._pyramids[v].images[0], cam.project(p1[idx]))
            I = np.where(inside, vals[:, 0], np.nan)
            ok = np.isfinite(T) & np.isfinite(I) & (T > 5.0) & (I > 5.0)
            if ok.sum() < 30:
                continue
            pick = np.flatnonzero(ok)
            if pick.size > 400:
                pick = rng.choice(pick, 400, replace=False)
            n0, n1p, y = self.prev_normals[idx[pick]], n1[idx[pick]], np.log(I[pick] / T[pick])
            # linearise at the current light and add to the running normal equations
            s0 = np.maximum(1.0 + n0 @ self.light, 0.05)
            s1 = np.maximum(1.0 + n1p @ self.light, 0.05)
            r = y - (np.log(s1) - np.log(s0))
            G = n1p / s1[:, None] - n0 / s0[:, None]
            w, _ = robust_weights(r, "huber", min_scale=0.01)
            self._light_H = tr.light_memory * self._light_H + (G * w[:, None]).T @ G
            self._light_g = tr.light_memory * self._light_g + (G * w[:, None]).T @ (r + G @ self.light)
        H = self._light_H + 1e-2 * np.eye(3)
        light = np.linalg.solve(H, self._light_g)
        norm = np.linalg.norm(light)
        self.light = light if norm <= 0.9 else light * (0.9 / norm)
        log.debug("light %s", np.round(self.light, 3))

    def _views(self, active_ids, visible, keep_segments, pyramids, memory):
        body = self.body
        jmask = body._descendants[body.channel_joint[active_ids]]
        moves = jmask[:, body.point_joint].any(axis=0)
        views = []
        for v, pyr in enumerate(pyramids):
            idx = np.flatnonzero(visible[v] & moves & keep_segments[body.point_segment_index])
            views.append(ViewTerms(pyr, idx, [self._templates[v][idx], memory[v][idx]],
                                   [self.tr.previous_weight, self.tr.memory_weight],
                                   radius=body.shape_radius[body.point_shape[idx]]))
        return views

    def _solve(self, q0, dofs, visible, hidden, pyramids, memory, final_only=False, segments=None,
               iterations=None):
        """Gauss-Newton over ``dofs`` (indices into the tracked DOFs); support per segment."""
        tr = self.tr
        if not dofs:
            return q0.copy(), None, np.full(self.n_seg, np.nan), np.zeros(self.n_seg)
        act_ids = self.ids[np.asarray(sorted(dofs))]
        keep = ~hidden if segments is None else segments
        views = self._views(act_ids, visible, keep, pyramids, memory)
        if iterations is None:
            iterations = (0,) * (tr.levels - 1) + (2,) if final_only else tr.iterations
        bounds = None
        if tr.limits is not None:
            order = np.asarray(sorted(dofs))
            bounds = (tr.limits[0][order], tr.limits[1][order])
        result = gauss_newton(self.body, q0, act_ids, views, iterations=iterations, loss=tr.loss,
                              min_radius=tr.min_radius, bounds=bounds,
                              max_scale=None if self._noise is None else 2.0 * self._noise)
        if segments is None:  # the main solve updates the noise level that inliers are judged by
            if self._noise is None:
                self._noise = result.scale
            self._tau = max(tr.inlier * self._noise, tr.min_inlier)
            self._noise = 0.9 * self._noise + 0.1 * min(result.scale, 1.5 * self._noise)
        sup, cnt = self._support(result, views)
        return result.q, result, sup, cnt

    def _support(self, result, views):
        """Per segment: the fraction of its visible points that are inliers, and their count.

        A point is an inlier when its grey level matches both the previous frame
        (consecutive frames differ little, so an occluder shows at once) and its
        remembered appearance (so that an occluder that slipped in is not taken for
        the limb), whichever of the two is known.
        """
        body, tr, n_seg = self.body, self.tr, self.n_seg
        inl = np.zeros(n_seg)
        cnt = np.zeros(n_seg)
        tau = self._tau
        for view, res in zip(views, result.residuals):
            if view.points.size == 0:
                continue
            r_prev, r_mem = res
            known = np.isfinite(r_prev) | np.isfinite(r_mem)
            good = (known & ~(np.abs(np.nan_to_num(r_prev)) >= tau)
                    & ~(np.abs(np.nan_to_num(r_mem)) >= tr.memory_slack * tau))
            seg = body.point_segment_index[view.points]
            cnt += np.bincount(seg[known], minlength=n_seg)
            inl += np.bincount(seg[good], minlength=n_seg)
        with np.errstate(invalid="ignore", divide="ignore"):
            sup = np.where(cnt > 0, inl / np.maximum(cnt, 1), np.nan)
        return sup, cnt

    def _regain(self, t, q, g, visible, pyramids, memory, sup, cnt) -> bool:
        """Try to track an occluded group again, from its prediction and a few other starts."""
        tr, ids = self.tr, self.ids
        segs, ks = self.groups[g]
        only = np.zeros(self.n_seg, dtype=bool)
        only[segs] = True
        forecast = np.array([self._forecast_value(k, t)[0] for k in ks])
        start = self.forecast[ks[0]][0]
        held = self.angles[start - 1, ks] if start > 0 else forecast
        starts = [forecast, held] + ([forecast + d for d in (-tr.regain_step, tr.regain_step)] if tr.regain_step > 0 else [])
        best = None
        for s0 in starts:
            q0 = q.copy()
            q0[ids[ks]] = s0
            q1, result, s1, c1 = self._solve(q0, list(ks), visible, None, pyramids, memory, segments=only,
                                             iterations=tuple(max(1, i - 1) for i in tr.iterations))
            if result is None:
                continue
            score = min(float(np.nan_to_num(s1[s])) if c1[s] >= tr.min_points else 0.0 for s in segs)
            if best is None or score > best[0]:
                best = (score, q1, result, s1, c1)
        log.debug("frame %d regain %s: best support %s", t, [tr.dofs[k] for k in ks],
                  None if best is None else round(best[0], 2))
        if best is None or best[0] < tr.regain_support:
            return False
        _, self._regained_q, self._regained_result, s1, c1 = best
        sup[segs], cnt[segs] = s1[segs], c1[segs]
        return True

    def _forecast_value(self, k: int, t: int) -> tuple[float, float]:
        """The prediction of tracked DOF ``k`` at frame ``t``, made when its group was lost."""
        tr = self.tr
        entry = self.forecast.get(k)
        if entry is None or t - entry[0] >= len(entry[1]):
            start = t if entry is None else entry[0]
            past = self.angles[:start, k]
            horizon = max(int(2 * self.rate), 2 * (t - start + 1), 30)
            values, var = None, None
            if start >= tr.min_history:
                index = pd.timedelta_range(0, periods=start, freq=pd.Timedelta(seconds=1.0 / self.rate), name="time")
                frame = pd.DataFrame({tr.dofs[k]: past}, index=index)
                try:
                    values, var = tr.predictor(frame, horizon)
                    values = np.asarray(values, dtype=float).reshape(horizon, -1)[:, 0]
                    var = np.asarray(var, dtype=float).reshape(horizon, -1)[:, 0]
                    if not (np.all(np.isfinite(values)) and np.all(np.isfinite(var))):
                        raise ArkitValueError(f"the predictor returned non-finite values for {tr.dofs[k]}")
                except ArkitError as exc:
                    log.warning("prediction of %s from frame %d failed (%s); extrapolating instead",
                                tr.dofs[k], start, exc)
                    values = None
            if values is None:
                values, var = _extrapolate(past, horizon)
            if tr.limits is not None:
                values = np.clip(values, tr.limits[0][k], tr.limits[1][k])
            entry = (start, values, var)
            self.forecast[k] = entry
        start, values, var = entry
        return float(values[t - start]), float(var[t - start])

    def result(self) -> TrackResult:
        tr = self.tr
        T = self.T
        index = pd.timedelta_range(0, periods=T, freq=pd.Timedelta(seconds=1.0 / self.rate), name="time")
        columns = pd.MultiIndex.from_tuples(tr.dofs, names=["joint", "channel"])
        angles = pd.DataFrame(self.angles, index=index, columns=columns)
        angles.attrs["frame_rate"] = self.rate
        status = pd.DataFrame(np.where(self.predicted, PREDICTED, TRACKED), index=index, columns=columns)
        variance = pd.DataFrame(self.variance, index=index, columns=columns)
        support = pd.DataFrame(self.support, index=index, columns=pd.Index(self.body.segments, name="segment"))
        return TrackResult(angles, status, variance, support)


def _extrapolate(past: np.ndarray, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Continue at the last velocity, slowing to a stop over ten frames (for too short a history)."""
    if past.size == 0:
        return np.zeros(horizon), np.full(horizon, 1e4)
    v = float(np.mean(np.diff(past[-4:]))) if past.size > 1 else 0.0
    h = np.arange(1, horizon + 1)
    steps = np.minimum(h, 10)
    values = past[-1] + v * steps * (1.0 - 0.05 * steps)
    var = (0.5 * v * steps) ** 2 + (0.5 * h) ** 2
    return values, var


def _covariance_diag(result) -> np.ndarray:
    """Diagonal of ``s^2 (G^T W G)^-1``, the least-squares variance of the solved DOFs."""
    H = result.hessian
    K = len(H)
    reg = 1e-9 * max(float(np.trace(H)), 1e-12) * np.eye(K)
    try:
        return np.diag(np.linalg.inv(H + reg)) * result.scale ** 2
    except np.linalg.LinAlgError:
        return np.full(K, np.inf)


def _ar_predictor(method: str) -> Predictor:
    """The default predictor: :func:`arkit.predict_gaps` (causal; an AR model fitted on the
    track so far and the Kalman filter through the gap), asked for the next ``horizon`` frames."""

    def predict(history: pd.DataFrame, horizon: int) -> tuple[np.ndarray, np.ndarray]:
        step = history.index[1] - history.index[0] if len(history) > 1 else pd.Timedelta(seconds=1 / 30)
        future = pd.timedelta_range(history.index[-1] + step, periods=horizon, freq=step, name=history.index.name)
        frame = pd.concat([history, pd.DataFrame(np.nan, index=future, columns=history.columns)])
        result = predict_gaps(frame, method=method, causal=True)
        values = np.asarray(result.values, dtype=float).reshape(len(frame), -1)[-horizon:]
        variance = np.asarray(result.variance, dtype=float).reshape(len(frame), -1)[-horizon:]
        return values, variance

    predict.__name__ = method
    return predict
