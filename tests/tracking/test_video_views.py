"""read_views: several videos for the tracker (undistortion, scaling, checks)."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from arkit.errors import ShapeError
from arkit.tracking import Body, Camera, read_calibration
from arkit.tracking.initialise import initial_pose
from arkit.tracking.video import read_views

REPO = Path(__file__).resolve().parents[2]
SHARED = next((b / "shared" / "datasets" / "video" / "pose2sim_multiperson" for b in (REPO.parent, REPO.parent.parent)
               if (b / "shared" / "datasets").is_dir()), REPO.parent / "shared" / "datasets" / "video" / "pose2sim_multiperson")


def _video(path, frames, size):
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 25.0, size, isColor=False)
    for f in frames:
        writer.write(f)
    writer.release()
    return path


def test_distortion_is_undone_before_tracking(tmp_path):
    """A bright dot drawn where a distorted camera sees a point ends up where its pinhole sees it."""
    cam = Camera(180.0, 99.5, 79.5, t=[0.0, 0.0, 3.0], size=(200, 160), dist=[-0.3, 0.08, 0.002, -0.001, 0.0])
    X = np.array([[1.3, 1.0, 0.0]])  # towards a corner, where the distortion is strong
    u, v = cam.project(X)[0]
    assert np.hypot(*(cam.project(X)[0] - cam.pinhole().project(X)[0])) > 3.0
    frames = np.zeros((3, 160, 200), np.uint8)
    yy, xx = np.mgrid[0:160, 0:200]
    frames[:] = (255 * np.exp(-((xx - u) ** 2 + (yy - v) ** 2) / 4.0)).astype(np.uint8)
    path = _video(tmp_path / "dot.avi", frames, (200, 160))
    (clip,), (pin,), rate = read_views([path], [cam])
    assert not pin.distorted and rate == 25.0
    w = clip[0].astype(float)
    centre = np.array([(w * xx).sum(), (w * yy).sum()]) / w.sum()
    np.testing.assert_allclose(centre, pin.project(X)[0], atol=0.3)
    # and at half size, the scaled pinhole
    (half,), (pin2,), _ = read_views([path], [cam], scale=0.5)
    assert half.shape[1:] == (80, 100) and pin2.size == (100, 80)


def test_views_must_match_their_cameras(tmp_path):
    frames = np.zeros((4, 60, 80), np.uint8)
    a = _video(tmp_path / "a.avi", frames, (80, 60))
    b = _video(tmp_path / "b.avi", frames[:3], (80, 60))
    cam = Camera(100.0, 39.5, 29.5, size=(80, 60))
    with pytest.raises(ShapeError, match="different lengths"):
        read_views([a, b], [cam, cam])
    with pytest.raises(ShapeError, match="2 video"):
        read_views([a, a], [cam])
    with pytest.raises(ShapeError, match="another aspect ratio"):
        read_views([a], [Camera(100.0, 39.5, 29.5, size=(80, 80))])
    with pytest.raises(ShapeError, match="distortion calibrated for 160x120"):
        read_views([a], [Camera(200.0, 79.5, 59.5, size=(160, 120), dist=[0.1, 0, 0, 0])])
    with pytest.raises(ShapeError, match="no image size"):
        read_views([a], [Camera(100.0, 39.5, 29.5, dist=[0.1, 0, 0, 0])])


@pytest.mark.skipif(not (SHARED / "Calib.qca.txt").is_file(), reason="needs ../shared/datasets/video")
def test_initialiser_finds_the_man_in_the_four_pose2sim_views():
    """The root lands below the man's cap, triangulated from hand-labelled pixels (about (-1.31, -0.08) m)."""
    cams = read_calibration(SHARED / "Calib.qca.txt")
    frames, cams, _ = read_views([SHARED / f"cam0{k}.mp4" for k in range(1, 5)], cams, scale=0.125, stop=60)
    found = initial_pose(Body.human(), cams, frames, refine=0)
    x, y, z = (found.pose[("Hips", f"{a}position")] for a in "XYZ")
    assert np.hypot(x + 1.31, y + 0.08) < 0.3  # z is up in the Qualisys world
    assert 0.7 < z < 1.1  # the hip height of a standing person
    labels = json.loads((REPO / "tests" / "fixtures" / "calibration" / "pose2sim_cap_post.json").read_text())
    assert "cap_top" in labels["points"]
