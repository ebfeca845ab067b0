"""``read_amc``: Acclaim motion files (``.amc``), as the CMU motion-capture database ships them.

An AMC file holds joint angles only; the skeleton (bone lengths, axes and which degrees of
freedom each bone has) is in a separate ASF file. The layout is strict and simple:

* optional comment lines starting with ``#``, then keyword lines starting with ``:``
  (``:FULLY-SPECIFIED``, and ``:DEGREES`` or ``:RADIANS``);
* per frame, a line holding the frame number (1, 2, 3, ... in order), then one line per bone,
  ``name v1 v2 ...``, every frame naming the same bones in the same order.

The values of a bone follow its ASF ``dof`` order. Without the ASF the reader takes that order
from ``dofs``: by default the CMU skeleton's (29 bones; ``root`` is ``tx ty tz rx ry rz``, as in
the CMU ``SkeletonJoints.key``). Channels are named as :func:`arkit.read_bvh` names them
(``rx`` -> ``Xrotation``, ``tx`` -> ``Xposition``), so :func:`arkit.unwrap_angles` and
:func:`arkit.evaluate.limb_frame` work on the result unchanged.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd

from .._validate import check_path, check_positive
from ..errors import ArkitTypeError, DataFormatError

__all__ = ["read_amc", "CMU_AMC_DOFS"]

#: The degrees of freedom of each bone of the CMU ASF skeletons, in file order.
CMU_AMC_DOFS = {
    "root": ("tx", "ty", "tz", "rx", "ry", "rz"),
    "lowerback": ("rx", "ry", "rz"), "upperback": ("rx", "ry", "rz"), "thorax": ("rx", "ry", "rz"),
    "lowerneck": ("rx", "ry", "rz"), "upperneck": ("rx", "ry", "rz"), "head": ("rx", "ry", "rz"),
    "rclavicle": ("ry", "rz"), "rhumerus": ("rx", "ry", "rz"), "rradius": ("rx",), "rwrist": ("ry",),
    "rhand": ("rx", "rz"), "rfingers": ("rx",), "rthumb": ("rx", "rz"),
    "lclavicle": ("ry", "rz"), "lhumerus": ("rx", "ry", "rz"), "lradius": ("rx",), "lwrist": ("ry",),
    "lhand": ("rx", "rz"), "lfingers": ("rx",), "lthumb": ("rx", "rz"),
    "rfemur": ("rx", "ry", "rz"), "rtibia": ("rx",), "rfoot": ("rx", "rz"), "rtoes": ("rx",),
    "lfemur": ("rx", "ry", "rz"), "ltibia": ("rx",), "lfoot": ("rx", "rz"), "ltoes": ("rx",),
}

_CHANNEL = {"rx": "Xrotation", "ry": "Yrotation", "rz": "Zrotation",
            "tx": "Xposition", "ty": "Yposition", "tz": "Zposition", "l": "length"}


def _dof_table(dofs) -> dict[str, tuple[str, ...]]:
    if not isinstance(dofs, Mapping):
        raise ArkitTypeError(f"dofs must be a mapping bone -> degree-of-freedom names, got {type(dofs).__name__}")
    out = {}
    for bone, names in dofs.items():
        names = (names,) if isinstance(names, str) else tuple(names)
        unknown = [d for d in names if str(d).lower() not in _CHANNEL]
        if unknown:
            raise DataFormatError(f"dofs[{bone!r}]: unknown degree of freedom {unknown[0]!r}; "
                                  f"choose from {sorted(_CHANNEL)}")
        out[str(bone)] = tuple(str(d).lower() for d in names)
    return out


def read_amc(path: str | os.PathLike, *, dofs: Mapping | None = None, frame_rate: float = 120.0) -> pd.DataFrame:
    """Read an Acclaim ``.amc`` motion file into a frame of joint angles.

    Parameters
    ----------
    path : str or path-like
    dofs : mapping bone -> sequence of dof names, optional
        Each bone's degrees of freedom in file order (``"rx"``, ``"tz"``...), as its ASF file
        lists them. Default :data:`CMU_AMC_DOFS`.
    frame_rate : float
        Frames per second (not stored in AMC files; CMU captured at 120).

    Returns
    -------
    DataFrame
        One row per frame on a ``TimedeltaIndex``; ``(bone, channel)`` columns such as
        ``("rhumerus", "Xrotation")``; angles in degrees (radian files are converted).
        ``attrs``: ``frame_rate``, ``source`` and ``units`` (as the file stated them).

    Raises
    ------
    arkit.errors.DataFormatError
        A missing header, a frame out of sequence, a bone that is unknown, repeated, missing or
        has the wrong number of values, or a value that is not a finite number; the message
        names the line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> text = ":FULLY-SPECIFIED\\n:DEGREES\\n1\\nroot 0 1 2 10 20 30\\nrtibia 45\\n2\\nroot 0 1 2 11 21 31\\nrtibia 46\\n"
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "tiny.amc"
    >>> _ = p.write_text(text)
    >>> frame = read_amc(p)
    >>> frame[("rtibia", "Xrotation")].tolist(), frame.attrs["frame_rate"]
    ([45.0, 46.0], 120.0)
    """
    path = check_path(path)
    table = _dof_table(CMU_AMC_DOFS if dofs is None else dofs)
    rate = check_positive(frame_rate, "frame_rate", strict=True)
    try:
        text = path.read_bytes().decode("latin-1")
    except OSError as exc:
        raise DataFormatError(f"{path.name}: cannot read it ({exc.strerror or exc})") from None
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    i, units = 0, None
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip()[:1] in "#:"):
        word = lines[i].strip().upper()
        if word in (":DEGREES", ":RADIANS"):
            units = word[1:].lower()
        i += 1
    if units is None:
        raise DataFormatError(f"{path.name}: no ':DEGREES' or ':RADIANS' line in the header; is it an AMC file?")
    bones: list[str] | None = None
    rows: list[list[float]] = []
    current: list[float] = []
    seen: list[str] = []

    def close(line_no: int) -> None:
        nonlocal bones
        if bones is None:
            bones = list(seen)
        elif seen != bones:
            missing = [b for b in bones if b not in seen]
            what = f"lacks bone {missing[0]!r}" if missing else f"names bones {seen} instead of {bones}"
            raise DataFormatError(f"{path.name}, line {line_no}: frame {len(rows) + 1} {what}")
        rows.append(list(current))

    frame_no = 0
    for j in range(i, len(lines)):
        toks = lines[j].split()
        if not toks:
            continue
        if len(toks) == 1 and toks[0].lstrip("-").isdigit():
            if frame_no:
                close(j + 1)
            if int(toks[0]) != frame_no + 1:
                raise DataFormatError(f"{path.name}, line {j + 1}: frame number {toks[0]}, expected {frame_no + 1}")
            frame_no += 1
            current, seen = [], []
            continue
        if not frame_no:
            raise DataFormatError(f"{path.name}, line {j + 1}: bone data before the first frame number")
        bone = toks[0]
        if bone not in table:
            raise DataFormatError(f"{path.name}, line {j + 1}: unknown bone {bone!r}; pass its degrees of "
                                  "freedom in dofs (from the subject's ASF file)")
        if bone in seen:
            raise DataFormatError(f"{path.name}, line {j + 1}: bone {bone!r} appears twice in frame {frame_no}")
        if len(toks) - 1 != len(table[bone]):
            raise DataFormatError(f"{path.name}, line {j + 1}: bone {bone!r} has {len(toks) - 1} values, "
                                  f"expected {len(table[bone])} ({' '.join(table[bone])})")
        try:
            values = [float(t) for t in toks[1:]]
        except ValueError:
            raise DataFormatError(f"{path.name}, line {j + 1}: a value of bone {bone!r} is not a number") from None
        if not np.all(np.isfinite(values)):
            raise DataFormatError(f"{path.name}, line {j + 1}: bone {bone!r} has a non-finite value")
        seen.append(bone)
        current.extend(values)
    if not frame_no:
        raise DataFormatError(f"{path.name}: no frames after the header")
    close(len(lines))
    columns = pd.MultiIndex.from_tuples([(b, _CHANNEL[d]) for b in bones for d in table[b]],
                                        names=["joint", "channel"])
    values = np.asarray(rows, dtype=float)
    if units == "radians":
        rot = np.array(["rotation" in c for _, c in columns])
        values[:, rot] = np.degrees(values[:, rot])
    index = pd.timedelta_range(0, periods=len(values), freq=pd.Timedelta(seconds=1 / rate), name="time")
    out = pd.DataFrame(values, index=index, columns=columns)
    out.attrs.update(frame_rate=rate, source=path.name, units=units)
    return out
