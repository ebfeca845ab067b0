"""Real-video acceptance of the initialiser + tracker on Pose2Sim's 4-camera demo (issue 11).

Runs arkit's pose initialiser and the gradient tracker on all 100 frames of the four views of
../shared/datasets/video/pose2sim_multiperson at 272x480 (0.25 scale), then measures the
silhouette IoU of the projected body against the man's foreground mask (median background
subtraction), outside hand-drawn boxes around the other people (tests/fixtures/video/
pose2sim_ignore_boxes.json), on frames 0, 40 and 80. Writes overlay PNGs to docs/img/.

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
from arkit.tracking.initialise import _HUMAN_LIMBS, _draw_model, foreground_masks, initial_pose  # noqa: E402
from arkit.tracking.video import full_poses, overlay_frame, read_views  # noqa: E402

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
    rows = []
    out = REPO / "docs" / "img"
    for frame in (0, 40, 80):
        line = []
        for k, (cam, clip) in enumerate(zip(cams, frames)):
            name = cam.name
            fg = foreground_masks(clip, index=frame) > 0
            ignore = np.zeros_like(fg)
            for x0, y0, x1, y1 in labels["boxes"][str(frame)][name]:
                ignore[y0:y1, x0:x1] = True
            model, _, _ = _draw_model(found.body, poses.iloc[frame].to_numpy(), cam, fg.shape)
            keep = ~ignore
            iou = np.count_nonzero(model & fg & keep) / max(np.count_nonzero((model | fg) & keep), 1)
            line.append(iou)
            image = overlay_frame(clip[frame], found.body, poses.iloc[frame], cam)
            image[ignore & fg] = (0.6 * image[ignore & fg] + [0, 0, 100]).astype(np.uint8)
            small = cv2.resize(image, (136, 240), interpolation=cv2.INTER_AREA)
            if len(sys.argv) == 1:  # the documented run
                cv2.imwrite(str(out / f"pose2sim_{name}_{frame:03d}.png"), small)
        rows.append((frame, line))
    print("silhouette IoU of the man (projected body vs foreground, outside the other people's boxes)")
    print("frame  " + "  ".join(c.name for c in cams))
    for frame, line in rows:
        print(f"{frame:5d}  " + "  ".join(f"{v:5.2f}" for v in line))
    status = result.status
    print("status counts:", {s: int((status == s).to_numpy().sum()) for s in np.unique(status.to_numpy())})


if __name__ == "__main__":
    main()
