"""A pose initialiser: the body's first pose from foreground silhouettes and image edges, in every view.

The tracker (eqs. (1)-(4)) needs a starting pose close to the truth. This module
finds one for static, calibrated cameras without a human in the loop:

1. **Foreground.** The background of each static camera is the per-pixel median
   over the clip (a moving person is at any pixel for less than half the frames);
   the foreground of a frame is where it differs from the background by more than a
   threshold set from the frame's own noise (median absolute difference), cleaned by
   a morphological opening and closing.
2. **Edges.** ``cv2.Canny`` edges inside the (dilated) foreground, and their
   distance transform: the chamfer distance of a model outline point is the
   distance transform at its pixel.
3. **Model silhouette.** Every segment's ellipsoid projects to an ellipse
   (:meth:`Camera.project_ellipsoids`), drawn filled at a coarse working resolution.
4. **Cost.** Over the views, ``1 - IoU`` of the model's and the foreground's
   silhouettes inside a window around the model, plus ``edge_weight`` times the mean
   chamfer distance of the outline points in units of the body's image height.
5. **Search.** Coarse to fine: the root's ground position by a grid of candidates
   (the best candidate, or the one nearest ``near``); heading and a global body
   scale by a grid; then each limb's main angles (shoulder flexion and abduction,
   elbow, hip flexion and abduction, knee) by coordinate search, twice; finally a
   joint Nelder-Mead refinement. When the body moves over the first frames, the
   heading is taken from its direction of motion (people walk forwards), which settles
   the front/back ambiguity of silhouettes.

The world's vertical is the cameras' mean "up" (image -y), so the cameras need only
stand roughly upright; the body's own up is +y (BVH). The floor is the plane of height 0
along that vertical, and the body's lengths must be in the cameras' world units (the
built-in human is in metres); the global scale searched is only a few per cent either way.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._validate import check_order, check_positive
from ..errors import ArkitTypeError, ArkitValueError, ShapeError
from .body import Body, Shape
from .camera import Camera
from .silhouette import _draw_model, _Objective, _Views, _working_views, foreground_masks  # noqa: F401 (foreground_masks is public here too)

__all__ = ["InitialPose", "initial_pose", "foreground_masks", "scale_body", "world_up"]


@dataclass(frozen=True, eq=False)
class InitialPose:
    """What :func:`initial_pose` found.

    Attributes
    ----------
    pose : Series
        Every channel of ``body`` on (joint, channel), for the scaled body.
    scale : float
        The global body scale (1 is the body as given).
    body : Body
        The body scaled by ``scale`` (:func:`scale_body`).
    iou : tuple of float
        The silhouette IoU of the model and the foreground per view, at the end.
    cost : float
        The final cost (see the module description).
    seconds : float
        Time taken.
    """

    pose: pd.Series
    scale: float
    body: Body
    iou: tuple
    cost: float
    seconds: float
    evaluations: int = 0
    notes: tuple = field(default_factory=tuple)

    def summary(self) -> str:
        ious = ", ".join(f"{v:.2f}" for v in self.iou)
        return (f"initial pose: scale {self.scale:.3f}, silhouette IoU per view [{ious}], cost {self.cost:.3f}, "
                f"{self.evaluations} evaluations in {self.seconds:.2f} s")

    def __repr__(self) -> str:
        return f"InitialPose(scale={self.scale:.3f}, iou={[round(v, 2) for v in self.iou]}, cost={self.cost:.3f})"


def scale_body(body: Body, factor: float) -> Body:
    """The same body with every length (bone offsets, shapes, point spacing) times ``factor``.

    Examples
    --------
    >>> big = scale_body(Body.human(), 1.1)
    >>> round(big.height / Body.human().height, 6)
    1.1
    """
    if not isinstance(body, Body):
        raise ArkitTypeError(f"body must be an arkit.tracking.Body, got {type(body).__name__}")
    s = check_positive(factor, "factor", strict=True)
    joints = [(name, None if p < 0 else int(p), tuple(np.asarray(off, float) * s), chans)
              for name, p, off, chans in zip(body.names, body.parents, body.offsets, body.joint_channels)]
    shapes = [Shape(sh.joint, tuple(np.multiply(sh.start, s)), tuple(np.multiply(sh.end, s)), sh.lateral * s,
                    sh.depth * s, sh.overlap) for sh in body.shapes]
    return Body(joints, shapes=shapes, dofs=body.dofs, spacing=body.spacing * s, lateral=body.lateral)


def world_up(cameras) -> np.ndarray:
    """The world's vertical, as the unit mean of the cameras' image-up directions (``-R[1]``).

    Examples
    --------
    >>> cam = Camera.look_at([-5, 1, 0], [0, 1, 0], f=300, size=(320, 240))
    >>> world_up([cam]).round(6).tolist()
    [0.0, 1.0, 0.0]
    """
    ups = np.array([-np.asarray(c.R)[1] for c in cameras])
    up = ups.mean(axis=0)
    norm = np.linalg.norm(up)
    if norm < 0.5:
        raise ArkitValueError("the cameras do not agree on which way is up (their image y axes point in "
                              "different directions); give them upright")
    return up / norm


# -- the human's main limb angles: (joint, channel, low, high) in degrees ----------------------
_HUMAN_LIMBS = [
    ("LeftArm", "Xrotation", -120.0, 60.0), ("LeftArm", "Zrotation", 0.0, 100.0),
    ("LeftForeArm", "Xrotation", -140.0, 0.0),
    ("RightArm", "Xrotation", -120.0, 60.0), ("RightArm", "Zrotation", -100.0, 0.0),
    ("RightForeArm", "Xrotation", -140.0, 0.0),
    ("LeftUpLeg", "Xrotation", -80.0, 40.0), ("LeftUpLeg", "Zrotation", -5.0, 30.0),
    ("LeftLeg", "Xrotation", 0.0, 120.0),
    ("RightUpLeg", "Xrotation", -80.0, 40.0), ("RightUpLeg", "Zrotation", -30.0, 5.0),
    ("RightLeg", "Xrotation", 0.0, 120.0),
]


def _up_rotation(up: np.ndarray) -> np.ndarray:
    """A rotation taking the body's +y to the world's ``up`` (the smallest one)."""
    y = np.array([0.0, 1.0, 0.0])
    v = np.cross(y, up)
    c = float(y @ up)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def _root_euler(body: Body, R: np.ndarray) -> dict:
    """The root's rotation channels (degrees) for a rotation matrix, in the root's channel order."""
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    order = [c[0].lower() for c in body.joint_channels[0] if c.endswith("rotation")]
    if len(order) != 3:
        raise ArkitValueError(f"the root {body.names[0]!r} needs three rotation channels to be placed, "
                              f"it has {body.joint_channels[0]}")
    angles = Rotation.from_matrix(R).as_euler("".join(order).upper(), degrees=True)  # intrinsic, R = R1 R2 R3
    return {(body.names[0], f"{a.upper()}rotation"): float(v) for a, v in zip(order, angles)}


def initial_pose(body: Body, cameras, frames, *, frame: int = 0, near=None, guess=None, motion_frames: int = 10,
                 edge_weight: float = 0.5, working_height: int = 160, scales=(0.88, 0.94, 1.0, 1.06, 1.12),
                 limbs=None, refine: int = 200) -> InitialPose:
    """Fit the root pose, a global body scale and the main limb angles to frame ``frame`` of every view.

    Parameters
    ----------
    body : Body
        The body model (its up is +y, as in BVH); :meth:`Body.human` has default limb ranges.
    cameras : Camera or list of Camera
        Calibrated, static cameras, one per clip.
    frames : array or list of arrays
        One clip per camera, (T, H, W) grey or (T, H, W, 3) BGR, at the camera's size
        (or any size with its aspect ratio). The whole clip makes the background.
    frame : int
        The frame to fit.
    near : (3,) array, optional
        A world point near the person to fit (the root's ground position is searched
        around it); default: the best-fitting place in the whole view.
    guess : Series, optional
        A starting pose; default the rest pose with arms slightly away from the body.
    motion_frames : int
        The heading is set by the root's motion from ``frame`` to ``frame + motion_frames``
        when it moved more than a tenth of the body height (0: never).
    edge_weight : float
        Weight of the chamfer (edge) term against the silhouette term.
    working_height : int
        Image height in pixels at which the cost is computed.
    scales : sequence of float
        Body scales tried.
    limbs : list of (joint, channel, low, high), optional
        The limb angles fitted and their ranges (degrees); default the human's
        shoulders, elbows, hips and knees, or none for other bodies.
    refine : int
        Evaluations of the final Nelder-Mead refinement (0: none).

    Returns
    -------
    InitialPose

    Raises
    ------
    arkit.errors.ArkitValueError
        If no view has enough foreground to fit (no camera sees a person).

    Examples
    --------
    >>> from arkit.tracking import render_motion
    >>> body = Body.human()
    >>> truth = body.rest_pose()
    >>> cam = Camera.look_at([0.0, 1.0, -6.0], [0.0, 0.9, 0.0], f=180.0, size=(160, 120))
    >>> walk = pd.DataFrame([body.rest_pose()] * 8)
    >>> walk[("Hips", "Xposition")] = -0.5 + 0.15 * np.arange(8)  # walking along x
    >>> video = render_motion(body, walk, cam, (160, 120))
    >>> found = initial_pose(body, cam, video.frames, refine=0, working_height=120)
    >>> bool(abs(found.pose[("Hips", "Xposition")] + 0.5) < 0.1), min(found.iou) > 0.6
    (True, True)
    """
    t0 = time.perf_counter()
    if not isinstance(body, Body):
        raise ArkitTypeError(f"body must be an arkit.tracking.Body, got {type(body).__name__}")
    cameras = [cameras] if isinstance(cameras, Camera) else list(cameras)
    if not cameras or not all(isinstance(c, Camera) for c in cameras):
        raise ArkitTypeError("cameras must be a Camera or a list of Camera")
    if isinstance(frames, np.ndarray) and len(cameras) == 1:
        frames = [frames]
    frames = [np.asarray(f) for f in frames]
    if len(frames) != len(cameras):
        raise ShapeError(f"{len(cameras)} camera(s) but {len(frames)} clip(s); give one clip per camera")
    lengths = {len(f) for f in frames}
    if len(lengths) != 1:
        raise ShapeError(f"the clips have different lengths {sorted(lengths)}")
    n = lengths.pop()
    frame = check_order(frame, "frame")
    if frame >= n:
        raise ArkitValueError(f"frame {frame} is past the clip's end ({n} frames)")
    motion = bool(motion_frames) and frame + motion_frames < n
    views, *later = _working_views(cameras, frames, [frame] + ([frame + motion_frames] if motion else []),
                                   working_height)
    covered = [float(np.mean(f)) for f in views.fg]
    if max(covered) < 1e-3:
        raise ArkitValueError("no camera sees anyone: the foreground is empty in every view (is the clip static, "
                              "or the person standing still throughout?)")

    ranges = limbs if limbs is not None else ([] if not _is_human(body) else _HUMAN_LIMBS)
    notes = []
    up = world_up(cameras)
    lift = _up_rotation(up)
    base = body.vector(guess, "guess") if guess is not None else _relaxed(body)
    root = body.names[0]
    pos_ids = [body.channels.index((root, f"{a}position")) for a in "XYZ" if (root, f"{a}position") in body.channels]
    if len(pos_ids) != 3:
        raise ArkitValueError(f"the root {root!r} needs X/Y/Zposition channels to be placed")

    eulers: dict = {}

    def pose_at(b: Body, q0, position, heading) -> np.ndarray:
        q = q0.copy()
        if heading not in eulers:
            eulers[heading] = [(b.channels.index(k), v) for k, v in _root_euler(b, lift @ _yaw(heading)).items()]
        for i, value in eulers[heading]:
            q[i] = value
        q[pos_ids] = position
        return q

    # 1. where: the feet of every foreground blob, back-projected on the ground, are candidate places
    rest = body.vector(body.rest_pose())
    hip_height = float(body.joint_positions(rest).iloc[0]["y"] - body.points(rest)[:, 1].min())
    candidates = _foot_points(views, up)
    if near is not None:
        near = np.asarray(near, float).reshape(3)
        candidates.sort(key=lambda g: float(np.linalg.norm((g - near) - up * ((g - near) @ up))))
        candidates = candidates[:3]
    if not candidates:
        raise ArkitValueError("no camera sees anyone: no foreground blob is large enough to be a person")
    e1 = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    objective = _Objective(body, views, 0.0)
    best = None
    for g in candidates:
        c = objective(pose_at(body, base, g + up * hip_height, 0.0))
        if best is None or c < best[0]:
            best = (c, g)
    ground = best[1]
    for step in (0.12 * body.height, 0.06 * body.height, 0.03 * body.height):  # local refinement of the place
        for a in (-step, 0, step):
            for b_ in (-step, 0, step):
                g = ground + a * e1 + b_ * e2
                c = objective(pose_at(body, base, g + up * hip_height, 0.0))
                if c < best[0]:
                    best = (c, g)
        ground = best[1]

    # 2. heading (and the place again) and scale
    full = _Objective(body, views, edge_weight)
    full.evaluations = objective.evaluations
    heading_grid = np.arange(0.0, 360.0, 30.0)
    best = None
    for s in scales:
        b = scale_body(body, s) if s != 1.0 else body
        full.body = b
        h = hip_height * s
        for heading in heading_grid:
            c = full(pose_at(b, base, ground + up * h, heading))
            if best is None or c < best[0]:
                best = (c, s, heading)
    _, scale, heading = best
    if motion:
        moved = _place(body, later[0], base, pose_at, ground, up, hip_height, e1, e2, body.height / 2)
        step = moved - ground
        if np.linalg.norm(step) > 0.1 * body.height:
            heading = float(np.degrees(np.arctan2(step @ _forward_axis(lift, 90.0), step @ _forward_axis(lift, 0.0))))
            notes.append("heading from the direction of motion")
    body_s = scale_body(body, scale) if scale != 1.0 else body
    full.body = body_s
    q = pose_at(body_s, base, ground + up * hip_height * scale, heading)
    for dh in (-20.0, -10.0, 10.0, 20.0):
        trial = pose_at(body_s, base, ground + up * hip_height * scale, heading + dh)
        if full(trial) < full(q):
            q, heading = trial, heading + dh

    # 3. limbs, one angle at a time, twice (coarse then fine)
    ids = [(body_s.channels.index((j, c)), lo, hi) for j, c, lo, hi in ranges if (j, c) in body_s.channels]
    current = full(q)
    for grid in (7, 5):
        for i, lo, hi in ids:
            width = (hi - lo) if grid == 7 else (hi - lo) / 4
            centre_v = (lo + hi) / 2 if grid == 7 else q[i]
            for value in np.clip(np.linspace(centre_v - width / 2, centre_v + width / 2, grid), lo, hi):
                trial = q.copy()
                trial[i] = value
                c = full(trial)
                if c < current:
                    q, current = trial, c
    # and the root position along the ground and up, finely
    for i in pos_ids:
        for d in (-0.04, 0.04, -0.02, 0.02):
            trial = q.copy()
            trial[i] += d * body.height
            c = full(trial)
            if c < current:
                q, current = trial, c

    # 4. everything together
    if refine:
        from scipy.optimize import minimize  # noqa: PLC0415

        free = pos_ids + [i for i, _, _ in ids]
        lo = np.array([q[i] - 0.1 * body.height if i in pos_ids else dict((k, a) for k, a, _ in ids)[i] for i in free])
        hi = np.array([q[i] + 0.1 * body.height if i in pos_ids else dict((k, b) for k, _, b in ids)[i] for i in free])
        scale_vec = np.array([0.02 * body.height if i in pos_ids else 8.0 for i in free])

        def f(x):
            trial = q.copy()
            trial[free] = np.clip(q[free] + x * scale_vec, lo, hi)
            return full(trial)

        res = minimize(f, np.zeros(len(free)), method="Nelder-Mead",
                       options={"maxfev": refine, "xatol": 0.05, "fatol": 1e-4, "initial_simplex": None})
        if res.fun < current:
            q[free] = np.clip(q[free] + res.x * scale_vec, lo, hi)
            current = float(res.fun)
    cost, ious = full(q, details=True)
    index = pd.MultiIndex.from_tuples(body_s.channels, names=["joint", "channel"])
    return InitialPose(pd.Series(q, index=index, name="initial"), float(scale), body_s, tuple(float(v) for v in ious), float(cost),
                       time.perf_counter() - t0, full.evaluations, tuple(notes))


def _is_human(body: Body) -> bool:
    return all((j, c) in body.channels for j, c, _, _ in _HUMAN_LIMBS)


def _relaxed(body: Body) -> np.ndarray:
    """The rest pose, with the human's arms 15 degrees away from the body (as people stand)."""
    q = body.vector(body.rest_pose())
    for joint, sign in (("LeftArm", 1.0), ("RightArm", -1.0)):
        if (joint, "Zrotation") in body.channels:
            q[body.channels.index((joint, "Zrotation"))] = 15.0 * sign
    return q


def _yaw(degrees: float) -> np.ndarray:
    a = np.radians(degrees)
    return np.array([[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]])


def _forward_axis(lift: np.ndarray, heading: float) -> np.ndarray:
    """The world direction the body faces (its +z) at a heading."""
    return lift @ _yaw(heading) @ np.array([0.0, 0.0, 1.0])


def _foot_points(views: _Views, up: np.ndarray, min_fraction: float = 0.002) -> list[np.ndarray]:
    """Ground points (height 0 along ``up``) below each large foreground blob of each view."""
    import cv2  # noqa: PLC0415

    out = []
    for cam, mask in zip(views.cameras, views.masks):
        count, labels, stats, _ = cv2.connectedComponentsWithStats((mask > 0).astype(np.uint8))
        for k in range(1, count):
            if stats[k, cv2.CC_STAT_AREA] < min_fraction * mask.size:
                continue
            ys, xs = np.nonzero(labels == k)
            low = ys >= np.percentile(ys, 95)
            u, v = float(np.median(xs[low])), float(ys.max())
            d = cam.rays(np.array([u]), np.array([v]))[0]
            denom = float(d @ up)
            if abs(denom) < 1e-9:
                continue
            s = -float(cam.center @ up) / denom
            if s > 0:  # the ray meets the ground in front of the camera
                out.append(cam.center + s * d)
    return out


def _view_centre(cameras, up) -> np.ndarray:
    """Where the cameras' optical axes pass closest to each other (or the one camera's axis at 4 m)."""
    if len(cameras) == 1:
        c = cameras[0]
        return c.center + 4.0 * np.asarray(c.R)[2]
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for c in cameras:
        d = np.asarray(c.R)[2]
        P = np.eye(3) - np.outer(d, d)
        A += P
        b += P @ c.center
    return np.linalg.lstsq(A, b, rcond=None)[0]


def _place(body, views, base, pose_at, ground, up, hip_height, e1, e2, radius) -> np.ndarray:
    """The ground position, near ``ground``, where the upright model fits ``views`` best."""
    objective = _Objective(body, views, 0.0)
    best = None
    for a in np.linspace(-radius, radius, 9):
        for b in np.linspace(-radius, radius, 9):
            g = ground + a * e1 + b * e2
            c = objective(pose_at(body, base, g + up * hip_height, 0.0))
            if best is None or c < best[0]:
                best = (c, g)
    return best[1]
