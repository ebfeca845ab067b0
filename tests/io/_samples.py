"""Helpers for the io tests: a small valid BVH text and the shared mocap folder."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
#: CI puts a copy of shared/ beside the clone; so does the developers' checkout layout.
SHARED = REPO.parent / "shared" / "datasets" / "mocap"

#: A small valid BVH: 3 joints (6-channel root, a ZXY joint, a ZYX joint with an End Site).
#: Line numbers matter to the tests: the MOTION line is 23, Frames 24, Frame Time 25, data 26-28.
SMALL = """\
HIERARCHY
ROOT Hips
{
  OFFSET 0.0 0.0 0.0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine
  {
    OFFSET 0.0 5.0 0.0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {
      OFFSET 0.0 3.0 1.0
      CHANNELS 3 Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET 0.0 2.0 0.0
      }
    }
  }
}


MOTION
Frames: 3
Frame Time: 0.0333333
1.0 17.5 -3.0 10.0 -20.0 30.0 5.5 6.5 -7.5 0.25 0.5 -0.75
1.5 17.0 -2.5 12.0 -21.0 31.0 6.5 7.5 -8.5 1.25 1.5 -1.75
2.0 16.5 -2.0 14.0 -22.0 32.0 7.5 8.5 -9.5 2.25 2.5 -2.75
"""
SMALL_VALUES = [[float(v) for v in line.split()] for line in SMALL.splitlines()[25:28]]


def shared_file(relative: str) -> Path:
    """A file of the shared mocap folder, or skip the test when it is not there."""
    path = SHARED / relative
    if not path.is_file():
        pytest.skip(f"shared dataset {relative} not present (expected under {SHARED})")
    return path
