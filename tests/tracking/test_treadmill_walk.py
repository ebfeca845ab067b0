"""The walk on the spot that benchmarks/bench_tracker.py times: the bundled CMU walk rendered on a
treadmill (the trunk stays in place, so the clip's median shows it) from one side camera, with the
bench's 10 DOFs. The static-camera background model must not take the still trunk for background
and declare well-fitted limbs lost (it did: RMSE 0.95 -> 12 deg, the near arm predicted and the far
leg predicted from frame 10)."""

import numpy as np

import arkit
from arkit.datasets import data_dir
from arkit.tracking import Body, Camera, GradientTracker, render_motion
from arkit.tracking.limits import body_axes
from arkit.tracking.synthetic import sagittal_dofs, treadmill


def test_a_walk_on_the_spot_stays_tracked_with_the_background_model():
    angles = arkit.read_bvh(data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh")
    body = Body.from_bvh(angles.attrs["skeleton"])
    angles = treadmill(body, arkit.unwrap_angles(angles).iloc[:45])
    pose0 = angles.iloc[0]
    lateral, up, _ = body_axes(body, pose0)
    d = sagittal_dofs(body, pose0)
    root = body.names[0]
    dofs = d["near"] + d["far"] + [(root, "Yposition"), (root, "Zposition")]
    visible = d["near"] + d["far"][2:]
    camera = Camera.side_view(body, (320, 240), pose=angles, side="right", up=up, lateral=lateral)
    video = render_motion(body, angles, camera)
    tracker = GradientTracker(body, camera, dofs=dofs)
    assert tracker.options.static_cameras  # the default: the background model is on
    result = tracker.track(video, pose0, known=angles)
    err = result.angles[visible].to_numpy() - angles[visible].to_numpy()
    assert np.sqrt(np.mean(err ** 2)) < 1.5
    status = result.status[visible]
    assert ((status == "tracked") | (status == "unobservable")).to_numpy().mean() > 0.9
