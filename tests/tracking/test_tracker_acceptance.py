"""Issue 5 acceptance: 300+ frames of real CMU walking at 30 fps, 320x240, seen from the side.

The video is rendered from motion capture (CMU 02_01, two gait cycles looped: see
datasets/make_walk_loop.py), so the true joint angles are known. The root and the
DOFs that are not tracked are given (``known=``); the tracker solves the sagittal
angles of the near arm (shoulder, elbow) and of both legs (hips, knees). The far
arm is hidden behind the trunk in a side view and is not tracked.
"""

import numpy as np
import pandas as pd
import pytest

from arkit import predict_gaps
from arkit.tracking import GradientTracker, Occluder, render_motion
from arkit.tracking.render import SyntheticVideo

N = 330
GAP = (150, 180)  # 1 s at 30 fps
ELBOW = ("RightForeArm", "Yrotation")


@pytest.fixture(scope="module")
def videos(walk_body, walk_angles, side_camera):
    clean = render_motion(walk_body, walk_angles.iloc[:N], side_camera)
    # the occluded video differs only in the occluder's frames: render those again
    part = render_motion(walk_body, walk_angles.iloc[GAP[0]:GAP[1]], side_camera,
                         occluder=Occluder("RightForeArm", 0, GAP[1] - GAP[0]))
    frames = clean.frames.copy()
    frames[GAP[0]:GAP[1]] = part.frames
    visibility = clean.visibility.copy()
    visibility.iloc[GAP[0]:GAP[1]] = part.visibility.to_numpy()
    occluded = SyntheticVideo(frames, visibility, clean.angles, clean.camera, clean.frame_rate)
    return clean, occluded


def track(video, body, camera, dofs):
    tracker = GradientTracker(body, camera, dofs=dofs)
    return tracker.track(video, video.angles.iloc[0], known=video.angles)


def test_follows_300_frames_without_drift(videos, walk_body, side_camera, side_dofs):
    SIDE_DOFS = side_dofs
    clean, _ = videos
    assert len(clean) >= 300 and clean.frame_rate == pytest.approx(30.0)
    assert clean.frames.shape[1:] == (240, 320)
    result = track(clean, walk_body, side_camera, SIDE_DOFS)
    err = result.angles[SIDE_DOFS].to_numpy() - clean.angles[SIDE_DOFS].to_numpy()
    rmse = np.sqrt(np.mean(err ** 2))
    last = np.sqrt(np.mean(err[-100:] ** 2))
    per_dof = np.sqrt(np.mean(err ** 2, axis=0))
    print(f"\nRMSE {rmse:.2f} deg, last 100 frames {last:.2f} deg, per DOF {np.round(per_dof, 2)}")
    assert rmse <= 3.0 and last <= 3.0
    assert (per_dof <= 3.0).all()


def _reference_gap_error(truth: pd.Series) -> float:
    """predict_gaps (causal, Burg) on the ground truth with the same gap."""
    masked = truth.copy()
    masked.iloc[GAP[0]:GAP[1]] = np.nan
    predicted = predict_gaps(masked.to_frame(), method="burg", causal=True).values.iloc[GAP[0]:GAP[1], 0]
    return float(np.sqrt(np.mean((predicted.to_numpy() - truth.iloc[GAP[0]:GAP[1]].to_numpy()) ** 2)))


def test_hidden_forearm_is_predicted_and_regained(videos, walk_body, side_camera, side_dofs):
    SIDE_DOFS = side_dofs
    _, occluded = videos
    assert not occluded.visibility["RightForeArm"].iloc[GAP[0]:GAP[1]].any()
    result = track(occluded, walk_body, side_camera, SIDE_DOFS)
    status = result.status[ELBOW].to_numpy()
    assert (status[GAP[0]:GAP[1]] == "predicted").all()
    truth = occluded.angles[ELBOW]
    err = np.abs(result.angles[ELBOW].to_numpy() - truth.to_numpy())
    ours = float(np.sqrt(np.mean(err[GAP[0]:GAP[1]] ** 2)))
    reference = _reference_gap_error(truth)
    print(f"\ngap RMSE: tracker {ours:.2f} deg, predict_gaps on the truth {reference:.2f} deg, "
          f"ratio {ours / reference:.3f}")
    assert ours <= 1.1 * reference
    # regained within 10 frames: under 3 degrees for 5 frames in a row
    after = err[GAP[1]:GAP[1] + 10] < 3.0
    runs = np.convolve(after.astype(int), np.ones(5, int), mode="valid")
    assert (runs == 5).any()
    assert (status[GAP[1] + 10:] == "tracked").mean() > 0.95
    # the other DOFs went on being tracked
    others = [d for d in SIDE_DOFS if d[0] not in ("RightForeArm",)]
    e = result.angles[others].to_numpy() - occluded.angles[others].to_numpy()
    assert np.sqrt(np.mean(e ** 2)) <= 3.0
