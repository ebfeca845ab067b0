"""Canonical limb channels across motion-capture rigs, so one protocol runs on all of them.

The same anatomical joint has different names in different releases: the upper arm is
``RightArm`` in the 2008 CMU release, ``RightShoulder`` in the 3dsMax-friendly CMU release,
``UpperArm_R`` in Bandai Namco's, ``CC_Base_R_Upperarm`` on the iClone rig, ``rhumerus`` in CMU's AMC
files and ``arm_flex_r``... in OpenSim's models. :func:`limb_frame`
renames the rotation channels of the four limbs to ``r_shoulder/Xrotation`` and so on.
"""

from __future__ import annotations

from collections.abc import Iterable

import pandas as pd

from ..errors import ArkitTypeError, ShapeError, UnknownOptionError

__all__ = ["CANONICAL", "OPENSIM", "RIGS", "limb_frame", "limb_groups"]

CANONICAL = ("r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist",
             "r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle")

#: joint names per rig, in the order of CANONICAL
RIGS = {
    "cmu": ("RightArm", "RightForeArm", "RightHand", "LeftArm", "LeftForeArm", "LeftHand",
            "RightUpLeg", "RightLeg", "RightFoot", "LeftUpLeg", "LeftLeg", "LeftFoot"),
    "cmu_3dsmax": ("RightShoulder", "RightElbow", "RightWrist", "LeftShoulder", "LeftElbow", "LeftWrist",
                   "RightHip", "RightKnee", "RightAnkle", "LeftHip", "LeftKnee", "LeftAnkle"),
    "bandai": ("UpperArm_R", "LowerArm_R", "Hand_R", "UpperArm_L", "LowerArm_L", "Hand_L",
               "UpperLeg_R", "LowerLeg_R", "Foot_R", "UpperLeg_L", "LowerLeg_L", "Foot_L"),
    "cmu_amc": ("rhumerus", "rradius", "rwrist", "lhumerus", "lradius", "lwrist",
                "rfemur", "rtibia", "rfoot", "lfemur", "ltibia", "lfoot"),
    "iclone": ("CC_Base_R_Upperarm", "CC_Base_R_Forearm", "CC_Base_R_Hand", "CC_Base_L_Upperarm",
               "CC_Base_L_Forearm", "CC_Base_L_Hand", "CC_Base_R_Thigh", "CC_Base_R_Calf", "CC_Base_R_Foot",
               "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot"),
}


#: OpenSim coordinates (``.mot`` columns of the Gait2392 and Hamner models) per canonical joint
OPENSIM = {
    "r_shoulder": ("arm_flex_r", "arm_add_r", "arm_rot_r"), "r_elbow": ("elbow_flex_r", "pro_sup_r"),
    "r_wrist": ("wrist_flex_r", "wrist_dev_r"),
    "l_shoulder": ("arm_flex_l", "arm_add_l", "arm_rot_l"), "l_elbow": ("elbow_flex_l", "pro_sup_l"),
    "l_wrist": ("wrist_flex_l", "wrist_dev_l"),
    "r_hip": ("hip_flexion_r", "hip_adduction_r", "hip_rotation_r"), "r_knee": ("knee_angle_r",),
    "r_ankle": ("ankle_angle_r", "subtalar_angle_r"),
    "l_hip": ("hip_flexion_l", "hip_adduction_l", "hip_rotation_l"), "l_knee": ("knee_angle_l",),
    "l_ankle": ("ankle_angle_l", "subtalar_angle_l"),
}


def _opensim_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """The limb coordinates of an OpenSim ``.mot`` frame (flat column names), renamed."""
    cols = [c for canon in CANONICAL for c in OPENSIM[canon] if c in frame.columns]
    if not cols:
        raise ShapeError("limb_frame needs (joint, channel) columns, as read_bvh returns, or the "
                         f"coordinates of an OpenSim model (hip_flexion_r, ...); got {list(frame.columns)[:4]}...")
    canon_of = {c: canon for canon in CANONICAL for c in OPENSIM[canon]}
    out = frame[cols].set_axis([f"{canon_of[c]}/{c}" for c in cols], axis=1)
    out.attrs.update(frame.attrs)
    out.attrs["rig"] = "opensim"
    return out


def _rig(joints: set) -> str:
    # the 2008 release also has a "RightShoulder" (the clavicle), so test for RightArm first
    for name in ("cmu", "bandai", "iclone", "cmu_amc", "cmu_3dsmax"):
        if set(RIGS[name]) <= joints:
            return name
    raise ShapeError(f"unknown rig: none of {sorted(RIGS)} matches the joints {sorted(joints)[:8]}...")


def limb_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """The limbs' rotation channels of a ``read_bvh``/``read_expmap(euler=...)``/``read_amc`` frame,
    or the limb coordinates of an OpenSim ``.mot`` frame, renamed.

    Columns become ``"{canonical}/{channel}"`` (e.g. ``"r_elbow/Xrotation"``), in the order of
    :data:`CANONICAL`; ``attrs`` are kept and ``attrs["rig"]`` says which naming was found.

    Examples
    --------
    >>> from arkit import datasets
    >>> limbs = limb_frame(datasets.load("cmu_131_01"))
    >>> limbs.attrs["rig"], limbs.columns[0]
    ('cmu_3dsmax', 'r_shoulder/Zrotation')
    """
    if not isinstance(frame, pd.DataFrame):
        raise ArkitTypeError(f"frame must be a DataFrame with (joint, channel) columns, got {type(frame).__name__}")
    if not isinstance(frame.columns, pd.MultiIndex):
        return _opensim_frame(frame)
    rig = _rig(set(frame.columns.get_level_values(0)))
    cols, names = [], []
    for canon, joint in zip(CANONICAL, RIGS[rig]):
        for joint_name, channel in frame.columns:
            if joint_name == joint and "rotation" in str(channel).lower():
                cols.append((joint_name, channel))
                names.append(f"{canon}/{channel}")
    out = frame[cols].set_axis(names, axis=1)
    out.attrs.update(frame.attrs)
    out.attrs["rig"] = rig
    return out


def limb_groups(columns, limbs=("right arm", "left leg")) -> dict[str, list[str]]:
    """Channel groups that disappear together: ``"right arm"`` is shoulder, elbow and wrist, etc.

    Examples
    --------
    >>> limb_groups(["r_shoulder/Xrotation", "r_elbow/Xrotation", "l_hip/Xrotation"])["right arm"]
    ['r_shoulder/Xrotation', 'r_elbow/Xrotation']
    """
    parts = {"right arm": ("r_shoulder", "r_elbow", "r_wrist"), "left arm": ("l_shoulder", "l_elbow", "l_wrist"),
             "right leg": ("r_hip", "r_knee", "r_ankle"), "left leg": ("l_hip", "l_knee", "l_ankle")}
    if isinstance(columns, str) or not isinstance(columns, Iterable):
        raise ArkitTypeError(f"columns must be a sequence of channel names, got {columns!r}")
    columns = list(columns)
    limbs = (limbs,) if isinstance(limbs, str) else limbs
    out = {}
    for limb in limbs:
        if limb not in parts:
            raise UnknownOptionError(f"unknown limb {limb!r}; choose from {sorted(parts)}")
        out[limb] = [c for c in columns if str(c).split("/")[0] in parts[limb]]
        if not out[limb]:
            raise ShapeError(f"no channel of the {limb} ({', '.join(parts[limb])}) among the columns "
                             f"{[str(c) for c in columns[:4]]}...; pass the columns of limb_frame()")
    return out
