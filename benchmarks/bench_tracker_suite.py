"""The tracker's synthetic acceptance suite (issue 11): every walk, run, hop and dance in ../shared.

Run from the repository root:  PYTHONPATH=. python benchmarks/bench_tracker_suite.py [--frames N] [--only NAME]

Each motion is read, unwrapped (a leading T-pose frame, which some CMU conversions
hold, is dropped), resampled to 30 fps and put on a treadmill
(:func:`arkit.tracking.synthetic.treadmill`: the root's horizontal position held at
its mean and its heading at the first frame's; the joint angles are as captured),
then rendered at 320x240 with arkit's own renderer from the right side, and from
the left. The tracker follows the flexion DOFs of both shoulders, elbows, hips and
knees (:func:`arkit.tracking.synthetic.sagittal_dofs`, 8 DOFs), the rest of the pose
given (``known=``). Printed per sequence:

* one camera (right side): RMSE over the DOFs it can see (near shoulder and elbow,
  both hips and knees) over all frames and the last 100, the worst DOF, the longest
  run of frames a visible DOF is ``lost``, the share of frames the far arm is
  ``unobservable`` and the share it is (wrongly) ``tracked``; frames per second;
* two cameras (right and left): RMSE over all 8 DOFs and the worst DOF.

Targets: RMSE <= 3 deg (all frames and last 100), no visible DOF lost > 10 frames
in a row, far arm unobservable; two cameras <= 3 deg on every DOF.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import arkit
from arkit.io.expmap import CMU_EXPMAP_JOINTS
from arkit.tracking import Body, Camera, GradientTracker, render_motion
from arkit.tracking.limits import body_axes
from arkit.tracking.synthetic import sagittal_dofs, treadmill

ROOT = Path(__file__).resolve().parents[1]
#: ../shared beside the repository (or beside one of its parent folders, for a worktree)
SHARED = next((d / "shared" / "datasets" / "mocap" for d in ROOT.parents if (d / "shared" / "datasets").is_dir()),
              ROOT.parent / "shared" / "datasets" / "mocap")
BVH = ["cmu_bvh/01_01.bvh", "cmu_bvh/02_01.bvh", "cmu_bvh/131_01.bvh", "cmu_bvh/131_03.bvh",
       "cmu_bvh_iclone_retarget/002_03.bvh", "cmu_bvh_iclone_retarget/007_01.bvh",
       "bandai_namco/dataset-1_walk_normal_001.bvh", "bandai_namco/dataset-2_walk_normal_001.bvh",
       "bandai_namco/dataset-2_run_normal_001.bvh", "bandai_namco/dataset-2_run_normal_002.bvh",
       "bandai_namco/dataset-1_punch_normal_001.bvh", "bandai_namco/dataset-1_bye_normal_001.bvh",
       "bandai_namco/dataset-2_wave-both-hands_normal_001.bvh",
       "bandai_namco/dataset-2_wave-right-hand_normal_001.bvh"]
EXPMAP = ["walking_1", "walking_2", "running_1", "running_2", "jumping_1", "jumping_2",
          "basketball_1", "soccer_1"]
SIZE = (320, 240)


def load(name: str, frames: int):
    """(body, angles at 30 fps on a treadmill) of one sequence."""
    if name.endswith(".bvh"):
        angles = arkit.read_bvh(SHARED / name)
        skeleton = angles.attrs["skeleton"]
    else:
        raw = arkit.read_expmap(SHARED / "cmu_expmap" / "train" / f"{name}.txt", drop_tpose=True, euler="ZYX")
        template = arkit.read_bvh(ROOT / "datasets" / "cmu" / "02_01.bvh")
        skeleton = template.attrs["skeleton"]
        cols = [c for c in template.columns if c[0] in CMU_EXPMAP_JOINTS and c in raw.columns]
        angles = template.iloc[:1].reindex(range(len(raw))).ffill()
        angles.index = raw.index
        angles[cols] = raw[cols].to_numpy()
        angles.attrs.update(frame_rate=raw.attrs["frame_rate"])
    angles = arkit.unwrap_angles(angles)
    rot = [c for c in angles.columns if c[1].endswith("rotation")]
    step = np.abs(np.diff(angles[rot].to_numpy()[:3], axis=0)).max(axis=1)
    if step[0] > 5.0 and step[0] > 10 * step[1]:  # a converter's T-pose frame leads some CMU files: drop it
        angles = angles.iloc[1:]
    rate = angles.attrs.get("frame_rate") or arkit.io.angles.frame_rate_of(angles)
    if abs(rate - 30.0) > 1e-6:
        angles = arkit.resample(angles, 30.0, from_fps=rate)
    body = Body.from_bvh(skeleton)
    angles = treadmill(body, angles.iloc[:frames])
    return body, angles


def lost_run(status) -> int:
    best = 0
    for col in status.columns:
        run = 0
        for s in status[col].to_numpy():
            run = run + 1 if s == "lost" else 0
            best = max(best, run)
    return best


def one(name: str, frames: int, options: dict | None = None, two_cameras: bool = True) -> dict:
    options = options or {}
    body, angles = load(name, frames)
    pose0 = angles.iloc[0]
    lateral, up, _ = body_axes(body, pose0)
    dofs = sagittal_dofs(body, pose0, side="right")
    visible = dofs["near"] + dofs["far"][2:]  # near arm, both legs
    far_arm = dofs["far"][:2]
    all8 = dofs["near"] + dofs["far"]
    cams = [Camera.side_view(body, SIZE, pose=angles, side=s, up=up, lateral=lateral) for s in ("right", "left")]
    videos = [render_motion(body, angles, cam, SIZE) for cam in cams]
    step = np.abs(np.diff(angles[visible].to_numpy(), axis=0)).max()
    t0 = time.perf_counter()
    one_cam = GradientTracker(body, cams[0], dofs=all8, **options).track(videos[0], pose0, known=angles)
    fps = (len(angles) - 1) / (time.perf_counter() - t0)
    err = one_cam.angles[visible].to_numpy() - angles[visible].to_numpy()
    far = one_cam.status[far_arm].to_numpy()
    if two_cameras:
        two = GradientTracker(body, cams, dofs=all8, **options).track(videos, pose0, known=angles)
        err2 = two.angles[all8].to_numpy() - angles[all8].to_numpy()
    else:
        err2 = np.full((1, len(all8)), np.nan)
    per = np.sqrt(np.mean(err ** 2, axis=0))
    per2 = np.sqrt(np.mean(err2 ** 2, axis=0))
    return dict(name=name.split("/")[-1].removesuffix(".bvh"), frames=len(angles), step=step,
                rmse=float(np.sqrt(np.mean(err ** 2))), last=float(np.sqrt(np.mean(err[-100:] ** 2))),
                worst=float(per.max()), worst_dof=visible[int(per.argmax())][0], lost=lost_run(one_cam.status[visible]),
                unobs=float((far == "unobservable").mean()), far_tracked=float((far == "tracked").mean()),
                fps=fps, rmse2=float(np.sqrt(np.mean(err2 ** 2))), worst2=float(per2.max()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--only", nargs="*", default=None, help="sequence names (substrings)")
    parser.add_argument("--one", action="store_true", help="one camera only")
    parser.add_argument("--opt", nargs="*", default=[], help="tracker options, key=value")
    args = parser.parse_args()
    options = {k: eval(v) for k, v in (o.split("=", 1) for o in args.opt)}  # noqa: S307 (a benchmark's own flags)
    names = BVH + EXPMAP
    if args.only:
        names = [n for n in names if any(o in n for o in args.only)]
    if not SHARED.exists():
        raise SystemExit(f"{SHARED} not found: the suite needs ../shared/datasets/mocap")
    print(f"{'sequence':34s} {'n':>4s} {'max/fr':>6s} | {'RMSE':>5s} {'last':>5s} {'worst':>5s} {'(dof)':14s} "
          f"{'lost':>4s} {'farU':>5s} {'farT':>5s} {'fps':>5s} | {'2cam':>5s} {'worst':>5s}")
    rows = []
    for name in names:
        r = one(name, args.frames, options, not args.one)
        rows.append(r)
        ok = r["rmse"] <= 3 and r["last"] <= 3 and r["lost"] <= 10 and r["far_tracked"] == 0 and r["worst2"] <= 3
        print(f"{r['name']:34s} {r['frames']:4d} {r['step']:6.1f} | {r['rmse']:5.2f} {r['last']:5.2f} {r['worst']:5.1f} "
              f"{r['worst_dof'][:14]:14s} {r['lost']:4d} {r['unobs']:5.2f} {r['far_tracked']:5.2f} {r['fps']:5.1f} | "
              f"{r['rmse2']:5.2f} {r['worst2']:5.1f} {'ok' if ok else 'FAIL'}", flush=True)
    passed = sum(r["rmse"] <= 3 and r["last"] <= 3 and r["lost"] <= 10 and r["far_tracked"] == 0 and r["worst2"] <= 3
                 for r in rows)
    print(f"{passed} of {len(rows)} sequences meet every target")


if __name__ == "__main__":
    main()
