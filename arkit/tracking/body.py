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

This module reads and checks the tree, the channels and the poses; the body's other
concerns are mixins: the forward kinematics in :mod:`arkit.tracking.kinematics`, the
Jacobian in :mod:`arkit.tracking.jacobian`, the shapes and surface points in
:mod:`arkit.tracking.surface`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import _numeric_array, check_finite, check_positive
from ..errors import ArkitTypeError, ArkitValueError, ShapeError, UnknownNameError
from .jacobian import Jacobian
from .kinematics import POSITIONS, ROTATIONS, Kinematics
from .surface import Shape, Surface

__all__ = ["Body", "Shape"]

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


class Body(Kinematics, Jacobian, Surface):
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

    @property
    def bones(self) -> tuple[tuple[str, str], ...]:
        """The (parent, child) joint pairs of the tree, for drawing a stick figure.

        Examples
        --------
        >>> Body.human().bones[:2]
        (('Hips', 'LeftUpLeg'), ('LeftUpLeg', 'LeftLeg'))
        """
        return tuple((self.names[p], self.names[j]) for j, p in enumerate(self.parents) if p >= 0)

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
