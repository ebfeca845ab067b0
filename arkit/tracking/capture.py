"""Capture range that follows the motion: how coarse each frame's solve must start, per segment.

The gradient solve of eq. (1) is a local method: it converges from a start whose
image is within a few pixels (``basin``) of the truth on the level it works on,
and a level ``L`` of the Gaussian pyramid widens that by ``2**L``. A segment's
start is off by about as much as it moves in one frame (the constant-velocity
start misses by the change of velocity, the held one by the velocity itself), so
its coarsest level is the one whose basin covers its predicted image
displacement: ``ceil(log2(displacement / basin))``. A limb that barely moves is
solved on the fine levels alone, a fast one starts coarser, and the frame's
pyramid is as deep as its fastest segment needs.
"""

from __future__ import annotations

import numpy as np

from .body import Body
from .camera import Camera

__all__ = ["segment_displacement", "start_levels"]


def segment_displacement(body: Body, q_from: np.ndarray, q_to: np.ndarray, camera: Camera,
                         points: np.ndarray) -> np.ndarray:
    """Per segment, the largest image displacement (pixels) of its ``points`` from ``q_from`` to ``q_to``.

    Segments without points in ``points`` get 0.

    Examples
    --------
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (320, 240))
    >>> q0 = body.vector(body.rest_pose()); q1 = q0.copy()
    >>> q1[body.channel_index(("RightLeg", "Xrotation"))] = 30.0
    >>> d = segment_displacement(body, q0, q1, cam, np.arange(len(body.point_segments)))
    >>> segs = list(body.segments)
    >>> bool(d[segs.index("RightLeg")] > 10), float(d[segs.index("Head")])
    (True, 0.0)
    """
    idx = np.asarray(points, dtype=int)
    out = np.zeros(len(body.segments))
    if idx.size == 0:
        return out
    a = camera.project(body.surface(q_from)[0][idx])
    b = camera.project(body.surface(q_to)[0][idx])
    d = np.linalg.norm(b - a, axis=1)
    d = np.where(np.isfinite(d), d, 0.0)
    np.maximum.at(out, body.point_segment_index[idx], d)
    return out


def start_levels(displacement: np.ndarray, radius_px: np.ndarray, *, basin: float, levels: int,
                 min_levels: int = 1, min_radius: float = 0.5) -> tuple[int, np.ndarray, np.ndarray]:
    """The pyramid depth of a frame, and per segment the levels it is solved on.

    Parameters
    ----------
    displacement : (S,) array
        Predicted image displacement of each segment (pixels of level 0).
    radius_px : (S,) array
        Each segment's radius in pixels of level 0 (its motion takes it to no level
        where it is thinner than ``min_radius`` pixels).
    basin : float
        The displacement (level-0 pixels) a solve on level 0 still captures.
    levels : int
        The most levels there are.
    min_levels : int
        The fewest levels a frame uses (every segment is solved on them, as far as
        its size allows).

    Returns
    -------
    n_levels : int
    start : (S,) int array
        Coarsest level per segment: ``max(need, min_levels - 1)``.
    need : (S,) int array
        The coarsest level its motion needs, ``ceil(log2(displacement / basin))``.

    Examples
    --------
    >>> n, start, need = start_levels(np.array([1.0, 5.0, 20.0]), np.array([8.0, 8.0, 8.0]), basin=3.0,
    ...                               levels=4, min_levels=2)
    >>> n, start.tolist(), need.tolist()
    (4, [1, 1, 3], [0, 1, 3])
    """
    d = np.maximum(np.asarray(displacement, float), 1e-9)
    need = np.ceil(np.log2(np.maximum(d / basin, 1.0))).astype(int)
    thin = np.floor(np.log2(np.maximum(np.asarray(radius_px, float) / min_radius, 1.0))).astype(int)
    need = np.clip(np.minimum(need, thin), 0, levels - 1)
    floor = min(min_levels, levels) - 1
    n_levels = int(max(need.max(initial=0), floor) + 1)
    return n_levels, np.maximum(need, floor), need
