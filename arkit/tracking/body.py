"""An articulated body: a kinematic tree of rigid, ellipsoidal segments.

Each joint has up to three rotation channels (and the root three position
channels too), composed in the order the joint lists them, as in BVH and
:mod:`arkit.io.skeleton`: for ``CHANNELS 3 Zrotation Yrotation Xrotation`` the
joint's rotation is ``R = Rz Ry Rx`` acting on column vectors in the joint's
local frame. A joint sits at ``parent position + parent rotation @ offset``,
where a position channel replaces that component of the offset.

Segments are named by the joint at their proximal end, the joint whose rotation
moves them. Each segment is one or more ellipsoids fixed in its joint's frame,
and carries surface sample points: their world positions are ``p = f(q)``
(eq. (2)) and :meth:`Body.jacobian` gives ``J = df/dq`` (eq. (3)).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import _numeric_array, check_finite, check_positive
from ..errors import ArkitTypeError, ArkitValueError, ShapeError, UnknownNameError
from .surface import Shape, Surface

__all__ = ["Body", "Shape"]

ROTATIONS = {"Xrotation": 0, "Yrotation": 1, "Zrotation": 2}
POSITIONS = {"Xposition": 0, "Yposition": 1, "Zposition": 2}


def _joint_fields(joint) -> tuple[str, object, np.ndarray, tuple[str, ...], np.ndarray | None]:
    """Read (name, parent, offset, channels, end) from a Skeleton joint, a dict or a tuple."""
    if isinstance(joint, Mapping):
        get = joint.get
    elif isinstance(joint, (tuple, list)):
        values = dict(zip(("name", "parent", "offset", "channels", "end"), joint))
        get = values.get
    else:
        def get(key, default=None):
            return getattr(joint, key, default)
    name = get("name")
    if not isinstance(name, str) or not name:
        raise ArkitTypeError(f"every joint needs a name string, got {name!r}")
    end = None
    for key in ("end", "end_site", "end_offset", "end_site_offset"):
        if get(key) is not None:
            end = np.asarray(get(key), dtype=float).reshape(3)
            break
    offset = np.asarray(get("offset", (0.0, 0.0, 0.0)), dtype=float).reshape(3)
    channels = tuple(get("channels", ()) or ())
    return name, get("parent"), offset, channels, end


class Body(Surface):
    """A kinematic tree of rigid segments with 1-3 rotational DOFs per joint plus the root's pose.

    Parameters
    ----------
    joints : sequence
        The joints in topological order (parents first), each a Skeleton joint
        (``name, parent, offset, channels`` attributes), a dict with those keys,
        or a tuple ``(name, parent, offset, channels[, end])``. ``parent`` is a
        joint name, an index, or None / -1 for the root. ``end`` is an optional
        End Site offset.
    shapes : sequence of Shape, optional
        The segments' ellipsoids. By default one per bone, sized from the bone
        lengths (see :meth:`from_bvh`).
    radius : float or dict, optional
        For the automatic shapes: a radius for every limb bone, or per joint name
        (a number, or a ``(lateral, depth)`` pair).
    dofs : list of (joint, channel), optional
        The tracked joint parameters; default every channel.
    spacing : float, optional
        Distance between surface sample points; default 1/80 of the body's height.

    Examples
    --------
    >>> body = Body.human()
    >>> body.n_channels, len(body.dofs)
    (54, 54)
    >>> leg = body.with_dofs([("RightLeg", "Xrotation")])
    >>> leg.jacobian(leg.rest_pose()).shape[1:]
    (3, 1)
    """

    def __init__(self, joints: Sequence, *, shapes: Sequence[Shape] | None = None, radius=None,
                 dofs=None, spacing: float | None = None, lateral=(1.0, 0.0, 0.0)) -> None:
        if isinstance(joints, (str, bytes)) or not isinstance(joints, Sequence) or len(joints) == 0:
            raise ArkitTypeError("joints must be a non-empty sequence of joints")
        names, parents, offsets, channels, ends = [], [], [], [], []
        for j, joint in enumerate(joints):
            name, parent, offset, chans, end = _joint_fields(joint)
            if name in names:
                raise ArkitValueError(f"joint name {name!r} appears twice")
            if parent is None or (isinstance(parent, (int, np.integer)) and parent < 0):
                p = -1
            elif isinstance(parent, str):
                if parent not in names:
                    raise ArkitValueError(f"joint {name!r}: parent {parent!r} must come before it")
                p = names.index(parent)
            elif isinstance(parent, (int, np.integer)):
                if parent >= j:
                    raise ArkitValueError(f"joint {name!r}: parent index {parent} must come before it")
                p = int(parent)
            else:
                raise ArkitTypeError(f"joint {name!r}: parent must be a name or an index, got {parent!r}")
            for c in chans:
                if c not in ROTATIONS and c not in POSITIONS:
                    raise ArkitValueError(f"joint {name!r}: unknown channel {c!r}")
            if sum(c in ROTATIONS for c in chans) > 3 or len(set(chans)) != len(chans):
                raise ArkitValueError(f"joint {name!r}: channels {chans} repeat an axis")
            check_finite(offset, f"offset of joint {name!r}")
            names.append(name), parents.append(p), offsets.append(offset), channels.append(chans)
            ends.append(end)
        if parents.count(-1) != 1 or parents[0] != -1:
            raise ArkitValueError("the body must have exactly one root, listed first")
        self.names: tuple[str, ...] = tuple(names)
        self.parents = np.array(parents)
        self.offsets = np.array(offsets)
        self.joint_channels: tuple[tuple[str, ...], ...] = tuple(channels)
        self._ends = ends
        self.lateral = np.asarray(lateral, float)
        self._index = {n: j for j, n in enumerate(names)}
        self.channels: tuple[tuple[str, str], ...] = tuple((n, c) for n, cs in zip(names, channels) for c in cs)
        self._channel_index = {key: i for i, key in enumerate(self.channels)}
        self._setup_kinematics()
        rest = self._forward(self._rest_vector())[1]
        self.height = float(max(np.ptp(rest[:, 1]), np.ptp(rest, axis=0).max(), 1e-9))
        if shapes is None:
            shapes = self._default_shapes(radius)
        self.shapes: tuple[Shape, ...] = tuple(shapes)
        if not self.shapes:
            raise ArkitValueError("the body has no segments with a shape (all bones have zero length)")
        self.spacing = (check_positive(spacing, "spacing", strict=True) if spacing is not None
                        else self.height / 80.0)
        self._setup_shapes()
        self.dofs = self._check_dofs(dofs)

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def from_bvh(cls, source, *, radius=None, dofs=None, spacing: float | None = None) -> "Body":
        """Build a body from a BVH file or a skeleton (``read_bvh(path).attrs["skeleton"]``).

        Each joint keeps its channel order. Every bone (joint to child, or to its
        End Site) becomes an ellipsoid of the joint's segment; the trunk's are wide,
        the limbs' have a radius of 0.15 bone lengths unless ``radius`` says otherwise.

        Examples
        --------
        >>> from arkit.datasets import data_dir
        >>> body = Body.from_bvh(data_dir() / "cmu" / "02_01.bvh")
        >>> "RightForeArm" in body.segments
        True
        """
        from ..io import Skeleton, read_bvh  # noqa: PLC0415 (io is a lower layer; import when needed)

        if isinstance(source, (str, Path)):
            skeleton = read_bvh(source).attrs["skeleton"]
        elif isinstance(source, (Skeleton, Mapping, list, tuple)):
            skeleton = source
        else:
            raise ArkitTypeError(f"source must be a BVH path or a Skeleton, got {type(source).__name__}")
        joints = getattr(skeleton, "joints", skeleton)
        if isinstance(joints, Mapping):
            joints = list(joints.values())
        return cls(list(joints), radius=radius, dofs=dofs, spacing=spacing)

    @classmethod
    def human(cls, *, dofs=None, spacing: float | None = None) -> "Body":
        """A simple built-in human, 1.75 m tall, standing with arms down, facing +z (y up, x left).

        Every joint has the channels ``Zrotation Xrotation Yrotation``; for the
        limbs Xrotation is flexion (negative swings an arm or thigh forward, as in CMU) and
        Yrotation is the twist about the bone. The root also has positions.

        Examples
        --------
        >>> body = Body.human()
        >>> body.segments[:4]
        ('Hips', 'LeftUpLeg', 'LeftLeg', 'LeftFoot')
        """
        rot = ("Zrotation", "Xrotation", "Yrotation")
        root = ("Xposition", "Yposition", "Zposition") + rot
        joints = [("Hips", None, (0.0, 0.95, 0.0), root)]
        shapes = [Shape("Hips", (0, -0.07, 0), (0, 0.08, 0), 0.16, 0.11)]
        for side, sx in (("Left", 1.0), ("Right", -1.0)):
            joints += [(f"{side}UpLeg", "Hips", (0.09 * sx, -0.04, 0.0), rot),
                       (f"{side}Leg", f"{side}UpLeg", (0.0, -0.43, 0.0), rot),
                       (f"{side}Foot", f"{side}Leg", (0.0, -0.43, 0.0), rot)]
            shapes += [Shape(f"{side}UpLeg", (0, 0, 0), (0, -0.43, 0), 0.075, 0.075),
                       Shape(f"{side}Leg", (0, 0, 0), (0, -0.43, 0), 0.055, 0.055),
                       Shape(f"{side}Foot", (0, -0.02, -0.04), (0, -0.06, 0.16), 0.045, 0.04)]
        joints += [("Spine", "Hips", (0.0, 0.10, 0.0), rot), ("Chest", "Spine", (0.0, 0.20, 0.0), rot),
                   ("Neck", "Chest", (0.0, 0.24, 0.0), rot), ("Head", "Neck", (0.0, 0.08, 0.0), rot)]
        shapes += [Shape("Spine", (0, 0, 0), (0, 0.20, 0), 0.15, 0.10),
                   Shape("Chest", (0, 0, 0), (0, 0.24, 0), 0.18, 0.115, overlap=0.3),
                   Shape("Neck", (0, 0, 0), (0, 0.08, 0), 0.05, 0.05),
                   Shape("Head", (0, 0, 0.01), (0, 0.22, 0.01), 0.08, 0.095, overlap=0.2)]
        for side, sx in (("Left", 1.0), ("Right", -1.0)):
            joints += [(f"{side}Arm", "Chest", (0.20 * sx, 0.20, 0.0), rot),
                       (f"{side}ForeArm", f"{side}Arm", (0.0, -0.29, 0.0), rot),
                       (f"{side}Hand", f"{side}ForeArm", (0.0, -0.26, 0.0), rot)]
            shapes += [Shape(f"{side}Arm", (0, 0, 0), (0, -0.29, 0), 0.05, 0.05),
                       Shape(f"{side}ForeArm", (0, 0, 0), (0, -0.26, 0), 0.04, 0.04),
                       Shape(f"{side}Hand", (0, 0, 0), (0, -0.17, 0), 0.04, 0.022)]
        return cls(joints, shapes=shapes, dofs=dofs, spacing=spacing)

    def with_dofs(self, dofs) -> "Body":
        """The same body with another selection of tracked parameters."""
        other = object.__new__(Body)
        other.__dict__.update(self.__dict__)
        other.dofs = self._check_dofs(dofs)
        return other

    # -- set-up ----------------------------------------------------------------------------
    def check_dofs(self, dofs) -> tuple[tuple[str, str], ...]:
        """``dofs`` checked against the body's channels, as a tuple of (joint, channel) pairs.

        None means every channel. Unknown joints or channels and repeats raise an
        :class:`~arkit.errors.ArkitValueError` that names them.

        Examples
        --------
        >>> Body.human().check_dofs([["RightLeg", "Xrotation"]])
        (('RightLeg', 'Xrotation'),)
        """
        return self._check_dofs(dofs)

    def _check_dofs(self, dofs) -> tuple[tuple[str, str], ...]:
        if dofs is None:
            return self.channels
        if isinstance(dofs, (str, bytes)):
            raise ArkitTypeError("dofs must be a list of (joint, channel) pairs, got a string")
        out = []
        for d in dofs:
            if not isinstance(d, (tuple, list)) or len(d) != 2:
                raise ArkitTypeError(f"dofs must be (joint, channel) pairs; got {d!r}")
            key = (str(d[0]), str(d[1]))
            if key not in self._channel_index:
                if key[0] not in self._index:
                    raise ArkitValueError(f"dofs: unknown joint {key[0]!r}")
                raise ArkitValueError(f"dofs: joint {key[0]!r} has no channel {key[1]!r} "
                                      f"(it has {list(self.joint_channels[self._index[key[0]]])})")
            if key in out:
                raise ArkitValueError(f"dofs: {key} is listed twice")
            out.append(key)
        if not out:
            raise ArkitValueError("dofs is empty; select at least one (joint, channel)")
        return tuple(out)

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
        self._fk_cache: dict = {}
        self._surface_cache: dict = {}
        self._mask_key, self._mask_value = None, None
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
        desc = np.eye(J, dtype=bool)
        for j in range(J - 1, 0, -1):
            desc[self.parents[j]] |= desc[j]
        self._descendants = desc  # desc[a, b]: b is a or below a
        self.children = [np.flatnonzero(self.parents == j) for j in range(J)]

    def joint_index(self, joint: str) -> int:
        """Position of ``joint`` in :attr:`names`.

        Examples
        --------
        >>> Body.human().joint_index("Hips")
        0
        """
        if joint not in self._index:
            raise UnknownNameError(f"{joint!r} is not a joint of the body (joints: {list(self.names[:4])}, ...)")
        return self._index[joint]

    def channel_index(self, dof) -> int:
        """Position of the (joint, channel) pair ``dof`` in :attr:`channels`.

        Examples
        --------
        >>> body = Body.human()
        >>> body.channels[body.channel_index(("Hips", "Yposition"))]
        ('Hips', 'Yposition')
        """
        key = tuple(dof) if isinstance(dof, (tuple, list)) else dof
        if key not in self._channel_index:
            raise UnknownNameError(f"{dof!r} is not a (joint, channel) pair of the body")
        return self._channel_index[key]

    def has_channel(self, dof) -> bool:
        """Whether ``dof`` is a (joint, channel) pair of the body."""
        return isinstance(dof, (tuple, list)) and tuple(dof) in self._channel_index

    @property
    def descendants(self) -> np.ndarray:
        """``descendants[a, b]``: joint ``b`` is ``a`` or below it (a read-only (J, J) bool array)."""
        view = self._descendants.view()
        view.flags.writeable = False
        return view

    @property
    def segment_joints(self) -> np.ndarray:
        """The joint index of every segment (:attr:`segments` are named by their joint)."""
        return np.array([self._index[s] for s in self.segments])

    def moved_points(self, channel_ids) -> np.ndarray:
        """A bool mask over the sample points: moved by at least one of the channels ``channel_ids``.

        Examples
        --------
        >>> body = Body.human()
        >>> moved = body.moved_points([body.channel_index(("RightLeg", "Xrotation"))])
        >>> sorted(set(body.point_segments[moved]))
        ['RightFoot', 'RightLeg']
        """
        ids = np.asarray(channel_ids, dtype=int).reshape(-1)
        return self._descendants[self.channel_joint[ids]][:, self.point_joint].any(axis=0)

    # -- poses -----------------------------------------------------------------------------
    @property
    def n_channels(self) -> int:
        """Number of joint parameters (every channel of every joint)."""
        return len(self.channels)

    @property
    def point_segments(self) -> np.ndarray:
        """The segment name of each sample point (rows of :meth:`points`)."""
        return np.asarray(self.segments, dtype=object)[self.point_segment_index]

    def rest_pose(self) -> pd.Series:
        """The rest pose, a Series on (joint, channel): rotations 0, positions at the offsets."""
        index = pd.MultiIndex.from_tuples(self.channels, names=["joint", "channel"])
        return pd.Series(self._rest_vector(), index=index, name="rest")

    def _rest_vector(self) -> np.ndarray:
        q = np.zeros(self.n_channels)
        pos = ~self.channel_is_rotation
        q[pos] = self.offsets[self.channel_joint[pos], self.channel_axis[pos]]
        return q

    def vector(self, pose, name: str = "pose") -> np.ndarray:
        """A pose as the numeric vector over :attr:`channels`.

        ``pose`` is a Series on (joint, channel) pairs (extra entries are ignored),
        a dict with such keys, or an array of length :attr:`n_channels`.
        """
        if isinstance(pose, pd.DataFrame):
            raise ShapeError(f"{name} must be one pose (a Series), got a DataFrame of {len(pose)} rows")
        if isinstance(pose, (pd.Series, Mapping)):
            series = pose if isinstance(pose, pd.Series) else pd.Series(dict(pose))
            lookup = {(k if isinstance(k, tuple) else (k,)): v for k, v in series.items()}
            missing = [c for c in self.channels if c not in lookup]
            if missing:
                more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
                raise ArkitValueError(f"{name} lacks {len(missing)} channel(s) of the body: "
                                      f"{missing[:5]}{more}")
            q = _numeric_array([lookup[c] for c in self.channels], name)
        else:
            q = _numeric_array(pose, name).reshape(-1)
            if q.shape != (self.n_channels,):
                raise ShapeError(f"{name} must have {self.n_channels} entries (one per channel), got {q.size}")
        check_finite(q, name)
        return q

    # -- kinematics (eq. 2) ----------------------------------------------------------------
    def _forward(self, q: np.ndarray):
        """Global rotations (J,3,3), joint positions (J,3) and world axes of every channel (n,3).

        The last few results are memoised: a frame asks for the same poses several
        times (points, normals, Jacobian, keyframe lookup).
        """
        key = q.tobytes()
        hit = self._fk_cache.get(key)
        if hit is not None:
            return hit
        theta = np.deg2rad(q[self._rot_ids])
        M = self._M
        M[:-1] = self._P0 + np.cos(theta)[:, None, None] * self._Pc + np.sin(theta)[:, None, None] * self._Ps
        S = self._slots
        pre1 = M[S[:, 0]]
        pre2 = pre1 @ M[S[:, 1]]
        local = pre2 @ M[S[:, 2]]
        # a position channel replaces that component of the OFFSET (arkit.io.skeleton's convention)
        trans = self.offsets.copy()
        trans[self._pos_joint, self._pos_axis] = q[self._pos_ids]
        # global frames by pointer doubling (see _setup_kinematics): a few batched products
        J = len(self.names)
        Rg = np.empty((J + 1, 3, 3))
        pg = np.empty((J + 1, 3))
        Rg[:J], pg[:J] = local[:J], trans
        Rg[J], pg[J] = np.eye(3), 0.0
        for up in self._doubling:
            Ru = Rg[up]
            pg[:J] = pg[up] + np.einsum("jab,jb->ja", Ru, pg[:J])
            Rg[:J] = Ru @ Rg[:J]
        Rg, pg = Rg[:J], pg[:J]
        # world axis of each channel: parent rotation times the rotations listed before it
        Rp = np.empty_like(Rg)
        Rp[0] = np.eye(3)
        Rp[1:] = Rg[self.parents[1:]]
        cj = self.channel_joint
        frames = Rp[cj]
        rot = self._rot_ids
        slot = self._slot_of[rot]
        prefix = np.stack([np.broadcast_to(np.eye(3), pre1.shape), pre1, pre2], axis=1)[cj[rot], slot]
        frames[rot] = frames[rot] @ prefix
        axes = frames[np.arange(len(cj)), :, self.channel_axis]
        if len(self._fk_cache) >= 6:
            self._fk_cache.pop(next(iter(self._fk_cache)))
        self._fk_cache[key] = (Rg, pg, axes)
        return Rg, pg, axes

    def joint_positions(self, pose) -> pd.DataFrame:
        """World positions of the joints, a DataFrame (joint by x, y, z).

        Examples
        --------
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

    @property
    def bones(self) -> tuple[tuple[str, str], ...]:
        """The (parent, child) joint pairs of the tree, for drawing a stick figure.

        Examples
        --------
        >>> Body.human().bones[:2]
        (('Hips', 'LeftUpLeg'), ('LeftUpLeg', 'LeftLeg'))
        """
        return tuple((self.names[p], self.names[j]) for j, p in enumerate(self.parents) if p >= 0)

    def jacobian(self, pose, dofs=None) -> np.ndarray:
        """The analytic Jacobian ``J = df/dq`` (eq. (3)) of the sample points: (N, 3, K).

        Column ``k`` is the world velocity of every point per unit of ``dofs[k]``
        (per degree for rotations, per length unit for positions). A rotation
        channel of joint j turns every point below j about the channel's world
        axis ``a`` through the joint: ``dp/dtheta = a x (p - o_j)``.

        Examples
        --------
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

    def jacobian_rows(self, w: np.ndarray, p: np.ndarray, subset: np.ndarray, pg, axes, channel_ids) -> np.ndarray:
        """``w_i . J_i`` for row vectors ``w`` (N, 3) at points ``p``: an (N, K) array, without forming J.

        For a rotation channel, ``w . (a x (p - o)) = a . (p x w) - w . (a x o)``.
        """
        ids = np.asarray(channel_ids, dtype=int)
        cj = self.channel_joint[ids]
        A = axes[ids]
        rot = self.channel_is_rotation[ids]
        pw = _cross(p, w)
        ao = _cross(A, pg[cj])
        G = np.where(rot[None, :], (pw @ A.T - w @ ao.T) * (np.pi / 180.0), w @ A.T)
        mask = self._point_dof_mask(subset, ids)
        return G * mask

    def _point_dof_mask(self, subset: np.ndarray, ids: np.ndarray) -> np.ndarray:
        key = (subset.tobytes(), ids.tobytes())
        if self._mask_key != key:
            self._mask_key = key
            self._mask_value = self._descendants[self.channel_joint[ids]][:, self.point_joint[subset]].T
        return self._mask_value

    def channel_ids(self, dofs) -> np.ndarray:
        """Positions of the given (joint, channel) pairs in :attr:`channels`."""
        return np.array([self._channel_index[d] for d in self._check_dofs(dofs)], dtype=int)

    def dof_segments(self, dof) -> list[str]:
        """The segments whose visibility decides if ``dof`` can be tracked: its joint's own
        segment, or if that joint has no shape, the nearest segments below it."""
        if not isinstance(dof, tuple) or len(dof) != 2 or dof[0] not in self._index:
            raise UnknownNameError(f"dof must be a (joint, channel) pair of this body, got {dof!r}")
        j = self._index[dof[0]]
        own = [s for s in self.segments if self._index[s] == j]
        if own:
            return own
        below = [self._index[s] for s in self.segments if self._descendants[j, self._index[s]]]
        if not below:
            return []
        depth = {b: self._depth(b) for b in below}
        best = min(depth.values())
        return [self.names[b] for b in below if depth[b] == best]

    def _depth(self, j: int) -> int:
        d = 0
        while self.parents[j] >= 0:
            j, d = self.parents[j], d + 1
        return d

    def extent_points(self, pose=None) -> np.ndarray:
        """Sample points for framing: of the rest pose, one pose, or up to 25 frames of a motion."""
        if pose is None:
            return self.points(self._rest_vector())
        if isinstance(pose, pd.DataFrame):
            rows = np.unique(np.linspace(0, len(pose) - 1, min(len(pose), 25)).astype(int))
            return np.vstack([self.points(self.vector(pose.iloc[r], "pose")) for r in rows])
        return self.points(pose)

    def __repr__(self) -> str:
        return (f"Body({len(self.names)} joints, {len(self.segments)} segments, "
                f"{len(self.local_points)} sample points, {len(self.dofs)} dofs)")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (``np.cross`` without its axis handling)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
