"""The joint hierarchy of a motion-capture file, and its forward kinematics.

A :class:`Skeleton` is what :func:`arkit.read_bvh` puts in ``frame.attrs["skeleton"]``: the
joints in file order, each with its parent, its OFFSET, its channels in file order and its End
Site. It is plain data (frozen dataclasses and read-only numpy arrays), so the tracker can build
a body model from it without reading the file again.

Rotation convention (BVH)
-------------------------
Angles are in degrees. A joint's ``CHANNELS`` line, read left to right, gives its rotation as

    R = R_first @ R_second @ R_third

acting on column vectors in the joint's local frame (``Zrotation Yrotation Xrotation`` gives
``Rz @ Ry @ Rx``: intrinsic Z, then Y, then X; scipy's ``Rotation.from_euler("ZYX", ...)`` with
upper-case letters). The elementary rotations are right-handed:

    Rz(a) = [[cos a, -sin a, 0], [sin a, cos a, 0], [0, 0, 1]]

and likewise for X and Y. Globally, with ``G`` a joint's global rotation and ``p`` its position,

    G_joint = G_parent @ R_joint
    p_joint = p_parent + G_parent @ t_joint

where ``t_joint`` is the joint's OFFSET. A joint with position channels (the root, and every
joint of the Bandai Namco files) takes its translation from them instead: each ``Xposition``,
``Yposition``, ``Zposition`` value replaces that component of the OFFSET. The root's position is
its translation, its global rotation its local one. An End Site sits at
``p_joint + G_joint @ end_offset``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._validate import _numeric_array, check_finite
from ..errors import ArkitTypeError, ArkitValueError, ShapeError, UnknownNameError

__all__ = ["CHANNEL_NAMES", "Joint", "Skeleton", "euler_matrix"]

#: The six BVH channel names, in their canonical spelling.
CHANNEL_NAMES = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
_AXIS = {"X": 0, "Y": 1, "Z": 2}


def _vector3(value, name: str) -> np.ndarray:
    arr = _numeric_array(value, name).copy()
    if arr.shape != (3,):
        raise ShapeError(f"{name} must have 3 components, got shape {arr.shape}")
    check_finite(arr, name)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Joint:
    """One joint of a :class:`Skeleton`.

    Attributes
    ----------
    name : str
        The joint's name as written in the file.
    parent : str or None
        The parent joint's name; None for the root.
    offset : ndarray, shape (3,)
        The OFFSET: the joint's position in its parent's frame at rest (read-only).
    channels : tuple of str
        The joint's channels in file order, e.g. ``("Zrotation", "Xrotation", "Yrotation")``.
    end_site : ndarray of shape (3,), or None
        The OFFSET of the joint's End Site, if it has one (read-only).

    Examples
    --------
    >>> j = Joint("RightArm", "RightShoulder", [-3.4, 0.0, 0.0], ("Zrotation", "Yrotation", "Xrotation"))
    >>> j.rotation_order
    'ZYX'
    """

    name: str
    parent: str | None
    offset: np.ndarray
    channels: tuple[str, ...]
    end_site: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ArkitTypeError(f"joint name must be a non-empty string, got {self.name!r}")
        if self.parent is not None and not isinstance(self.parent, str):
            raise ArkitTypeError(f"parent of joint {self.name!r} must be a string or None, got {self.parent!r}")
        object.__setattr__(self, "offset", _vector3(self.offset, f"offset of joint {self.name!r}"))
        if self.end_site is not None:
            object.__setattr__(self, "end_site", _vector3(self.end_site, f"end_site of joint {self.name!r}"))
        if isinstance(self.channels, str) or not isinstance(self.channels, (tuple, list)):
            raise ArkitTypeError(f"channels of joint {self.name!r} must be a tuple of channel names, "
                                 f"got {self.channels!r}")
        channels = tuple(self.channels)
        for c in channels:
            if c not in CHANNEL_NAMES:
                raise ArkitValueError(f"joint {self.name!r} has an unknown channel {c!r}; "
                                      f"channels are {', '.join(CHANNEL_NAMES)}")
        if len(set(channels)) != len(channels):
            raise ArkitValueError(f"joint {self.name!r} lists a channel twice: {channels}")
        object.__setattr__(self, "channels", channels)

    @property
    def rotation_order(self) -> str:
        """The axes of the rotation channels in file order, e.g. ``"ZYX"`` ("" if none)."""
        return "".join(c[0] for c in self.channels if c.endswith("rotation"))

    def __eq__(self, other) -> bool:
        if not isinstance(other, Joint):
            return NotImplemented
        return (self.name == other.name and self.parent == other.parent
                and self.channels == other.channels and np.array_equal(self.offset, other.offset)
                and (self.end_site is None) == (other.end_site is None)
                and (self.end_site is None or np.array_equal(self.end_site, other.end_site)))

    __hash__ = None  # type: ignore[assignment]  # equal by value, so not hashable

    def __deepcopy__(self, memo) -> Joint:
        return self  # immutable


def euler_matrix(angles, order: str) -> np.ndarray:
    """Rotation matrices ``R_first @ R_second @ ...`` from Euler angles in degrees.

    Parameters
    ----------
    angles : array_like, shape (..., len(order))
        Angles in degrees, one per letter of ``order``, last axis in the same order.
    order : str
        Axis letters in channel order, e.g. ``"ZYX"`` for ``Rz @ Ry @ Rx``; "" gives identities.

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> R = euler_matrix([90.0, 0.0, 0.0], "ZYX")
    >>> np.round(R @ [1.0, 0.0, 0.0], 12) + 0.0
    array([0., 1., 0.])
    """
    if not isinstance(order, str) or any(a not in _AXIS for a in order.upper()):
        raise ArkitValueError(f"order must be a string of the letters X, Y, Z, got {order!r}")
    order = order.upper()
    a = _numeric_array(angles, "angles")
    if a.shape[-1:] != (len(order),):
        raise ShapeError(f"angles must have {len(order)} values on the last axis for order "
                         f"{order!r}, got shape {a.shape}")
    check_finite(a, "angles")
    a = np.radians(a)
    out = np.broadcast_to(np.eye(3), a.shape[:-1] + (3, 3)).copy()
    for k, axis in enumerate(order):
        c, s = np.cos(a[..., k]), np.sin(a[..., k])
        i, j = [(1, 2), (2, 0), (0, 1)][_AXIS[axis]]  # the plane the axis rotates
        R = np.zeros(a.shape[:-1] + (3, 3))
        R[..., _AXIS[axis], _AXIS[axis]] = 1.0
        R[..., i, i] = c
        R[..., j, j] = c
        R[..., i, j] = -s
        R[..., j, i] = s
        out = out @ R
    return out


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A joint hierarchy: joints in file order, the root first, each parent before its children.

    See the module docstring for the rotation convention.

    Examples
    --------
    >>> sk = Skeleton((Joint("Hips", None, [0, 0, 0], ("Xposition", "Yposition", "Zposition",
    ...                                                 "Zrotation", "Yrotation", "Xrotation")),
    ...                Joint("Spine", "Hips", [0, 5, 0], ("Zrotation", "Xrotation", "Yrotation"),
    ...                      end_site=[0, 3, 0])))
    >>> sk.names
    ('Hips', 'Spine')
    >>> sk.children("Hips"), sk.parent_of("Spine"), sk.rotation_order("Spine")
    (('Spine',), 'Hips', 'ZXY')
    """

    joints: tuple[Joint, ...]
    _index: dict = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.joints, (tuple, list)):
            raise ArkitTypeError(f"joints must be a tuple of Joint objects, got {type(self.joints).__name__}")
        joints = tuple(self.joints)
        if not joints:
            raise ArkitValueError("a Skeleton needs at least one joint")
        index: dict[str, int] = {}
        for k, j in enumerate(joints):
            if not isinstance(j, Joint):
                raise ArkitTypeError(f"joints must be Joint objects, got {type(j).__name__} at position {k}")
            if j.name in index:
                raise ArkitValueError(f"joint name {j.name!r} is used twice")
            if k == 0 and j.parent is not None:
                raise ArkitValueError(f"the first joint ({j.name!r}) must be the root (parent None)")
            if k > 0 and j.parent not in index:
                raise ArkitValueError(f"joint {j.name!r} comes before its parent {j.parent!r} "
                                      "or its parent is missing; list parents first")
            index[j.name] = k
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "_index", index)

    # -- lookup -----------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Joint names in file order."""
        return tuple(j.name for j in self.joints)

    @property
    def root(self) -> str:
        """The root joint's name."""
        return self.joints[0].name

    @property
    def columns(self) -> tuple[tuple[str, str], ...]:
        """Every ``(joint, channel)`` in file order: the columns of the MOTION table."""
        return tuple((j.name, c) for j in self.joints for c in j.channels)

    def __len__(self) -> int:
        return len(self.joints)

    def __iter__(self) -> Iterator[Joint]:
        return iter(self.joints)

    def __contains__(self, name) -> bool:
        return name in self._index

    def __getitem__(self, name: str) -> Joint:
        try:
            return self.joints[self._index[name]]
        except (KeyError, TypeError):
            raise UnknownNameError(f"no joint named {name!r} in this skeleton; joints are "
                                   f"{', '.join(self.names[:8])}{', ...' if len(self) > 8 else ''}") from None

    def parent_of(self, name: str) -> str | None:
        """The parent's name (None for the root)."""
        return self[name].parent

    def children(self, name: str) -> tuple[str, ...]:
        """The joints whose parent is ``name``, in file order."""
        self[name]
        return tuple(j.name for j in self.joints if j.parent == name)

    def rotation_order(self, name: str) -> str:
        """The joint's rotation axes in channel order, e.g. ``"ZYX"`` (R = Rz @ Ry @ Rx)."""
        return self[name].rotation_order

    def __eq__(self, other) -> bool:
        if not isinstance(other, Skeleton):
            return NotImplemented
        return self.joints == other.joints

    __hash__ = None  # type: ignore[assignment]

    def __deepcopy__(self, memo) -> Skeleton:
        # immutable (frozen, read-only arrays): pandas deep-copies attrs on every operation,
        # so sharing keeps slicing a frame cheap
        return self

    def __repr__(self) -> str:
        return f"Skeleton({len(self)} joints, root {self.root!r}, {len(self.columns)} channels)"

    # -- kinematics -------------------------------------------------------------------------
    def forward_kinematics(self, motion, *, end_sites: bool = False):
        """Global joint positions from joint angles (degrees) and root positions.

        Parameters
        ----------
        motion : Series, DataFrame or array_like
            One frame (a Series indexed by ``(joint, channel)``, or a 1-D array in
            :attr:`columns` order) or several (a DataFrame with ``(joint, channel)`` columns, as
            :func:`arkit.read_bvh` returns, or a 2-D array of shape (n, len(columns))).
            Extra DataFrame columns are ignored.
        end_sites : bool
            Also return the End Sites, named ``"<joint>_end"``, after the joints.

        Returns
        -------
        DataFrame or ndarray
            A Series gives a DataFrame indexed by joint with columns ``x, y, z``; a DataFrame
            gives a DataFrame on the same index with ``(joint, axis)`` columns; arrays give
            arrays of shape (n_joints, 3) or (n, n_joints, 3).

        Examples
        --------
        >>> sk = Skeleton((Joint("Hips", None, [0, 0, 0], ("Zrotation",)),
        ...                Joint("Arm", "Hips", [1, 0, 0], ("Zrotation",), end_site=[1, 0, 0])))
        >>> np.round(sk.forward_kinematics([90.0, 0.0], end_sites=True), 12) + 0.0
        array([[0., 0., 0.],
               [0., 1., 0.],
               [0., 2., 0.]])
        """
        values, kind, index = self._motion_values(motion)
        positions = self._positions(values, end_sites)
        names = list(self.names) + ([f"{j.name}_end" for j in self.joints if j.end_site is not None]
                                    if end_sites else [])
        if kind == "series":
            return pd.DataFrame(positions[0], index=pd.Index(names, name="joint"), columns=["x", "y", "z"])
        if kind == "frame":
            cols = pd.MultiIndex.from_product([names, ["x", "y", "z"]], names=["joint", "axis"])
            return pd.DataFrame(positions.reshape(len(values), -1), index=index, columns=cols)
        return positions[0] if kind == "1d" else positions

    def _motion_values(self, motion) -> tuple[np.ndarray, str, pd.Index | None]:
        cols = list(self.columns)
        if isinstance(motion, pd.DataFrame):
            missing = [c for c in cols if c not in motion.columns]
            if missing:
                raise UnknownNameError(f"motion has no column {missing[0]!r} ({len(missing)} of the "
                                 f"skeleton's {len(cols)} channels missing)")
            values = _numeric_array(motion.loc[:, cols], "motion") if cols else np.zeros((len(motion), 0))
            kind, index = "frame", motion.index
        elif isinstance(motion, pd.Series):
            missing = [c for c in cols if c not in motion.index]
            if missing:
                raise UnknownNameError(f"motion has no entry {missing[0]!r} ({len(missing)} of the "
                                 f"skeleton's {len(cols)} channels missing)")
            values = _numeric_array(motion.loc[cols], "motion")[None, :]
            kind, index = "series", None
        else:
            values = _numeric_array(motion, "motion")
            kind, index = ("1d" if values.ndim == 1 else "2d"), None
            if values.ndim == 1:
                values = values[None, :]
            if values.ndim != 2 or values.shape[1] != len(cols):
                raise ShapeError(f"motion must have {len(cols)} values per frame (one per channel), "
                                 f"got shape {np.shape(motion)}")
        check_finite(values, "motion")
        return values, kind, index

    def _positions(self, values: np.ndarray, end_sites: bool) -> np.ndarray:
        n = len(values)
        pos = np.zeros((n, len(self), 3))
        rot = np.zeros((n, len(self), 3, 3))
        col = 0
        for k, j in enumerate(self.joints):
            t = np.broadcast_to(j.offset, (n, 3)).copy()
            rot_cols, order = [], ""
            for c in j.channels:
                if c.endswith("position"):
                    t[:, _AXIS[c[0]]] = values[:, col]
                else:
                    rot_cols.append(col)
                    order += c[0]
                col += 1
            R = euler_matrix(values[:, rot_cols], order)
            if j.parent is None:
                pos[:, k], rot[:, k] = t, R
            else:
                p = self._index[j.parent]
                pos[:, k] = pos[:, p] + np.einsum("nij,nj->ni", rot[:, p], t)
                rot[:, k] = rot[:, p] @ R
        if not end_sites:
            return pos
        ends = [pos[:, k] + rot[:, k] @ j.end_site
                for k, j in enumerate(self.joints) if j.end_site is not None]
        return np.concatenate([pos, np.stack(ends, axis=1)], axis=1) if ends else pos
