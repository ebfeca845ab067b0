"""The Jacobian ``J = df/dq`` (eq. (3)) of :class:`~arkit.tracking.Body`'s surface points.

A rotation channel of joint j turns every point below j about the channel's world axis
``a`` through the joint, ``dp/dtheta = a x (p - o_j)``; a position channel moves them along
its axis. The tracker needs J only contracted with eq. (1)'s image-gradient vectors
``w``, so :meth:`Jacobian.jacobian_rows` forms ``w . J`` without J.

:class:`Jacobian` is a mixin of ``Body``: it uses the frames of
:mod:`arkit.tracking.kinematics` and the points of :mod:`arkit.tracking.surface`.
"""

from __future__ import annotations

import numpy as np


class Jacobian:
    """Eq. (3) for the sample points, whole or contracted with row vectors (a mixin of ``Body``)."""

    def moved_points(self, channel_ids) -> np.ndarray:
        """A bool mask over the sample points: moved by at least one of the channels ``channel_ids``.

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> body = Body.human()
        >>> moved = body.moved_points([body.channel_index(("RightLeg", "Xrotation"))])
        >>> sorted(set(body.point_segments[moved]))
        ['RightFoot', 'RightLeg']
        """
        ids = np.asarray(channel_ids, dtype=int).reshape(-1)
        return self._descendants[self.channel_joint[ids]][:, self.point_joint].any(axis=0)


    def jacobian(self, pose, dofs=None) -> np.ndarray:
        """The analytic Jacobian ``J = df/dq`` (eq. (3)) of the sample points: (N, 3, K).

        Column ``k`` is the world velocity of every point per unit of ``dofs[k]``
        (per degree for rotations, per length unit for positions). A rotation
        channel of joint j turns every point below j about the channel's world
        axis ``a`` through the joint: ``dp/dtheta = a x (p - o_j)``.

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> body = Body.human()
        >>> J = body.jacobian(body.rest_pose(), dofs=[("Hips", "Xposition")])
        >>> bool(np.allclose(J[:, :, 0], [1.0, 0.0, 0.0]))
        True
        """
        dofs = self.dofs if dofs is None else self._check_dofs(dofs)
        q = self.vector(pose)
        Rg, pg, axes = self._forward(q)
        p = self._points(Rg, pg)
        return self._jacobian(p, self.point_joint, pg, axes, [self._channel_index[d] for d in dofs])

    def _jacobian(self, p, point_joint, pg, axes, channel_ids) -> np.ndarray:
        ids = np.asarray(channel_ids, dtype=int)
        cj = self.channel_joint[ids]
        mask = self._descendants[cj][:, point_joint].T  # (N, K)
        A = axes[ids]  # (K, 3)
        rot = self.channel_is_rotation[ids]
        lever = p[:, None, :] - pg[cj][None, :, :]  # (N, K, 3)
        cols = np.where(rot[None, :, None], np.cross(A[None, :, :], lever) * (np.pi / 180.0), A[None, :, :])
        return np.transpose(cols * mask[:, :, None], (0, 2, 1))

    def point_positions(self, Rg: np.ndarray, pg: np.ndarray, subset: np.ndarray) -> np.ndarray:
        """World positions (n, 3) of the sample points ``subset`` for joint frames ``Rg, pg``
        (from :meth:`kinematics`): eq. (2) for a few points."""
        return self._points(Rg, pg, subset)

    def jacobian_rows(self, w: np.ndarray, p: np.ndarray, subset: np.ndarray, pg, axes, channel_ids, *,
                      moved: np.ndarray | None = None) -> np.ndarray:
        """``w_i . J_i`` for row vectors ``w`` (N, 3) at points ``p``: an (N, K) array, without forming J.

        For a rotation channel, ``w . (a x (p - o)) = a . (p x w) - w . (a x o)``. ``moved`` is the
        (N, K) bool mask of which channel moves which point of ``subset``, if the caller keeps it
        (``descendants[channel_joint[channel_ids]][:, point_joint[subset]].T``).
        """
        ids = np.asarray(channel_ids, dtype=int)
        cj = self.channel_joint[ids]
        A = axes[ids]
        rot = self.channel_is_rotation[ids]
        # one product: [p x w, w] (N, 6) times the (6, K) columns [a; -(a x o)] (rotations, per degree)
        # or [0; a] (positions)
        B = np.empty((6, len(ids)))
        B[:3] = A.T * (np.pi / 180.0)
        B[3:] = -_cross(A, pg[cj]).T * (np.pi / 180.0)
        if not rot.all():
            B[:3, ~rot] = 0.0
            B[3:, ~rot] = A[~rot].T
        pw = np.empty((len(w), 6))
        _cross(p, w, out=pw[:, :3])
        pw[:, 3:] = w
        return (pw @ B) * (self._point_dof_mask(subset, ids) if moved is None else moved)

    def _point_dof_mask(self, subset: np.ndarray, ids: np.ndarray) -> np.ndarray:
        key = (subset.tobytes(), ids.tobytes())
        memo = self._mask_memo  # one (key, value) tuple, read and replaced as a whole
        if memo is None or memo[0] != key:
            memo = (key, self._descendants[self.channel_joint[ids]][:, self.point_joint[subset]].T)
            memo[1].flags.writeable = False
            self._mask_memo = memo
        return memo[1]


def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (``np.cross`` without its axis handling), into ``out``."""
    if out is None:
        out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
