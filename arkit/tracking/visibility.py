"""Which sample points a camera sees: facing it, inside the image and not covered by another segment.

A point is used in eq. (1) only where the model says it is seen. Visibility is
decided on the model itself: its normal must face the camera (a cosine above
``min_facing`` with the line of sight, which drops the limbs' rims), its image
must fall inside the frame, and the z-buffered segment label at that pixel
(:func:`arkit.tracking.render.segment_map`) must be its own segment.
"""

from __future__ import annotations

import numpy as np

from .body import Body
from .camera import Camera
from .render import _segment_map

__all__ = ["visible_points", "segment_orientations", "cover_edges"]


def visible_points(body: Body, q: np.ndarray, camera: Camera, shape: tuple[int, int], *,
                   candidates: np.ndarray | None = None, min_facing: float = 0.3, labels: np.ndarray | None = None):
    """A boolean mask over the body's sample points: seen by ``camera`` at pose ``q``.

    Parameters
    ----------
    body : Body
    q : ndarray
        The pose, every channel.
    camera : Camera
    shape : (height, width)
        The image size.
    candidates : bool array, optional
        Only these points are tested (the others are reported unseen).
    min_facing : float
        Smallest cosine between a point's normal and its line of sight.
    labels : (height, width) int array, optional
        The model's segment map at ``q`` (:func:`arkit.tracking.render.segment_map`), if already made.

    Examples
    --------
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120), side="right")
    >>> seen = visible_points(body, body.vector(body.rest_pose()), cam, (120, 160))
    >>> segs = body.point_segments
    >>> bool(seen[segs == "RightArm"].any()), bool(seen[segs == "LeftArm"].sum() < seen[segs == "RightArm"].sum())
    (True, True)
    """
    h, w = shape
    n_all = len(body.local_points)
    idx = np.arange(n_all) if candidates is None else np.flatnonzero(candidates)
    p, n = body.surface(q) if candidates is None else body.surface_of(q, idx)
    view = camera.center - p
    facing = np.einsum("ij,ij->i", n, view) > min_facing * np.linalg.norm(view, axis=1)
    uv = camera.project(p)
    u = np.rint(uv[:, 0])
    v = np.rint(uv[:, 1])
    inside = np.isfinite(u) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    lab = np.full(len(p), -2)
    ui, vi = u[inside].astype(int), v[inside].astype(int)
    if labels is None and ui.size:
        # only the pixels the candidates fall on are needed: the segment map of their bounding box
        window = (int(ui.min()), int(vi.min()), int(ui.max()) + 1, int(vi.max()) + 1)
        Rg, pg, _ = body.kinematics(q)
        lab[inside] = _segment_map(body, Rg, pg, camera, int(w), int(h), window)[vi - window[1], ui - window[0]]
    elif ui.size:
        lab[inside] = labels[vi, ui]
    out = np.zeros(n_all, dtype=bool)
    out[idx] = facing & inside & (lab == body.point_segment_index[idx])
    return out


def segment_orientations(body: Body, q: np.ndarray, camera: Camera) -> np.ndarray:
    """Every segment's rotation in the camera's coordinates (S, 3, 3) at pose ``q``.

    Examples
    --------
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> segment_orientations(body, body.vector(body.rest_pose()), cam).shape == (len(body.segments), 3, 3)
    True
    """
    Rg, _ = body.transforms(q)
    return camera.R @ Rg[body.segment_joints]


def cover_edges(labels: np.ndarray, *, reach: float | None = None) -> np.ndarray:
    """Distance (pixels) of every pixel to the nearest edge where one segment covers another.

    ``labels`` is a segment map (-1 for background). Edges between a segment and
    the background are not counted: only those between two segments, where a
    blurred image mixes the near limb with the far one. With ``reach``, only the
    distances up to ``reach`` pixels are wanted: the transform runs on the bounding box
    of the segments' pixels widened by ``reach``, at a fraction of the cost, and the
    pixels outside it (all farther than ``reach`` from any edge) read inf. Its distances
    are the exact square roots of whole squared distances (OpenCV's full transform is a
    float32 step off them on some image sizes, not on 320x240).

    Examples
    --------
    >>> lab = np.full((5, 11), -1); lab[:, 2:6] = 0; lab[:, 4:6] = 1
    >>> cover_edges(lab)[2].round(1).tolist()
    [3.0, 2.0, 1.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    >>> cover_edges(lab, reach=1)[2].round(1).tolist()
    [3.0, 2.0, 1.0, 0.0, 0.0, 1.0, 2.0, 3.0, inf, inf, inf]
    """
    import cv2  # noqa: PLC0415 (arkit.tracking needs OpenCV; imported where used)

    labels = np.asarray(labels)
    out = None
    if reach is not None:
        u, v, w, h = cv2.boundingRect((labels >= 0).astype(np.uint8))  # of the nonzero pixels
        out = np.full(labels.shape, np.inf, dtype=np.float32)
        if w == 0 or h == 0:
            return out
        pad = int(np.ceil(max(float(reach), 0.0))) + 1  # every segment-segment edge is in the box
        box = (slice(max(v - pad, 0), v + h + pad), slice(max(u - pad, 0), u + w + pad))
        labels = labels[box]
    edge = np.zeros(labels.shape, dtype=bool)
    a, b = labels[:, :-1], labels[:, 1:]
    e = (a != b) & (a >= 0) & (b >= 0)
    edge[:, :-1] |= e
    edge[:, 1:] |= e
    a, b = labels[:-1], labels[1:]
    e = (a != b) & (a >= 0) & (b >= 0)
    edge[:-1] |= e
    edge[1:] |= e
    if not edge.any():
        return np.full(labels.shape, np.inf, dtype=np.float32) if out is None else out
    dist = cv2.distanceTransform((~edge).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    if out is None:
        return dist
    # the exact transform's values are square roots of whole squared distances; OpenCV rounds some a
    # float32 step apart, depending on the image size: taken back to those whole numbers
    out[box] = np.sqrt(np.rint(dist.astype(np.float64) ** 2)).astype(np.float32)
    return out
