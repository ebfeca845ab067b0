"""Forward kinematics of :class:`~arkit.tracking.Body`: the joints' world frames at a pose.

Each joint's rotation is the product of its rotation channels in the order the joint
lists them (BVH: ``R = R_first R_second R_third`` on column vectors), and a joint sits
at ``parent position + parent rotation @ offset``, where a position channel replaces that
component of the offset. The frames place the surface points ``p = f(q)`` (eq. (2)), and
the world axis of each channel gives the Jacobian (eq. (3), :mod:`arkit.tracking.jacobian`).

:class:`Kinematics` is a mixin of ``Body``: it uses the tree that ``Body.__init__`` reads
(``names``, ``parents``, ``offsets``, ``channels``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import ShapeError

ROTATIONS = {"Xrotation": 0, "Yrotation": 1, "Zrotation": 2}
POSITIONS = {"Xposition": 0, "Yposition": 1, "Zposition": 2}
#: poses whose forward kinematics are kept (least recently used dropped): a frame's solves, starts,
#: regain trials and searches come back to a few of them
FK_MEMO = 16


class Kinematics:
    """The joints' world rotations, positions and channel axes at a pose (a mixin of ``Body``)."""

    def _setup_kinematics(self) -> None:
        J = len(self.names)
        n = len(self.channels)
        self.channel_joint = np.array([self._index[j] for j, _ in self.channels], dtype=int)
        self.channel_is_rotation = np.array([c in ROTATIONS for _, c in self.channels])
        self.channel_axis = np.array([ROTATIONS.get(c, POSITIONS.get(c)) for _, c in self.channels])
        # slots: up to three rotation channels per joint; index n is the identity
        slots = np.full((J, 3), n, dtype=int)
        position = np.full((J, 3), -1, dtype=int)
        self._slot_of = np.full(n, -1, dtype=int)
        for j, chans in enumerate(self.joint_channels):
            k = 0
            for c in chans:
                i = self._channel_index[(self.names[j], c)]
                if c in ROTATIONS:
                    slots[j, k] = i
                    self._slot_of[i] = k
                    k += 1
                else:
                    position[j, POSITIONS[c]] = i
        self._slots, self._position = slots, position
        # elementary rotations as M = P0 + cos(theta) Pc + sin(theta) Ps, one per rotation channel
        self._rot_ids = np.flatnonzero(self.channel_is_rotation)
        self._pos_ids = np.flatnonzero(~self.channel_is_rotation)
        self._pos_joint = self.channel_joint[self._pos_ids]
        self._pos_axis = self.channel_axis[self._pos_ids]
        nr = self._rot_ids.size
        self._P0 = np.zeros((nr, 3, 3))
        self._Pc = np.zeros((nr, 3, 3))
        self._Ps = np.zeros((nr, 3, 3))
        for r, i in enumerate(self._rot_ids):
            axis = self.channel_axis[i]
            a, b = [(1, 2), (2, 0), (0, 1)][axis]
            self._P0[r, axis, axis] = 1.0
            self._Pc[r, a, a] = self._Pc[r, b, b] = 1.0
            self._Ps[r, a, b], self._Ps[r, b, a] = -1.0, 1.0
        remap = np.full(n + 1, nr)
        remap[self._rot_ids] = np.arange(nr)
        self._slots = remap[slots]  # into M, whose last entry is the identity
        self._M = np.zeros((nr + 1, 3, 3))
        self._M[-1] = np.eye(3)
        self._M[:-1] = self._P0  # the fixed axis; cos and sin go into the flat positions below
        cos_at, sin_at, msin_at = [], [], []
        for r, i in enumerate(self._rot_ids):
            a, b = [(1, 2), (2, 0), (0, 1)][self.channel_axis[i]]
            cos_at += [(r * 3 + a) * 3 + a, (r * 3 + b) * 3 + b]
            sin_at.append((r * 3 + b) * 3 + a)
            msin_at.append((r * 3 + a) * 3 + b)
        self._cos_at, self._sin_at, self._msin_at = (np.array(x, dtype=int) for x in (cos_at, sin_at, msin_at))
        self._fk_cache: dict = {}
        self._surface_cache: dict = {}
        self._mask_memo = None
        depth = np.zeros(J, dtype=int)
        for j in range(1, J):
            depth[j] = depth[self.parents[j]] + 1
        self._levels = [np.flatnonzero(depth == d) for d in range(1, depth.max() + 1)] if J > 1 else []
        self._level_pairs = [(idx, self.parents[idx]) for idx in self._levels]
        # pointer doubling for the forward kinematics: after round r, every joint's transform is
        # composed with its ancestors up to 2^r levels up; ceil(log2(depth)) rounds reach the root
        up = np.where(self.parents < 0, J, self.parents)  # J: the identity, above the root
        rounds = []
        while (up < J).any():
            rounds.append(up.copy())
            up = np.where(up < J, np.append(up, J)[up], J)
        self._doubling = rounds
        self._T = np.zeros((J + 1, 4, 4))
        self._T[:, 3, 3] = 1.0
        self._T[J, :3, :3] = np.eye(3)
        self._eyes = np.broadcast_to(np.eye(3), (J, 3, 3))
        self._axis_slot = np.maximum(self._slot_of, 0)
        self._axis_parent = np.where(self.parents < 0, J, self.parents)[self.channel_joint]  # J: identity
        # column `axis` of the slot's prefix rotation of each channel's joint, as flat positions
        # into the stacked (3, J, 3, 3) prefixes [identity, first, first second]
        rows = np.arange(3)
        self._prefix_at = (((self._axis_slot[:, None] * J + self.channel_joint[:, None]) * 3 + rows) * 3
                           + self.channel_axis[:, None])
        desc = np.eye(J, dtype=bool)
        for j in range(J - 1, 0, -1):
            desc[self.parents[j]] |= desc[j]
        self._descendants = desc  # desc[a, b]: b is a or below a
        self.children = [np.flatnonzero(self.parents == j) for j in range(J)]

    def _forward(self, q: np.ndarray):
        """Global rotations (J,3,3), joint positions (J,3) and world axes of every channel (n,3).

        The last ``FK_MEMO`` poses' results are memoised: a frame asks for the same poses
        several times (points, normals, Jacobian, keyframe lookup).
        """
        if q.shape != (self.n_channels,):  # every public pose entry point comes through here
            raise ShapeError(f"a pose vector must have {self.n_channels} entries (one per channel), "
                             f"got shape {q.shape}")
        key = q.tobytes()
        hit = self._fk_cache.pop(key, None)
        if hit is not None:
            self._fk_cache[key] = hit  # the most recently used last
            return hit
        theta = np.deg2rad(q[self._rot_ids])
        M = self._M.copy()  # scratch buffers are copied: no state shared between calls
        # M = P0 + cos Pc + sin Ps, entry by entry (the same values; 0 - sin keeps a zero's sign)
        c, sn = np.cos(theta), np.sin(theta)
        flat = M.reshape(-1)
        flat[self._cos_at] = np.repeat(c, 2)
        flat[self._sin_at] = sn
        flat[self._msin_at] = 0.0 - sn
        S = self._slots
        pre1 = M[S[:, 0]]
        pre2 = pre1 @ M[S[:, 1]]
        # every joint's local transform as a 4x4 matrix, the identity above the root in row J
        J = len(self.names)
        T = self._T.copy()
        T[:J, :3, :3] = pre2 @ M[S[:, 2]]
        T[:J, :3, 3] = self.offsets
        # a position channel replaces that component of the OFFSET (arkit.io.skeleton's convention)
        T[self._pos_joint, self._pos_axis, 3] = q[self._pos_ids]
        # global frames by pointer doubling (see _setup_kinematics): one batched product a round
        G = T
        for up in self._doubling:
            G[:J] = G[up] @ G[:J]
        Rg, pg = G[:J, :3, :3], G[:J, :3, 3]
        # world axis of each channel: the parent's rotation times the rotations listed before it
        # (slot 0, the identity, for a position channel), applied to the channel's own axis
        prefix = np.concatenate([self._eyes.reshape(-1), pre1.reshape(-1), pre2.reshape(-1)])[self._prefix_at]
        axes = np.einsum("nij,nj->ni", G[self._axis_parent, :3, :3], prefix)
        Rg, pg = np.ascontiguousarray(Rg), np.ascontiguousarray(pg)
        for a in (Rg, pg, axes):  # memoised and handed out again: read-only, as documented
            a.flags.writeable = False
        if len(self._fk_cache) >= FK_MEMO:
            self._fk_cache.pop(next(iter(self._fk_cache)), None)  # the least recently used
        self._fk_cache[key] = (Rg, pg, axes)
        return Rg, pg, axes

    def joint_positions(self, pose) -> pd.DataFrame:
        """World positions of the joints, a DataFrame (joint by x, y, z).

        Examples
        --------
        >>> from arkit.tracking import Body
        >>> Body.human().joint_positions(Body.human().rest_pose()).loc["Head"].round(2).tolist()
        [0.0, 1.57, 0.0]
        """
        _, pg, _ = self._forward(self.vector(pose))
        return pd.DataFrame(pg, index=pd.Index(self.names, name="joint"), columns=["x", "y", "z"])

    def transforms(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """Global rotation (J, 3, 3) and position (J, 3) of every joint frame."""
        fast = isinstance(pose, np.ndarray) and pose.shape == (self.n_channels,) and pose.dtype == float \
            and np.isfinite(pose).all()
        Rg, pg, _ = self._forward(pose if fast else self.vector(pose))
        return Rg, pg
