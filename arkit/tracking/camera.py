"""A calibrated pinhole camera: the perspective projection of Fig. 1.

World points ``X`` map to camera coordinates ``R X + t``; the camera looks along
its +z axis, image x points right and image y points down. A camera point
``(Xc, Yc, Zc)`` lands on the pixel ``(f Xc / Zc + cx, f Yc / Zc + cy)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import _numeric_array, check_finite, check_option, check_positive, check_real, check_size
from ..errors import ArkitTypeError, ShapeError

__all__ = ["Camera"]


def _rotation(R) -> np.ndarray:
    R = _numeric_array(R, "R")
    if R.shape != (3, 3):
        raise ShapeError(f"R must be a 3x3 rotation matrix, got shape {R.shape}")
    check_finite(R, "R")
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ShapeError("R must be a proper rotation (orthonormal, determinant +1)")
    return R


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera with focal length ``f`` (pixels) and principal point ``(cx, cy)``.

    Parameters
    ----------
    f : float
        Focal length in pixels.
    cx, cy : float
        Principal point in pixels (image x right, y down; pixel centres at integers).
    R : (3, 3) array, optional
        World-to-camera rotation; default the identity.
    t : (3,) array, optional
        World-to-camera translation: a world point ``X`` sits at ``R X + t`` in
        camera coordinates. Default zero.
    size : (width, height), optional
        The image size the camera was calibrated for. The tracker checks frames
        against it.

    Examples
    --------
    >>> cam = Camera(100.0, 160.0, 120.0, t=[0.0, 0.0, 10.0], size=(320, 240))
    >>> cam.project([[1.0, -2.0, 0.0]]).round(3).tolist()
    [[170.0, 100.0]]
    >>> (cam.center + 0.0).tolist()
    [0.0, 0.0, -10.0]
    """

    f: float
    cx: float
    cy: float
    R: np.ndarray = field(default_factory=lambda: np.eye(3))
    t: np.ndarray = field(default_factory=lambda: np.zeros(3))
    size: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "f", check_positive(self.f, "f", strict=True))
        for name in ("cx", "cy"):
            object.__setattr__(self, name, check_real(getattr(self, name), name))
        R = _rotation(self.R)
        t = _numeric_array(self.t, "t").reshape(-1)
        if t.shape != (3,):
            raise ShapeError(f"t must have 3 entries, got shape {t.shape}")
        check_finite(t, "t")
        R, t = R.copy(), t.copy()
        R.flags.writeable = t.flags.writeable = False
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "t", t)
        if self.size is not None:
            object.__setattr__(self, "size", check_size(self.size))

    # -- geometry --------------------------------------------------------------------------
    @property
    def K(self) -> np.ndarray:
        """The 3x3 intrinsic matrix."""
        return np.array([[self.f, 0.0, self.cx], [0.0, self.f, self.cy], [0.0, 0.0, 1.0]])

    @property
    def P(self) -> np.ndarray:
        """The 3x4 projection matrix ``K [R | t]``."""
        return self.K @ np.hstack([self.R, self.t[:, None]])

    @property
    def center(self) -> np.ndarray:
        """The camera centre in world coordinates, ``-R^T t``."""
        return -self.R.T @ self.t

    def to_camera(self, X) -> np.ndarray:
        """World points (n, 3) to camera coordinates ``R X + t`` (n, 3)."""
        X = _numeric_array(X, "X")
        if X.shape[-1:] != (3,):
            raise ShapeError(f"X must hold 3-D points, shape (n, 3); got {X.shape}")
        check_finite(X, "X")
        return X @ self.R.T + self.t

    def project(self, X, *, depth: bool = False):
        """Pixel coordinates (n, 2) of world points (n, 3); with ``depth=True`` also ``Zc`` (n,).

        Points at or behind the camera plane get NaN pixels (their depth is returned as is).
        """
        Xc = self.to_camera(np.atleast_2d(X))
        z = Xc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(z > 1e-12, 1.0 / z, np.nan)
        uv = np.column_stack([self.f * Xc[:, 0] * inv + self.cx, self.f * Xc[:, 1] * inv + self.cy])
        return (uv, z) if depth else uv

    def projection_jacobian(self, Xc: np.ndarray) -> np.ndarray:
        """d(pixel)/d(world point) at camera points ``Xc`` (n, 3): an (n, 2, 3) array.

        This is the perspective factor of eq. (1): ``du = f/Z (dXc - x dZc)`` with
        ``x = Xc / Zc``, chained with ``dXc = R dX``.
        """
        z = Xc[:, 2]
        inv = 1.0 / z
        x, y = Xc[:, 0] * inv, Xc[:, 1] * inv
        A = np.zeros((len(Xc), 2, 3))
        A[:, 0, 0] = A[:, 1, 1] = self.f * inv
        A[:, 0, 2] = -self.f * x * inv
        A[:, 1, 2] = -self.f * y * inv
        return A @ self.R

    def project_ellipsoids(self, centres, E) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The exact image outlines of ellipsoids ``{c + E y : |y| = 1}``.

        The dual quadric ``Q* = [[E E^T - c c^T, -c], [-c^T, -1]]`` projects to the dual
        conic ``C* = P Q* P^T`` (Hartley & Zisserman, result 8.9); written in the same
        form, ``C* = [[S - x0 x0^T, -x0], [-x0^T, -1]]``, it gives the outline's centre
        ``x0`` and shape ``S``: the outline is ``{x0 + S^{1/2} z : |z| = 1}``.

        Parameters
        ----------
        centres : (n, 3) array
            World centres of the ellipsoids.
        E : (n, 3, 3) array
            Their matrices (columns: the semi-axes in world coordinates).

        Returns
        -------
        x0 : (n, 2) array
            Outline centres in pixels.
        S : (n, 2, 2) array
            Outline shape matrices (pixels squared).
        valid : (n,) bool array
            False for an ellipsoid that contains the camera or lies behind it.

        Examples
        --------
        >>> cam = Camera(100.0, 50.0, 50.0, t=[0.0, 0.0, 10.0])
        >>> x0, S, valid = cam.project_ellipsoids([[0.0, 0.0, 0.0]], [np.eye(3)])
        >>> x0.round(3).tolist(), bool(valid[0])
        ([[50.0, 50.0]], True)
        >>> round(float(np.sqrt(S[0, 0, 0])), 3)  # a unit sphere 10 m away: 100 / sqrt(99) pixels
        10.05
        """
        centres = np.atleast_2d(np.asarray(centres, dtype=float))
        E = np.asarray(E, dtype=float).reshape(len(centres), 3, 3)
        n = len(centres)
        Q = np.empty((n, 4, 4))
        Q[:, :3, :3] = E @ np.transpose(E, (0, 2, 1)) - centres[:, :, None] * centres[:, None, :]
        Q[:, :3, 3] = -centres
        Q[:, 3, :3] = -centres
        Q[:, 3, 3] = -1.0
        P = self.P
        C = np.einsum("ij,sjk,lk->sil", P, Q, P)
        scale = -C[:, 2, 2]
        depth = self.to_camera(centres)[:, 2]
        valid = (scale > 1e-12) & (depth > 0)
        scale = np.where(valid, scale, 1.0)
        C = C / scale[:, None, None]
        x0 = -C[:, :2, 2]
        S = C[:, :2, :2] + x0[:, :, None] * x0[:, None, :]
        det = S[:, 0, 0] * S[:, 1, 1] - S[:, 0, 1] ** 2
        valid &= (S[:, 0, 0] > 0) & (det > 0)
        return x0, S, valid

    def rays(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """World directions (n, 3) of the rays through pixels ``(u, v)``, scaled so that camera z is 1."""
        dc = np.column_stack([(np.asarray(u, float) - self.cx) / self.f,
                              (np.asarray(v, float) - self.cy) / self.f, np.ones(np.size(u))])
        return dc @ self.R

    def scaled(self, factor: float) -> "Camera":
        """The same camera for an image resized by ``factor`` (0.5 is one ``cv2.pyrDown`` level).

        Pixel centres stay consistent: ``u' = (u + 0.5) factor - 0.5``.

        Examples
        --------
        >>> Camera(200.0, 159.5, 119.5, size=(320, 240)).scaled(0.5).size
        (160, 120)
        """
        factor = check_positive(factor, "factor", strict=True)
        size = None if self.size is None else (int(round(self.size[0] * factor)), int(round(self.size[1] * factor)))
        return Camera(self.f * factor, (self.cx + 0.5) * factor - 0.5, (self.cy + 0.5) * factor - 0.5,
                      R=self.R, t=self.t, size=size)

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def look_at(cls, eye, target, up=(0.0, 1.0, 0.0), *, f: float, size: tuple[int, int]) -> "Camera":
        """A camera at ``eye`` looking at ``target``, with world ``up`` appearing upwards in the image.

        Examples
        --------
        >>> cam = Camera.look_at([-10, 1, 0], [0, 1, 0], f=300, size=(320, 240))
        >>> cam.project([[0.0, 1.0, 0.0], [0.0, 2.0, 0.0]]).round(2).tolist()
        [[159.5, 119.5], [159.5, 89.5]]
        """
        eye, target, up = (np.asarray(v, dtype=float).reshape(3) for v in (eye, target, up))
        z = target - eye
        if np.linalg.norm(z) < 1e-12:
            raise ShapeError("look_at needs eye and target to differ")
        z /= np.linalg.norm(z)
        x = np.cross(z, up)  # = y x z with camera y along -up (image y points down)
        if np.linalg.norm(x) < 1e-9:
            raise ShapeError("look_at: the viewing direction is parallel to up")
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        R = np.vstack([x, y, z])
        w, h = int(size[0]), int(size[1])
        return cls(f, (w - 1) / 2.0, (h - 1) / 2.0, R=R, t=-R @ eye, size=(w, h))

    @classmethod
    def side_view(cls, body, size: tuple[int, int] = (320, 240), *, pose=None, side: str = "right",
                  fill: float = 0.8, fov: float = 40.0, up=(0.0, 1.0, 0.0), lateral=(1.0, 0.0, 0.0)) -> "Camera":
        """A camera that frames ``body`` from its side, the view of the paper's Fig. 2.

        Parameters
        ----------
        body : Body
            The body to frame.
        size : (width, height)
            Image size in pixels.
        pose : Series, DataFrame or array, optional
            A pose, or the angles of a whole motion (then every frame is framed). Default the rest pose.
        side : {"right", "left"}
            Which side of the body faces the camera. ``lateral`` is the body's
            left direction (BVH convention: +x is the subject's left).
        fill : float
            Fraction of the image height the body's extent takes.
        fov : float
            Vertical field of view, in degrees; sets ``f``.

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> cam = Camera.side_view(Body.human(), (320, 240))
        >>> cam.size
        (320, 240)
        """
        from .body import Body  # noqa: PLC0415

        if not isinstance(body, Body):
            raise ArkitTypeError(f"body must be an arkit.tracking.Body, got {type(body).__name__}")
        w, h = int(size[0]), int(size[1])
        up = np.asarray(up, float)
        lateral = np.asarray(lateral, float)
        lateral = lateral / np.linalg.norm(lateral)
        side = check_option(side, "side", ("right", "left"))
        X = body.extent_points(pose)
        lo, hi = X.min(axis=0), X.max(axis=0)
        target = (lo + hi) / 2.0
        height = float(np.ptp(X @ up))
        length = float(np.ptp(X @ np.cross(up, lateral)))
        f = (h / 2.0) / np.tan(np.deg2rad(fov) / 2.0)
        extent = max(height, length * h / w, 1e-9)
        distance = f * extent / (fill * h)
        direction = -lateral if side == "right" else lateral
        depth = float(np.ptp(X @ lateral)) / 2.0
        return cls.look_at(target + direction * (distance + depth), target, up, f=f, size=(w, h))
