"""The gradient tracker: its configuration and its entry point.

Per frame, :class:`GradientTracker` solves eq. (1) for the tracked DOFs (see
:mod:`arkit.tracking.gradient`) from the previous pose, extrapolated at constant
velocity. A segment whose visible, inlier support falls below a threshold is
declared occluded: the DOFs of its joint switch to prediction from AR models
fitted, causally, on the track so far (:mod:`arkit.tracking.handoff`), and are
held at the predicted values while the rest of the body is still tracked. Every
frame the tracker tries to regain an occluded segment from its predicted pose;
once its support is back it is tracked again. The frame loop itself is
:mod:`arkit.tracking.loop`; the settings are :class:`~arkit.tracking.TrackerOptions`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import check_finite, check_option, check_positive
from ..errors import ArkitTypeError, ArkitValueError, ShapeError, UnknownNameError
from .body import Body
from .camera import Camera
from .frames import read_frames
from .limits import anatomical_limits, limits_array
from .handoff import Predictor, ar_predictor
from .loop import FrameLoop
from .options import TrackerOptions
from .render import SyntheticVideo
from .result import TrackResult

__all__ = ["GradientTracker", "TrackResult", "Predictor"]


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
    options : TrackerOptions, optional
        The solver's, the support test's and the hand-off's settings.
    limits : dict or False, optional
        ``{(joint, channel): (low, high)}``: joint limits of tracked DOFs, enforced in
        the solve (projected Gauss-Newton), the starting poses and the predictions.
        By default the anatomical limits of elbows, knees and hips for the known
        rigs (:meth:`joint_limits`); a dict replaces those for its DOFs; ``False``: none.
    **settings
        Any field of :class:`~arkit.tracking.TrackerOptions` (``levels=3``,
        ``lose_support=0.4``, ...), overriding ``options``.

    Examples
    --------
    >>> from arkit.tracking import Body
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> tracker = GradientTracker(body, cam, dofs=[("RightLeg", "Xrotation")], levels=3, iterations=2)
    >>> tracker.dofs, tracker.options.iterations
    ((('RightLeg', 'Xrotation'),), (2, 2, 2))
    """

    def __init__(self, body: Body, camera: Camera, dofs=None, predictor="burg", *,
                 options: TrackerOptions | None = None, limits: dict | None = None, **settings) -> None:
        if not isinstance(body, Body):
            raise ArkitTypeError(f"body must be an arkit.tracking.Body, got {type(body).__name__}")
        cameras = [camera] if isinstance(camera, Camera) else list(camera) if isinstance(camera, (list, tuple)) \
            else None
        if not cameras or not all(isinstance(c, Camera) for c in cameras):
            raise ArkitTypeError("camera must be an arkit.tracking.Camera (or a list of them)")
        if options is None:
            options = TrackerOptions(**_known_settings(settings))
        elif not isinstance(options, TrackerOptions):
            raise ArkitTypeError(f"options must be a TrackerOptions, got {type(options).__name__}")
        elif settings:
            options = options.replace(**settings)
        self.options = options
        self.body = body
        self.cameras = cameras
        self.dofs = body.check_dofs(dofs) if dofs is not None else body.dofs
        self.channel_ids = body.channel_ids(self.dofs)
        if isinstance(predictor, str):
            self.predictor_name = check_option(predictor, "predictor", ("burg", "levinson", "lsq"))
            self.predictor: Predictor = ar_predictor(self.predictor_name)
        elif callable(predictor):
            self.predictor_name = getattr(predictor, "__name__", "custom")
            self.predictor = predictor
        else:
            raise ArkitTypeError(f"predictor must be 'burg', 'levinson', 'lsq' or a function, got {predictor!r}")
        self.limits = self._check_limits(limits)
        # segments that decide each DOF's status
        self.dof_segments = []
        for dof in self.dofs:
            segs = body.dof_segments(dof)
            if not segs:
                raise ArkitValueError(f"DOF {dof} moves no segment with a shape; it cannot be tracked")
            self.dof_segments.append([body.segments.index(s) for s in segs])
        # sample points whose position depends on a tracked DOF
        self.point_moves = body.moved_points(self.channel_ids)

    def __getattr__(self, name: str):
        # the options read as attributes, as before they were a TrackerOptions (tracker.levels, ...)
        if name != "options" and name in TrackerOptions.names() and "options" in self.__dict__:
            return getattr(self.options, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _check_limits(self, limits) -> dict | bool | None:
        """The user's limits: None (defaults), False (none) or a checked {(joint, channel): (low, high)} dict."""
        if limits is None or limits is False:
            return limits
        if limits is True:
            return None
        if not isinstance(limits, dict):
            raise ArkitTypeError("limits must be a dict {(joint, channel): (low, high)}, None or False")
        for key in limits:
            if tuple(key) not in self.dofs:
                raise ArkitValueError(f"limits: {tuple(key)} is not a tracked DOF")
        limits_array(self.dofs, limits)  # checks the bounds
        return {tuple(k): v for k, v in limits.items()}

    def joint_limits(self, initial=None) -> dict[tuple[str, str], tuple[float, float]]:
        """The limits the tracker enforces: ``{(joint, channel): (low, high)}`` over the tracked DOFs.

        By default (``limits=None``) the anatomical defaults of
        :func:`arkit.tracking.limits.anatomical_limits` for a body of a known rig,
        identified at the pose ``initial``; a default that ``initial`` itself
        violates is left out (the rig's zero is not where the defaults assume).
        A ``limits`` dict replaces the defaults for its DOFs; ``limits=False``
        turns all limits off.

        Examples
        --------
        >>> body = Body.human()
        >>> cam = Camera.side_view(body, (160, 120))
        >>> GradientTracker(body, cam, dofs=[("RightLeg", "Xrotation")]).joint_limits()
        {('RightLeg', 'Xrotation'): (-15.0, 170.0)}
        """
        if self.limits is False:
            return {}
        out = {}
        pose = self.body.vector(self.body.rest_pose() if initial is None else initial, "initial")
        try:
            defaults = anatomical_limits(self.body, pose)
        except ArkitValueError:  # not a known rig
            defaults = {}
        for key, (lo, hi) in defaults.items():
            if key in self.dofs and lo <= pose[self.body.channel_index(key)] <= hi:
                out[key] = (lo, hi)
        out.update(self.limits or {})
        return out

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
            unknown = [c for c in known.columns if not body.has_channel(c)]
            if unknown:
                raise UnknownNameError(f"known has column(s) that are not channels of the body: {unknown[:4]}")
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
                base[:, body.channel_index(c)] = values[:, k]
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
        base = self._poses(initial, known, len(frames[0]))
        bounds = limits_array(self.dofs, self.joint_limits(base[0]))
        run = FrameLoop(self, frames, base, rate, progress, limits=bounds)
        return run.result()


def _known_settings(settings: dict) -> dict:
    unknown = sorted(set(settings) - set(TrackerOptions.names()))
    if unknown:
        raise ArkitTypeError(f"GradientTracker got unknown option(s) {unknown}; "
                             f"the options are {sorted(TrackerOptions.names())}")
    return settings
