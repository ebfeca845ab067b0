"""A calibrated camera: the perspective projection of Fig. 1, with OpenCV's lens distortion.

World points ``X`` map to camera coordinates ``R X + t``; the camera looks along
its +z axis, image x points right and image y points down. A camera point
``(Xc, Yc, Zc)`` has normalised coordinates ``(x, y) = (Xc / Zc, Yc / Zc)``. Lens
distortion (OpenCV's model and coefficient order ``k1, k2, p1, p2, k3``) moves them to

    xd = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2),
    yd = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y,    r^2 = x^2 + y^2,

and the pixel is ``(fx xd + cx, fy yd + cy)``. Without distortion this is the
pinhole of the paper's eq. (1), ``u = f Xc / Zc + cx``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import _numeric_array, check_finite, check_option, check_positive, check_real, check_size
from ..errors import ArkitTypeError, ArkitValueError, ShapeError

__all__ = ["Camera"]

#: names of the distortion coefficients, in OpenCV's order
DISTORTION = ("k1", "k2", "p1", "p2", "k3")


def _rotation(R) -> np.ndarray:
    R = _numeric_array(R, "R")
    if R.shape != (3, 3):
        raise ShapeError(f"R must be a 3x3 rotation matrix, got shape {R.shape}")
    check_finite(R, "R")
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ShapeError("R must be a proper rotation (orthonormal, determinant +1)")
    return R


def _distortion(dist) -> np.ndarray | None:
    """OpenCV's (k1, k2, p1, p2[, k3]) as a 5-vector; None for no (or all-zero) distortion."""
    if dist is None:
        return None
    d = _numeric_array(dist, "dist").reshape(-1)
    if d.size not in (4, 5):
        raise ShapeError(f"dist must hold OpenCV's 4 or 5 coefficients (k1, k2, p1, p2[, k3]), got {d.size}; "
                         "the rational and thin-prism models (8 or more) are not supported")
    check_finite(d, "dist")
    d = np.concatenate([d, np.zeros(5 - d.size)])
    return None if not d.any() else d


def _fold_radius2(d: np.ndarray, limit2: float) -> float:
    """The largest r^2 <= limit2 up to which r (1 + k1 r^2 + k2 r^4 + k3 r^6) still grows.

    Past it the polynomial folds back and far-away points would land inside the image.
    """
    k1, k2, _, _, k3 = d
    r2 = np.linspace(0.0, limit2, 4001)
    slope = 1 + 3 * k1 * r2 + 5 * k2 * r2 ** 2 + 7 * k3 * r2 ** 3  # d/dr of r * radial(r^2)
    bad = np.flatnonzero(slope <= 0.05)
    return float(limit2 if bad.size == 0 else r2[max(bad[0] - 1, 0)])


@dataclass(frozen=True, eq=False)
class Camera:
    """A camera with focal lengths ``f`` (= fx) and ``fy`` (pixels), principal point ``(cx, cy)``
    and optional lens distortion.

    Parameters
    ----------
    f : float
        Focal length in pixels along image x (``fx``).
    cx, cy : float
        Principal point in pixels (image x right, y down; pixel centres at integers).
    R : (3, 3) array, optional
        World-to-camera rotation; default the identity.
    t : (3,) array, optional
        World-to-camera translation: a world point ``X`` sits at ``R X + t`` in
        camera coordinates. Default zero.
    size : (width, height), optional
        The image size the camera was calibrated for. The tracker checks frames
        against it; a camera with distortion is only used on frames of its size.
    dist : sequence of 4 or 5 floats, optional
        OpenCV's distortion coefficients ``(k1, k2, p1, p2[, k3])`` (see the module
        description). Default none.
    fy : float, optional
        Focal length along image y; default ``f`` (square pixels).
    name : str, optional
        A label (a calibration file's camera name).

    Examples
    --------
    >>> cam = Camera(100.0, 160.0, 120.0, t=[0.0, 0.0, 10.0], size=(320, 240))
    >>> cam.project([[1.0, -2.0, 0.0]]).round(3).tolist()
    [[170.0, 100.0]]
    >>> (cam.center + 0.0).tolist()
    [0.0, 0.0, -10.0]
    >>> lens = Camera(100.0, 160.0, 120.0, t=[0.0, 0.0, 10.0], size=(320, 240), dist=[-0.2, 0, 0, 0])
    >>> lens.project([[1.0, -2.0, 0.0]]).round(3).tolist()  # pulled towards the centre by 1 %
    [[169.9, 100.2]]
    """

    f: float
    cx: float
    cy: float
    R: np.ndarray = field(default_factory=lambda: np.eye(3))
    t: np.ndarray = field(default_factory=lambda: np.zeros(3))
    size: tuple[int, int] | None = None
    dist: np.ndarray | None = None
    fy: float | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "f", check_positive(self.f, "f", strict=True))
        object.__setattr__(self, "fy", self.f if self.fy is None else check_positive(self.fy, "fy", strict=True))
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
        d = _distortion(self.dist)
        limit2 = np.inf
        if d is not None:
            d.flags.writeable = False
            # the normalised radius of the farthest image corner (or a generous default), doubled
            w, h = self.size if self.size is not None else (2 * abs(self.cx) + 2, 2 * abs(self.cy) + 2)
            corner2 = max(((u - self.cx) / self.f) ** 2 + ((v - self.cy) / self.fy) ** 2
                          for u in (0, w) for v in (0, h))
            limit2 = _fold_radius2(d, 4.0 * corner2 + 1e-6)
        object.__setattr__(self, "dist", d)
        object.__setattr__(self, "_limit2", limit2)
        if self.name is not None and not isinstance(self.name, str):
            raise ArkitTypeError(f"name must be a string, got {type(self.name).__name__}")

    def __repr__(self) -> str:
        size = "" if self.size is None else f", size={self.size[0]}x{self.size[1]}"
        fy = "" if self.fy == self.f else f", fy={self.fy:.6g}"
        dist = "" if self.dist is None else ", dist=[" + ", ".join(f"{v:.4g}" for v in self.dist) + "]"
        name = "" if self.name is None else f"{self.name!r}, "
        c = self.center
        return (f"Camera({name}f={self.f:.6g}{fy}, c=({self.cx:.6g}, {self.cy:.6g}){size}{dist}, "
                f"centre=[{c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g}])")

    # -- geometry --------------------------------------------------------------------------
    @property
    def fx(self) -> float:
        """Focal length along image x (the same as ``f``)."""
        return self.f

    @property
    def distorted(self) -> bool:
        """True if the camera has lens distortion."""
        return self.dist is not None

    @property
    def K(self) -> np.ndarray:
        """The 3x3 intrinsic matrix."""
        return np.array([[self.f, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def P(self) -> np.ndarray:
        """The 3x4 projection matrix ``K [R | t]`` of the pinhole part (distortion left out)."""
        return self.K @ np.hstack([self.R, self.t[:, None]])

    @property
    def center(self) -> np.ndarray:
        """The camera centre in world coordinates, ``-R^T t``."""
        return -self.R.T @ self.t

    @property
    def rvec(self) -> np.ndarray:
        """The rotation as OpenCV's Rodrigues vector (axis times angle, radians)."""
        import cv2  # noqa: PLC0415

        return cv2.Rodrigues(np.asarray(self.R, float))[0].ravel()

    def to_camera(self, X) -> np.ndarray:
        """World points (n, 3) to camera coordinates ``R X + t`` (n, 3)."""
        X = _numeric_array(X, "X")
        if X.shape[-1:] != (3,):
            raise ShapeError(f"X must hold 3-D points, shape (n, 3); got {X.shape}")
        check_finite(X, "X")
        return X @ self.R.T + self.t

    def _distort(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k1, k2, p1, p2, k3 = self.dist
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
        yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
        return xd, yd

    def _distortion_jacobian(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """d(xd, yd) / d(x, y): an (n, 2, 2) array."""
        k1, k2, p1, p2, k3 = self.dist
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d radial / d r^2
        D = np.empty((len(x), 2, 2))
        D[:, 0, 0] = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x
        D[:, 0, 1] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
        D[:, 1, 0] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
        D[:, 1, 1] = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x
        return D

    def project(self, X, *, depth: bool = False):
        """Pixel coordinates (n, 2) of world points (n, 3); with ``depth=True`` also ``Zc`` (n,).

        Points at or behind the camera plane get NaN pixels (their depth is returned as is),
        and so do points so far outside the view that the distortion polynomial folds back.
        """
        Xc = self.to_camera(np.atleast_2d(X))
        z = Xc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(z > 1e-12, 1.0 / z, np.nan)
        x, y = Xc[:, 0] * inv, Xc[:, 1] * inv
        if self.dist is not None:
            far = x * x + y * y > self._limit2
            x, y = self._distort(x, y)
            x[far] = y[far] = np.nan
        uv = np.column_stack([self.f * x + self.cx, self.fy * y + self.cy])
        return (uv, z) if depth else uv

    def projection_jacobian(self, Xc: np.ndarray) -> np.ndarray:
        """d(pixel)/d(world point) at camera points ``Xc`` (n, 3): an (n, 2, 3) array.

        This is the perspective factor of eq. (1): ``du = f/Z (dXc - x dZc)`` with
        ``x = Xc / Zc``, chained with ``dXc = R dX`` and, for a camera with
        distortion, with the distortion's 2x2 Jacobian in between.
        """
        Xc = np.asarray(Xc, dtype=float)
        z = Xc[:, 2]
        inv = 1.0 / z
        x, y = Xc[:, 0] * inv, Xc[:, 1] * inv
        N = np.zeros((len(Xc), 2, 3))  # d(x, y) / d(Xc)
        N[:, 0, 0] = N[:, 1, 1] = inv
        N[:, 0, 2] = -x * inv
        N[:, 1, 2] = -y * inv
        if self.dist is not None:
            N = self._distortion_jacobian(x, y) @ N
        N[:, 0] *= self.f
        N[:, 1] *= self.fy
        return N @ self.R

    def undistort_points(self, uv) -> np.ndarray:
        """The pixels (n, 2) a distortion-free camera with the same ``K`` would see (``cv2.undistortPoints``).

        Examples
        --------
        >>> cam = Camera(300.0, 160.0, 120.0, t=[0, 0, 4.0], dist=[-0.3, 0.1, 0.001, 0.0], size=(320, 240))
        >>> X = [[0.5, 0.3, 0.0]]
        >>> bool(np.allclose(cam.undistort_points(cam.project(X)), cam.pinhole().project(X), atol=1e-6))
        True
        """
        uv = np.atleast_2d(np.asarray(uv, dtype=float))
        if self.dist is None:
            return uv.copy()
        import cv2  # noqa: PLC0415

        # iterate to convergence (the default is a fixed 5 iterations, visibly off in the corners)
        pts = cv2.undistortPoints(uv.reshape(-1, 1, 2), self.K, self.dist, R=None, P=self.K,
                                  criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-10))
        return pts.reshape(-1, 2)

    def pinhole(self) -> "Camera":
        """The same camera without lens distortion (for frames undistorted by :meth:`undistortion_maps`)."""
        return Camera(self.f, self.cx, self.cy, R=self.R, t=self.t, size=self.size, fy=self.fy, name=self.name)

    def undistortion_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """``cv2.remap`` maps that turn this camera's frames into :meth:`pinhole`'s (same ``K``).

        Examples
        --------
        >>> import cv2
        >>> cam = Camera(200.0, 79.5, 59.5, dist=[-0.2, 0.0, 0.0, 0.0], size=(160, 120))
        >>> mx, my = cam.undistortion_maps()
        >>> flat = cv2.remap(np.full((120, 160), 7, np.uint8), mx, my, cv2.INTER_LINEAR)
        >>> flat.shape, int(flat[60, 80])
        ((120, 160), 7)
        """
        if self.size is None:
            raise ArkitValueError("undistortion_maps needs the camera's image size")
        import cv2  # noqa: PLC0415

        dist = np.zeros(5) if self.dist is None else self.dist
        return cv2.initUndistortRectifyMap(self.K, dist, None, self.K, self.size, cv2.CV_32FC1)

    def project_ellipsoids(self, centres, E) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The image outlines of ellipsoids ``{c + E y : |y| = 1}``: exact for a pinhole camera.

        The dual quadric ``Q* = [[E E^T - c c^T, -c], [-c^T, -1]]`` projects to the dual
        conic ``C* = P Q* P^T`` (Hartley & Zisserman, result 8.9); written in the same
        form, ``C* = [[S - x0 x0^T, -x0], [-x0^T, -1]]``, it gives the outline's centre
        ``x0`` and shape ``S``: the outline is ``{x0 + S^{1/2} z : |z| = 1}``. With lens
        distortion the outline is no longer an ellipse; the centre is distorted and the
        shape mapped by the distortion's local Jacobian (a first-order outline).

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
        C = P @ Q @ P.T  # (n, 3, 3): P Q* P^T for every ellipsoid
        scale = -C[:, 2, 2]
        depth = centres @ self.R[2] + self.t[2]
        valid = (scale > 1e-12) & (depth > 0)
        scale = np.where(valid, scale, 1.0)
        C = C / scale[:, None, None]
        x0 = -C[:, :2, 2]
        S = C[:, :2, :2] + x0[:, :, None] * x0[:, None, :]
        det = S[:, 0, 0] * S[:, 1, 1] - S[:, 0, 1] ** 2
        valid &= (S[:, 0, 0] > 0) & (det > 0)
        if self.dist is not None:
            x = (x0[:, 0] - self.cx) / self.f
            y = (x0[:, 1] - self.cy) / self.fy
            valid &= x * x + y * y <= self._limit2
            xd, yd = self._distort(x, y)
            A = self._distortion_jacobian(x, y) * np.array([[1.0, self.f / self.fy], [self.fy / self.f, 1.0]])
            x0 = np.column_stack([self.f * xd + self.cx, self.fy * yd + self.cy])
            S = A @ S @ np.transpose(A, (0, 2, 1))
        return x0, S, valid

    def rays(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """World directions (n, 3) of the rays through pixels ``(u, v)``, scaled so that camera z is 1."""
        u = np.asarray(u, float).ravel()
        v = np.asarray(v, float).ravel()
        if self.dist is not None:
            u, v = self.undistort_points(np.column_stack([u, v])).T
        dc = np.column_stack([(u - self.cx) / self.f, (v - self.cy) / self.fy, np.ones(u.size)])
        return dc @ self.R

    def scaled(self, factor, *, pyramid: bool = False) -> "Camera":
        """The same camera for an image resized by ``factor``, or to ``(width, height)``.

        Focal lengths and principal point scale with the image; the distortion
        coefficients act on normalised coordinates and stay as they are. With a
        size, x and y scale separately (``width / self.size[0]``, ``height / self.size[1]``).

        Parameters
        ----------
        factor : float or (width, height)
            The scale (0.5 halves the image) or the new size.
        pyramid : bool
            Pixel-centre convention. False (default): ``cv2.resize``, which keeps the
            image's outer edges, ``u' = (u + 0.5) factor - 0.5``. True: ``cv2.pyrDown``,
            whose pixel ``i`` is centred on source pixel ``2 i``, ``u' = u factor``
            (the size rounds up, as pyrDown's does).

        Examples
        --------
        >>> cam = Camera(200.0, 159.5, 119.5, size=(320, 240))
        >>> cam.scaled(0.5).size, cam.scaled(0.5).cx
        ((160, 120), 79.5)
        >>> cam.scaled((640, 480)).f, cam.scaled(0.5, pyramid=True).cx
        (400.0, 79.75)
        """
        if isinstance(factor, (tuple, list, np.ndarray)):
            if self.size is None:
                raise ArkitValueError("scaled((width, height)) needs a camera with a size; give a factor instead")
            new = check_size(factor, "size")
            sx, sy = new[0] / self.size[0], new[1] / self.size[1]
            if abs(sx / sy - 1.0) > 0.01:
                raise ShapeError(f"cannot scale a {self.size[0]}x{self.size[1]} camera to {new[0]}x{new[1]}: "
                                 "another aspect ratio (the image would be stretched)")
            size = new
        else:
            sx = sy = check_positive(factor, "factor", strict=True)
            size = None
            if self.size is not None:
                def rounding(v: float) -> int:  # pyrDown's size rounds up; cv2.resize's is the caller's
                    return max(1, math.ceil(v - 1e-9) if pyramid else int(round(v)))

                size = (rounding(self.size[0] * sx), rounding(self.size[1] * sy))
        if pyramid:
            cx, cy = self.cx * sx, self.cy * sy
        else:
            cx, cy = (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5
        return Camera(self.f * sx, cx, cy, R=self.R, t=self.t, size=size, dist=self.dist, fy=self.fy * sy,
                      name=self.name)

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def from_opencv(cls, K, dist=None, rvec=None, tvec=None, *, R=None, size=None, name=None) -> "Camera":
        """A camera from OpenCV's ``K`` (3x3), ``dist``, and ``rvec`` (Rodrigues) or ``R``, and ``tvec``.

        Examples
        --------
        >>> cam = Camera.from_opencv([[500, 0, 320], [0, 505, 240], [0, 0, 1]], [0.1, 0, 0, 0, 0],
        ...                          rvec=[0, 0, 0], tvec=[0, 0, 2], size=(640, 480))
        >>> cam.f, cam.fy, cam.size
        (500.0, 505.0, (640, 480))
        """
        K = _numeric_array(K, "K")
        if K.shape != (3, 3):
            raise ShapeError(f"K must be a 3x3 matrix, got shape {K.shape}")
        check_finite(K, "K")
        if abs(K[0, 1]) > 1e-9 * abs(K[0, 0]) or np.any(np.abs(K[2] - [0, 0, 1]) > 1e-9) or abs(K[1, 0]) > 1e-9:
            raise ShapeError(f"K must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew), got {K.tolist()}")
        if R is not None and rvec is not None:
            raise ArkitValueError("give the rotation as rvec or as R, not both")
        if rvec is not None:
            import cv2  # noqa: PLC0415

            rv = _numeric_array(rvec, "rvec").reshape(-1)
            if rv.size != 3:
                raise ShapeError(f"rvec must have 3 entries, got {rv.size}")
            check_finite(rv, "rvec")
            R = cv2.Rodrigues(rv)[0]
        t = np.zeros(3) if tvec is None else _numeric_array(tvec, "tvec").reshape(-1)
        return cls(K[0, 0], K[0, 2], K[1, 2], R=np.eye(3) if R is None else R, t=t, size=size, dist=dist,
                   fy=K[1, 1], name=name)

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
