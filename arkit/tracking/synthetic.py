"""Motion prepared for synthetic tracking tests: on a treadmill, facing one way, with its sagittal DOFs.

A single side camera sees the limbs' flexion, the rotations about the body's
lateral axis; it cannot follow a subject who walks out of the picture or turns
to face it. :func:`treadmill` therefore holds the horizontal position channels
(the root's, and any other joint's) at their means and the root's heading at the
first frame's, keeping every joint angle below
the root as captured. :func:`sagittal_dofs` names the flexion channels of the
shoulders, elbows, hips and knees (:func:`arkit.tracking.limits.flexion_channel`),
near side first.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from .body import Body
from .limits import body_axes, flexion_channel, limb_joints

__all__ = ["treadmill", "sagittal_dofs"]


def _euler_order(body: Body, j: int) -> tuple[list[str], str]:
    chans = [c for c in body.joint_channels[j] if c.endswith("rotation")]
    return chans, "".join(c[0] for c in chans)


def treadmill(body: Body, angles: pd.DataFrame, *, heading: bool = True) -> pd.DataFrame:
    """The motion with the root held at its mean horizontal position and (optionally) its first heading.

    Parameters
    ----------
    body : Body
        The motion's body (a known rig: :func:`arkit.tracking.limits.limb_joints`).
    angles : DataFrame
        Joint angles on (joint, channel) columns, one row per frame.
    heading : bool
        Also turn every frame about the vertical so that the body's lateral axis
        points where it did in the first frame.

    Examples
    --------
    >>> import arkit
    >>> from arkit.datasets import data_dir
    >>> walk = arkit.read_bvh(data_dir() / "cmu" / "02_01.bvh").iloc[::4]
    >>> body = Body.from_bvh(walk.attrs["skeleton"])
    >>> still = treadmill(body, walk)
    >>> bool(still[("Hips", "Zposition")].std() < 1e-9), bool(walk[("Hips", "Zposition")].std() > 1)
    (True, True)
    """
    out = angles.copy()
    root = body.names[0]
    _, up, _ = body_axes(body, angles.iloc[0])
    axis = int(np.argmax(np.abs(up)))
    for joint in body.names:  # the root's, and those of any other joint with position channels
        for a, c in enumerate(("Xposition", "Yposition", "Zposition")):
            if a != axis and (joint, c) in out.columns:
                out[(joint, c)] = float(out[(joint, c)].mean())
    if not heading:
        return out
    chans, order = _euler_order(body, 0)
    if len(chans) != 3:
        return out
    cols = [(root, c) for c in chans]
    R = Rotation.from_euler(order.upper(), out[cols].to_numpy(), degrees=True)
    # the lateral axis of the root frame, in world coordinates, at the rest pose orientation
    rest_lateral, _, _ = body_axes(body)
    lateral_local = rest_lateral  # at rest the root frame is the world frame
    lat = R.apply(lateral_local)
    lat -= np.outer(lat @ up, up)
    ref = lat[0] / np.linalg.norm(lat[0])
    cos = lat @ ref
    sin = np.cross(lat, ref) @ up
    turn = Rotation.from_rotvec(np.outer(np.arctan2(sin, cos), up))
    out[cols] = (turn * R).as_euler(order.upper(), degrees=True)
    return out


def sagittal_dofs(body: Body, pose, side: str = "right", roles=("shoulder", "elbow", "hip", "knee")) -> dict:
    """The flexion DOFs of the limbs, as ``{"near": [...], "far": [...]}`` lists of (joint, channel).

    ``side`` is the side of the body that faces the camera; each list runs in
    the order of ``roles``.

    Examples
    --------
    >>> body = Body.human()
    >>> sagittal_dofs(body, body.rest_pose())["near"]
    [('RightArm', 'Xrotation'), ('RightForeArm', 'Xrotation'), ('RightUpLeg', 'Xrotation'), ('RightLeg', 'Xrotation')]
    """
    joints = limb_joints(body)
    far = "left" if side == "right" else "right"
    out = {}
    for name, s in (("near", side), ("far", far)):
        out[name] = [(joints[(s, r)], flexion_channel(body, joints[(s, r)], r, pose)[0]) for r in roles]
    return out
