"""Joint limits: anatomical defaults for the common rigs, and per-DOF bounds for the tracker.

The limbs' main joints (shoulder, elbow, hip, knee) are found by name in the rigs
arkit meets most: the CMU BVH release of 2008 (``RightArm``, ``RightForeArm``,
``RightUpLeg``, ``RightLeg``; also :meth:`Body.human`), the CMU "3dsMax" BVH
(``RightShoulder``, ``RightElbow``, ``RightHip``, ``RightKnee``), the Bandai Namco
set (``UpperArm_R``, ``LowerArm_R``, ``UpperLeg_R``, ``LowerLeg_R``) and the
Character Creator / iClone rig (``CC_Base_R_Upperarm``, ``CC_Base_R_Forearm``,
``CC_Base_R_Thigh``, ``CC_Base_R_Calf``).

A joint's flexion is its rotation about the body's lateral axis. Which channel
that is, and its sign, differ between rigs, so both are read from the geometry:
the flexion channel is the rotation channel whose world axis lies closest to the
lateral axis at a reference pose, and its sign is the one that moves the next
joint the anatomical way (the knee bends the shank backwards, the elbow the
forearm forwards, hip and shoulder flexion swing the limb forwards). Every rig
here has straight limbs in its rest pose, so a flexion channel of 0 is a straight
elbow or knee and a thigh in line with the trunk. The default ranges, in degrees
of flexion (negative: extension), are generous versions of the textbook ranges
of motion (knee 0-140, elbow 0-145, hip -20-120), widened because a flexion
channel also carries some of the other axes' motion where a joint is turned
(Euler cross-talk): knee -15 to 170, elbow -45 to 170, hip -60 to 150; the
shoulder's range is nearly a full turn and is not limited. Other channels are not limited by default.
"""

from __future__ import annotations

import numpy as np

from ..errors import ArkitTypeError, ArkitValueError
from .body import Body

__all__ = ["RIGS", "limb_joints", "flexion_channel", "anatomical_limits", "limits_array", "body_axes"]

#: joint names per rig: role -> pattern, ``{S}`` the side word (Right/Left), ``{s}`` its letter (R/L)
RIGS: dict[str, dict[str, str]] = {
    "cmu": {"shoulder": "{S}Arm", "elbow": "{S}ForeArm", "hip": "{S}UpLeg", "knee": "{S}Leg", "ankle": "{S}Foot"},
    "cmu_3dsmax": {"shoulder": "{S}Shoulder", "elbow": "{S}Elbow", "hip": "{S}Hip", "knee": "{S}Knee",
                   "ankle": "{S}Ankle"},
    "bandai": {"shoulder": "UpperArm_{s}", "elbow": "LowerArm_{s}", "hip": "UpperLeg_{s}", "knee": "LowerLeg_{s}",
               "ankle": "Foot_{s}"},
    "iclone": {"shoulder": "CC_Base_{s}_Upperarm", "elbow": "CC_Base_{s}_Forearm", "hip": "CC_Base_{s}_Thigh",
               "knee": "CC_Base_{s}_Calf", "ankle": "CC_Base_{s}_Foot"},
}
#: default flexion range (degrees) per role; None: not limited
FLEXION_RANGE = {"shoulder": None, "elbow": (-45.0, 170.0), "hip": (-60.0, 150.0), "knee": (-15.0, 170.0)}
#: the joint whose position a role's flexion moves, and the way it moves (+1 forwards, -1 backwards)
_DISTAL = {"shoulder": ("elbow", 1.0), "elbow": ("wrist", 1.0), "hip": ("knee", 1.0), "knee": ("ankle", -1.0)}
#: the hinges, and the joint above them
_PROXIMAL = {"elbow": "shoulder", "knee": "hip"}


def limb_joints(body: Body) -> dict[tuple[str, str], str]:
    """The rig's shoulder, elbow, hip and knee (and ankle) joints: ``{(side, role): joint}``.

    ``side`` is ``"right"`` or ``"left"``. The rig is recognised by its joint names
    (:data:`RIGS`); a body of none of them raises an :class:`~arkit.errors.ArkitValueError`.

    Examples
    --------
    >>> limb_joints(Body.human())[("right", "knee")]
    'RightLeg'
    """
    for rig, roles in RIGS.items():
        found = {}
        for side, S, s in (("right", "Right", "R"), ("left", "Left", "L")):
            for role, pattern in roles.items():
                name = pattern.format(S=S, s=s)
                if name in body.names:
                    found[(side, role)] = name
        if all((side, role) in found for side in ("right", "left") for role in ("shoulder", "elbow", "hip", "knee")):
            return found
    raise ArkitValueError("the body's joint names match none of the known rigs (CMU, CMU 3dsMax, Bandai, "
                          f"iClone); name the limits per DOF instead. Joints: {list(body.names[:8])} ...")


def body_axes(body: Body, pose=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit ``lateral`` (towards the subject's left), ``up`` and ``forward`` (= lateral x up) at a pose.

    Read from the hips' and shoulders' joint positions (default the rest pose).

    Examples
    --------
    >>> lateral, up, forward = body_axes(Body.human())
    >>> np.round(lateral, 3).tolist(), np.round(up, 3).tolist(), np.round(forward, 3).tolist()
    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    """
    joints = limb_joints(body)
    q = body.vector(body.rest_pose()) if pose is None else body.vector(pose)
    _, pg, _ = body.kinematics(q)
    at = {key: pg[body.joint_index(name)] for key, name in joints.items()}
    lateral = (at[("left", "hip")] - at[("right", "hip")]) + (at[("left", "shoulder")] - at[("right", "shoulder")])
    lateral /= np.linalg.norm(lateral)
    up = (at[("left", "shoulder")] + at[("right", "shoulder")] - at[("left", "hip")] - at[("right", "hip")]) / 2.0
    up -= lateral * (up @ lateral)
    up /= np.linalg.norm(up)
    return lateral, up, np.cross(lateral, up)


def _distal_position(body: Body, pg: np.ndarray, joint: str, role: str, joints: dict) -> np.ndarray:
    """Where the next joint down the limb is (for the elbow: its first child with an offset)."""
    side = next(s for (s, r), name in joints.items() if name == joint and r == role)
    target = _DISTAL[role][0]
    if (side, target) in joints:
        return pg[body.joint_index(joints[(side, target)])]
    j = body.joint_index(joint)
    below = [k for k in range(len(body.names)) if body.descendants[j, k] and k != j
             and np.linalg.norm(pg[k] - pg[j]) > 1e-6 * body.height]
    if not below:
        raise ArkitValueError(f"joint {joint!r} has no joint below it to tell its flexion from")
    return pg[min(below, key=lambda k: np.linalg.norm(pg[k] - pg[j]))]


def flexion_channel(body: Body, joint: str, role: str, pose=None) -> tuple[str, float]:
    """The rotation channel of ``joint`` closest to flexion at ``pose``, and its sign.

    Returns ``(channel, sign)``: ``sign * value`` is flexion. For the hinges
    (elbow, knee) the flexion axis is the normal ``u1 x u2`` of the plane of the two
    bones (``u1`` towards the joint, ``u2`` away from it) where the limb is bent by
    more than 15 degrees; for a straight limb, and for hip and shoulder, it is the
    axis that swings the distal joint the anatomical way (the knee bends the shank
    backwards, the elbow the forearm forwards, hip and shoulder flexion swing the
    limb forwards). The channel is the one whose world axis lies closest to it.

    Examples
    --------
    >>> flexion_channel(Body.human(), "RightLeg", "knee")
    ('Xrotation', 1.0)
    """
    if role not in _DISTAL:
        raise ArkitValueError(f"role must be one of {sorted(_DISTAL)}, got {role!r}")
    joints = limb_joints(body)
    lateral, up, forward = body_axes(body, pose)
    q = body.vector(body.rest_pose()) if pose is None else body.vector(pose)
    _, pg, axes = body.kinematics(q)
    chans = [c for c in body.joint_channels[body.joint_index(joint)] if c.endswith("rotation")]
    if not chans:
        raise ArkitValueError(f"joint {joint!r} has no rotation channel")
    here = pg[body.joint_index(joint)]
    u2 = _distal_position(body, pg, joint, role, joints) - here
    u2 /= max(np.linalg.norm(u2), 1e-12)
    way = _DISTAL[role][1] * forward
    if role in _PROXIMAL:
        side = next(s for (s, r), name in joints.items() if name == joint and r == role)
        u1 = here - pg[body.joint_index(joints[(side, _PROXIMAL[role])])]
        u1 /= max(np.linalg.norm(u1), 1e-12)
        n = np.cross(u1, u2)
        if np.linalg.norm(n) < np.sin(np.deg2rad(15.0)):  # straight: bend it the anatomical way
            n = np.cross(u1, way)
    else:
        n = np.cross(u2, way)
    n /= max(np.linalg.norm(n), 1e-12)
    ids = [body.channel_index((joint, c)) for c in chans]
    best = max(range(len(ids)), key=lambda i: abs(axes[ids[i]] @ n))
    return chans[best], 1.0 if axes[ids[best]] @ n >= 0 else -1.0


def anatomical_limits(body: Body, pose=None, ranges: dict | None = None) -> dict[tuple[str, str], tuple[float, float]]:
    """Default limits of the flexion channels of elbows, knees and hips: ``{(joint, channel): (low, high)}``.

    Parameters
    ----------
    body : Body
        A body of a known rig (:func:`limb_joints`).
    pose : optional
        The pose at which the flexion channels are identified (default the rest
        pose; give a typical pose of the motion for rigs whose rest pose holds the
        arms out sideways).
    ranges : dict, optional
        Flexion ranges per role overriding :data:`FLEXION_RANGE` (None: no limit).

    Examples
    --------
    >>> anatomical_limits(Body.human())[("RightLeg", "Xrotation")]
    (-15.0, 170.0)
    """
    table = dict(FLEXION_RANGE)
    if ranges is not None:
        if not isinstance(ranges, dict) or set(ranges) - set(table):
            raise ArkitValueError(f"ranges must be a dict over the roles {sorted(table)}, got {ranges!r}")
        table.update(ranges)
    out = {}
    for (_, role), joint in limb_joints(body).items():
        if role not in table or table[role] is None:
            continue
        channel, sign = flexion_channel(body, joint, role, pose)
        lo, hi = (float(v) for v in table[role])
        out[(joint, channel)] = (lo, hi) if sign > 0 else (-hi, -lo)
    return out


def limits_array(dofs, limits) -> tuple[np.ndarray, np.ndarray] | None:
    """Per-DOF (low, high) arrays from a ``{(joint, channel): (low, high)}`` dict (others unbounded).

    Entries for DOFs that are not in ``dofs`` are ignored.

    Examples
    --------
    >>> limits_array([("a", "x"), ("b", "x")], {("b", "x"): (0, 90)})[1].tolist()
    [inf, 90.0]
    """
    if limits is None:
        return None
    if not isinstance(limits, dict):
        raise ArkitTypeError("limits must be a dict {(joint, channel): (low, high)}")
    dofs = [tuple(d) for d in dofs]
    low = np.full(len(dofs), -np.inf)
    high = np.full(len(dofs), np.inf)
    for key, bounds in limits.items():
        key = tuple(key)
        if key not in dofs:
            continue
        try:
            lo, hi = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise ArkitValueError(f"limits for {key} must be a (low, high) pair of numbers, got {bounds!r}") from None
        if not lo < hi:
            raise ArkitValueError(f"limits for {key}: low ({lo}) must be below high ({hi})")
        k = dofs.index(key)
        low[k], high[k] = lo, hi
    return low, high
