"""A fast subset of the synthetic suite (benchmarks/bench_tracker_suite.py has all of it).

Motion that arkit was not developed on, from the bundled data: CMU 131_01 (3dsMax
rig), whose knee changes by up to 31 degrees a frame at 30 fps, and the CMU walk
seen from one side, where the far arm is hidden behind the trunk.
"""

import numpy as np
import pytest

import arkit
from arkit.datasets import data_dir
from arkit.tracking import Body, Camera, GradientTracker, render_motion
from arkit.tracking.limits import body_axes
from arkit.tracking.result import STATES
from arkit.tracking.synthetic import sagittal_dofs, treadmill


def _prepared(path, frames):
    angles = arkit.unwrap_angles(arkit.read_bvh(path))
    rate = angles.attrs["frame_rate"]
    if abs(rate - 30) > 1e-6:
        angles = arkit.resample(angles, 30.0, from_fps=rate)
    body = Body.from_bvh(angles.attrs["skeleton"])
    angles = treadmill(body, angles.iloc[:frames])
    lateral, up, _ = body_axes(body, angles.iloc[0])
    camera = Camera.side_view(body, (320, 240), pose=angles, up=up, lateral=lateral)
    return body, angles, camera


def _longest(mask: np.ndarray) -> int:
    best = run = 0
    for m in mask:
        run = run + 1 if m else 0
        best = max(best, run)
    return best


@pytest.fixture(scope="module")
def fast_legs():
    body, angles, camera = _prepared(data_dir() / "cmu" / "131_01.bvh", 60)
    dofs = sagittal_dofs(body, angles.iloc[0])
    video = render_motion(body, angles, camera)
    result = GradientTracker(body, camera, dofs=dofs["near"] + dofs["far"]).track(video, angles.iloc[0], known=angles)
    return angles, dofs, result


def test_a_knee_moving_30_degrees_a_frame_is_followed(fast_legs):
    angles, dofs, result = fast_legs
    near_leg = dofs["near"][2:]
    step = np.abs(np.diff(angles[near_leg].to_numpy(), axis=0)).max()
    assert step >= 25.0  # the motion is as fast as the issue asks for
    err = result.angles[near_leg].to_numpy() - angles[near_leg].to_numpy()
    rmse = np.sqrt(np.mean(err ** 2, axis=0))
    print(f"\nnear hip, knee RMSE {np.round(rmse, 2)} deg; fastest change {step:.1f} deg/frame")
    assert (rmse <= 3.0).all()
    for dof in near_leg:
        assert _longest(result.status[dof].to_numpy() == "lost") <= 10


def test_status_says_one_of_four_things(fast_legs):
    _, _, result = fast_legs
    assert set(np.unique(result.status.to_numpy())) <= set(STATES)


def test_far_arm_in_a_side_view_is_unobservable(walk_body, walk_angles, side_camera):
    angles = walk_angles.iloc[:40]
    dofs = sagittal_dofs(walk_body, angles.iloc[0])
    video = render_motion(walk_body, angles, side_camera)
    result = GradientTracker(walk_body, side_camera, dofs=dofs["near"] + dofs["far"]).track(
        video, angles.iloc[0], known=angles)
    far_arm = result.status[dofs["far"][:2]].to_numpy()
    assert (far_arm == "unobservable").all()
    assert not (result.status[dofs["near"]].to_numpy() == "unobservable").any()
