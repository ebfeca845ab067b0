"""Frames per second of the gradient tracker against OpenCV's Farneback dense flow, same frames, same run.

Run from the repository root:  PYTHONPATH=. python benchmarks/bench_tracker.py

The frames are 150 frames (5 s at 30 fps) of the bundled CMU walk (02_01, looped),
rendered at 320x240 from the side. The tracker follows 10 DOFs (near shoulder and
elbow, both hips, knees and ankles, and the root's height and forward position);
the rest of the pose is given. Farneback runs with the usual parameters
(pyr_scale 0.5, 3 levels, window 15, 3 iterations, poly_n 5, poly_sigma 1.2) on the
same consecutive frame pairs. Runs alternate and the medians are printed with their
ratio; the tracker's joint-angle RMSE is printed too, as a check that it tracked.
Target (issue 5): at least 30 fps, and no slower than Farneback.
"""

from __future__ import annotations

import time

import cv2
import numpy as np

import arkit
from arkit.datasets import data_dir
from arkit.tracking import Body, Camera, GradientTracker, render_motion

FRAMES = 150
REPEATS = 3
DOFS = [("RightArm", "Yrotation"), ("RightForeArm", "Yrotation"),
        ("RightUpLeg", "Xrotation"), ("RightLeg", "Xrotation"),
        ("LeftUpLeg", "Xrotation"), ("LeftLeg", "Xrotation"),
        ("RightFoot", "Xrotation"), ("LeftFoot", "Xrotation"),
        ("Hips", "Yposition"), ("Hips", "Zposition")]


def farneback(frames: np.ndarray) -> None:
    for a, b in zip(frames[:-1], frames[1:]):
        cv2.calcOpticalFlowFarneback(a, b, None, 0.5, 3, 15, 3, 5, 1.2, 0)


def main() -> None:
    angles = arkit.read_bvh(data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh").iloc[:FRAMES]
    body = Body.from_bvh(angles.attrs["skeleton"])
    camera = Camera.side_view(body, (320, 240), pose=angles)
    video = render_motion(body, angles, camera)
    tracker = GradientTracker(body, camera, dofs=DOFS)
    track_fps, flow_fps = [], []
    result = None
    for _ in range(REPEATS):
        t = time.perf_counter()
        result = tracker.track(video, video.angles.iloc[0], known=video.angles)
        track_fps.append((FRAMES - 1) / (time.perf_counter() - t))
        t = time.perf_counter()
        farneback(video.frames)
        flow_fps.append((FRAMES - 1) / (time.perf_counter() - t))
    err = result.angles[DOFS].to_numpy() - video.angles[DOFS].to_numpy()
    rot = [i for i, d in enumerate(DOFS) if d[1].endswith("rotation")]
    rmse = float(np.sqrt(np.mean(err[:, rot] ** 2)))
    a, b = float(np.median(track_fps)), float(np.median(flow_fps))
    print(f"frames: {FRAMES} at 320x240, {len(DOFS)} tracked DOFs; OpenCV {cv2.__version__}, "
          f"{cv2.getNumThreads()} OpenCV threads; median of {REPEATS} alternating runs")
    print(f"arkit GradientTracker     {a:7.1f} fps  ({1e3 / a:6.2f} ms/frame; joint-angle RMSE {rmse:.2f} deg)")
    print(f"cv2 Farneback dense flow  {b:7.1f} fps  ({1e3 / b:6.2f} ms/frame)")
    print(f"ratio tracker / Farneback {a / b:7.2f}x  (target: >= 30 fps and >= 1x)")


if __name__ == "__main__":
    main()
