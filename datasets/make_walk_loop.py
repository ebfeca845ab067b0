"""Make a long 30 fps walk from CMU 02_01 by looping its first two gait cycles.

Run from the repository root:  python datasets/make_walk_loop.py

CMU 02_01 is 343 frames at 120 fps (2.9 s), too short for the tracker's
300-frame acceptance test at 30 fps. Frames 2..266 are two full gait cycles
(frame 267 is the pose closest to frame 2 in angles and angular velocity among
all pairs more than 200 frames apart). This script

1. takes frames 2..266 of every channel,
2. closes the loop: subtracts a linear ramp so that the pose after the last
   frame equals the first (the largest correction is printed),
3. holds the root's horizontal position at its mean ("treadmill" walking, so the
   walker stays in the camera's view); the vertical bob and all rotations stay,
4. repeats the loop and keeps every 4th frame: 360 frames at 30 fps (12 s),

and writes ``cmu/02_01_walk_loop_30fps.bvh`` with the original HIERARCHY. The
motion is real capture throughout; only the seams are synthetic.
"""

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "cmu" / "02_01.bvh"
TARGET = HERE / "cmu" / "02_01_walk_loop_30fps.bvh"
FIRST, LOOP_END = 2, 267  # frames FIRST .. LOOP_END - 1 form the loop
STEP, FRAMES = 4, 360


def main() -> None:
    text = SOURCE.read_text()
    head, motion = text.split("MOTION", 1)
    lines = motion.strip().splitlines()
    frame_time = float(lines[1].split(":")[1])
    data = np.array([[float(v) for v in row.split()] for row in lines[2:] if row.strip()])
    names = []
    joint = None
    for line in head.splitlines():
        words = line.split()
        if words[:1] in (["ROOT"], ["JOINT"]):
            joint = words[1]
        elif words[:1] == ["CHANNELS"]:
            names += [(joint, c) for c in words[2:]]
    loop = data[FIRST:LOOP_END].copy()
    closing = data[LOOP_END] - data[FIRST]
    n = len(loop)
    loop -= np.outer(np.arange(n) / n, closing)
    root = names[0][0]
    for axis in ("Xposition", "Zposition"):
        k = names.index((root, axis))
        loop[:, k] = loop[:, k].mean()
    rotations = [i for i, (_, c) in enumerate(names) if c.endswith("rotation")]
    print(f"loop of {n} frames; largest ramp correction {np.abs(closing[rotations]).max():.2f} deg")
    index = (np.arange(FRAMES) * STEP) % n
    out = loop[index]
    rows = "\n".join(" ".join(f"{v:.6f}" for v in row) for row in out)
    TARGET.write_text(f"{head}MOTION\nFrames: {FRAMES}\nFrame Time: {1 / (round(1 / frame_time) / STEP):.7f}\n{rows}\n")
    print(f"wrote {TARGET.relative_to(HERE)}: {FRAMES} frames at {round(1 / frame_time) / STEP:g} fps")


if __name__ == "__main__":
    main()
