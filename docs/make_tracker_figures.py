"""Make the figures of docs/tracker.md and the walker's initial pose file.

Run from the repository root:  PYTHONPATH=. python docs/make_tracker_figures.py

1. Synthetic: the bundled CMU walk rendered at 320x240 with a box hiding the right
   forearm for 1 s; the elbow angle, true, tracked and predicted, and a few frames
   with the model drawn over them (docs/img/tracker_synthetic_*.png).
2. Real video: ../shared/datasets/video/sports2d_demo.mp4 downscaled to 640x360.
   The camera is a guess (f = 470 px, about 69 degrees across; its height and
   distance from the walker's image height); the initial pose is fitted to the
   walker's silhouette (background = the video's median frame) in frame 60; the
   root's forward position per frame comes from the silhouette's upper-body
   column, the near-side (left) arm and both legs are tracked with
   arkit.tracking.track_video. Writes datasets/sports2d_walker_init.json and
   docs/img/tracker_sports2d*.png.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy.ndimage import uniform_filter1d  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

import arkit  # noqa: E402
from arkit.datasets import data_dir  # noqa: E402
from arkit.tracking import Body, Camera, GradientTracker, Occluder, render_motion  # noqa: E402
from arkit.tracking.frames import read_frames  # noqa: E402
from arkit.tracking.render import draw_overlay, segment_map  # noqa: E402
from arkit.tracking.video import full_poses, track_video  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
IMG = ROOT / "docs" / "img"
VIDEO = ROOT.parent / "shared" / "datasets" / "video" / "sports2d_demo.mp4"
INIT = ROOT / "datasets" / "sports2d_walker_init.json"
SIDE_DOFS = [("RightArm", "Yrotation"), ("RightForeArm", "Yrotation"), ("RightUpLeg", "Xrotation"),
             ("RightLeg", "Xrotation"), ("LeftUpLeg", "Xrotation"), ("LeftLeg", "Xrotation")]
ELBOW = ("RightForeArm", "Yrotation")
GAP = (150, 180)


def synthetic() -> None:
    angles = arkit.read_bvh(data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh").iloc[:240]
    body = Body.from_bvh(angles.attrs["skeleton"])
    cam = Camera.side_view(body, (320, 240), pose=angles)
    video = render_motion(body, angles, cam, occluder=Occluder("RightForeArm", *GAP))
    result = GradientTracker(body, cam, dofs=SIDE_DOFS).track(video, video.angles.iloc[0], known=video.angles)
    t = np.arange(len(video)) / video.frame_rate
    truth = video.angles[ELBOW].to_numpy()
    est = result.angles[ELBOW].to_numpy()
    pred = result.status[ELBOW].to_numpy() == "predicted"
    sd = np.sqrt(result.variance[ELBOW].to_numpy())
    fig, ax = plt.subplots(figsize=(7.5, 3.0), dpi=110)
    ax.axvspan(t[GAP[0]], t[GAP[1] - 1], color="0.9", label="forearm hidden")
    ax.plot(t, truth, "k-", lw=1.2, label="truth (CMU 02_01)")
    ax.plot(t, np.where(pred, np.nan, est), "C0-", lw=1.2, label="tracked")
    ax.plot(t, np.where(pred, est, np.nan), "C3-", lw=1.5, label="predicted (AR + Kalman)")
    ax.fill_between(t, est - 2 * sd, est + 2 * sd, where=pred, color="C3", alpha=0.15, lw=0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("right elbow, Yrotation (deg)")
    ax.set_xlim(3.0, 8.0)
    ax.legend(loc="upper left", fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(IMG / "tracker_synthetic_elbow.png")
    plt.close(fig)
    poses = full_poses(body, video.angles.iloc[0], video.angles, result)
    tiles = []
    for i in (GAP[0] - 5, GAP[0] + 10, GAP[1] + 3):
        image = draw_overlay(video.frames[i], body, poses.iloc[i], cam, segments=[d[0] for d in SIDE_DOFS])
        if pred[i]:
            image = draw_overlay(image, body, poses.iloc[i], cam, segments=["RightForeArm"], color=(0, 0, 255))
        tiles.append(image[20:230, 90:230])
    cv2.imwrite(str(IMG / "tracker_synthetic_frames.png"), np.hstack(tiles))
    err = result.angles[SIDE_DOFS].to_numpy() - video.angles[SIDE_DOFS].to_numpy()
    print(f"synthetic: RMSE {np.sqrt(np.mean(err ** 2)):.2f} deg over {len(video)} frames")


def _mask(frame, background):
    m = (np.abs(frame.astype(np.float32) - background) > 25).astype(np.uint8)
    m[:185] = 0  # the walker is in the foreground: keep the person on the box out
    m = cv2.morphologyEx(m, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    m = cv2.morphologyEx(m, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, lab, stats, _ = cv2.connectedComponentsWithStats(m)
    return lab == 1 + np.argmax(stats[1:, cv2.CC_STAT_AREA])


def real(start: int = 60, stop: int = 170) -> None:
    frames, _ = read_frames(VIDEO, size=(640, 360))
    background = np.median(frames, axis=0).astype(np.float32)
    body = Body.human()
    f, eye_height = 470.0, 1.4
    mask = _mask(frames[start], background)
    ys, xs = np.nonzero(mask)

    def camera(d, target_height):
        return Camera.look_at([-d, eye_height, 0.0], [0.0, target_height, 0.0], f=f, size=(640, 360))

    def misfit(p):  # head top and feet of a 1.72 m walker on the silhouette's top and bottom
        uv = camera(*p).project([[0.0, 1.72, 0.0], [0.0, 0.0, 0.0]])
        return (uv[0, 1] - ys.min()) ** 2 + (uv[1, 1] - ys.max()) ** 2

    d, target = minimize(misfit, [6.0, 1.0], method="Nelder-Mead").x
    cam = camera(d, target)
    pose = body.rest_pose()
    pose[("Hips", "Yrotation")] = 180.0  # walking towards -z: image left; the left side faces the camera
    free = [("Hips", "Zposition"), ("Hips", "Yposition"), ("LeftUpLeg", "Xrotation"), ("LeftLeg", "Xrotation"),
            ("RightUpLeg", "Xrotation"), ("RightLeg", "Xrotation"), ("LeftArm", "Xrotation"),
            ("LeftForeArm", "Xrotation"), ("RightArm", "Xrotation"), ("RightForeArm", "Xrotation")]
    window = (slice(max(ys.min() - 20, 0), 360), slice(max(xs.min() - 40, 0), min(xs.max() + 40, 640)))
    z0 = ((xs.min() + xs.max()) / 2 - cam.cx) / f * d

    def overlap(x):
        p = pose.copy()
        for k, v in zip(free, x):
            p[k] = v
        model = segment_map(body, body.vector(p), cam, (640, 360))[window] >= 0
        seen = mask[window]
        return -(model & seen).sum() / max((model | seen).sum(), 1)

    best = None
    for legs in [(-25, 10, 20, 5), (20, 5, -25, 10), (10, 30, -15, 5)]:
        fit = minimize(overlap, [z0, 0.95, *legs, 20, -20, -20, -20], method="Powell",
                       options=dict(maxiter=3000, xtol=0.1, ftol=1e-4))
        if best is None or fit.fun < best.fun:
            best = fit
    for k, v in zip(free, best.x):
        pose[k] = float(v)
    # the root's forward position per frame, from the silhouette's upper body
    column = []
    for t in range(start, stop):
        m = _mask(frames[t], background)
        yy, xx = np.nonzero(m)
        upper = yy < yy.min() + 0.45 * (yy.max() - yy.min())
        column.append(np.median(xx[upper]))
    column = uniform_filter1d(np.asarray(column, float), 5)
    z = (column - column[0]) / f * d + pose[("Hips", "Zposition")]
    dofs = [("LeftUpLeg", "Xrotation"), ("LeftLeg", "Xrotation"), ("RightUpLeg", "Xrotation"),
            ("RightLeg", "Xrotation"), ("LeftArm", "Xrotation"), ("LeftForeArm", "Xrotation")]
    limits = {("LeftUpLeg", "Xrotation"): (-90, 40), ("RightUpLeg", "Xrotation"): (-90, 40),
              ("LeftLeg", "Xrotation"): (0, 130), ("RightLeg", "Xrotation"): (0, 130),
              ("LeftArm", "Xrotation"): (-80, 60), ("LeftForeArm", "Xrotation"): (-130, 0)}
    options = dict(sigma=1.0, lose_support=0.3, regain_support=0.5, min_inlier=15.0)
    init = {
        "video": "../shared/datasets/video/sports2d_demo.mp4", "size": [640, 360], "start": start, "stop": stop,
        "body": "human", "camera": {"f": f, "eye": [-d, eye_height, 0.0], "target": [0.0, target, 0.0]},
        "initial": {f"{j}/{c}": round(float(v), 4) for (j, c), v in pose.items()},
        "dofs": [f"{j}/{c}" for j, c in dofs],
        "limits": {f"{j}/{c}": list(b) for (j, c), b in limits.items()},
        "known": {"Hips/Zposition": [round(float(v), 4) for v in z]},
        "tracker": options,
        "how": "docs/make_tracker_figures.py: silhouette fit in frame 'start'; root from the silhouette",
    }
    INIT.write_text(json.dumps(init, indent=1) + "\n")
    known = pd.DataFrame({("Hips", "Zposition"): z})
    result = track_video(VIDEO, body, cam, pose, dofs=dofs, known=known, start=start, stop=stop,
                         limits=limits, **options)
    poses = full_poses(body, pose, known, result)
    tiles = []
    for i in range(0, 72, 12):
        image = draw_overlay(frames[start + i], body, poses.iloc[i], cam)
        hidden = {dof[0] for dof in result.status.columns if result.status[dof].iloc[i] == "predicted"}
        if hidden:
            image = draw_overlay(image, body, poses.iloc[i], cam, segments=sorted(hidden), color=(0, 0, 255))
        u = int(cam.project(body.joint_positions(poses.iloc[i]).loc[["Hips"]].to_numpy())[0, 0])
        u = min(max(u - 70, 0), 640 - 140)
        tiles.append(image[180:360, u:u + 140])
    cv2.imwrite(str(IMG / "tracker_sports2d.png"), np.hstack(tiles))
    share = (result.status == "predicted").to_numpy().mean()
    print(f"real video: frames {start}..{stop - 1}, silhouette overlap of the initial fit {-best.fun:.2f}, "
          f"{share:.0%} of DOF-frames predicted")


if __name__ == "__main__":
    IMG.mkdir(parents=True, exist_ok=True)
    synthetic()
    if VIDEO.is_file():
        real()
    else:
        print(f"{VIDEO} not found: skipped the real video")
