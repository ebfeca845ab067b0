"""What the tracked body looked like: keyframes of the sample points' grey levels.

A point's grey level depends on its segment's orientation to the camera and the
light (shading), so a single remembered appearance goes stale as a limb turns.
The tracker therefore keeps keyframes (the points' grey levels together with
every segment's orientation in camera coordinates) and, for each segment, uses
the keyframe in which that segment was seen at the orientation closest to the
current one. In a repetitive motion such as walking, that is the same phase of an
earlier cycle, which anchors the track against drift.
"""

from __future__ import annotations

import numpy as np

__all__ = ["KeyframeBank"]


class KeyframeBank:
    """Keyframes of point appearance, looked up per segment by orientation.

    Parameters
    ----------
    n_points : int
        Number of body sample points.
    point_segment : (n_points,) int array
        The segment index of each point.
    n_segments : int
        Number of segments.
    capacity : int
        Most keyframes kept; when full, the oldest (but the first) is dropped.
    min_points : int
        A keyframe is used for a segment only if it saw at least this many of its points.

    Examples
    --------
    >>> import numpy as np
    >>> bank = KeyframeBank(3, np.array([0, 0, 1]), 2, min_points=1)
    >>> bank.add(np.stack([np.eye(3)] * 2), np.array([10.0, 11.0, np.nan]))
    >>> bank.lookup(np.stack([np.eye(3)] * 2)).tolist()
    [10.0, 11.0, nan]
    """

    def __init__(self, n_points: int, point_segment: np.ndarray, n_segments: int, *, capacity: int = 240,
                 min_points: int = 10) -> None:
        self.point_segment = np.asarray(point_segment, dtype=int)
        self.n_segments = int(n_segments)
        self.capacity = max(int(capacity), 2)
        self.min_points = int(min_points)
        self.rotations = np.empty((0, n_segments, 3, 3))
        self.values = np.empty((0, n_points))
        self.counts = np.empty((0, n_segments), dtype=int)

    def __len__(self) -> int:
        return len(self.values)

    def add(self, rotations: np.ndarray, values: np.ndarray) -> None:
        """Store a keyframe: segment rotations in camera coordinates (S, 3, 3) and point values (NaN = unseen)."""
        counts = np.bincount(self.point_segment[np.isfinite(values)], minlength=self.n_segments)
        if len(self) >= self.capacity:
            keep = np.r_[0, np.arange(2, len(self))]
            self.rotations, self.values, self.counts = self.rotations[keep], self.values[keep], self.counts[keep]
        self.rotations = np.concatenate([self.rotations, rotations[None]])
        self.values = np.concatenate([self.values, values[None]])
        self.counts = np.concatenate([self.counts, counts[None]])

    def lookup(self, rotations: np.ndarray, points: np.ndarray | None = None, *, depth: int = 4,
               return_index: bool = False):
        """Per point, its value in the keyframe where its segment's orientation was closest.

        ``rotations`` (S, 3, 3) are the current segment orientations; returns the
        values of ``points`` (default all). A point that the closest keyframe did
        not see takes its value from the next closest, down to the ``depth``-th;
        NaN if none of them saw it. With ``return_index`` also the keyframe each
        value came from (-1 for none).
        """
        idx = np.arange(self.values.shape[1]) if points is None else np.asarray(points)
        if len(self) == 0:
            empty = np.full(len(idx), np.nan)
            return (empty, np.full(len(idx), -1)) if return_index else empty
        # trace(Ra^T Rb) = 1 + 2 cos(angle between them): larger is closer
        score = np.einsum("ksij,sij->ks", self.rotations, rotations)
        score = np.where(self.counts >= self.min_points, score, -np.inf)
        order = np.argsort(-score, axis=0)[:depth]  # (depth, S)
        seg = self.point_segment[idx]
        out = np.full(len(idx), np.nan)
        source = np.full(len(idx), -1)
        for rank in range(order.shape[0]):
            todo = np.isnan(out)
            if not todo.any():
                break
            k = order[rank, seg[todo]]
            vals = self.values[k, idx[todo]]
            ok = np.isfinite(score[k, seg[todo]]) & np.isfinite(vals)
            where = np.flatnonzero(todo)[ok]
            out[where] = vals[ok]
            source[where] = k[ok]
        return (out, source) if return_index else out
