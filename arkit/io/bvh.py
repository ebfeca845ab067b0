"""``read_bvh``: a strict, fast reader of Biovision Hierarchy (BVH) motion capture.

Why not a BVH library
---------------------
The issue asks to build on a well-kept BVH package if one reads every shared file correctly.
``bvhio`` 1.5.4 (the best kept on PyPI) does read all 14 shared files, but it
* keeps rotations only as quaternions, so the Euler angles in degrees (and the Bandai values beyond
  +-180 degrees) cannot be returned as written;
* hangs forever on a ``Frames:`` count larger than the data, accepts NaN, silently ignores extra
  values on a line and skips unknown channel names (shifting every later column), and leaks an
  IndexError on a short line;
* pins ``pyglm==2.8.2`` and ``spatial-transform==1.3.3``, outside arkit's dependencies.
``bvhtools`` 1.6.0 needs raylib and fails on the tab after ``Frames:`` of the Bandai files.
So arkit has this small parser of its own (hierarchy line by line, MOTION block by
``numpy.loadtxt`` in one call, with a line-by-line diagnosis only when something is wrong).

What it accepts
---------------
* One ``ROOT``; ``JOINT`` and ``End Site`` blocks to any depth; ``OFFSET`` and ``CHANNELS`` (in
  either order, each exactly once, before the first child); ``{`` alone on its line or at the end
  of the ``ROOT``/``JOINT``/``End Site`` line; any indentation (tabs, spaces, none).
* Channel names ``X/Y/Zposition`` and ``X/Y/Zrotation`` in any order and any letter case (they
  come back in the canonical spelling); any number of channels per joint (0 to 6).
* ``Frames:`` and ``Frame Time:`` separated from their values by spaces or tabs, and blank lines
  after the data.

Everything else raises :class:`arkit.BVHFormatError` (a ValueError) naming the file and line:
unbalanced braces, a missing ``MOTION``, unknown keywords or channel names, a ``CHANNELS`` count
that disagrees with its list, a data line with the wrong number of values, a non-numeric, NaN or
infinite value, a blank line inside the data, and a ``Frames:`` count that disagrees with the
number of data lines. Nothing is allocated from the ``Frames:`` header.
"""

from __future__ import annotations

import io
import math
import os
import re

import numpy as np
import pandas as pd

from .._validate import check_flag, check_path
from ._text import decode
from ..errors import BVHFormatError, InsufficientDataError
from .skeleton import CHANNEL_NAMES, Joint, Skeleton

__all__ = ["read_bvh", "frame_rate_from_time"]

_CHANNEL = {c.lower(): c for c in CHANNEL_NAMES}
#: The frame times a TimedeltaIndex (nanoseconds, +-292 years) holds, with room to spare.
MIN_FRAME_TIME, MAX_DURATION = 1e-6, 1e9
_FRAMES = re.compile(r"\s*Frames:\s*(\S+)\s*")
_FRAME_TIME = re.compile(r"\s*Frame\s+Time:\s*(\S+)\s*")


def read_bvh(path: str | os.PathLike, *, drop_tpose: bool = False) -> pd.DataFrame:
    """Read a BVH file: one row per frame, one column per channel, angles in degrees.

    Parameters
    ----------
    path : str or path-like
        The ``.bvh`` file.
    drop_tpose : bool
        Drop the first frame, the calibration T-pose that some converters prepend (CMU
        ``01_01``). The other frames keep their times, so the index starts at one frame time.

    Returns
    -------
    DataFrame
        Index: a ``TimedeltaIndex`` named ``time``, frame ``k`` at ``k / frame_rate``.
        Columns: a MultiIndex ``(joint, channel)`` in file order, e.g. ``("RightArm",
        "Zrotation")``; values exactly as written (degrees; positions in the file's units).
        ``attrs``: ``frame_rate`` (frames per second: ``1 / Frame Time``, snapped to the
        nearest whole number when within 0.01%, since files round the frame time, e.g.
        ``0.0083333``), ``frame_time`` (as written), ``skeleton`` (a :class:`Skeleton`: the
        hierarchy, offsets and per-joint channel order, with forward kinematics) and ``source``
        (the file name).

    Raises
    ------
    BVHFormatError
        The file is malformed; the message names the line.

    Notes
    -----
    Euler channels are returned as written, including jumps of 360 degrees and values beyond
    +-180; fit models on :func:`arkit.unwrap_angles` of them.

    Examples
    --------
    >>> from arkit import datasets
    >>> walk = read_bvh(datasets.path("cmu_02_01"))
    >>> walk.shape, walk.attrs["frame_rate"]
    ((343, 96), 120.0)
    >>> walk.attrs["skeleton"].rotation_order("RightArm")
    'ZYX'
    >>> float(walk["RightArm", "Zrotation"].iloc[0])
    65.262058
    """
    path = check_path(path)
    drop_tpose = check_flag(drop_tpose, "drop_tpose")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise BVHFormatError(f"{path.name}: cannot read it ({exc.strerror or exc})") from None
    skeleton, frame_time, values = _parse(_decode(raw), path.name)
    rate = frame_rate_from_time(frame_time)
    index = pd.timedelta_range(0, periods=len(values), freq=pd.Timedelta(seconds=1 / rate), name="time")
    columns = pd.MultiIndex.from_tuples(skeleton.columns, names=["joint", "channel"])
    frame = pd.DataFrame(values, index=index, columns=columns)
    if drop_tpose:
        if len(frame) == 0:
            raise InsufficientDataError(f"{path.name} has no frames, so there is no T-pose frame to drop")
        frame = frame.iloc[1:]
    frame.attrs.update(frame_rate=rate, frame_time=frame_time, skeleton=skeleton, source=path.name)
    return frame


def frame_rate_from_time(frame_time: float) -> float:
    """Frames per second from a BVH ``Frame Time``, snapped to a whole number within 0.01%.

    Examples
    --------
    >>> frame_rate_from_time(0.0083333), frame_rate_from_time(0.016667), frame_rate_from_time(0.01)
    (120.0, 60.0, 100.0)
    """
    rate = 1.0 / frame_time
    whole = round(rate)
    return float(whole) if whole > 0 and abs(rate - whole) <= 1e-4 * rate else rate


def _decode(raw: bytes) -> str:
    return decode(raw)  # the readers' one rule: UTF-8 (BOM or not), UTF-16 with a BOM, else Latin-1


class _Block:
    """A ROOT/JOINT or End Site block being read."""

    def __init__(self, kind: str, name: str | None, parent: str | None, line: int):
        self.kind, self.name, self.parent, self.line = kind, name, parent, line
        self.offset: np.ndarray | None = None
        self.channels: tuple[str, ...] | None = None
        self.end_site: np.ndarray | None = None
        self.has_children = False
        self.index = -1  # position in the joint list once complete

    def describe(self) -> str:
        return f"End Site of joint {self.parent!r}" if self.kind == "end" else f"joint {self.name!r}"


def _parse(text: str, source: str) -> tuple[Skeleton, float, np.ndarray]:
    lines = text.split("\n")

    def fail(i: int, message: str) -> BVHFormatError:
        return BVHFormatError(f"{source}, line {i + 1}: {message}")

    joints, motion_line = _parse_hierarchy(lines, fail)
    skeleton = Skeleton(tuple(joints))
    n_channels = len(skeleton.columns)
    if n_channels == 0:
        raise fail(motion_line, "the hierarchy has no channels, so there is no motion to read")

    i = _next_nonblank(lines, motion_line + 1)
    match = _FRAMES.fullmatch(lines[i]) if i < len(lines) else None
    if match is None:
        raise fail(min(i, len(lines) - 1), "expected 'Frames: <count>' after MOTION, found "
                   + (repr(lines[i].strip()) if i < len(lines) else "the end of the file"))
    frames_line = i
    try:
        frames = _int(match.group(1))
    except ValueError:
        raise fail(i, f"the frame count {match.group(1)!r} is not a whole number") from None
    if frames < 0:
        raise fail(i, f"the frame count must not be negative, got {frames}")

    i = _next_nonblank(lines, i + 1)
    match = _FRAME_TIME.fullmatch(lines[i]) if i < len(lines) else None
    if match is None:
        raise fail(min(i, len(lines) - 1), "expected 'Frame Time: <seconds>' after 'Frames:', found "
                   + (repr(lines[i].strip()) if i < len(lines) else "the end of the file"))
    try:
        frame_time = _float(match.group(1))
    except ValueError:
        raise fail(i, f"the frame time {match.group(1)!r} is not a number") from None
    if not (math.isfinite(frame_time) and frame_time > 0):
        raise fail(i, f"the frame time must be a positive number of seconds, got {match.group(1)!r}")
    if not MIN_FRAME_TIME <= frame_time <= MAX_DURATION:
        raise fail(i, f"the frame time {match.group(1)!r} s is out of range ({MIN_FRAME_TIME:g} to "
                   f"{MAX_DURATION:g} s)")
    frame_time_line = i

    start = i + 1
    end = len(lines)
    while end > start and not lines[end - 1].strip():
        end -= 1
    values = _read_values(lines, start, end, skeleton.columns, fail)
    n = len(values)
    if n < frames:
        raise fail(frames_line, f"'Frames: {frames}' but the MOTION data has only {n} line(s)"
                   + (f" (lines {start + 1}-{end})" if n else ""))
    if n > frames:
        raise fail(start + frames, f"more data than 'Frames: {frames}' (line {frames_line + 1}) "
                   f"announces: {n} data lines")
    if frame_time * n > MAX_DURATION:
        raise fail(frame_time_line, f"the frame time {frame_time:g} s makes {n} frames last "
                   f"{frame_time * n:g} s, beyond the {MAX_DURATION:g} s a time index holds")
    return skeleton, frame_time, values


_INT = re.compile(r"-?[0-9]+")
_FLOAT = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:nan|inf|infinity)", re.I)


def _int(token: str) -> int:
    """A whole number in ASCII digits (Python's int() also takes '1_0', '+1' and other scripts' digits)."""
    if not _INT.fullmatch(token):
        raise ValueError(token)
    return int(token)


def _float(token: str) -> float:
    """A decimal number as numpy's loadtxt reads it (no '1_0', no non-ASCII digits)."""
    if not _FLOAT.fullmatch(token):
        raise ValueError(token)
    return float(token)


def _next_nonblank(lines: list[str], i: int) -> int:
    while i < len(lines) and not lines[i].strip():
        i += 1
    return i


def _parse_hierarchy(lines: list[str], fail) -> tuple[list[Joint], int]:
    """Read HIERARCHY up to MOTION. Returns the joints and the index of the MOTION line."""
    i = _next_nonblank(lines, 0)
    if i == len(lines) or lines[i].split() != ["HIERARCHY"]:
        found = repr(lines[i].strip()) if i < len(lines) else "an empty file"
        raise fail(min(i, len(lines) - 1), f"a BVH file starts with 'HIERARCHY', found {found}")
    joints: list[Joint] = []
    names: set[str] = set()
    stack: list[_Block] = []
    pending: _Block | None = None  # a header whose '{' has not come yet
    root_done = False

    for i in range(i + 1, len(lines)):
        toks = lines[i].split()
        if not toks:
            continue
        key = toks[0]
        if pending is not None:
            if toks != ["{"]:
                raise fail(i, f"expected '{{' to open {pending.describe()} (line {pending.line + 1}), "
                           f"found {lines[i].strip()!r}")
            stack.append(pending)
            pending = None
            continue
        if key == "MOTION":
            if stack:
                raise fail(i, f"unbalanced braces: MOTION while {stack[-1].describe()} "
                           f"(line {stack[-1].line + 1}) is still open")
            if not root_done:
                raise fail(i, "MOTION before any ROOT joint")
            if toks != ["MOTION"]:
                raise fail(i, f"'MOTION' must stand alone on its line, found {lines[i].strip()!r}")
            return joints, i
        if not stack:
            if key == "}":
                raise fail(i, "unbalanced braces: '}' closes no open block")
            if key == "ROOT" and root_done:
                raise fail(i, "a second ROOT: only one skeleton per file is supported")
            if key != "ROOT":
                raise fail(i, f"expected {'MOTION' if root_done else 'ROOT'}, found {lines[i].strip()!r}")
            pending = _header(toks, i, None, names, fail)
        elif stack[-1].kind == "end":
            top = stack[-1]
            if key == "OFFSET":
                if top.offset is not None:
                    raise fail(i, f"a second OFFSET in the {top.describe()}")
                top.offset = _offset(toks, i, fail)
            elif toks == ["}"]:
                if top.offset is None:
                    raise fail(i, f"the {top.describe()} (line {top.line + 1}) has no OFFSET")
                stack.pop()
                stack[-1].end_site = top.offset
            else:
                raise fail(i, f"only OFFSET may stand in an End Site, found {lines[i].strip()!r}")
        else:
            top = stack[-1]
            if key in ("OFFSET", "CHANNELS"):
                if top.has_children:
                    raise fail(i, f"{key} of {top.describe()} after its first child")
                if key == "OFFSET":
                    if top.offset is not None:
                        raise fail(i, f"a second OFFSET for {top.describe()}")
                    top.offset = _offset(toks, i, fail)
                else:
                    if top.channels is not None:
                        raise fail(i, f"a second CHANNELS line for {top.describe()}")
                    top.channels = _channels(toks, i, fail)
            elif key in ("JOINT", "}") or key.lower() == "end":
                if top.offset is None or top.channels is None:
                    what = "OFFSET" if top.offset is None else "CHANNELS"
                    raise fail(i, f"{top.describe()} (line {top.line + 1}) has no {what} line")
                if not top.has_children:  # complete now: parents enter the list before children
                    top.index = len(joints)
                    joints.append(Joint(top.name, top.parent, top.offset, top.channels))
                    top.has_children = True
                if key == "}":
                    if toks != ["}"]:
                        raise fail(i, f"'}}' must stand alone on its line, found {lines[i].strip()!r}")
                    stack.pop()
                    if top.end_site is not None:
                        j = joints[top.index]
                        joints[top.index] = Joint(j.name, j.parent, j.offset, j.channels, top.end_site)
                    root_done = not stack
                elif key == "JOINT":
                    pending = _header(toks, i, top.name, names, fail)
                else:
                    if [t.lower() for t in toks[:2]] != ["end", "site"] or toks[2:] not in ([], ["{"]):
                        raise fail(i, f"expected 'End Site', found {lines[i].strip()!r}")
                    if top.end_site is not None:
                        raise fail(i, f"{top.describe()} has a second End Site")
                    pending = _Block("end", None, top.name, i)
            elif key == "ROOT":
                raise fail(i, f"ROOT inside {top.describe()}; use JOINT for children")
            elif key == "{":
                raise fail(i, "unbalanced braces: '{' opens no joint")
            else:
                raise fail(i, f"unknown keyword {key!r} in {top.describe()}")

        if pending is not None and toks[-1] == "{":  # the '{' ends the header line itself
            stack.append(pending)
            pending = None

    last = len(lines) - 1  # name the last line that has text
    while last > 0 and not lines[last].strip():
        last -= 1
    if pending is not None or stack:
        block = pending if pending is not None else stack[-1]
        raise fail(last, f"unbalanced braces: the file ends inside {block.describe()} "
                   f"(opened at line {block.line + 1})")
    raise fail(last, "no MOTION section: the file ends after the hierarchy")


def _header(toks: list[str], i: int, parent: str | None, names: set[str], fail) -> _Block:
    """A ``ROOT name`` or ``JOINT name`` line, optionally ending in '{'."""
    words = toks[1:-1] if toks[-1] == "{" else toks[1:]
    if len(words) != 1:
        what = "a joint name" if not words else "a one-word joint name"
        raise fail(i, f"{toks[0]} needs {what}, found {' '.join(toks)!r}")
    name = words[0]
    if name in names:
        raise fail(i, f"joint name {name!r} is used twice")
    names.add(name)
    return _Block("joint", name, parent, i)


def _offset(toks: list[str], i: int, fail) -> np.ndarray:
    if len(toks) != 4:
        raise fail(i, f"OFFSET needs 3 numbers, found {len(toks) - 1}")
    try:
        values = [_float(t) for t in toks[1:]]
    except ValueError:
        raise fail(i, f"OFFSET values must be numbers, found {' '.join(toks[1:])!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise fail(i, f"OFFSET values must be finite, found {' '.join(toks[1:])!r}")
    return np.array(values)


def _channels(toks: list[str], i: int, fail) -> tuple[str, ...]:
    if len(toks) < 2:
        raise fail(i, "CHANNELS needs a count and the channel names")
    try:
        count = _int(toks[1])
    except ValueError:
        raise fail(i, f"the CHANNELS count {toks[1]!r} is not a whole number") from None
    names = toks[2:]
    if count != len(names):
        raise fail(i, f"'CHANNELS {count}' but {len(names)} channel name(s) follow")
    out = []
    for name in names:
        canonical = _CHANNEL.get(name.lower())
        if canonical is None:
            raise fail(i, f"unknown channel name {name!r}; channels are {', '.join(CHANNEL_NAMES)}")
        if canonical in out:
            raise fail(i, f"channel {canonical} is listed twice")
        out.append(canonical)
    return tuple(out)


def _read_values(lines: list[str], start: int, end: int, columns, fail) -> np.ndarray:
    """Parse data lines ``start..end-1`` in one numpy call; diagnose line by line on failure."""
    k = len(columns)
    if end <= start:
        return np.zeros((0, k))
    try:
        values = np.loadtxt(io.StringIO("\n".join(lines[start:end])), dtype=float, ndmin=2,
                            comments=None)
    except ValueError as exc:
        _diagnose(lines, start, end, columns, fail)
        raise fail(start, f"could not read the MOTION data: {exc}") from None
    if values.shape != (end - start, k):
        _diagnose(lines, start, end, columns, fail)
        raise fail(start, f"the MOTION data has shape {values.shape}, expected {(end - start, k)}")
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = (int(v) for v in np.argwhere(bad)[0])
        token = lines[start + row].split()[col]
        raise fail(start + row, f"value {col + 1} ({columns[col][0]} {columns[col][1]}) is "
                   f"{token!r}; values must be finite numbers")
    return values


def _diagnose(lines: list[str], start: int, end: int, columns, fail) -> None:
    """Find the first bad data line and raise naming it (the slow path, only on error)."""
    k = len(columns)
    for i in range(start, end):
        toks = lines[i].split()
        if not toks:
            raise fail(i, "blank line inside the MOTION data")
        if len(toks) != k:
            raise fail(i, f"{len(toks)} values on a data line, expected {k} (one per channel)")
        for col, tok in enumerate(toks):
            try:
                value = _float(tok)
            except ValueError:
                raise fail(i, f"value {col + 1} ({columns[col][0]} {columns[col][1]}) is not a "
                           f"number: {tok!r}") from None
            if not math.isfinite(value):
                raise fail(i, f"value {col + 1} ({columns[col][0]} {columns[col][1]}) is "
                           f"{tok!r}; values must be finite numbers")
