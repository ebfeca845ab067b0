"""Tracking a video file, and drawing the tracked model over its frames."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import check_order
from ..errors import ArkitTypeError, ArkitValueError, DataFormatError, ShapeError
from .body import Body
from .camera import Camera
from .frames import read_frames, video_info
from .render import draw_overlay
from .tracker import GradientTracker, TrackResult

__all__ = ["track_video", "read_video_for", "read_views", "check_seen", "full_poses", "overlay_frame", "write_overlays", "write_overlay_video"]


def track_video(path, body: Body, camera: Camera, initial, *, dofs=None, known: pd.DataFrame | None = None,
                start: int = 0, stop: int | None = None, overlay_dir=None, overlay_every: int = 30,
                progress=None, **options) -> TrackResult:
    """Track the body through a video file.

    The frames are read with ``cv2.VideoCapture``, turned grey, undistorted if the
    camera has lens distortion (:func:`read_views`), and resized to the camera's
    ``size`` (so a 1768x994 video can be tracked at 640x360 with a camera made for
    that size); the aspect ratio must match.

    Parameters
    ----------
    path : str or Path
        The video file.
    body, camera
        The body model and the camera, calibrated for ``camera.size``.
    initial : Series
        The pose in frame ``start`` (see :meth:`GradientTracker.track`).
    dofs : list of (joint, channel), optional
        The tracked DOFs (default ``body.dofs``).
    known : DataFrame, optional
        Per-frame values of untracked DOFs, one row per frame from ``start``.
    start, stop : int
        The frames to track (``start .. stop - 1``).
    overlay_dir : str or Path, optional
        If given, every ``overlay_every``-th frame is written there as a PNG with
        the model drawn over it (green: tracked segments, red: the others -- predicted, lost or
        unobservable).
    progress : callable, optional
        ``progress(done, total)`` after each tracked frame (see :meth:`GradientTracker.track`).
    **options
        Passed on to :class:`GradientTracker`.

    Returns
    -------
    TrackResult
        Its index starts at zero at frame ``start``.
    """
    if not isinstance(camera, Camera):
        raise ArkitTypeError(f"camera must be an arkit.tracking.Camera, got {type(camera).__name__}")
    (frames,), (camera,), rate = read_views([path], [camera], start=start, stop=stop)  # undistorted if need be
    tracker = GradientTracker(body, camera, dofs=dofs, **options)
    result = tracker.track(frames, initial, known=known, frame_rate=rate, progress=progress)
    if overlay_dir is not None:
        poses = full_poses(body, initial, known, result)
        write_overlays(frames, body, poses, camera, overlay_dir, every=overlay_every, result=result,
                       first_frame=start)
    return result


def read_video_for(path, camera: Camera, *, start: int = 0, stop: int | None = None) -> tuple[np.ndarray, float]:
    """The frames of a video resized to ``camera.size`` (same aspect ratio required), and its rate."""
    if not isinstance(camera, Camera):
        raise ArkitTypeError(f"camera must be an arkit.tracking.Camera, got {type(camera).__name__}")
    w, h, _, _ = video_info(path)
    if camera.distorted and camera.size != (w, h):
        raise ShapeError(f"the video is {w}x{h} but the camera has lens distortion calibrated for "
                         f"{'an unknown size' if camera.size is None else '%dx%d' % camera.size}; "
                         "use read_views, which undoes the distortion at the calibrated size")
    if camera.size is None or camera.size == (w, h):
        return read_frames(path, start=start, stop=stop)
    cw, ch = camera.size
    if abs(w / h - cw / ch) > 0.01 * (w / h):
        raise ShapeError(f"the video is {w}x{h} but the camera is for {cw}x{ch}, another aspect ratio; "
                         "make the camera for the video's shape")
    return read_frames(path, size=camera.size, start=start, stop=stop)


def full_poses(body: Body, initial, known: pd.DataFrame | None, result: TrackResult) -> pd.DataFrame:
    """Every channel per frame: ``initial``, overridden by ``known``, and by the tracked DOFs.

    Examples
    --------
    >>> body = Body.human()
    >>> angles = pd.DataFrame({("RightLeg", "Xrotation"): [10.0, 12.0]})
    >>> status = pd.DataFrame({("RightLeg", "Xrotation"): ["tracked", "tracked"]})
    >>> result = TrackResult(angles, status, angles * 0, pd.DataFrame(index=angles.index))
    >>> full_poses(body, body.rest_pose(), None, result)[("RightLeg", "Xrotation")].tolist()
    [10.0, 12.0]
    """
    base = pd.DataFrame([body.vector(initial, "initial")] * len(result.angles), index=result.angles.index,
                        columns=pd.MultiIndex.from_tuples(body.channels, names=["joint", "channel"]))
    if known is not None:
        for col in known.columns:
            if tuple(col) in base.columns:
                base[tuple(col)] = known[col].to_numpy(dtype=float)[:len(base)]
    for col in result.angles.columns:
        base[tuple(col)] = result.angles[col].to_numpy()
    return base


def _predicted_segments(body: Body, result: TrackResult | None, i: int) -> list[str]:
    if result is None:
        return []
    hidden = {d[0] for d in result.status.columns if result.status[d].iloc[i] != "tracked"}
    return [s for s in body.segments if s in hidden]


def overlay_frame(frame: np.ndarray, body: Body, pose, camera: Camera, predicted=()) -> np.ndarray:
    """One frame (BGR copy) with the model's outlines: green, and red for the ``predicted`` segments.

    Examples
    --------
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> image = overlay_frame(np.zeros((120, 160), np.uint8), body, body.rest_pose(), cam, ["RightLeg"])
    >>> image.shape, bool((image[..., 2] > 0).any()), bool((image[..., 1] > 0).any())
    ((120, 160, 3), True, True)
    """
    image = draw_overlay(frame, body, pose, camera)
    if len(predicted):
        image = draw_overlay(image, body, pose, camera, segments=list(predicted), color=(0, 0, 255))
    return image


def write_overlays(frames: np.ndarray, body: Body, poses: pd.DataFrame, camera: Camera, directory, *,
                   every: int = 30, result: TrackResult | None = None, first_frame: int = 0,
                   prefix: str = "frame") -> list[Path]:
    """Write every ``every``-th frame with the model's outline drawn over it, as PNG files.

    Segments with a DOF that is not ``tracked`` in that frame (``predicted``, ``lost`` or
    ``unobservable`` per ``result.status``) are drawn in red, the others in green. Returns the paths written.
    """
    import cv2  # noqa: PLC0415

    every = check_order(every, "every", minimum=1)
    out = Path(directory)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ArkitValueError(f"{out}: cannot write overlays there ({exc.strerror or exc})") from None
    written = []
    for i in range(0, len(frames), every):
        image = overlay_frame(frames[i], body, poses.iloc[i], camera, _predicted_segments(body, result, i))
        path = out / f"{prefix}_{first_frame + i:04d}.png"
        if not cv2.imwrite(str(path), image):  # OpenCV reports a failed write only by its return value
            raise ArkitValueError(f"{path}: OpenCV could not write the image")
        written.append(path)
    return written


def write_overlay_video(frames: np.ndarray, body: Body, poses: pd.DataFrame, camera: Camera, path, *,
                        rate: float = 30.0, result: TrackResult | None = None) -> Path:
    """Write every frame with the model drawn over it as a video (``cv2.VideoWriter``).

    The codec follows the extension: ``.mp4`` is MPEG-4 part 2 (``mp4v``), ``.avi``
    Motion JPEG. Colours as in :func:`write_overlays`.
    """
    import cv2  # noqa: PLC0415

    path = Path(path)
    codecs = {".mp4": "mp4v", ".avi": "MJPG"}
    if path.suffix.lower() not in codecs:
        raise ArkitValueError(f"overlay video {path.name!r}: the extension must be .mp4 or .avi")
    h, w = frames.shape[1:3]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*codecs[path.suffix.lower()]), float(rate), (w, h))
    try:
        if not writer.isOpened():
            raise DataFormatError(f"OpenCV cannot write the video {str(path)!r} (codec "
                                  f"{codecs[path.suffix.lower()]})")
        for i in range(len(frames)):
            writer.write(overlay_frame(frames[i], body, poses.iloc[i], camera, _predicted_segments(body, result, i)))
    finally:
        writer.release()
    return path


def read_views(paths, cameras, *, scale: float = 1.0, start: int = 0,
               stop: int | None = None) -> tuple[list[np.ndarray], list[Camera], float]:
    """The frames of several synchronised videos, ready for the tracker, and their cameras.

    Each video is checked against its camera, resized to ``scale`` times the camera's
    size (a 1768x994 video with a camera made for 640x360 is tracked at 640x360), and undistorted when the camera has lens distortion (``cv2.remap``), so
    the returned cameras are pinholes whose frames match them exactly.

    Parameters
    ----------
    paths : list of str or Path
        One video per camera, in the cameras' order.
    cameras : list of Camera
        Their calibrated cameras. A camera without a size is for its video's size.
    scale : float
        Resize factor of the frames (0.5 halves width and height).
    start, stop : int
        The frames read (``start .. stop - 1``).

    Returns
    -------
    frames : list of (T, H, W) uint8 arrays
    cameras : list of Camera
        The cameras of those frames (scaled, without distortion).
    rate : float
        The frame rate (of the first video).

    Raises
    ------
    arkit.errors.ShapeError
        Cameras and videos of different counts, videos of different lengths or rates,
        a video whose size does not fit its camera (another aspect ratio, or any
        other size for a camera with distortion: its coefficients belong to the
        calibrated size).
    """
    import cv2  # noqa: PLC0415

    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    cameras = [cameras] if isinstance(cameras, Camera) else list(cameras)
    if not all(isinstance(c, Camera) for c in cameras):
        raise ArkitTypeError("cameras must be arkit.tracking.Camera objects")
    if len(paths) != len(cameras):
        raise ShapeError(f"{len(paths)} video(s) but {len(cameras)} camera(s) in the calibration; give one video "
                         "per camera, in the calibration's order")
    scale = float(scale)
    infos = [video_info(p) for p in paths]
    counts = [info[3] for info in infos]
    if len(set(counts)) > 1:
        listing = ", ".join(f"{Path(p).name}: {n}" for p, n in zip(paths, counts))
        raise ShapeError(f"the videos have different lengths ({listing} frames); synchronised cameras must "
                         "give the same number of frames (trim them to a common start and end)")
    rates = [info[2] for info in infos]
    if max(rates) - min(rates) > 0.01 * max(rates):
        raise ShapeError(f"the videos have different frame rates {rates}; they must be synchronised")
    frames, out = [], []
    for path, cam, (w, h, _, _) in zip(paths, cameras, infos):
        label = Path(path).name
        if cam.size is None:
            if cam.distorted:
                raise ShapeError(f"{label}: the camera has lens distortion but no image size; its coefficients "
                                 "only hold for the size it was calibrated at")
            cam = replace(cam, size=(w, h))
        if cam.distorted and cam.size != (w, h):
            raise ShapeError(f"{label} is {w}x{h} but its camera {cam.name or ''} has lens distortion calibrated "
                             f"for {cam.size[0]}x{cam.size[1]}; use the video at its calibrated size (arkit scales "
                             "both with --scale)")
        if abs(w / h - cam.size[0] / cam.size[1]) > 0.01 * (w / h):
            raise ShapeError(f"{label} is {w}x{h} but its camera is for {cam.size[0]}x{cam.size[1]}, another "
                             "aspect ratio")
        target = cam.scaled(scale) if scale != 1.0 else cam  # frames at scale x the camera's size
        clip, rate = read_frames(path, start=start, stop=stop)
        if target.distorted:  # then cam.size is the video's
            mx, my = cam.undistortion_maps()
            clip = np.stack([cv2.remap(f, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE) for f in clip])
        if target.size != (w, h):
            clip = np.stack([cv2.resize(f, target.size, interpolation=cv2.INTER_AREA) for f in clip])
        frames.append(clip)
        out.append(target.pinhole() if target.distorted else target)
    lengths = {len(f) for f in frames}
    if len(lengths) > 1:  # a container that misreports its frame count
        raise ShapeError(f"the videos gave different numbers of frames {sorted(lengths)} from frame {start}")
    return frames, out, float(rates[0])


def check_seen(body: Body, pose, cameras) -> None:
    """Raise if no camera sees any of ``body``'s points at ``pose`` (a body out of every view).

    Examples
    --------
    >>> body = Body.human()
    >>> away = Camera.look_at([0, 1, 10], [0, 1, 20], f=300, size=(320, 240))  # looking the other way
    >>> check_seen(body, body.rest_pose(), [away])
    Traceback (most recent call last):
    ...
    arkit.errors.ArkitValueError: no camera sees the body at its initial pose (none of its points projects into any of the 1 view(s)); check the calibration's units and the pose's position
    """
    p = body.points(body.vector(pose, "initial pose"))
    for cam in cameras:
        uv, z = cam.project(p, depth=True)
        w, h = cam.size if cam.size is not None else (2 * cam.cx + 1, 2 * cam.cy + 1)
        inside = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
        if inside.any():
            return
    raise ArkitValueError(f"no camera sees the body at its initial pose (none of its points projects into any of "
                          f"the {len(cameras)} view(s)); check the calibration's units and the pose's position")
