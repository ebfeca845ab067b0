"""Export the right-side joint angles of CMU 02_01 (walk) to CSV.

Run from the repository root:  python datasets/extract_cmu_02_01.py

A deliberately small BVH channel reader (arkit.read_bvh is the full one): it
reads the joint names and channel lists of the HIERARCHY and the MOTION table,
and writes the rotation channels of the right arm and leg with a time column.
"""

from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "cmu" / "02_01.bvh"
TARGET = HERE / "cmu_02_01_right_side.csv"
JOINTS = ("RightArm", "RightForeArm", "RightUpLeg", "RightLeg")


def main() -> None:
    lines = SOURCE.read_text().splitlines()
    names, joint = [], None
    for i, line in enumerate(lines):
        words = line.split()
        if words[:1] in (["ROOT"], ["JOINT"]):
            joint = words[1]
        elif words[:1] == ["CHANNELS"]:
            names += [f"{joint}_{c}" for c in words[2:]]
        elif words[:1] == ["MOTION"]:
            frame_time = float(lines[i + 2].split(":")[1])
            data = np.array([[float(v) for v in row.split()] for row in lines[i + 3:] if row.strip()])
            break
    frame = pd.DataFrame(data, columns=names)
    keep = [c for c in names if c.split("_")[0] in JOINTS and "rotation" in c]
    out = frame[keep].round(6)
    out.insert(0, "time", np.round(np.arange(len(out)) * frame_time, 6))
    out.to_csv(TARGET, index=False)
    print(f"wrote {TARGET.name}: {len(out)} frames at {1 / frame_time:.1f} fps, {len(keep)} channels")


if __name__ == "__main__":
    main()
