"""Ground-truth video from real motion: ray-cast, shaded, textured ellipsoids with a z-buffer.

:func:`render_motion` turns a joint-angle DataFrame (for example from
``arkit.read_bvh``) into greyscale frames, with each segment's visibility per
frame, so that the tracker can be tested on video whose answer is known. The
texture is a solid noise fixed in each segment's frame, so it moves with the
limb and gives the image gradients something to hold on to; a z-buffer hides
one limb behind another, as in the paper's Fig. 2.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .._validate import _numeric_array, check_order, check_positive, check_size
from ..errors import ArkitTypeError, ArkitValueError, ShapeError
from .body import Body
from .camera import Camera

__all__ = ["Occluder", "SyntheticVideo", "render_motion", "render_pose", "ellipse_params", "segment_map",
           "draw_overlay"]


@dataclass(frozen=True)
class Occluder:
    """A textured box drawn over one segment's image region in frames ``start .. stop - 1``.

    The box covers the segment's projected outline plus ``margin`` pixels and is
    drawn in front of everything; the segment's visibility is False there.
    """

    segment: str
    start: int
    stop: int
    margin: int = 3
    seed: int = 7

    def __post_init__(self) -> None:
        check_order(self.start, "Occluder start")
        check_order(self.stop, "Occluder stop")
        check_order(self.margin, "Occluder margin")
        if self.stop <= self.start:
            raise ArkitValueError(f"Occluder stop ({self.stop}) must be after start ({self.start})")


@dataclass(frozen=True, eq=False)
class SyntheticVideo:
    """Rendered video with its answer.

    Attributes
    ----------
    frames : ndarray, (T, H, W) uint8
        Greyscale frames.
    visibility : DataFrame
        Frames by segments, True where at least ``visible_fraction`` of the
        segment's outline is in view.
    angles : DataFrame
        The ground-truth joint angles, on the same index as ``visibility``.
    camera : Camera
        The camera the frames were rendered with.
    frame_rate : float
        Frames per second.
    """

    frames: np.ndarray
    visibility: pd.DataFrame
    angles: pd.DataFrame
    camera: Camera
    frame_rate: float

    def __len__(self) -> int:
        return len(self.frames)


# -- geometry of the ellipsoids -------------------------------------------------------------
def _world_ellipsoids(body: Body, Rg: np.ndarray, pg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres (S, 3) and matrices E (S, 3, 3) of every shape in world coordinates."""
    return body._ellipsoids(Rg, pg)


def ellipse_params(camera: Camera, centres: np.ndarray, E: np.ndarray):
    """The exact image outlines of ellipsoids: :meth:`Camera.project_ellipsoids`."""
    return camera.project_ellipsoids(centres, E)


def _bboxes(x0, S, valid, size, margin: float = 1.0) -> np.ndarray:
    """Integer pixel boxes (S, 4) = (u0, v0, u1, v1), half-open, clipped to the image."""
    w, h = size
    half = np.sqrt(np.clip(np.stack([S[:, 0, 0], S[:, 1, 1]], axis=1), 0, None)) + margin
    lo = np.floor(x0 - half).astype(np.int64)
    hi = np.ceil(x0 + half).astype(np.int64) + 1
    box = np.column_stack([np.clip(lo[:, 0], 0, w), np.clip(lo[:, 1], 0, h),
                           np.clip(hi[:, 0], 0, w), np.clip(hi[:, 1], 0, h)])
    box[~valid] = 0
    return box


# -- texture and shading --------------------------------------------------------------------
_ALBEDO = (("hand", 0.85), ("finger", 0.85), ("thumb", 0.85), ("wrist", 0.85), ("fore", 0.85),
           ("elbow", 0.85), ("arm", 0.8), ("shoulder", 0.55), ("collar", 0.55), ("head", 0.8),
           ("neck", 0.75), ("foot", 0.35), ("toe", 0.35), ("ankle", 0.35), ("leg", 0.62), ("knee", 0.62),
           ("hip", 0.6), ("thigh", 0.62))


class _Texture:
    """A solid texture per segment: a sum of plane waves in the segment's frame.

    The base albedo follows the body part, like clothes and skin (bare arms, a
    darker shirt, trousers, shoes), so limbs stand out against the trunk.
    """

    def __init__(self, body: Body, n_waves: int = 10) -> None:
        H = body.height
        leaves = body._descendants & np.array([len(c) == 0 for c in body.children])[None, :]
        trunk = leaves.sum(axis=1) >= 3
        self.waves, self.phase, self.albedo = [], [], []
        for name in body.segments:
            rng = np.random.default_rng(zlib.crc32(name.encode()))
            direction = rng.normal(size=(n_waves, 3))
            direction /= np.linalg.norm(direction, axis=1, keepdims=True)
            wavelength = H * np.exp(rng.uniform(np.log(0.03), np.log(0.10), n_waves))
            self.waves.append(direction * (2 * np.pi / wavelength[:, None]))
            self.phase.append(rng.uniform(0, 2 * np.pi, n_waves))
            albedo = 0.42 if trunk[body.names.index(name)] else next(
                (a for key, a in _ALBEDO if key in name.lower()), float(rng.uniform(0.45, 0.8)))
            self.albedo.append(albedo)
        self.amp = 0.55 / np.sqrt(n_waves / 2.0)

    def __call__(self, segment: int, local: np.ndarray) -> np.ndarray:
        value = np.sin(local @ self.waves[segment].T + self.phase[segment]).sum(axis=1) * self.amp
        return self.albedo[segment] * (1.0 + 0.8 * np.tanh(value))


def _background(size, seed: int, scale: int = 1) -> np.ndarray:
    w, h = size
    rng = np.random.default_rng(seed)
    yy, xx = (np.mgrid[0:h, 0:w].astype(float) + 0.5) / scale - 0.5
    img = np.full((h, w), 95.0) + 25.0 * (yy * scale / h)
    for _ in range(6):
        k = rng.normal(size=2) * 2 * np.pi / rng.uniform(25, 90)
        img += rng.uniform(3, 8) * np.sin(k[0] * xx + k[1] * yy + rng.uniform(0, 2 * np.pi))
    return img


def _box_texture(size, seed: int) -> np.ndarray:
    w, h = size
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    img = np.full((h, w), 150.0)
    for _ in range(8):
        k = rng.normal(size=2) * 2 * np.pi / rng.uniform(4, 14)
        img += rng.uniform(10, 25) * np.sin(k[0] * xx + k[1] * yy + rng.uniform(0, 2 * np.pi))
    return img


# -- the ray caster --------------------------------------------------------------------------
def render_pose(body: Body, q, camera: Camera, size=(320, 240), *, texture=None, background=None,
                light=None, ambient: float = 0.6):
    """Ray-cast one pose. Returns (image float (H, W), segment id (H, W), -1 for background,
    silhouette pixel count per segment).

    Examples
    --------
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> image, seg, outline = render_pose(body, body.rest_pose(), cam, (160, 120))
    >>> image.shape, int((seg >= 0).sum()) > 500
    ((120, 160), True)
    """
    w, h = check_size(size)
    q = body.vector(q) if not isinstance(q, np.ndarray) else q
    texture = texture if texture is not None else _Texture(body)
    Rg, pg = body.transforms(q)
    centres, E = _world_ellipsoids(body, Rg, pg)
    x0, S, valid = ellipse_params(camera, centres, E)
    boxes = _bboxes(x0, S, valid, (w, h))
    image = np.array(background, dtype=float, copy=True) if background is not None else np.full((h, w), 110.0)
    zbuf = np.full((h, w), np.inf)
    seg = np.full((h, w), -1, dtype=np.int32)
    outline = np.zeros(len(body.segments), dtype=np.int64)
    C = camera.center
    if light is None:
        light = -camera.R[2] + 0.3 * np.array([0.0, 1.0, 0.0])
    light = np.asarray(light, float) / np.linalg.norm(light)
    Einv = np.linalg.inv(E)
    for s in np.flatnonzero(valid):
        u0, v0, u1, v1 = boxes[s]
        if u1 <= u0 or v1 <= v0:
            continue
        vv, uu = np.mgrid[v0:v1, u0:u1]
        uu, vv = uu.ravel(), vv.ravel()
        d = camera.rays(uu, vv)
        y0 = Einv[s] @ (C - centres[s])
        e = d @ Einv[s].T
        a = np.einsum("ij,ij->i", e, e)
        b = 2.0 * (e @ y0)
        c = y0 @ y0 - 1.0
        disc = b * b - 4.0 * a * c
        hit = disc > 0
        if not hit.any():
            continue
        uu, vv, e, a, b, disc = uu[hit], vv[hit], e[hit], a[hit], b[hit], disc[hit]
        t = (-b - np.sqrt(disc)) / (2.0 * a)
        front = t > 0
        sid = body.shape_segment[s]
        outline[sid] += int(front.sum())
        closer = front & (t < zbuf[vv, uu])
        if not closer.any():
            continue
        uu, vv, t, e = uu[closer], vv[closer], t[closer], e[closer]
        y = y0 + t[:, None] * e  # the hit on the unit sphere
        joint = body.shape_joint[s]
        local = body.shape_centre[s] + y @ body.shape_E[s].T
        normal = y @ Einv[s]  # E^{-T} y, in world coordinates
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        shade = ambient + (1.0 - ambient) * np.clip(normal @ light, 0.0, None)
        image[vv, uu] = 255.0 * texture(sid, local) * shade * 0.85
        zbuf[vv, uu] = t
        seg[vv, uu] = sid
        del joint
    return image, seg, outline


def render_motion(body: Body, angles: pd.DataFrame, camera: Camera, size=(320, 240), occluder=None, *,
                  noise: float = 1.0, seed: int = 0, visible_fraction: float = 0.3,
                  frame_rate: float | None = None, light=None, ambient: float = 0.6,
                  supersample: int = 2) -> SyntheticVideo:
    """Render a joint-angle motion as greyscale video with known answers.

    Parameters
    ----------
    body : Body
        The body to draw (for motion capture, ``Body.from_bvh`` of the same file).
    angles : DataFrame
        One pose per row, columns (joint, channel), e.g. from ``arkit.read_bvh``.
        Every channel of the body must be present.
    camera : Camera
        The camera, for example ``Camera.side_view(body, size, pose=angles)``.
    size : (width, height)
        Image size.
    occluder : Occluder or list of Occluder, optional
        Boxes that hide a segment in some frames.
    noise : float
        Standard deviation of the added sensor noise, in grey levels.
    seed : int
        Seed of the background and the noise.
    visible_fraction : float
        A segment counts as visible when at least this fraction of its outline is in view.
    frame_rate : float, optional
        Default ``angles.attrs["frame_rate"]``, else from the index, else 30.
    light : (3,) array, optional
        Direction towards the light (default: from the camera, a little from above).
    ambient : float
        Share of ambient light in the Lambertian shading (1 = no shading).
    supersample : int
        Rays per pixel along each axis; the pixel is their mean, as a camera's
        sensor integrates over the pixel (anti-aliasing).

    Returns
    -------
    SyntheticVideo

    Examples
    --------
    >>> body = Body.human()
    >>> angles = pd.DataFrame([body.rest_pose()] * 3).reset_index(drop=True)
    >>> cam = Camera.side_view(body, (160, 120))
    >>> video = render_motion(body, angles, cam, (160, 120), Occluder("RightForeArm", 1, 2))
    >>> video.frames.shape, video.visibility["RightForeArm"].tolist()
    ((3, 120, 160), [True, False, True])
    """
    if not isinstance(body, Body):
        raise ArkitTypeError(f"body must be an arkit.tracking.Body, got {type(body).__name__}")
    if not isinstance(camera, Camera):
        raise ArkitTypeError(f"camera must be an arkit.tracking.Camera, got {type(camera).__name__}")
    if not isinstance(angles, pd.DataFrame) or len(angles) == 0:
        raise ArkitTypeError("angles must be a non-empty DataFrame with (joint, channel) columns")
    w, h = check_size(size)
    if camera.size is not None and camera.size != (w, h):
        raise ShapeError(f"size {w}x{h} does not match the camera's {camera.size[0]}x{camera.size[1]}; "
                         "use camera.scaled(...) or another size")
    noise = check_positive(noise, "noise")
    occluders = [] if occluder is None else ([occluder] if isinstance(occluder, Occluder) else list(occluder))
    for occ in occluders:
        if not isinstance(occ, Occluder):
            raise ArkitTypeError(f"occluder must be an Occluder, got {type(occ).__name__}")
        if occ.segment not in body.segments:
            raise ArkitValueError(f"occluder segment {occ.segment!r} is not a segment of the body "
                                  f"(segments: {list(body.segments)})")
    supersample = check_order(supersample, "supersample", minimum=1)
    Q = np.vstack([body.vector(angles.iloc[i], f"angles row {i}") for i in range(len(angles))])
    rate = frame_rate or angles.attrs.get("frame_rate") or _rate_from_index(angles.index) or 30.0
    texture = _Texture(body)
    ss = supersample
    fine = camera if ss == 1 else replace(camera, size=(w, h)).scaled(float(ss))
    background = _background((w * ss, h * ss), seed, scale=ss)
    rng = np.random.default_rng(seed + 1)
    frames = np.empty((len(Q), h, w), dtype=np.uint8)
    vis = np.zeros((len(Q), len(body.segments)), dtype=bool)
    boxes_tex = {id(o): _box_texture((w, h), o.seed) for o in occluders}
    for i, q in enumerate(Q):
        image, seg, outline = render_pose(body, q, fine, (w * ss, h * ss), texture=texture, background=background,
                                          light=light, ambient=ambient)
        shown = np.bincount(seg[seg >= 0].ravel(), minlength=len(body.segments))
        if ss > 1:
            image = image.reshape(h, ss, w, ss).mean(axis=(1, 3))
        vis[i] = (shown > 0) & (shown >= visible_fraction * np.maximum(outline, 1))
        for occ in occluders:
            if occ.start <= i < occ.stop:
                box = _segment_box(body, q, camera, occ.segment, (w, h), occ.margin)
                if box is not None:
                    u0, v0, u1, v1 = box
                    image[v0:v1, u0:u1] = boxes_tex[id(occ)][v0:v1, u0:u1]
                vis[i, body.segments.index(occ.segment)] = False
        if noise > 0:
            image += rng.normal(0.0, noise, image.shape)
        frames[i] = np.clip(np.rint(image), 0, 255).astype(np.uint8)
    index = angles.index
    visibility = pd.DataFrame(vis, index=index, columns=pd.Index(body.segments, name="segment"))
    truth = pd.DataFrame(Q, index=index, columns=pd.MultiIndex.from_tuples(body.channels, names=["joint", "channel"]))
    truth.attrs["frame_rate"] = float(rate)
    return SyntheticVideo(frames, visibility, truth, camera, float(rate))


def _rate_from_index(index) -> float | None:
    if isinstance(index, pd.TimedeltaIndex) and len(index) > 1:
        step = (index[1] - index[0]).total_seconds()
        return 1.0 / step if step > 0 else None
    return None


def _segment_box(body: Body, q, camera: Camera, segment: str, size, margin: int):
    Rg, pg = body.transforms(q)
    centres, E = _world_ellipsoids(body, Rg, pg)
    sel = body.shape_segment == body.segments.index(segment)
    x0, S, valid = ellipse_params(camera, centres[sel], E[sel])
    if not valid.any():
        return None
    boxes = _bboxes(x0[valid], S[valid], valid[valid], size, margin=margin)
    u0, v0 = boxes[:, 0].min(), boxes[:, 1].min()
    u1, v1 = boxes[:, 2].max(), boxes[:, 3].max()
    return (u0, v0, u1, v1) if u1 > u0 and v1 > v0 else None


def segment_map(body: Body, q: np.ndarray, camera: Camera, size, *,
                window: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """A fast label image of the model (painter's algorithm on the exact ellipse outlines).

    Pixel values are segment indices, -1 for background. The tracker uses it to
    decide which sample points are in view (self-occlusion).

    ``window=(u0, v0, u1, v1)`` (integer pixels, half-open) draws only that part of
    the image: the result is ``full[v0:v1, u0:u1]``, pixel for pixel, at a fraction
    of the cost when the window is small (only the ellipses that reach it are drawn).

    Examples
    --------
    >>> from arkit.tracking import Body, Camera
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> q = body.vector(body.rest_pose())
    >>> full = segment_map(body, q, cam, (160, 120))
    >>> bool((segment_map(body, q, cam, (160, 120), window=(40, 30, 90, 100)) == full[30:100, 40:90]).all())
    True
    """
    w, h = check_size(size)
    Rg, pg = body.transforms(q)
    return _segment_map(body, Rg, pg, camera, w, h, None if window is None else _window(window))


def _segment_map(body: Body, Rg: np.ndarray, pg: np.ndarray, camera: Camera, w: int, h: int,
                 window: tuple[int, int, int, int] | None) -> np.ndarray:
    """:func:`segment_map` for checked arguments: the joint frames ``Rg, pg``, the image size, four ints or None."""
    import cv2  # noqa: PLC0415

    if window is None:
        u0, v0, u1, v1 = a0, b0, a1, b1 = 0, 0, w, h  # the window, and the part drawn
    else:
        u0, v0, u1, v1 = window
        u0, v0 = min(max(u0, 0), w), min(max(v0, 0), h)
        u1, v1 = min(max(u1, u0), w), min(max(v1, v0), h)
        # OpenCV clips a polygon at the image's edge a pixel differently: draw 8 pixels more
        a0, b0, a1, b1 = max(u0 - 8, 0), max(v0 - 8, 0), min(u1 + 8, w), min(v1 + 8, h)
    centres, E = _world_ellipsoids(body, Rg, pg)
    x0, S, valid = ellipse_params(camera, centres, E)
    depth = (centres @ camera.R.T + camera.t)[:, 2]  # camera.to_camera, of checked centres
    labels = np.full((b1 - b0, a1 - a0), -1, dtype=np.int16)
    lam, vec = np.linalg.eigh(S)
    axes_all = np.sqrt(np.clip(lam, 0, None))
    inside = (x0[:, 0] + axes_all[:, 1] >= a0) & (x0[:, 0] - axes_all[:, 1] < a1) \
        & (x0[:, 1] + axes_all[:, 1] >= b0) & (x0[:, 1] - axes_all[:, 1] < b1)
    draw = valid & inside & (axes_all[:, 1] >= 0.5)
    order = [s for s in np.argsort(-depth).tolist() if draw[s]]  # far to near
    angles = np.degrees(np.arctan2(vec[:, 1, 1], vec[:, 0, 1])).tolist()
    # OpenCV keeps a centre in float32: rounded first, the window's integer shift is exact
    centres = (x0.astype(np.float32) - np.array([a0, b0], np.float32)).tolist()
    axes, segment = (2.0 * axes_all).tolist(), body.shape_segment.tolist()
    for s in order:
        cv2.ellipse(labels, (tuple(centres[s]), (axes[s][1], axes[s][0]), angles[s]), segment[s], thickness=-1)
    return labels[v0 - b0:v1 - b0, u0 - a0:u1 - a0]


def draw_overlay(image: np.ndarray, body: Body, q, camera: Camera, *, segments=None,
                 color=(0, 255, 0)) -> np.ndarray:
    """The model's ellipse outlines (:meth:`Body.outlines`) drawn over a frame (a BGR uint8 copy)."""
    import cv2  # noqa: PLC0415

    arr = _numeric_array(image, "image")
    if not (arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] == 3)) or arr.size == 0:
        raise ShapeError(f"image must be (H, W) grey or (H, W, 3) BGR, got shape {arr.shape}")
    arr = np.asarray(image).astype(np.uint8) if np.asarray(image).dtype != np.uint8 else np.asarray(image)
    out = cv2.cvtColor(arr, cv2.COLOR_GRAY2BGR) if arr.ndim == 2 else arr.copy()
    for row in body.outlines(q, camera, segments=segments).itertuples():
        cv2.ellipse(out, ((float(row.u), float(row.v)), (2 * float(row.major), 2 * float(row.minor)),
                          float(row.angle)), color, 1, cv2.LINE_AA)
    return out


def _window(window) -> tuple[int, int, int, int]:
    """``(u0, v0, u1, v1)`` as four integers, or a clear error."""
    if isinstance(window, (str, bytes)):
        raise ArkitTypeError(f"window must be four integers (u0, v0, u1, v1), got a string {window!r}")
    if np.ndim(window) != 1 or len(window) != 4:
        raise ShapeError(f"window must be four integers (u0, v0, u1, v1), got {window!r}")
    values = _numeric_array(window, "window")
    if not np.all(np.isfinite(values)) or not np.array_equal(values, np.round(values)):
        raise ArkitValueError(f"window must be four whole pixel numbers (u0, v0, u1, v1), got {window!r}")
    return tuple(int(x) for x in values)
