"""Real-video check of the initialiser + tracker on the single-view Sports2D demo (issue 11).

The video has no calibration: the camera is the hand-made one of datasets/sports2d_walker_init.json
(f = 470 px, 1.4 m high). Frames 60-169 at 640x360. The initialiser finds the first pose by itself
(the init file's hand-fitted pose is reported beside it); the tracker then follows the root's
in-plane position and the init file's six sagittal DOFs. The walker's silhouette IoU is measured
against the foreground (median background) outside hand-drawn boxes around the person in the
background (tests/fixtures/video/sports2d_ignore_boxes.json, labelled on frames 60, 90, 120 and 150; frames
between use the union of the boxes on either side), every 10th frame and the last. It also counts the
DOF-frames whose segment is mostly off her foreground, by status. Writes overlays to docs/img/.

    PYTHONPATH=. python benchmarks/eval_sports2d.py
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

from arkit.tracking import Body, GradientTracker, read_init  # noqa: E402
from arkit.tracking.initialise import _draw_model, foreground_masks, initial_pose  # noqa: E402
from arkit.tracking.video import _predicted_segments, full_poses, overlay_frame, read_views  # noqa: E402

sys.path.insert(0, str(REPO / "benchmarks"))
from _silhouette_eval import boxes_at, keep_mask, measure, off_person, write_small_png  # noqa: E402

PICTURES = (60, 90, 120, 150)


def iou(body, q, cam, fg, boxes) -> float:
    keep = np.ones_like(fg)
    for x0, y0, x1, y1 in boxes:
        keep[y0:y1, x0:x1] = False
    model, _, _ = _draw_model(body, q, cam, fg.shape)
    return np.count_nonzero(model & fg & keep) / max(np.count_nonzero((model | fg) & keep), 1)


def main() -> None:
    video = next(b / "shared" / "datasets" / "video" / "sports2d_demo.mp4" for b in (REPO.parent, REPO.parent.parent)
                 if (b / "shared" / "datasets").is_dir())
    init = read_init(REPO / "datasets" / "sports2d_walker_init.json")
    labels = json.loads((REPO / "tests" / "fixtures" / "video" / "sports2d_ignore_boxes.json").read_text())["boxes"]
    (frames,), (cam,), rate = read_views([video], [init.camera], start=init.start, stop=init.stop)
    body = Body.human()
    found = initial_pose(body, cam, frames)
    print(found.summary())
    fg0 = foreground_masks(frames, index=0) > 0
    print(f"frame {init.start}: IoU of the initialiser's pose {iou(found.body, found.pose.to_numpy(), cam, fg0, labels[str(init.start)]):.2f}, "
          f"of the init file's hand-fitted pose {iou(body, body.vector(init.initial), cam, fg0, labels[str(init.start)]):.2f}")
    dofs = [("Hips", "Yposition"), ("Hips", "Zposition")] + list(init.dofs)
    tracker = GradientTracker(found.body, cam, dofs=dofs, limits=init.limits, **init.options)
    t = time.perf_counter()
    result = tracker.track(frames, found.pose, frame_rate=rate)
    print(f"tracked {len(frames)} frames in {time.perf_counter() - t:.1f} s")
    poses = full_poses(found.body, found.pose, None, result)
    background = np.median(frames[np.linspace(0, len(frames) - 1, 31).astype(int)], axis=0)
    segments = sorted({found.body.dof_segments(d)[0] for d in dofs})
    shares, lines = {}, []
    for frame in list(range(init.start, init.stop, 10)) + [init.stop - 1]:
        i = frame - init.start
        fg = foreground_masks(frames, index=i, background=background) > 0
        keep = keep_mask(fg.shape, boxes_at(labels, frame))
        value, per = measure(found.body, poses.iloc[i].to_numpy(), cam, fg, keep, segments)
        shares[i] = {seg: [v] for seg, v in per.items()}
        lines.append(f"{frame:5d}  {value:.2f}")
        if frame in PICTURES:
            image = overlay_frame(frames[i], found.body, poses.iloc[i], cam, _predicted_segments(found.body, result, i))
            write_small_png(REPO / "docs" / "img" / f"tracker_sports2d_{frame:03d}.png",
                            cv2.resize(image, (320, 180), interpolation=cv2.INTER_AREA))
    print("frame  IoU")
    print("\n".join(lines))
    status = result.status
    print("status counts:", {s: int((status == s).to_numpy().sum()) for s in np.unique(status.to_numpy())})
    counts = off_person(status, found.body, shares)
    print("DOF-frames on the measured frames whose segment is mostly off her foreground, by status:",
          {s: f"{off} of {n}" for s, (n, off) in sorted(counts.items())})


if __name__ == "__main__":
    main()
