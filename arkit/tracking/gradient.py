"""The spatio-temporal gradient solve: eq. (1) with ``v = J q_dot``, stacked and robustly solved.

For a body point at camera coordinates ``(X, Y, Z)``, moving with velocity
``v = J q_dot`` (eq. (3)), brightness constancy under perspective projection
gives one linear equation per point (eq. (1)),

    (f Ex / Z) vx + (f Ey / Z) vy - (x Ex + y Ey) f vz / Z + Et = 0,

with ``(x, y) = (X / Z, Y / Z)`` and ``v`` in camera coordinates. Written for
every visible sample point it is an overdetermined linear system in ``q_dot``.
Here the system is solved by iteratively reweighted least squares (Huber or
Tukey weights, so that outlier pixels count less) and iterated Gauss-Newton
style: after each step the points are re-projected ("re-warped") at the new pose
and ``Et`` becomes the remaining brightness difference. The iteration runs
coarse to fine on a Gaussian pyramid, and every camera's rows stack into the
same normal equations, so several calibrated views are solved together.

Brightness differences are taken against *templates*: the same points' grey
levels in the previous frame (the temporal difference of eq. (1)) and, to keep
the track from drifting, in an appearance the tracker remembers per point.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import cv2
import numpy as np

from .._validate import check_option
from ..errors import ArkitValueError
from .body import Body
from .camera import Camera

__all__ = ["Pyramid", "build_pyramid", "level_cameras", "sample", "robust_weights", "ViewTerms", "SolveResult", "covariance_diag",
           "gauss_newton", "LOSSES"]

LOSSES = ("huber", "tukey", "l2")
#: Margin (pixels of a level) around an edge where one segment covers another inside which a point
#: gives no rows on the levels above 0. A row's image footprint there is about 3 pixels (bilinear
#: sample, Scharr stencil, pyramid blur), but 3 was measured worse than 1.5 over the synthetic suite
#: (docs/tracker.md): it fixed the far leg of some walks and lost the two-camera forearm and waves.
COVER_MARGIN = 1.5


@dataclass(frozen=True, eq=False)
class Pyramid:
    """One frame of one camera: per level a float32 (h, w, 3) image of (I, Ex, Ey) and its camera."""

    images: list
    cameras: list

    @property
    def levels(self) -> int:
        return len(self.images)


def build_pyramid(frame: np.ndarray, camera: Camera, levels: int = 3, sigma: float = 1.0,
                  operator: str = "scharr") -> Pyramid:
    """The Gaussian pyramid of a greyscale frame with OpenCV spatial gradients at every level.

    Level 0 is the frame smoothed by a Gaussian of ``sigma`` pixels; each further
    level is ``cv2.pyrDown`` of the previous one (smoothed again). ``Ex, Ey`` are
    the Scharr (or Sobel) derivatives in grey levels per pixel of that level.

    Examples
    --------
    >>> import numpy as np
    >>> from arkit.tracking import Camera
    >>> ramp = np.tile(np.arange(64, dtype=np.uint8) * 2, (48, 1))
    >>> pyr = build_pyramid(ramp, Camera(50.0, 31.5, 23.5), levels=2)
    >>> round(float(pyr.images[0][24, 32, 1]), 3), round(float(pyr.images[1][12, 16, 1]), 3)
    (2.0, 4.0)
    """
    operator = check_option(operator, "operator", ("scharr", "sobel"))
    image = np.asarray(frame, dtype=np.float32)
    images = []
    cameras = level_cameras(camera, levels)
    for level in range(levels):
        if level > 0:
            image = cv2.pyrDown(image)  # pixel i of the result is centred on pixel 2i of its source
        smooth = cv2.GaussianBlur(image, (0, 0), sigma) if sigma > 0 else image
        if operator == "scharr":
            ex = cv2.Scharr(smooth, cv2.CV_32F, 1, 0, scale=1.0 / 32.0, borderType=cv2.BORDER_REPLICATE)
            ey = cv2.Scharr(smooth, cv2.CV_32F, 0, 1, scale=1.0 / 32.0, borderType=cv2.BORDER_REPLICATE)
        else:
            ex = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / 8.0, borderType=cv2.BORDER_REPLICATE)
            ey = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / 8.0, borderType=cv2.BORDER_REPLICATE)
        images.append(cv2.merge([smooth, ex, ey]))
    return Pyramid(images, cameras)


#: the pyramid cameras of every camera seen so far (a memo: a Camera is immutable)
_LEVEL_CAMERAS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def level_cameras(camera: Camera, levels: int) -> list[Camera]:
    """The camera of every pyramid level: level ``L`` is ``camera`` scaled by ``2**-L`` as by ``cv2.pyrDown``.

    Memoised per camera (cameras are immutable), so that a frame's pyramid does not
    build and validate new cameras.

    Examples
    --------
    >>> from arkit.tracking import Camera
    >>> [c.cx for c in level_cameras(Camera(100.0, 64.0, 48.0), 3)]
    [64.0, 32.0, 16.0]
    """
    cams = _LEVEL_CAMERAS.get(camera)
    if cams is None or len(cams) < levels:
        cams = [camera]
        while len(cams) < levels:
            cams.append(cams[-1].scaled(0.5, pyramid=True))
        _LEVEL_CAMERAS[camera] = cams  # replaced whole, never changed in place
    return cams[:levels]


def sample(image: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear samples (N, channels) of an image at pixel positions ``uv`` (N, 2), and which were inside."""
    h, w = image.shape[:2]
    u = uv[:, 0].astype(np.float32)
    v = uv[:, 1].astype(np.float32)
    inside = (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1)
    if not len(uv):  # OpenCV refuses an empty map; no points, no samples
        return np.zeros((0, image.shape[2] if image.ndim == 3 else 1), np.float32), inside
    out = cv2.remap(image, u.reshape(-1, 1), v.reshape(-1, 1), cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(len(uv), -1), inside


def robust_weights(r: np.ndarray, loss: str = "huber", scale: float | None = None,
                   min_scale: float = 1.0) -> tuple[np.ndarray, float]:
    """IRLS weights of residuals ``r`` and the robust scale (1.4826 MAD, at least ``min_scale``).

    Huber: ``w = min(1, k / |r|)`` with ``k = 1.345 s``; Tukey's biweight:
    ``w = (1 - (r / c)^2)^2`` inside ``c = 4.685 s``, else 0.

    Examples
    --------
    >>> w, s = robust_weights(np.array([0.0, 1.0, -1.0, 100.0]), "tukey", scale=2.0)
    >>> w.round(3).tolist(), s
    ([1.0, 0.977, 0.977, 0.0], 2.0)
    """
    loss = check_option(loss, "loss", LOSSES)
    if scale is None:
        scale = 1.4826 * float(np.median(np.abs(r))) if r.size else min_scale
    scale = max(float(scale), min_scale)
    return _weights(r, loss, scale), scale


def _weights(r: np.ndarray, loss: str, scale: float) -> np.ndarray:
    """The IRLS weights of :func:`robust_weights` for a checked ``loss`` and ``scale``."""
    if loss == "l2":
        return np.ones_like(r)
    a = np.abs(r)
    if loss == "huber":
        return np.minimum(1.0, 1.345 * scale / np.maximum(a, 1e-12))
    c = 4.685 * scale
    return np.where(a < c, (1.0 - (r / c) ** 2) ** 2, 0.0)


@dataclass(eq=False)
class ViewTerms:
    """What one camera contributes to a frame's solve.

    Attributes
    ----------
    pyramid : Pyramid
        The current frame.
    points : ndarray of int
        Indices of the body's sample points that are in view in this camera.
    templates : list of (N_points, levels) arrays
        Target grey levels per point and level (NaN where unknown): the previous
        frame at the previous pose, a remembered appearance, ...
    template_weights : list of float
        Relative weight of each template's rows.
    radius : (N_points,) array, optional
        The physical radius of each point's segment. At each level a point's rows
        are used only if that radius spans at least ``min_radius`` pixels, so that
        small limbs are solved only at the levels that resolve them.
    start_level : (N_points,) int array, optional
        The coarsest level at which each point gives rows: a slow limb is solved on
        the fine levels only, a fast one starts coarser (capture range).
    capture_level : (N_points,) int array, optional
        Up to this level a point gives rows even where its radius is below
        ``min_radius`` pixels: the levels its motion needs.
    edge_distance : (N_points,) array, optional
        Distance (level-0 pixels) from each point to the nearest edge where one
        segment covers another. On a level ``L > 0`` a point closer than
        ``COVER_MARGIN * 2**L`` gives no rows: blurred, the near limb's edge would pull the far one.

    A solve keeps, per view, what does not depend on the pose (the points' local
    coordinates, the templates per level, the masks): replace a field rather than
    write into its array once the view has been solved with.
    """

    pyramid: Pyramid
    points: np.ndarray
    templates: list = field(default_factory=list)
    template_weights: list = field(default_factory=list)
    radius: np.ndarray | None = None
    start_level: np.ndarray | None = None
    capture_level: np.ndarray | None = None
    edge_distance: np.ndarray | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False)  # per-solve, pose-free values


@dataclass(frozen=True, eq=False)
class SolveResult:
    """The outcome of :func:`gauss_newton`.

    ``residuals[v][k]`` are the final level-0 residuals of view v and template k
    (NaN where the template is unknown or the point left the image); ``scale`` the
    robust scale of the last iteration; ``hessian`` the weighted normal matrix
    ``G^T W G`` of the active DOFs (its inverse times ``scale**2`` estimates their
    covariance); ``intensity[v]`` the current frame's level-0 grey levels at the points.
    """

    q: np.ndarray
    residuals: list
    intensity: list
    scale: float
    hessian: np.ndarray
    iterations: int


def gauss_newton(body: Body, q0: np.ndarray, channel_ids, views: list[ViewTerms], *, iterations=(2, 2, 3),
                 loss: str = "huber", damping: float = 1e-3, max_step: float = 15.0,
                 min_scale: float = 1.0, min_radius: float = 2.0, max_scale: float | None = None,
                 tol: float = 0.01, bounds: tuple[np.ndarray, np.ndarray] | None = None,
                 dof_levels: np.ndarray | None = None) -> SolveResult:
    """Solve eq. (1) for the active DOFs, robustly, coarse to fine, with re-warping.

    Parameters
    ----------
    body : Body
    q0 : ndarray
        Starting pose (every channel); inactive channels stay fixed.
    channel_ids : array of int
        Positions in ``body.channels`` of the DOFs to solve for.
    views : list of ViewTerms
        One per camera; their rows are stacked into one least-squares problem.
    iterations : sequence of int
        Gauss-Newton iterations per pyramid level, coarsest level first
        (its length is the number of levels used).
    loss : {"huber", "tukey", "l2"}
        The robust loss of the IRLS weights.
    damping : float
        Levenberg-Marquardt damping, relative to each DOF's diagonal of the normal
        matrix (so degrees and length units mix freely).
    max_step : float
        Largest change of one DOF per iteration (degrees or length units).
    min_radius : float
        Smallest segment radius, in pixels of a level, whose points give rows there.
    max_scale : float, optional
        Cap on the robust scale at level 0 (halved per level up), for when many
        points may be outliers at once (an occluder), which would inflate the MAD.
    tol : float
        A level's iterations stop once no DOF changes by more than this.
    bounds : (low, high) arrays, optional
        Limits of the active DOFs, enforced after every step (projected Gauss-Newton).
    dof_levels : (K,) int array, optional
        The coarsest level on which each active DOF is solved; on coarser levels it
        is held (a slow trunk is not moved by the rows of a fast limb alone).
    """
    ids = np.asarray(channel_ids, dtype=int)
    if ids.size == 0:
        raise ArkitValueError("gauss_newton needs at least one active DOF")
    loss = check_option(loss, "loss", LOSSES)
    q = np.array(q0, dtype=float, copy=True)
    n_levels = len(iterations)
    K = ids.size
    hessian = np.zeros((K, K))
    scale = min_scale
    done = 0
    for pass_, level in enumerate(range(n_levels - 1, -1, -1)):
        for _ in range(int(iterations[pass_])):
            H, g, scale = _normal_equations(body, q, ids, views, level, loss, min_scale, min_radius,
                                            max_scale)
            if H is None:
                break
            d = np.diag(H)
            act = np.ones(K, dtype=bool) if dof_levels is None else np.asarray(dof_levels) >= level
            if not act.any():
                break
            step = np.zeros(K)
            Ha = H[np.ix_(act, act)] + np.diag(damping * d[act] + 1e-9 * max(float(d.max()), 1e-12))
            step[act] = np.linalg.solve(Ha, -g[act])
            step = np.clip(step, -max_step, max_step)
            q[ids] += step
            if bounds is not None:
                q[ids] = np.clip(q[ids], bounds[0], bounds[1])
            hessian = H
            done += 1
            if np.max(np.abs(step)) < tol:
                break
    # final level-0 residuals for the tracker's inlier support (the Hessian is the last iteration's)
    residuals, intensity = _final_residuals(body, q, views)
    return SolveResult(q, residuals, intensity, scale, hessian, done)


def _view_cache(view: ViewTerms, body: Body) -> dict:
    """What a view's points need at every iteration and does not depend on the pose (built once)."""
    cache = view._cache
    # the objects themselves, compared by identity (an id can be reused once its array is freed),
    # and the weights by value: a new view, a new body, or a field replaced since the last solve
    fields = (body, view.points, view.templates, *view.templates, view.start_level, view.edge_distance)
    weights = tuple(float(w) for w in view.template_weights)
    old = cache.get("signature")
    if (old is None or old[1] != weights or len(old[0]) != len(fields)
            or any(a is not b for a, b in zip(old[0], fields))):
        cache.clear()
        cache["signature"] = (fields, weights)
        idx = view.points
        cache["joint"] = body.point_joint[idx]
        cache["local"] = body.local_points[idx]
    return cache


def _level_mask(view: ViewTerms, level: int, cache: dict) -> np.ndarray | None:
    """The points that may give rows on ``level`` whatever the pose (start level, cover edges)."""
    key = ("mask", level)
    if key not in cache:
        ok = None
        if view.start_level is not None:
            ok = level <= view.start_level
        if level > 0 and view.edge_distance is not None:
            far = view.edge_distance >= COVER_MARGIN * 2.0 ** level
            ok = far if ok is None else ok & far
        cache[key] = ok
    return cache[key]


def _targets(view: ViewTerms, level: int, cache: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The templates' grey levels on ``level`` (N, T; 0 where unknown), where they are known, their weights:
    for the level's points (:func:`_level_points`)."""
    key = ("targets", level)
    if key not in cache:
        n = min(len(view.templates), len(view.template_weights))  # paired as by zip
        target = np.column_stack([t[:, level] for t in view.templates[:n]]) if n else np.zeros((len(view.points), 0))
        sel = _level_points(view, level, cache)["sel"]
        if sel is not None:
            target = target[sel]
        known = np.isfinite(target)
        cache[key] = (np.where(known, target, 0.0), known, np.asarray(view.template_weights[:n], dtype=float))
    return cache[key]


def _level_points(view: ViewTerms, level: int, cache: dict) -> dict:
    """The view's points that may give rows on ``level`` whatever the pose, with what they need.

    The points the start level or a cover edge rules out on a level are left out of its
    projection and rows altogether (they would give none); ``sel`` indexes the kept ones
    in ``view.points`` (None: all of them)."""
    key = ("points", level)
    if key not in cache:
        static = _level_mask(view, level, cache)
        sel = None if static is None or static.all() else np.flatnonzero(static)

        def take(a):
            return a if a is None or sel is None else a[sel]

        cache[key] = {"sel": sel, "points": take(view.points), "joint": take(cache["joint"]),
                      "local": take(cache["local"]), "radius": take(view.radius),
                      "capture": take(view.capture_level)}
    return cache[key]


def _project_rows(body: Body, q: np.ndarray, ids: np.ndarray, view: ViewTerms, level: int, need_rows: bool,
                  min_radius: float = 0.0):
    """Sample the view's points on ``level`` at pose ``q`` and write their eq. (1) rows.

    Returns the samples (N, 3) of (I, Ex, Ey), which points may give rows, and the
    rows ``G`` (N, K) = ``w . J`` with ``w`` the derivative of the point's pixel
    position, chained with the image gradient: ``w = (Ex, Ey) d(u, v)/dX``. All of it
    is done in the camera's coordinates (``w . J`` does not depend on the frame).
    For a camera with lens distortion (k1, k2, k3, p1, p2) the pixels are the
    distorted projection and ``d(u, v)/dX`` chains the distortion's Jacobian.
    """
    cache = _view_cache(view, body)
    pts = {"sel": None, "points": view.points, "joint": cache["joint"], "local": cache["local"],
           "radius": view.radius, "capture": view.capture_level}
    vals, ok, G = _rows(body, q, ids, view.pyramid, level, pts, need_rows, min_radius)
    static = _level_mask(view, level, cache)
    if static is not None:
        ok &= static
    return vals, ok, G


def _rows(body: Body, q: np.ndarray, ids: np.ndarray, pyramid: Pyramid, level: int, pts: dict, need_rows: bool,
          min_radius: float):
    """:func:`_project_rows` for the points ``pts`` (a :func:`_level_points` set), the static masks left out."""
    Rg, pg, axes = body.kinematics(q)
    cam = pyramid.cameras[level]
    R = cam.R
    Rc = R @ Rg  # the joint frames in camera coordinates (J small)
    tc = pg @ R.T + cam.t
    pj = pts["joint"]
    Xc = tc[pj] + np.einsum("nij,nj->ni", Rc[pj], pts["local"])
    z = Xc[:, 2]
    front = z > 1e-9
    zs = np.where(front, z, 1.0)
    x, y = Xc[:, 0] / zs, Xc[:, 1] / zs
    if cam.dist is not None:
        inrange = x * x + y * y <= cam._limit2  # beyond it the distortion polynomial folds back
        front &= inrange
        xd, yd = cam._distort(x, y)
    else:
        xd, yd = x, y
    uv = np.empty((len(z), 2))
    uv[:, 0] = cam.f * xd + cam.cx
    uv[:, 1] = cam.fy * yd + cam.cy
    vals, inside = sample(pyramid.images[level], uv)
    ok = inside & front
    radius = pts["radius"]
    if min_radius > 0 and radius is not None:
        wide = cam.f * radius >= min_radius * np.where(front, z, np.inf)
        if pts["capture"] is not None:
            wide |= level <= pts["capture"]
        ok &= wide
    if not need_rows:
        return vals, ok, None
    # eq. (1): the row of a point is w . v with v = J q_dot (eq. (3)) and, in camera coordinates,
    # w = (a, b, -(a x + b y)) / Z, where (a, b) = (f Ex, fy Ey) times d(distorted)/d(x, y)
    gx, gy = vals[:, 1] * cam.f, vals[:, 2] * cam.fy
    if cam.dist is not None:
        D = cam._distortion_jacobian(x, y)
        a = gx * D[:, 0, 0] + gy * D[:, 1, 0]
        b = gx * D[:, 0, 1] + gy * D[:, 1, 1]
    else:
        a, b = gx, gy
    w = np.empty((len(z), 3))
    w[:, 0] = a / zs
    w[:, 1] = b / zs
    w[:, 2] = -(x * w[:, 0] + y * w[:, 1])
    key = ("moved", ids.tobytes())  # which of the DOFs move which point (pose-free, kept with the points)
    if key not in pts:
        pts[key] = body.descendants[body.channel_joint[ids]][:, body.point_joint[pts["points"]]].T
    G = body.jacobian_rows(w, Xc, pts["points"], tc, axes @ R.T, ids, moved=pts[key])
    return vals, ok, G


def _median(a: np.ndarray) -> float:
    """``np.median`` of a 1-D array (the same value), by one partial sort."""
    n = a.size
    k = n // 2
    if n % 2:
        return float(np.partition(a, k)[k])
    part = np.partition(a, (k - 1, k))
    return float((part[k - 1] + part[k]) / 2.0)


def _normal_equations(body, q, ids, views, level, loss, min_scale, min_radius, max_scale=None):
    """``G^T W G`` and ``G^T W r`` over every view and template (a point's row ``G`` is shared by
    its templates, so their weights add up on one row)."""
    rows = []  # (G, residuals (N, T), which are used (N, T), template weights (T,)) per view
    residuals = []
    for view in views:
        if view.points.size == 0:
            continue
        cache = _view_cache(view, body)
        pts = _level_points(view, level, cache)
        if pts["points"].size == 0:  # no point gives rows on this level
            continue
        vals, ok, G = _rows(body, q, ids, view.pyramid, level, pts, True, min_radius)
        target, known, weights = _targets(view, level, cache)
        use = known & ok[:, None]
        if use.any():
            r = np.where(use, vals[:, :1] - target, 0.0)
            rows.append((G, r, use, weights))
            residuals.append(r[use])
    if not rows:
        return None, None, min_scale
    r_all = np.abs(np.concatenate(residuals))
    level_min = min_scale * 2.0 ** (-level)
    mad = 1.4826 * _median(r_all)
    scale = max(mad if max_scale is None else min(mad, max_scale * 2.0 ** (-level)), level_min)
    H = 0.0
    g = 0.0
    for G, r, use, weights in rows:
        w = np.where(use, _weights(r, loss, scale) * weights, 0.0)
        wsum = w.sum(axis=1)
        wr = (w * r).sum(axis=1)
        keep = wsum > 0
        Gk = G[keep]
        H = H + (Gk * wsum[keep, None]).T @ Gk
        g = g + Gk.T @ wr[keep]
    if not np.all(np.isfinite(H)) or np.trace(H) <= 0:
        return None, None, scale
    return H, g, scale


def _final_residuals(body, q, views):
    residuals, intensity = [], []
    for view in views:
        if view.points.size == 0:
            residuals.append([np.empty(0) for _ in view.templates])
            intensity.append(np.empty(0))
            continue
        vals, ok, _ = _project_rows(body, q, np.empty(0, int), view, 0, False)
        value = np.where(ok, vals[:, 0], np.nan)
        residuals.append([value - t[:, 0] for t in view.templates])
        intensity.append(value)
    return residuals, intensity


def covariance_diag(result: SolveResult) -> np.ndarray:
    """Diagonal of ``s^2 (G^T W G)^-1``, the least-squares variance of the solved DOFs.

    Examples
    --------
    >>> r = SolveResult(np.zeros(2), [], [], 2.0, np.diag([4.0, 1.0]), 1)
    >>> covariance_diag(r).round(6).tolist()
    [1.0, 4.0]
    """
    H = result.hessian
    K = len(H)
    reg = 1e-9 * max(float(np.trace(H)), 1e-12) * np.eye(K)
    try:
        return np.diag(np.linalg.inv(H + reg)) * result.scale ** 2
    except np.linalg.LinAlgError:
        return np.full(K, np.inf)
