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
from .gradient import COVER_MARGIN
from .visibility import cover_edges

__all__ = ["segment_displacement", "start_levels", "CaptureSteps"]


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

class CaptureSteps:
    """The frame loop's capture range and starting poses: levels per point and DOF, the best start per group.

    A part of :class:`arkit.tracking.loop.FrameLoop` (it works on the loop's state).
    """

    def _capture(self, q_last, guess, visible, labels) -> None:
        """Per camera and point, the coarsest level (from the segment's predicted displacement),
        and the distance to the edges where one segment covers another (:mod:`.capture`)."""
        opt, body = self.opt, self.body
        n_levels = 1
        self._edge_pose = guess
        self._start_level, self._need_level, self._edges = [], [], []
        for v, cam in enumerate(self.tr.cameras):
            idx = np.flatnonzero(visible[v])
            disp = segment_displacement(body, q_last, guess, cam, idx)
            depth = np.median(cam.to_camera(body.surface(guess)[0][idx])[:, 2]) if idx.size else 1.0
            radius_px = cam.f * self.seg_radius / max(depth, 1e-9)
            n, start, need = start_levels(disp, radius_px, basin=opt.basin, levels=opt.levels,
                                          min_levels=opt.min_levels)
            n_levels = max(n_levels, n)
            self._start_level.append(start[body.point_segment_index])
            self._need_level.append(need[body.point_segment_index])
            self._edges.append(cover_edges(labels[v], reach=COVER_MARGIN * 2.0 ** opt.levels))  # the widest margin
        self._n_levels = n_levels

    def _iterations(self) -> tuple[int, ...]:
        return self.opt.iterations[-self._n_levels:]

    def _best_start(self, guess, starts, tracked, visible, hidden, pyramids, memory) -> np.ndarray:
        """Per group, the start whose brief coarse solve fits its segments best."""
        ids = self.ids
        starts = self._distinct_in_image(guess, starts, tracked, visible, hidden)
        if len(starts) == 1:  # the starts agree in the image: nothing for the brief solves to choose
            return guess
        its = self._iterations()
        brief = (1,) + (0,) * (len(its) - 1)
        noise = self._noise
        costs, solved = [], []
        for _, value in starts:
            q0 = guess.copy()
            q0[ids] = np.where(self.occluded[self.group_of], q0[ids], value)
            q1, result, _, _ = self._solve(q0, tracked, visible, hidden, pyramids, memory, iterations=brief,
                                           update_noise=False, support=False)
            self._noise = noise
            costs.append(self._segment_cost(result))
            solved.append(q1)
        out = guess.copy()
        for g in np.flatnonzero(~self.occluded):
            segs, ks = self.groups[g]
            best = int(np.argmin([np.nansum(c[segs]) if np.isfinite(c[segs]).any() else np.inf for c in costs]))
            out[ids[ks]] = starts[best][1][ks]
        return out

    def _distinct_in_image(self, guess, starts, tracked, visible, hidden) -> list:
        """The starts that differ in the image: a start whose tracked, visible segments all lie within
        ``basin / 2`` pixels of an earlier kept start's is dropped (the first start is always kept).

        A segment's image displacement is measured on its shapes' centres and the ends of their
        long axes (three points per ellipsoid: cheap, and where a limb moves most)."""
        body, ids = self.body, self.ids
        on = np.zeros(self.n_seg, dtype=bool)
        for k in tracked:
            on[self.tr.dof_segments[k]] = True
        seen = np.zeros(self.n_seg, dtype=bool)
        for vis in visible:
            seen[body.point_segment_index[vis]] = True
        shapes = np.flatnonzero((on & seen & ~hidden)[body.shape_segment])
        if shapes.size == 0:
            return starts[:1]

        def pixels(value):
            q0 = guess.copy()
            q0[ids] = np.where(self.occluded[self.group_of], q0[ids], value)
            c, E = body.ellipsoids(q0)
            c, a = c[shapes], E[shapes, :, 0]
            return [cam.project(np.vstack([c, c + a, c - a])) for cam in self.tr.cameras]

        kept = [(starts[0], pixels(starts[0][1]))]
        for start in starts[1:]:
            uv = pixels(start[1])
            if any(max(np.nan_to_num(np.linalg.norm(u1 - u0, axis=1), nan=np.inf).max() for u0, u1 in zip(ref, uv))
                   < self.opt.basin / 2 for _, ref in kept):
                continue
            kept.append((start, uv))
        return [start for start, _ in kept]

    def _segment_cost(self, result) -> np.ndarray:
        """Mean truncated squared residual per segment (NaN where it has no known residual)."""
        tau2 = self._tau ** 2
        total = np.zeros(self.n_seg)
        n = np.zeros(self.n_seg)
        if result is None:
            return np.full(self.n_seg, np.nan)
        for view, res in zip(self._last_views, result.residuals):
            if view.points.size == 0:
                continue
            seg = self.body.point_segment_index[view.points]
            for r in res:
                ok = np.isfinite(r)
                total += np.bincount(seg[ok], np.minimum(r[ok] ** 2, tau2), minlength=self.n_seg)
                n += np.bincount(seg[ok], minlength=self.n_seg)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n > 0, total / np.maximum(n, 1), np.nan)

    # -- the background test -----------------------------------------------------------------
    def _dof_levels(self, dofs) -> np.ndarray | None:
        """Per DOF, the coarsest start level of the segments that decide it (over the cameras)."""
        if self._start_level is None:
            return None
        seg_level = np.zeros(self.n_seg, dtype=int)
        for start in self._start_level:
            np.maximum.at(seg_level, self.body.point_segment_index, start)
        seg_level[self._coarse] = self.opt.levels - 1
        return np.array([seg_level[self.tr.dof_segments[k]].max() for k in dofs])

    def _point_levels(self, v: int, idx: np.ndarray) -> np.ndarray | None:
        if self._start_level is None:
            return None
        levels = self._start_level[v][idx]
        return np.where(self._coarse[self.body.point_segment_index[idx]], self.opt.levels - 1, levels)

    def _edge_distance(self, v: int, idx: np.ndarray) -> np.ndarray:
        uv = self.tr.cameras[v].project(self.body.surface(self._edge_pose)[0][idx])
        edges = self._edges[v]
        h, w = edges.shape
        u = np.clip(np.rint(np.nan_to_num(uv[:, 0])), 0, w - 1).astype(int)
        r = np.clip(np.rint(np.nan_to_num(uv[:, 1])), 0, h - 1).astype(int)
        return edges[r, u]
