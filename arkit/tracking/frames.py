"""Reading video frames (``cv2.VideoCapture``) for the tracker."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .._validate import check_order, check_size
from ..errors import ArkitTypeError, DataFormatError, ShapeError

__all__ = ["read_frames", "video_info"]


def read_frames(source, *, size: tuple[int, int] | None = None, start: int = 0,
                stop: int | None = None) -> tuple[np.ndarray, float]:
    """Greyscale frames of a video file, read with ``cv2.VideoCapture``, and its frame rate.

    Parameters
    ----------
    source : str or Path
        The video file.
    size : (width, height), optional
        Resize every frame to this size (``cv2.INTER_AREA``).
    start, stop : int
        Keep frames ``start .. stop - 1`` (default all).

    Returns
    -------
    frames : (T, H, W) uint8 array
    rate : float
        Frames per second as the file states it (30 if it does not).

    Examples
    --------
    >>> read_frames("no-such-video.mp4")
    Traceback (most recent call last):
    ...
    arkit.errors.DataFormatError: video 'no-such-video.mp4' does not exist
    """
    import cv2  # noqa: PLC0415

    start = check_order(start, "start")
    if stop is not None:
        stop = check_order(stop, "stop")
        if stop <= start:
            raise ShapeError(f"stop ({stop}) must be after start ({start})")
    if size is not None:
        size = check_size(size)
    if not isinstance(source, (str, os.PathLike)):
        raise ArkitTypeError(f"source must be a video file's path, got {type(source).__name__}")
    path = Path(source)
    if not path.is_file():
        raise DataFormatError(f"video {str(path)!r} " + ("is a folder, not a file" if path.is_dir() else "does not exist"))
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
                    grey = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
                frames.append(grey)
            i += 1
    finally:
        cap.release()
    if not frames:
        raise DataFormatError(f"video {str(path)!r} has no readable frames (not a video OpenCV can decode, "
                              "or start is past its end)")
    return np.stack(frames), rate


def video_info(source) -> tuple[int, int, float, int]:
    """The ``(width, height, rate, n_frames)`` of a video file, as ``cv2.VideoCapture`` reports them.

    ``rate`` is 30 if the file does not state it; ``n_frames`` is the container's
    count (it can be approximate for some formats).

    Examples
    --------
    >>> video_info("no-such-video.mp4")
    Traceback (most recent call last):
    ...
    arkit.errors.DataFormatError: video 'no-such-video.mp4' does not exist
    """
    import cv2  # noqa: PLC0415

    path = Path(source)
    if not path.is_file():
        raise DataFormatError(f"video {str(path)!r} does not exist")
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise DataFormatError(f"video {str(path)!r} could not be opened by OpenCV")
        w, h = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
        rate = float(cap.get(cv2.CAP_PROP_FPS)) or 30.0
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    finally:
        cap.release()
    if w <= 0 or h <= 0:
        raise DataFormatError(f"video {str(path)!r} has no readable frames (OpenCV reports size {w}x{h})")
    return w, h, rate, max(n, 0)
