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

from .._validate import check_option, check_order, check_positive
from ..errors import ArkitTypeError, ArkitValueError, DataFormatError, ShapeError
from .body import Body
from .camera import Camera
from .appearance import KeyframeBank
from .gradient import LOSSES, Pyramid, ViewTerms, build_pyramid, gauss_newton, sample
from .render import SyntheticVideo, segment_map

__all__ = ["GradientTracker", "TrackResult", "Predictor", "read_frames"]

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


def read_frames(source, *, size: tuple[int, int] | None = None, start: int = 0, stop: int | None = None):
    """Greyscale frames of a video file (via ``cv2.VideoCapture``) and its frame rate.

    Returns a (T, H, W) uint8 array, resized to ``size`` (width, height) if given.
    """
    import cv2  # noqa: PLC0415

    path = Path(source)
    if not path.is_file():
        raise DataFormatError(f"video {str(path)!r} does not exist")
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise DataFormatError(f"video {str(path)!r} could not be opened by OpenCV")
        rate = float(cap.get(cv2.CAP_PROP_FPS)) or 30.0
        frames = []
        i = 0
        while stop is None or i < stop:
            ok, image = cap.read()
            if not ok:
                break
            if i >= start:
                grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
                if size is not None:
                    grey = cv2.resize(grey, tuple(int(s) for s in size), interpolation=cv2.INTER_AREA)
                frames.append(grey)
            i += 1
    finally:
        cap.release()
    if not frames:
        raise DataFormatError(f"video {str(path)!r} has no readable frames")
    return np.stack(frames), rate


class GradientTracker:
    """Track an articulated body through video by the spatio-temporal gradient method.

    Parameters
    ----------
    body : Body
        The body model (shapes and kinematics).
    camera : Camera
        The calibrated camera of the frames.
    dofs : list of (joint, channel), optional
        The DOFs to track; default ``body.dofs``.
    predictor : {"burg", "levinson", "lsq"} or callable
        How occluded DOFs are predicted: ``arkit.predict_gaps`` with that AR
        estimator (causal, from the track so far), or a function
        ``predictor(history, horizon) -> (values, variance)``.
    levels : int
        Pyramid levels (coarse to fine).
    iterations : int or sequence
        Gauss-Newton iterations per level (coarsest first).
    loss : {"huber", "tukey", "l2"}
        Robust loss of the least squares.
    lose_support, regain_support : float
        A segment is declared occluded when the inlier fraction of its visible
        points falls below ``lose_support``, and tracked again once it reaches
        ``regain_support``.
    min_points : int
        A segment with fewer visible (or inlier) sample points than this is occluded.
    inlier : float
        A point is an inlier when its residual is within ``inlier`` times the robust
        scale (but at least ``min_inlier`` grey levels).
    keyframe_every, keyframes : int
        Every ``keyframe_every`` frames the points' grey levels are stored as a
        keyframe (at most ``keyframes`` are kept); each segment is compared with the
        keyframe where it had the closest orientation (see :mod:`.appearance`).

    Examples
    --------
    >>> from arkit.tracking import Body
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> tracker = GradientTracker(body, cam, dofs=[("RightLeg", "Xrotation")])
    >>> tracker.dofs
    (('RightLeg', 'Xrotation'),)
    """

    def __init__(self, body: Body, camera: Camera, dofs=None, predictor="burg", *, levels: int = 3,
                 iterations=(2, 2, 3), loss: str = "huber", lose_support: float = 0.35,
                 regain_support: float = 0.6, min_points: int = 10, inlier: float = 3.0,
                 min_inlier: float = 12.0, previous_weight: float = 1.0, memory_weight: float = 1.0,
                 keyframe_every: int = 2, keyframes: int = 240, velocity: float = 0.8, sigma: float = 1.0,
                 min_radius: float = 2.0, min_facing: float = 0.3) -> None:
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
        its = [int(iterations)] * self.levels if np.isscalar(iterations) else [int(i) for i in iterations]
        if len(its) != self.levels:
            raise ArkitValueError(f"iterations must give one count per level ({self.levels}), got {iterations!r}")
        self.iterations = tuple(its)
        self.loss = check_option(loss, "loss", LOSSES)
        self.lose_support = check_positive(lose_support, "lose_support")
        self.regain_support = check_positive(regain_support, "regain_support")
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

    # -- input handling --------------------------------------------------------------------
    def _frames(self, frames, frame_rate):
        if isinstance(frames, SyntheticVideo):
            return frames.frames, frame_rate or frames.frame_rate
        if isinstance(frames, (str, Path)):
            size = self.cameras[0].size
            data, rate = read_frames(frames)
            if size is not None and data.shape[1:] != (size[1], size[0]):
                raise ShapeError(f"video frames are {data.shape[2]}x{data.shape[1]} but the camera is for "
                                 f"{size[0]}x{size[1]}; use arkit.tracking.track_video, which resizes")
            return data, frame_rate or rate
        arr = np.asarray(frames)
        if arr.ndim == 4 and arr.shape[-1] == 3:
            import cv2  # noqa: PLC0415

            arr = np.stack([cv2.cvtColor(np.asarray(f, np.uint8), cv2.COLOR_BGR2GRAY) for f in arr])
        if arr.ndim != 3 or arr.shape[0] < 1:
            raise ShapeError(f"frames must be (T, H, W) greyscale (or (T, H, W, 3) BGR), got shape {arr.shape}")
        if arr.dtype.kind not in "uif":
            raise ArkitTypeError(f"frames must be numeric images, got dtype {arr.dtype}")
        return arr, frame_rate or 30.0

    def _check_size(self, frames: np.ndarray) -> None:
        h, w = frames.shape[1:3]
        for cam in self.cameras:
            if cam.size is not None and cam.size != (w, h):
                raise ShapeError(f"frames are {w}x{h} but the camera was made for {cam.size[0]}x{cam.size[1]}")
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
            known_cols = [c for c in known.columns if tuple(c) in body._channel_index and tuple(c) not in tracked]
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
              frame_rate: float | None = None) -> TrackResult:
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

        Returns
        -------
        TrackResult
        """
        frames, rate = self._frames(frames, frame_rate)
        rate = check_positive(float(rate), "frame_rate", strict=True)
        self._check_size(frames)
        T = len(frames)
        base = self._poses(initial, known, T)
        body = self.body
        ids = self.channel_ids
        K = len(ids)
        n_seg = len(body.segments)
        n_pts = len(body.local_points)
        L = self.levels
        q = base[0].copy()
        q[ids] = [float(initial[d]) for d in self.dofs]

        angles = np.zeros((T, K))
        variance = np.zeros((T, K))
        status = np.zeros((T, K), dtype=bool)  # True = predicted
        support = np.full((T, n_seg), np.nan)
        occluded = np.zeros(n_seg, dtype=bool)
        forecast: dict[int, tuple[int, np.ndarray, np.ndarray]] = {}  # dof -> (start frame, values, variance)

        pyramids = [build_pyramid(frames[0], cam, L, self.sigma) for cam in self.cameras]
        visible = [self._visible(q, cam, frames.shape[1:3]) for cam in self.cameras]
        banks = [KeyframeBank(n_pts, body.point_segment_index, n_seg, capacity=self.keyframes,
                              min_points=self.min_points) for _ in self.cameras]
        previous = [np.full((n_pts, L), np.nan) for _ in self.cameras]
        for v, pyr in enumerate(pyramids):
            values = self._sample_levels(q, pyr, np.flatnonzero(visible[v]))
            previous[v][visible[v]] = values
            banks[v].add(self._orientations(q, self.cameras[v]), previous[v][:, 0].copy())
        angles[0] = q[ids]
        history = [q[ids].copy()]

        for t in range(1, T):
            guess = base[t].copy()
            last = history[-1]
            before = history[-2] if len(history) > 1 else last
            guess[ids] = last + self.velocity * (last - before)
            for k in np.flatnonzero(status[t - 1]):
                guess[ids[k]] = self._forecast_value(forecast, k, t, history, rate)[0]
            pyramids = [build_pyramid(frames[t], cam, L, self.sigma) for cam in self.cameras]
            visible = [self._visible(guess, cam, frames.shape[1:3]) for cam in self.cameras]
            seg_counts = sum(np.bincount(body.point_segment_index[vis], minlength=n_seg) for vis in visible)
            memory = []
            for v, cam in enumerate(self.cameras):
                mem = np.full((n_pts, L), np.nan)
                mem[:, 0] = banks[v].lookup(self._orientations(guess, cam))
                memory.append(mem)

            dof_pred = status[t - 1].copy()
            trial = [k for k in np.flatnonzero(dof_pred)
                     if all(seg_counts[s] >= self.min_points for s in self._dof_segments[k])]
            active = [k for k in range(K) if not dof_pred[k]] + trial
            hidden_segs = occluded.copy()
            for k in trial:
                hidden_segs[self._dof_segments[k]] = False
            q_new, result, views = self._solve(guess, ids, active, visible, hidden_segs, pyramids,
                                               memory, previous)
            sup, counts = self._support(result, views, n_seg)
            support[t] = sup
            if log.isEnabledFor(logging.DEBUG):
                log.debug("frame %d scale %.1f its %d support %s counts %s", t, result.scale if result else -1,
                          result.iterations if result else 0,
                          {body.segments[s]: round(float(sup[s]), 2) for s in range(n_seg) if np.isfinite(sup[s])},
                          {body.segments[s]: int(counts[s]) for s in range(n_seg) if counts[s]})
            # decisions, per segment
            ok_seg = np.isfinite(sup) & (counts >= self.min_points)
            lost = ~occluded & ~(ok_seg & (np.nan_to_num(sup) >= self.lose_support))
            found = occluded & ok_seg & (np.nan_to_num(sup) >= self.regain_support)
            new_pred = np.zeros(K, dtype=bool)
            for k in range(K):
                segs = self._dof_segments[k]
                if dof_pred[k]:
                    new_pred[k] = not all(found[s] for s in segs)
                else:
                    new_pred[k] = all(lost[s] | occluded[s] for s in segs)
            occluded = (occluded & ~found) | lost
            changed = [k for k in range(K) if new_pred[k] and (k in active)]
            for k in range(K):
                if new_pred[k]:
                    value, var = self._forecast_value(forecast, k, t, history, rate)
                    q_new[ids[k]] = value
                    variance[t, k] = var
                else:
                    forecast.pop(k, None)
            if changed and len(changed) < len(active):
                keep = [k for k in active if not new_pred[k]]
                hidden_segs = occluded.copy()
                q_new, result, views = self._solve(q_new, ids, keep, visible, hidden_segs, pyramids,
                                                   memory, previous, final_only=True)
            if result is not None:
                diag = _covariance_diag(result)
                for j, k in enumerate(self._last_active):
                    if not new_pred[k]:
                        variance[t, k] = diag[j]
            status[t] = new_pred
            q = q_new
            angles[t] = q[ids]
            history.append(q[ids].copy())
            # remember what the points look like now
            for v, pyr in enumerate(pyramids):
                vis = visible[v] & ~occluded[body.point_segment_index]
                idx = np.flatnonzero(vis)
                previous[v][:] = np.nan
                previous[v][idx] = self._sample_levels(q, pyr, idx)
                if t % self.keyframe_every == 0:
                    banks[v].add(self._orientations(q, self.cameras[v]), previous[v][:, 0].copy())

        index = pd.timedelta_range(0, periods=T, freq=pd.Timedelta(seconds=1.0 / rate), name="time")
        columns = pd.MultiIndex.from_tuples(self.dofs, names=["joint", "channel"])
        angles_df = pd.DataFrame(angles, index=index, columns=columns)
        angles_df.attrs["frame_rate"] = rate
        status_df = pd.DataFrame(np.where(status, PREDICTED, TRACKED), index=index, columns=columns)
        var_df = pd.DataFrame(variance, index=index, columns=columns)
        sup_df = pd.DataFrame(support, index=index, columns=pd.Index(body.segments, name="segment"))
        return TrackResult(angles_df, status_df, var_df, sup_df)

    # -- pieces ----------------------------------------------------------------------------
    def _visible(self, q: np.ndarray, camera: Camera, shape) -> np.ndarray:
        """Sample points in view: facing the camera and not hidden by another segment."""
        body = self.body
        h, w = shape
        labels = segment_map(body, q, camera, (w, h))
        p, n = body.points(q, normals=True)
        view = camera.center - p
        facing = np.einsum("ij,ij->i", n, view) > self.min_facing * np.linalg.norm(view, axis=1)
        uv = camera.project(p)
        u = np.rint(uv[:, 0])
        v = np.rint(uv[:, 1])
        inside = np.isfinite(u) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        lab = np.full(len(p), -2)
        lab[inside] = labels[v[inside].astype(int), u[inside].astype(int)]
        return facing & inside & (lab == body.point_segment_index)

    def _orientations(self, q: np.ndarray, camera: Camera) -> np.ndarray:
        """Every segment's rotation in camera coordinates (S, 3, 3)."""
        Rg, _ = self.body.transforms(q)
        return camera.R @ Rg[self._segment_joint]

    def _sample_levels(self, q: np.ndarray, pyr: Pyramid, idx: np.ndarray) -> np.ndarray:
        body = self.body
        Rg, pg = body.transforms(q)
        p = body._points(Rg, pg, idx)
        out = np.full((len(idx), pyr.levels), np.nan)
        for level, (image, cam) in enumerate(zip(pyr.images, pyr.cameras)):
            vals, inside = sample(image, cam.project(p))
            out[:, level] = np.where(inside, vals[:, 0], np.nan)
        return out

    def _solve(self, q0, ids, active, visible, hidden_segs, pyramids, memory, previous, final_only=False):
        body = self.body
        if not active:
            return q0.copy(), None, []
        act_ids = ids[np.asarray(sorted(active))]
        jmask = body._descendants[body.channel_joint[act_ids]]
        moves = jmask[:, body.point_joint].any(axis=0)
        views = []
        for v, pyr in enumerate(pyramids):
            idx = np.flatnonzero(visible[v] & moves & ~hidden_segs[body.point_segment_index])
            mem = memory[v][idx]
            views.append(ViewTerms(pyr, idx, [previous[v][idx], mem],
                                   [self.previous_weight, self.memory_weight],
                                   radius=body.shape_radius[body.point_shape[idx]]))
        iterations = (0,) * (self.levels - 1) + (2,) if final_only else self.iterations
        result = gauss_newton(body, q0, act_ids, views, iterations=iterations, loss=self.loss,
                              min_radius=self.min_radius)
        self._last_active = sorted(active)
        return result.q, result, views

    def _support(self, result, views, n_seg):
        """Per segment: the fraction of its visible points that are inliers, and their count.

        A point's residual is taken against the previous frame where the point was
        seen there (consecutive frames differ little, so an occluder shows at once),
        else against its remembered appearance (when a hidden segment comes back).
        """
        body = self.body
        inl = np.zeros(n_seg)
        cnt = np.zeros(n_seg)
        if result is None:
            return np.full(n_seg, np.nan), cnt
        tau = max(self.inlier * result.scale, self.min_inlier)
        for view, res in zip(views, result.residuals):
            if view.points.size == 0:
                continue
            r_prev, r_mem = res
            r = np.where(np.isfinite(r_prev), r_prev, r_mem)
            seg = body.point_segment_index[view.points]
            ok = np.isfinite(r)
            cnt += np.bincount(seg[ok], minlength=n_seg)
            inl += np.bincount(seg[ok & (np.abs(np.nan_to_num(r)) < tau)], minlength=n_seg)
        with np.errstate(invalid="ignore", divide="ignore"):
            sup = np.where(cnt > 0, inl / np.maximum(cnt, 1), np.nan)
        return sup, inl

    def _forecast_value(self, forecast, k, t, history, rate):
        entry = forecast.get(k)
        if entry is None or t - entry[0] >= len(entry[1]):
            start = t if entry is None else entry[0]
            past = np.asarray(history[:start])[:, k]
            horizon = max(int(2 * rate), 2 * (t - start + 1), 30)
            index = pd.timedelta_range(0, periods=len(past), freq=pd.Timedelta(seconds=1.0 / rate), name="time")
            frame = pd.DataFrame({self.dofs[k]: past}, index=index)
            values, var = self.predictor(frame, horizon)
            values = np.asarray(values, dtype=float).reshape(horizon, -1)[:, 0]
            var = np.asarray(var, dtype=float).reshape(horizon, -1)[:, 0]
            if not np.all(np.isfinite(values)):
                raise ArkitValueError(f"the predictor returned non-finite values for {self.dofs[k]}")
            entry = (start, values, var)
            forecast[k] = entry
        start, values, var = entry
        return float(values[t - start]), float(var[t - start])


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
    """The default predictor: ``arkit.predict_gaps`` (causal Kalman prediction from AR fits)."""

    def predict(history: pd.DataFrame, horizon: int) -> tuple[np.ndarray, np.ndarray]:
        try:
            from ..gaps import predict_gaps  # noqa: PLC0415
        except ImportError as exc:  # pragma: no cover - until the gaps module lands
            raise ArkitValueError("predictor='burg' needs arkit.predict_gaps; pass predictor=a function") from exc
        step = history.index[1] - history.index[0] if len(history) > 1 else pd.Timedelta(seconds=1 / 30)
        future = pd.timedelta_range(history.index[-1] + step, periods=horizon, freq=step, name=history.index.name)
        frame = pd.concat([history, pd.DataFrame(np.nan, index=future, columns=history.columns)])
        result = predict_gaps(frame, method=method, causal=True)
        values = np.asarray(result.values.iloc[-horizon:], dtype=float)
        variance = np.asarray(result.variance.iloc[-horizon:], dtype=float)
        return values, variance

    predict.__name__ = method
    return predict
