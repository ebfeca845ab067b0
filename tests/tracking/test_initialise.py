"""initial_pose on rendered video (known truth), helpers, and bad input."""

import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitValueError, ShapeError
from arkit.tracking import Body, Camera, render_motion
from arkit.tracking.initialise import foreground_masks, initial_pose, scale_body, world_up


@pytest.fixture(scope="module")
def scene():
    """A walker (the built-in human scaled by 1.05) seen by two cameras from the front-left and the right."""
    truth_body = scale_body(Body.human(), 1.05)
    walk = pd.DataFrame([truth_body.rest_pose()] * 10)
    walk[("Hips", "Xposition")] = -0.6 + 0.13 * np.arange(10)  # walks along +x
    walk[("Hips", "Yposition")] = 0.95 * 1.05
    walk[("Hips", "Yrotation")] = 90.0  # facing +x
    walk[("RightArm", "Xrotation")] = -40.0
    walk[("LeftUpLeg", "Xrotation")] = -25.0
    cams = [Camera.look_at([1.0, 1.2, -6.0], [0.0, 0.9, 0.0], f=200.0, size=(160, 120)),
            Camera.look_at([0.5, 1.4, 6.0], [0.0, 0.9, 0.0], f=200.0, size=(160, 120))]
    clips = [render_motion(truth_body, walk, cam, (160, 120), seed=k).frames for k, cam in enumerate(cams)]
    return truth_body, walk, cams, clips


def test_two_views_find_place_heading_and_scale(scene):
    _, walk, cams, clips = scene
    found = initial_pose(Body.human(), cams, clips, motion_frames=5, working_height=120, refine=0)
    pose = found.pose
    assert abs(pose[("Hips", "Xposition")] - walk[("Hips", "Xposition")].iloc[0]) < 0.1
    assert abs(pose[("Hips", "Zposition")]) < 0.15
    assert abs(found.scale - 1.05) <= 0.07
    assert "heading from the direction of motion" in found.notes
    # the body faces +x: its forward axis (+z of the root) in the world
    body = found.body
    Rg, _ = body.transforms(pose.to_numpy())
    forward = Rg[0] @ [0.0, 0.0, 1.0]
    assert forward[0] > 0.9
    assert min(found.iou) > 0.6
    assert "IoU" in found.summary()


def test_near_picks_the_person_near_a_point(scene):
    _, walk, cams, clips = scene
    found = initial_pose(Body.human(), cams[:1], clips[:1], near=[-0.6, 0.0, 0.0], working_height=120, refine=0,
                         motion_frames=0)
    assert abs(found.pose[("Hips", "Xposition")] + 0.6) < 0.15


def test_scale_body_scales_every_length():
    body = Body.human()
    big = scale_body(body, 1.2)
    np.testing.assert_allclose(big.offsets, body.offsets * 1.2)
    np.testing.assert_allclose(big.points(big.rest_pose()) - big.offsets[0],
                               (body.points(body.rest_pose()) - body.offsets[0]) * 1.2, atol=0.02)


def test_foreground_of_a_moving_square():
    clip = np.full((11, 60, 80), 90, np.uint8)
    for i in range(11):
        clip[i, 20:35, 5 + 6 * i:20 + 6 * i] = 160
    mask = foreground_masks(clip, index=3)
    assert mask[27, 30] == 255 and mask[27, 70] == 0 and mask[5, 5] == 0


def test_world_up_needs_upright_cameras():
    a = Camera.look_at([-5, 1, 0], [0, 1, 0], f=300, size=(320, 240))
    b = Camera.look_at([-5, 1, 0], [0, 1, 0], up=(0, -1, 0), f=300, size=(320, 240))
    with pytest.raises(ArkitValueError, match="up"):
        world_up([a, b])


def test_bad_input(scene):
    _, _, cams, clips = scene
    with pytest.raises(ShapeError, match="2 camera"):
        initial_pose(Body.human(), cams, clips[:1])
    with pytest.raises(ShapeError, match="different lengths"):
        initial_pose(Body.human(), cams, [clips[0], clips[1][:5]])
    with pytest.raises(ArkitValueError, match="no camera sees anyone"):
        initial_pose(Body.human(), cams, [np.full_like(c, 100) for c in clips])
    with pytest.raises(ArkitValueError, match="past the clip"):
        initial_pose(Body.human(), cams, clips, frame=10)
