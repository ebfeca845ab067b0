"""The body's surface: ellipsoidal shapes fixed in the joints' frames, their outlines in an image,
and the surface sample points ``p = f(q)`` (eq. (2)) that the tracker writes eq. (1) for.

:class:`Surface` is the half of :class:`~arkit.tracking.Body` that knows the shapes; the
kinematic tree, the pose vector and the Jacobian (eq. (3)) are in :mod:`arkit.tracking.body`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import ArkitTypeError, ArkitValueError, ShapeError

_EPS = 1e-9
#: poses whose whole surface is kept (least recently used dropped; 290 kB each for the CMU rig)
SURFACE_MEMO = 12


@dataclass(frozen=True)
class Shape:
    """One ellipsoid of a segment, in its joint's local frame.

    The ellipsoid runs from ``start`` to ``end`` (extended by ``overlap`` times
    its radius at both ends, so neighbouring segments meet without gaps) with
    semi-axes ``lateral`` and ``depth`` across it.
    """

    joint: str
    start: tuple[float, float, float]
    end: tuple[float, float, float]
    lateral: float
    depth: float
    overlap: float = 0.5

    def matrix(self, lateral_axis=(1.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
        """Centre (3,) and the matrix E (3, 3) with ellipsoid ``{c + E y : |y| = 1}``."""
        a, b = np.asarray(self.start, float), np.asarray(self.end, float)
        axis = b - a
        length = float(np.linalg.norm(axis))
        if length < _EPS:
            raise ShapeError(f"shape of joint {self.joint!r} has zero length")
        u = axis / length
        lat = np.asarray(lateral_axis, float)
        lat = lat - u * (lat @ u)
        if np.linalg.norm(lat) < 1e-6:  # the bone runs along the lateral axis
            lat = np.array([0.0, 1.0, 0.0]) - u * u[1]
        lat /= np.linalg.norm(lat)
        dep = np.cross(u, lat)
        semi = length / 2.0 + self.overlap * max(self.lateral, self.depth)
        E = np.column_stack([u * semi, lat * self.lateral, dep * self.depth])
        return (a + b) / 2.0, E


class Surface:
    """Shapes, outlines and surface points of a :class:`~arkit.tracking.Body` (a mixin: it uses the
    kinematic tree's attributes, set up by ``Body.__init__``)."""

    def _default_shapes(self, radius) -> list[Shape]:
        H = self.height
        leaves = self._descendants & np.array([len(c) == 0 for c in self.children])[None, :]
        trunk = leaves.sum(axis=1) >= 3
        shapes = []

        def radii(j: int, length: float) -> tuple[float, float]:
            name = self.names[j]
            if isinstance(radius, Mapping) and name in radius:
                r = radius[name]
                return (float(r), float(r)) if np.isscalar(r) else (float(r[0]), float(r[1]))
            if trunk[j]:
                return 0.10 * H, 0.07 * H
            if "head" in name.lower():
                return 0.045 * H, 0.055 * H
            if isinstance(radius, (int, float)) and not isinstance(radius, bool):
                return float(radius), float(radius)
            r = float(np.clip(0.15 * length, 0.01 * H, 0.045 * H))
            return r, r

        for j in range(len(self.names)):
            if j == 0 and len(self.children[0]) == 1:
                continue  # a reference root (at the floor, say) above the pelvis: no body part
            targets = [self.offsets[c] for c in self.children[j] if np.linalg.norm(self.offsets[c]) > _EPS]
            if self._ends[j] is not None and np.linalg.norm(self._ends[j]) > _EPS:
                targets.append(self._ends[j])
            if not targets and len(self.children[j]):  # a hollow joint (children at its origin)
                grand = [self.offsets[g] for c in self.children[j] for g in self.children[c]
                         if np.linalg.norm(self.offsets[g]) > _EPS]
                mean = np.mean(grand, axis=0) if grand else np.zeros(3)
                if np.linalg.norm(mean) > 0.02 * H:
                    targets = [mean]
            if not targets and len(self.children[j]) == 0 and j > 0:  # a leaf without an end site
                parent_bone = self.offsets[j]
                norm = np.linalg.norm(parent_bone)
                if norm > _EPS:
                    scale = 0.12 * H if "head" in self.names[j].lower() else 0.4 * norm
                    targets = [parent_bone / norm * scale]
            for target in targets:
                length = float(np.linalg.norm(target))
                lat, dep = radii(j, length)
                shapes.append(Shape(self.names[j], (0.0, 0.0, 0.0), tuple(float(v) for v in target), lat, dep))
        return shapes

    def _setup_shapes(self) -> None:
        centres, Es, joints, segs = [], [], [], []
        pts, pt_shape = [], []
        for s, shape in enumerate(self.shapes):
            if not isinstance(shape, Shape):
                raise ArkitTypeError(f"shapes must be Shape objects, got {type(shape).__name__}")
            if shape.joint not in self._index:
                raise ArkitValueError(f"shape for unknown joint {shape.joint!r}")
            c, E = shape.matrix(self.lateral)
            centres.append(c), Es.append(E), joints.append(self._index[shape.joint]), segs.append(shape.joint)
            y = _sphere_grid(E, self.spacing)
            pts.append(c + y @ E.T)
            pt_shape.append(np.full(len(y), s))
        self.shape_centre = np.array(centres)
        self.shape_E = np.array(Es)
        self.shape_joint = np.array(joints)
        self.segments: tuple[str, ...] = tuple(dict.fromkeys(segs))
        self.shape_segment = np.array([self.segments.index(s) for s in segs])
        self.shape_radius = np.array([min(shape.lateral, shape.depth) for shape in self.shapes])
        self.local_points = np.vstack(pts)
        self.point_shape = np.concatenate(pt_shape)
        self.point_joint = self.shape_joint[self.point_shape]
        self.point_segment_index = self.shape_segment[self.point_shape]
        # outward normals in the local frame: E^{-T} y for the sphere point y
        Einv = np.linalg.inv(self.shape_E)
        y = np.einsum("nij,nj->ni", Einv[self.point_shape], self.local_points - self.shape_centre[self.point_shape])
        nrm = np.einsum("nji,nj->ni", Einv[self.point_shape], y)
        self.local_normals = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)

    # -- read-only views of the tree, for the tracker ---------------------------------------

    def _ellipsoids(self, Rg: np.ndarray, pg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        R = Rg[self.shape_joint]
        c = pg[self.shape_joint] + np.einsum("sij,sj->si", R, self.shape_centre)
        return c, R @ self.shape_E

    def ellipsoids(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """Every shape's ellipsoid ``{c + E y : |y| = 1}`` in world coordinates at ``pose``.

        Returns
        -------
        centres : (S, 3) array
        E : (S, 3, 3) array
            One row per shape (``body.shapes``); shape ``s`` belongs to segment
            ``body.segments[body.shape_segment[s]]``.
        """
        Rg, pg = self.transforms(pose)
        return self._ellipsoids(Rg, pg)

    def outlines(self, pose, camera, *, segments=None) -> pd.DataFrame:
        """The image outlines of the segments' ellipsoids as seen by ``camera`` (exact ellipses).

        This is what the overlays draw (:func:`arkit.tracking.draw_overlay`,
        :func:`arkit.plot.plot_overlay`).

        Parameters
        ----------
        pose : Series or array
            The pose (see :meth:`vector`).
        camera : Camera
            The camera (its :meth:`~arkit.tracking.Camera.project_ellipsoids`).
        segments : list of str, optional
            Only these segments (default all).

        Returns
        -------
        DataFrame
            One row per visible shape: ``segment``, the centre ``u``, ``v`` (pixels),
            the semi-axes ``major``, ``minor`` (pixels), ``angle`` of the major axis
            (degrees from the image x axis towards y, i.e. clockwise on screen) and
            ``depth`` (camera z of the shape's centre). Shapes behind the camera are left out.

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> from arkit.tracking import Camera
        >>> body = Body.human()
        >>> cam = Camera.side_view(body, (320, 240))
        >>> table = body.outlines(body.rest_pose(), cam, segments=["RightLeg"])
        >>> table["segment"].tolist(), bool(table["major"].iloc[0] > table["minor"].iloc[0])
        (['RightLeg'], True)
        """
        centres, E = self.ellipsoids(pose if isinstance(pose, np.ndarray) else self.vector(pose))
        x0, S, valid = camera.project_ellipsoids(centres, E)
        lam, vec = np.linalg.eigh(S)
        axes = np.sqrt(np.clip(lam, 0, None))
        names = np.asarray(self.segments, dtype=object)[self.shape_segment]
        keep = valid.copy()
        if segments is not None:
            unknown = [s for s in segments if s not in self.segments]
            if unknown:
                raise ArkitValueError(f"segments: {unknown} are not segments of the body "
                                      f"(segments are named by their joint, e.g. {self.segments[:3]})")
            keep &= np.isin(names, list(segments))
        table = pd.DataFrame({"segment": names, "u": x0[:, 0], "v": x0[:, 1], "major": axes[:, 1],
                              "minor": axes[:, 0], "angle": np.degrees(np.arctan2(vec[:, 1, 1], vec[:, 0, 1])),
                              "depth": camera.to_camera(centres)[:, 2]})
        return table[keep].reset_index(drop=True)

    def points(self, pose, *, normals: bool = False):
        """World positions (N, 3) of the surface sample points, ``p = f(q)`` (eq. (2)).

        Row ``i`` lies on segment ``body.point_segments[i]``. With ``normals=True``
        also returns the outward unit normals (N, 3).

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> body = Body.human()
        >>> body.points(body.rest_pose()).shape == (len(body.point_segments), 3)
        True
        """
        q = pose if isinstance(pose, np.ndarray) and pose.ndim == 1 and pose.dtype == float \
            and pose.size == self.n_channels and np.isfinite(pose).all() else self.vector(pose)
        p, n = self._surface(q)
        return (p.copy(), n.copy()) if normals else p.copy()

    def surface(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All sample points and their outward normals (N, 3) at the pose vector ``q`` (read-only).

        The fast path of :meth:`points` for a numeric pose vector: the result is
        memoised for the last ``SURFACE_MEMO`` poses used and must not be modified.

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> body = Body.human()
        >>> p, n = body.surface(body.vector(body.rest_pose()))
        >>> p.shape == n.shape, p.flags.writeable
        (True, False)
        """
        return self._surface(np.asarray(q, dtype=float))

    def surface_of(self, q: np.ndarray, subset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The sample points ``subset`` (indices) and their normals at the pose vector ``q``.

        The same values as ``surface(q)`` at those rows, taken from its memo when the
        whole surface is there, else computed for these points alone (a few points at
        many poses, as in a search, cost a fraction of the whole surface).

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> body = Body.human()
        >>> q = body.vector(body.rest_pose())
        >>> p, n = body.surface_of(q, np.arange(5))
        >>> bool(np.array_equal(p, body.surface(q)[0][:5]))
        True
        """
        q = np.asarray(q, dtype=float)
        hit = self._surface_cache.get(q.tobytes())
        if hit is not None:
            return hit[0][subset], hit[1][subset]
        Rg, pg, _ = self._forward(q)
        return self._points(Rg, pg, np.asarray(subset), True)

    def kinematics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Forward kinematics (eq. (2)) at the pose vector ``q``: global rotations (J, 3, 3),
        joint positions (J, 3) and the world axis (n, 3) of every channel (memoised; read-only)."""
        return self._forward(np.asarray(q, dtype=float))

    def _surface(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All sample points and normals at ``q`` (memoised for the last poses used; read-only)."""
        key = q.tobytes()
        hit = self._surface_cache.pop(key, None)
        if hit is not None:
            self._surface_cache[key] = hit  # the most recently used last
        else:
            Rg, pg, _ = self._forward(q)
            hit = self._points(Rg, pg, None, True)
            for a in hit:
                a.flags.writeable = False
            if len(self._surface_cache) >= SURFACE_MEMO:
                self._surface_cache.pop(next(iter(self._surface_cache)), None)  # the least recently used
            self._surface_cache[key] = hit
        return hit

    def _points(self, Rg, pg, subset=None, normals: bool = False):
        pj = self.point_joint if subset is None else self.point_joint[subset]
        pl = self.local_points if subset is None else self.local_points[subset]
        R = Rg[pj]
        p = pg[pj] + np.einsum("nij,nj->ni", R, pl)
        if not normals:
            return p
        nl = self.local_normals if subset is None else self.local_normals[subset]
        return p, np.einsum("nij,nj->ni", R, nl)


def _sphere_grid(E: np.ndarray, spacing: float) -> np.ndarray:
    """Points on the unit sphere whose images under E are about ``spacing`` apart."""
    a = np.linalg.norm(E[:, 0])
    r = max(np.linalg.norm(E[:, 1]), np.linalg.norm(E[:, 2]))
    n_theta = max(3, int(round(np.pi * (a + r) / 2.0 / spacing)))
    theta = (np.arange(n_theta) + 0.5) * np.pi / n_theta
    out = []
    for i, th in enumerate(theta):
        ring = max(3, int(round(2.0 * np.pi * r * np.sin(th) / spacing)))
        phi = (np.arange(ring) + 0.5 * (i % 2)) * 2.0 * np.pi / ring
        out.append(np.column_stack([np.full(ring, np.cos(th)), np.sin(th) * np.cos(phi), np.sin(th) * np.sin(phi)]))
    return np.vstack(out)
