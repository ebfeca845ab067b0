"""``read_expmap``: the CMU exponential-map text files of the human-motion-prediction literature.

These files (the "CMU" benchmark of Li et al., CVPR 2018) hold one frame per line, comma
separated: the root position (3 values, CMU units), then one exponential map (axis-angle
rotation vector, radians) per joint of a 38-joint tree, the root's orientation first. They have
no header; the frame rate, 120 fps, is not stated in the files.

The joint names are not in the files either. The source repository defines the tree only by
parent indices; it is the CMU skeleton of the BVH files (31 joints) plus 7 End Sites, and the
names here are those of the CMU BVH release bundled as ``cmu_02_01``, with ``_end`` for the End
Sites. The match is by structure (three chains from the root, the neck and both arms from the
third spine joint, the thumb from the hand) and by the data: the End Sites and the four joints
that the BVH files also hold at zero (``LHipJoint``, ``RHipJoint``, ``LeftShoulder``,
``RightShoulder``) are exactly the columns that are zero in every file.

Rotation convention. The source's forward kinematics multiplies row vectors by
``exp([r]x)`` (``p_child = offset @ R_parent + p_parent``), so in the column-vector convention of
:mod:`arkit.io.skeleton` (``G_child = G_parent @ R_local``) a joint's local rotation is the
transpose, ``R_local = exp(-[r]x)``. The ``euler`` option of :func:`read_expmap` converts that
matrix. The T-pose row agrees: it turns ``LeftUpLeg`` by ``r = +21`` degrees about z, i.e.
``Zrotation = -21`` in the BVH convention, the sign of the converter's T-pose frame in CMU
``01_01.bvh`` (``LeftUpLeg Zrotation = -17``), which straightens the outward-slanting thigh.
"""

from __future__ import annotations

import io
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from .._validate import check_flag, check_path, check_positive
from ._text import content_lines, decode
from ..errors import DataFormatError, InsufficientDataError, UnknownOptionError

__all__ = ["read_expmap", "CMU_EXPMAP_JOINTS", "CMU_EXPMAP_PARENTS"]

#: The 38 joints of the CMU exponential-map files, in column order.
CMU_EXPMAP_JOINTS = (
    "Hips",
    "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftToeBase_end",
    "RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "RightToeBase_end",
    "LowerBack", "Spine", "Spine1", "Neck", "Neck1", "Head", "Head_end",
    "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftFingerBase", "LeftHandIndex1",
    "LeftHandIndex1_end", "LThumb", "LThumb_end",
    "RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightFingerBase", "RightHandIndex1",
    "RightHandIndex1_end", "RThumb", "RThumb_end",
)
#: Parent of each joint (index into :data:`CMU_EXPMAP_JOINTS`; -1 for the root), as in the
#: source repository's ``forward_kinematics_cmu.py``.
CMU_EXPMAP_PARENTS = (-1, 0, 1, 2, 3, 4, 5, 0, 7, 8, 9, 10, 11, 0, 13, 14, 15, 16, 17, 18,
                      15, 20, 21, 22, 23, 24, 25, 23, 27, 15, 29, 30, 31, 32, 33, 34, 32, 36)


def read_expmap(path: str | os.PathLike, *, drop_tpose: bool = False, euler: str | None = None,
                frame_rate: float = 120.0) -> pd.DataFrame:
    """Read a CMU exponential-map file (``walking_1.txt`` and the like).

    Parameters
    ----------
    path : str or path-like
        The text file: one frame per line, ``3 + 3 k`` comma-separated numbers.
    drop_tpose : bool
        Drop the first row, the BVH converter's T-pose frame that every CMU file starts with.
        The other rows keep their times.
    euler : str, optional
        Convert each joint's local rotation ``exp(-[r]x)`` (see the module docstring) to
        intrinsic Euler angles in degrees in this axis order, e.g. ``"ZYX"`` for
        ``R = Rz @ Ry @ Rx``, the convention of :func:`arkit.read_bvh`
        (:meth:`scipy.spatial.transform.Rotation.as_euler` with upper-case letters). The angles
        are wrapped to +-180 degrees frame by frame: apply :func:`arkit.unwrap_angles` before
        fitting. By default the exponential-map components are returned, in radians.
    frame_rate : float
        Frames per second; the files do not say. 120 for the CMU set.

    Returns
    -------
    DataFrame
        Index: ``TimedeltaIndex`` named ``time``. Columns: a MultiIndex ``(joint, channel)``:
        ``("Hips", "Xposition")``, ``("Hips", "Yposition")``, ``("Hips", "Zposition")``, then
        per joint ``x, y, z`` (rotation-vector components, radians) or, with ``euler``, e.g.
        ``Zrotation, Yrotation, Xrotation`` (degrees). The 117-column CMU files get the joint
        names of :data:`CMU_EXPMAP_JOINTS`; other widths ``joint00``, ``joint01``, ....
        ``attrs``: ``frame_rate``, ``source`` and ``parents`` (joint -> parent name, CMU only).

    Raises
    ------
    DataFormatError
        A line has the wrong number of values, or a value is not a finite number; the message
        names the line.

    Examples
    --------
    >>> from arkit import datasets
    >>> walk = read_expmap(datasets.path("cmu_expmap_walking_1"), drop_tpose=True)
    >>> walk.shape, walk.attrs["frame_rate"]
    ((343, 117), 120.0)
    >>> list(walk.columns[3:6])
    [('Hips', 'x'), ('Hips', 'y'), ('Hips', 'z')]
    """
    path = check_path(path)
    frame_rate = check_positive(frame_rate, "frame_rate", strict=True)
    drop_tpose = check_flag(drop_tpose, "drop_tpose")
    values = _read_table(path)
    n_joints = (values.shape[1] - 3) // 3
    names = CMU_EXPMAP_JOINTS if n_joints == len(CMU_EXPMAP_JOINTS) else tuple(
        f"joint{k:02d}" for k in range(n_joints))
    rotvec = values[:, 3:].reshape(len(values), n_joints, 3)
    if euler is None:
        parts, channels = rotvec, ("x", "y", "z")
    else:
        order = _euler_order(euler)
        flat = rotvec.reshape(-1, 3)
        # exp(-[r]x) = exp([r]x).T: the source applies its matrices to row vectors (module docstring)
        angles = Rotation.from_rotvec(-flat).as_euler(order, degrees=True) if len(flat) else flat
        parts, channels = angles.reshape(rotvec.shape), tuple(f"{a}rotation" for a in order)
    columns = [(names[0], c) for c in ("Xposition", "Yposition", "Zposition")]
    columns += [(name, c) for name in names for c in channels]
    data = np.concatenate([values[:, :3], parts.reshape(len(values), -1)], axis=1)
    index = pd.timedelta_range(0, periods=len(data), freq=pd.Timedelta(seconds=1 / frame_rate), name="time")
    frame = pd.DataFrame(data, index=index,
                         columns=pd.MultiIndex.from_tuples(columns, names=["joint", "channel"]))
    if drop_tpose:
        if len(frame) == 0:
            raise InsufficientDataError(f"{path.name} has no frames, so there is no T-pose frame to drop")
        frame = frame.iloc[1:]
    frame.attrs.update(frame_rate=float(frame_rate), source=path.name)
    if names is CMU_EXPMAP_JOINTS:
        frame.attrs["parents"] = {n: (None if p < 0 else names[p]) for n, p in zip(names, CMU_EXPMAP_PARENTS)}
    return frame


def _euler_order(euler) -> str:
    order = euler.upper() if isinstance(euler, str) else None
    if (order is None or len(order) != 3 or set(order) - set("XYZ")
            or order[0] == order[1] or order[1] == order[2]):
        raise UnknownOptionError(f"euler must be a 3-letter axis order such as 'ZYX' or 'ZXY', got {euler!r}")
    return order


def _read_table(path: Path) -> np.ndarray:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise DataFormatError(f"{path.name}: cannot read it ({exc.strerror or exc})") from None
    lines, skipped = content_lines(decode(raw))
    end = len(lines)
    if end == 0:
        raise DataFormatError(f"{path.name}: the file is empty (an exponential-map file has one frame per line)")
    if all(line.rstrip().endswith(",") for line in lines):  # a trailing comma on every line
        lines = [line.rstrip()[:-1] for line in lines]
    width = len(lines[0].split(","))
    if width < 6 or (width - 3) % 3:
        raise DataFormatError(f"{path.name}, line {skipped + 1}: {width} values; an exponential-map file has "
                              "3 root-position values and 3 per joint (117 for the CMU set)")
    try:
        values = np.loadtxt(io.StringIO("\n".join(lines[:end])), delimiter=",", dtype=float,
                            ndmin=2, comments=None)
        ok = values.shape == (end, width) and np.isfinite(values).all()
    except ValueError:
        ok = False
    if ok:
        return values
    for i, line in enumerate(lines[:end]):
        toks = line.split(",")
        if len(toks) != width:
            raise DataFormatError(f"{path.name}, line {skipped + i + 1}: {len(toks)} values, expected {width}")
        for k, tok in enumerate(toks):
            try:
                value = float(tok)
            except ValueError:
                raise DataFormatError(f"{path.name}, line {skipped + i + 1}: value {k + 1} is not a number: "
                                      f"{tok.strip()!r}") from None
            if not math.isfinite(value):
                raise DataFormatError(f"{path.name}, line {skipped + i + 1}: value {k + 1} is {tok.strip()!r}; "
                                      "values must be finite numbers")
    raise DataFormatError(f"{path.name}: could not read the table")
