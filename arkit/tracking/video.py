"""Tracking a video file, and drawing the tracked model over its frames."""

from __future__ import annotations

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

__all__ = ["track_video", "read_video_for", "full_poses", "overlay_frame", "write_overlays", "write_overlay_video"]


def track_video(path, body: Body, camera: Camera, initial, *, dofs=None, known: pd.DataFrame | None = None,
                start: int = 0, stop: int | None = None, overlay_dir=None, overlay_every: int = 30,
                progress=None, **options) -> TrackResult:
    """Track the body through a video file.

    The frames are read with ``cv2.VideoCapture``, turned grey and resized to the
    camera's ``size`` (so a 1768x994 video can be tracked at 640x360 with a camera
    made for that size); the aspect ratio must match.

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
        the model drawn over it (green: tracked segments, red: predicted).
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
    frames, rate = read_video_for(path, camera, start=start, stop=stop)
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
    hidden = {d[0] for d in result.status.columns if result.status[d].iloc[i] == "predicted"}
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

    Segments whose DOFs are predicted in that frame (per ``result.status``) are
    drawn in red, the others in green. Returns the paths written.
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
