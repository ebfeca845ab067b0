"""Frames per second of the gradient tracker against OpenCV's Farneback dense flow, same frames, same run.

Run from the repository root:  PYTHONPATH=. python benchmarks/bench_tracker.py [--frames N] [--repeats R] [--only NAME]

Three bundled motions, rendered at 320x240 from the side (30 fps): the CMU walk
(02_01, looped, 150 frames) and two fast ones, CMU 131_01 (3dsMax rig; the knee
changes by up to 31 degrees a frame) and the CMU exponential-map run
(``running_1``, up to 19 degrees a frame). The tracker follows 10 DOFs: the flexion
of both shoulders, elbows, hips and knees (:func:`arkit.tracking.synthetic.sagittal_dofs`)
and the root's height and forward position; the rest of the pose is given. With
one camera (right side) and with two (right and left). Farneback runs with the
usual parameters (pyr_scale 0.5, 3 levels, window 15, 3 iterations, poly_n 5,
poly_sigma 1.2) on the same consecutive frame pairs of the right camera. Runs
alternate and the medians are printed with their ratio; the RMSE of the visible
rotations (near arm, both legs) is printed too, as a check that it tracked.
The machine's load average is printed before and after. On a shared machine the
wall-clock rates fall with the load, so the ratio is also given in CPU time
(``time.process_time``, the work done, summed over OpenCV's threads), which the
load changes much less; "CPU fps" is the frame rate that CPU time allows.
Targets (issue 11): one camera at least 30 fps and no slower than Farneback on the
fast sequences; two cameras at least 15 fps.
"""

from __future__ import annotations

import argparse
import os
import time

import cv2
import numpy as np

import arkit
from arkit.datasets import data_dir
from arkit.io.expmap import CMU_EXPMAP_JOINTS
from arkit.tracking import Body, Camera, GradientTracker, render_motion
from arkit.tracking.limits import body_axes
from arkit.tracking.synthetic import sagittal_dofs, treadmill

FRAMES = 150
REPEATS = 3


def timed(run, *args, **kwargs) -> tuple[float, float, object]:
    """Wall-clock and CPU seconds of ``run(*args, **kwargs)``, and its result."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = run(*args, **kwargs)
    return time.perf_counter() - wall, time.process_time() - cpu, out


def load() -> str:
    return "load average " + " ".join(f"{x:.1f}" for x in os.getloadavg())


def farneback(frames: np.ndarray) -> None:
    for a, b in zip(frames[:-1], frames[1:]):
        cv2.calcOpticalFlowFarneback(a, b, None, 0.5, 3, 15, 3, 5, 1.2, 0)


def motion(name: str, frames: int = FRAMES):
    if name == "running_1":
        raw = arkit.read_expmap(data_dir() / "cmu_expmap" / "running_1.txt", drop_tpose=True, euler="ZYX")
        template = arkit.read_bvh(data_dir() / "cmu" / "02_01.bvh")
        angles = template.iloc[:1].reindex(range(len(raw))).ffill()
        angles.index = raw.index
        cols = [c for c in template.columns if c[0] in CMU_EXPMAP_JOINTS and c in raw.columns]
        angles[cols] = raw[cols].to_numpy()
        angles.attrs.update(frame_rate=120.0, skeleton=template.attrs["skeleton"])
    else:
        angles = arkit.read_bvh(data_dir() / "cmu" / name)
    angles = arkit.unwrap_angles(angles)
    if abs(angles.attrs["frame_rate"] - 30.0) > 1e-6:
        angles = arkit.resample(angles, 30.0, from_fps=angles.attrs["frame_rate"])
    body = Body.from_bvh(angles.attrs["skeleton"])
    return body, treadmill(body, angles.iloc[:frames])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=FRAMES)
    parser.add_argument("--repeats", type=int, default=REPEATS)
    parser.add_argument("--only", nargs="*", default=None)
    args = parser.parse_args()
    names = [n for n in ("02_01_walk_loop_30fps.bvh", "131_01.bvh", "running_1")
             if not args.only or any(o in n for o in args.only)]
    print(f"320x240, 10 tracked DOFs; OpenCV {cv2.__version__}, {cv2.getNumThreads()} OpenCV threads; "
          f"median of {args.repeats} alternating runs; {os.cpu_count()} CPUs, {load()}")
    print(f"{'sequence':22s} {'frames':>6s} {'max/fr':>6s} {'1 cam fps':>9s} {'Farneback':>9s} {'ratio':>6s} "
          f"{'CPU fps':>7s} {'CPU ratio':>9s} {'RMSE':>5s} | {'2 cams fps':>10s} {'CPU fps':>7s} {'RMSE':>5s}")
    for name in names:
        body, angles = motion(name, args.frames)
        pose0 = angles.iloc[0]
        lateral, up, _ = body_axes(body, pose0)
        d = sagittal_dofs(body, pose0)
        root = body.names[0]
        dofs = d["near"] + d["far"] + [(root, "Yposition"), (root, "Zposition")]
        visible = d["near"] + d["far"][2:]
        cams = [Camera.side_view(body, (320, 240), pose=angles, side=s, up=up, lateral=lateral)
                for s in ("right", "left")]
        videos = [render_motion(body, angles, cam) for cam in cams]
        one, two = GradientTracker(body, cams[0], dofs=dofs), GradientTracker(body, cams, dofs=dofs)
        n = len(angles)
        runs = {"one": [], "flow": [], "two": []}  # (wall, cpu) seconds per run
        for _ in range(args.repeats):
            *t1, r1 = timed(one.track, videos[0], pose0, known=angles)
            *t0, _ = timed(farneback, videos[0].frames)
            *t2, r2 = timed(two.track, videos, pose0, known=angles)
            for key, t in zip(runs, (t1, t0, t2)):
                runs[key].append(t)
        wall = {k: float(np.median([t[0] for t in v])) for k, v in runs.items()}
        cpu = {k: float(np.median([t[1] for t in v])) for k, v in runs.items()}
        e1 = r1.angles[visible].to_numpy() - angles[visible].to_numpy()
        rot = d["near"] + d["far"]
        e2 = r2.angles[rot].to_numpy() - angles[rot].to_numpy()
        step = np.abs(np.diff(angles[visible].to_numpy(), axis=0)).max()
        a, b, c = ((n - 1) / wall[k] for k in ("one", "flow", "two"))
        print(f"{name.removesuffix('.bvh'):22s} {n:6d} {step:6.1f} {a:9.1f} {b:9.1f} {a / b:5.2f}x "
              f"{(n - 1) / cpu['one']:7.1f} {cpu['flow'] / cpu['one']:8.2f}x {np.sqrt(np.mean(e1 ** 2)):5.2f} | {c:10.1f} "
              f"{(n - 1) / cpu['two']:7.1f} {np.sqrt(np.mean(e2 ** 2)):5.2f}", flush=True)
    print(f"after: {load()}")
    print("targets: one camera >= 30 fps and ratio >= 1x on the fast sequences; two cameras >= 15 fps")


if __name__ == "__main__":
    main()
