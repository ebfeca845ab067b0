"""Real-video acceptance of the initialiser + tracker on Pose2Sim's 4-camera demo (issue 11).

Runs arkit's pose initialiser and the gradient tracker on all 100 frames of the four views of
../shared/datasets/video/pose2sim_multiperson at 272x480 (0.25 scale), then measures the
silhouette IoU of the projected body against the man's foreground mask (median background
subtraction), outside hand-drawn boxes around the other people (tests/fixtures/video/
pose2sim_ignore_boxes.json, labelled on frames 0, 40 and 80; frames between use the union of the boxes
on either side, see benchmarks/_silhouette_eval.py), every 10th frame and the last. It also counts the
DOF-frames whose segment is mostly off the man's foreground, by status (the support test's check).
Writes overlay PNGs of frames 0, 40, 80 and 99 to docs/img/.

    PYTHONPATH=. python benchmarks/eval_pose2sim.py [--limits] [--no-hip-abduction]

--limits: the initialiser's limb ranges as joint limits; --no-hip-abduction: hips tracked in flexion only.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from arkit.tracking import Body, GradientTracker, read_calibration  # noqa: E402
from arkit.tracking.initialise import _HUMAN_LIMBS, foreground_masks, initial_pose  # noqa: E402
from arkit.tracking.video import _predicted_segments, full_poses, overlay_frame, read_views  # noqa: E402

sys.path.insert(0, str(REPO / "benchmarks"))
from _silhouette_eval import boxes_at, keep_mask, measure, off_person, write_small_png  # noqa: E402

FRAMES = list(range(0, 100, 10)) + [99]
PICTURES = (0, 40, 80, 99)

DOFS = [("Hips", c) for c in ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + [
    (j, c) for j in ("LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg") for c in ("Zrotation", "Xrotation")] + [
    (j, "Xrotation") for j in ("LeftForeArm", "RightForeArm", "LeftLeg", "RightLeg")]


def shared() -> Path:
    for base in (REPO.parent, REPO.parent.parent):
        if (base / "shared" / "datasets").is_dir():
            return base / "shared" / "datasets" / "video" / "pose2sim_multiperson"
    raise SystemExit("../shared/datasets not found")


def main() -> None:
    data = shared()
    labels = json.loads((REPO / "tests" / "fixtures" / "video" / "pose2sim_ignore_boxes.json").read_text())
    cams = read_calibration(data / "Calib.qca.txt")
    videos = [data / f"cam0{k}.mp4" for k in range(1, 5)]
    t = time.perf_counter()
    frames, cams, rate = read_views(videos, cams, scale=0.25)
    print(f"read 4 x {len(frames[0])} frames at {cams[0].size[0]}x{cams[0].size[1]} in {time.perf_counter() - t:.1f} s")
    found = initial_pose(Body.human(), cams, frames)
    print(found.summary())
    limits = {(j, c): (lo, hi) for j, c, lo, hi in _HUMAN_LIMBS} if "--limits" in sys.argv else None
    dofs = [d for d in DOFS if not (d[0].endswith("UpLeg") and d[1] == "Zrotation")] if "--no-hip-abduction" in sys.argv \
        else DOFS
    tracker = GradientTracker(found.body, cams, dofs=dofs, limits=limits)
    t = time.perf_counter()
    result = tracker.track(frames, found.pose, frame_rate=rate)
    print(f"tracked {len(frames[0])} frames x 4 views in {time.perf_counter() - t:.1f} s")
    poses = full_poses(found.body, found.pose, None, result)
    rows, shares = [], {}
    out = REPO / "docs" / "img"
    segments = sorted({found.body.dof_segments(d)[0] for d in dofs})
    backgrounds = [np.median(clip[np.linspace(0, len(clip) - 1, 31).astype(int)], axis=0) for clip in frames]
    for frame in FRAMES:
        line, shares[frame] = [], {}
        for k, (cam, clip) in enumerate(zip(cams, frames)):
            name = cam.name
            fg = foreground_masks(clip, index=frame, background=backgrounds[k]) > 0
            keep = keep_mask(fg.shape, boxes_at({f: b[name] for f, b in labels["boxes"].items()}, frame))
            iou, per = measure(found.body, poses.iloc[frame].to_numpy(), cam, fg, keep, segments)
            line.append(iou)
            for seg, value in per.items():
                shares[frame].setdefault(seg, []).append(value)
            if frame in PICTURES and len(sys.argv) == 1:  # the documented run
                image = overlay_frame(clip[frame], found.body, poses.iloc[frame], cam, _predicted_segments(found.body, result, frame))
                image[~keep & fg] = (0.6 * image[~keep & fg] + [100, 0, 0]).astype(np.uint8)  # the people not measured: blue
                small = cv2.resize(image, (136, 240), interpolation=cv2.INTER_AREA)
                write_small_png(out / f"tracker_pose2sim_{name}_{frame:03d}.png", small)
        rows.append((frame, line))
    print("silhouette IoU of the man (projected body vs foreground, outside the other people's boxes)")
    print("frame  " + "  ".join(c.name for c in cams))
    for frame, line in rows:
        print(f"{frame:5d}  " + "  ".join(f"{v:5.2f}" for v in line))
    print("mean   " + "  ".join(f"{v:5.2f}" for v in np.mean([line for _, line in rows], axis=0)))
    status = result.status
    print("status counts:", {s: int((status == s).to_numpy().sum()) for s in np.unique(status.to_numpy())})
    counts = off_person(status, found.body, shares)
    print("DOF-frames on the measured frames whose segment is mostly off the man's foreground, by status:",
          {s: f"{off} of {n}" for s, (n, off) in sorted(counts.items())})


if __name__ == "__main__":
    main()
