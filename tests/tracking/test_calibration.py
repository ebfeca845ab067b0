"""read_calibration: every format, the Qualisys conventions checked by triangulation, and bad files."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from arkit.errors import DataFormatError
from arkit.tracking import Camera, read_calibration

FIXTURES = Path(__file__).parents[1] / "fixtures" / "calibration"
REPO = Path(__file__).resolve().parents[2]
#: ../shared beside the repository (a worktree of it may sit one folder deeper)
SHARED = next((p / "shared" / "datasets" / "video" / "pose2sim_multiperson" for p in (REPO.parent, REPO.parent.parent)
               if (p / "shared" / "datasets").is_dir()), REPO.parent / "shared" / "datasets" / "video" / "pose2sim_multiperson")
QCA = SHARED / "Calib.qca.txt"

LEFT_K = np.array([[1200.0, 0, 639.5], [0, 1195.0, 359.5], [0, 0, 1]])
LEFT_R = cv2.Rodrigues(np.array([0.1, -0.4, 0.05]))[0]


@pytest.mark.parametrize("name", ["two_cameras.toml", "two_cameras.yml", "two_cameras.json"])
def test_every_opencv_format_gives_the_same_cameras(name):
    left, right = read_calibration(FIXTURES / name)
    assert (left.name, right.name) == ("left", "right")
    assert left.size == (1280, 720) and right.size == (640, 480)
    np.testing.assert_allclose(left.K, LEFT_K)
    np.testing.assert_allclose(left.R, LEFT_R, atol=1e-12)
    np.testing.assert_allclose(left.t, [0.2, -0.9, 4.5])
    np.testing.assert_allclose(left.dist, [-0.12, 0.05, 0.001, -0.0005, 0.0])
    np.testing.assert_allclose(right.dist, [0.02, -0.01, 0.0, 0.0, 0.0])
    # the camera projects as OpenCV does with the file's numbers
    X = np.array([[0.1, 0.2, 0.3], [-0.5, 0.4, 1.0]])
    expected, _ = cv2.projectPoints(X, np.array([0.1, -0.4, 0.05]), np.array([0.2, -0.9, 4.5]), LEFT_K,
                                    np.array([-0.12, 0.05, 0.001, -0.0005]))
    np.testing.assert_allclose(left.project(X), expected.reshape(-1, 2), atol=1e-8)


def test_qualisys_fixture_conventions():
    a, b = read_calibration(FIXTURES / "two_cameras.qca.txt")
    assert (a.name, b.name) == ("camA", "camB") and a.size == (1280, 720)
    np.testing.assert_allclose(a.center, [0.0, -4.0, 1.0], atol=1e-12)  # millimetres -> metres
    np.testing.assert_allclose((a.f, a.cx, a.cy), (1200.0, 639.5, 359.5))  # 64 sub-pixels per pixel
    np.testing.assert_allclose(b.cx, 639.5)  # relative to the video window's left edge (100)
    assert a.dist[0] == pytest.approx(-0.001)  # Pose2Sim's reading: divided by 64
    assert read_calibration(FIXTURES / "two_cameras.qca.txt", qualisys_distortion="raw")[0].dist[0] == -0.064
    # camA looks along +y with z up: the point at its height in front is the image centre, up is up,
    # +x is to the right; camB looks along -x
    centre, above, right = a.project([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0], [1.0, 0.0, 1.0]])
    np.testing.assert_allclose(centre, [639.5, 359.5], atol=1e-9)
    assert above[1] < centre[1] and right[0] > centre[0]
    np.testing.assert_allclose(b.project([[0.0, 0.0, 1.0]])[0], [639.5, 359.5], atol=1e-9)
    assert read_calibration(FIXTURES / "two_cameras.qca.txt", unit="mm")[0].center[1] == pytest.approx(-4000.0)


@pytest.mark.skipif(not QCA.is_file(), reason="needs ../shared/datasets/video/pose2sim_multiperson")
def test_pose2sim_demo_calibration_triangulates_hand_labelled_points():
    """Pixels labelled by hand in all four views meet in one 3-D point, a few pixels from every label."""
    cams = read_calibration(QCA)
    assert [c.name for c in cams] == ["cam01", "cam02", "cam03", "cam04"]
    assert all(c.size == (1088, 1920) for c in cams)
    labels = json.loads((FIXTURES / "pose2sim_cap_post.json").read_text())["points"]
    heights = {}
    for name, pixels in labels.items():
        A = []
        for cam, uv in zip(cams, pixels):
            u, v = cam.undistort_points([uv])[0]
            A += [u * cam.P[2] - cam.P[0], v * cam.P[2] - cam.P[1]]
        X = np.linalg.svd(np.array(A))[2][-1]
        X = X[:3] / X[3]
        errors = [np.linalg.norm(cam.project(X[None])[0] - uv) for cam, uv in zip(cams, pixels)]
        assert max(errors) < 15.0, (name, errors)  # labels are good to a few pixels; 1920 px high frames
        for cam in cams:  # in front of every camera
            assert cam.to_camera(X[None])[0, 2] > 1.0
        heights[name] = X[2]
    assert 1.6 < heights["cap_top"] < 1.9  # a man's head, metres above the floor (z up)
    assert 0.05 < heights["post_top_rim_centre"] < 0.4


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


QCA_CAMERA = ('<camera serial="c1"><fov_video bottom="719" left="0" right="1279" top="0"/>'
              '<transform r11="1" r12="0" r13="0" r21="0" r22="0" r23="1" r31="0" r32="-1" r33="0" x="0" y="-4000" '
              'z="1000"/><intrinsic centerPointU="40928" centerPointV="23008" focalLengthU="76800" '
              'focalLengthV="76800" radialDistortion1="0" radialDistortion2="0" radialDistortion3="0" '
              'tangentalDistortion1="0" tangentalDistortion2="0"/></camera>')


@pytest.mark.parametrize("name, text, message", [
    ("c.qca.txt", "<calibration><cameras>\n<camera serial='x'>\n</cameras></calibration>", r"line 3"),
    ("c.qca.txt", "<calibration>\n<cameras>\n" + QCA_CAMERA.replace('focalLengthU="76800" ', "") +
     "\n</cameras></calibration>", r"camera 'c1'.*line 3 has no 'focalLengthU'"),
    ("c.qca.txt", "<calibration><cameras>" + QCA_CAMERA.replace('x="0"', 'x="abc"') + "</cameras></calibration>",
     r"x='abc' is not a finite number"),
    ("c.qca.txt", "<calibration><cameras>" + QCA_CAMERA.replace('r11="1"', 'r11="2"') + "</cameras></calibration>",
     r"camera 'c1'.*proper rotation"),
    ("c.qca.txt", "<calibration><cameras>" + QCA_CAMERA.replace("<fov_video", "<fov_other") +
     "</cameras></calibration>", r"no <fov_video> element"),
    ("c.qca.txt", "<calibration><cameras>" + QCA_CAMERA.replace('serial="c1"', 'serial="c1" viewrotation="90"') +
     "</cameras></calibration>", r"viewrotation='90' is not supported"),
    ("c.qca.txt", "<other/>", r"not Qualisys' <calibration>"),
    ("c.qca.txt", "<calibration></calibration>", r"no <cameras>"),
    ("c.qca.txt", "<calibration><cameras></cameras></calibration>", r"holds no camera"),
    ("c.toml", "[cam_1]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsize 10\n", r"not valid TOML.*line 3"),
    ("c.toml", "[cam_1]\nname = 'a'\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsize = [10, 10]\n"
     "rotation = [0, 0]\ntranslation = [0, 0, 1]\n", r"\[cam_1\]: 'rotation' must have 3 or 9 numbers, got 2"),
    ("c.toml", "[cam_1]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsize = [10, 10]\ntranslation = [0, 0, 1]\n",
     r"\[cam_1\]: no 'rotation'"),
    ("c.toml", "[cam_1]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsize = [10, 10]\nrotation = [0, 0, 0]\n"
     "translation = [0, 0, 1]\nfisheye = true\n", r"fisheye cameras are not supported"),
    ("c.toml", "[cam_1]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsize = [10.5, 10]\nrotation = [0, 0, 0]\n"
     "translation = [0, 0, 1]\n", r"'size' must be two positive whole numbers"),
    ("c.toml", "[metadata]\nerror = 0.0\n", r"no camera table"),
    ("c.toml", "[cam_1]\nmatrix = [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]\nsize = [10, 10]\nrotation = [0, 0, 0]\n"
     "translation = [0, 0, 1]\n", r"\[cam_1\]: K must be .*no skew"),
    ("c.json", '{"cameras": [{"K": [1, 2, 3]}]}', r"cameras\[0\]: 'K' must have 9 numbers, got 3"),
    ("c.json", '{"K": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "dist": [0.1, "x", 0, 0]}', r"'dist' must hold numbers"),
    ("c.json", '{"K": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],\n "dist": [0.1, 0, 0, 0],, }', r"not valid JSON.*line 2"),
    ("c.json", '{"a": 1}', r"no camera"),
    ("c.json", '[1, 2]', r"expected a map"),
    ("c.yml", "%YAML:1.0\nK: [1, 2, 3]\n  x: 3\n  - 4\n", r"line 3"),
    ("c.yml", "%YAML:1.0\nleft:\n  K: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n  dist: [1, 2, 3, 4, 5, 6]\n",
     r"camera 'left': 'dist' must have 4 or 5 numbers, got 6"),
    ("c.txt", "anything", r"unknown calibration format"),
])
def test_bad_calibration_files_name_the_line_or_field(tmp_path, name, text, message):
    with pytest.raises(DataFormatError, match=message):
        read_calibration(_write(tmp_path, name, text))


def test_missing_or_binary_file(tmp_path):
    with pytest.raises(DataFormatError, match="does not exist"):
        read_calibration(tmp_path / "none.toml")
    (tmp_path / "b.toml").write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(DataFormatError, match="not a text file"):
        read_calibration(tmp_path / "b.toml")


def test_cameras_are_cameras():
    assert all(isinstance(c, Camera) for c in read_calibration(FIXTURES / "two_cameras.yml"))


@pytest.mark.skipif(not QCA.is_file(), reason="needs ../shared/datasets/video/pose2sim_multiperson")
def test_default_qualisys_distortion_keeps_straight_edges_straight():
    """Plumb lines: long straight edges of frame 0, undistorted with the default reading, stay as straight as
    they are; the raw reading bends them (benchmarks/check_qualisys_distortion.py does it over 30 frames)."""
    readings = {"default": read_calibration(QCA), "raw": read_calibration(QCA, qualisys_distortion="raw")}
    rms = {name: [] for name in readings}
    for k in range(4):
        ok, frame = cv2.VideoCapture(str(SHARED / f"cam0{k + 1}.mp4")).read()
        assert ok
        grey = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        edges = cv2.Canny(cv2.GaussianBlur(grey, (5, 5), 0), 50, 150)
        ys, xs = np.nonzero(edges)
        pixels = np.column_stack([xs, ys]).astype(float)
        segments = cv2.HoughLinesP(edges, 1, np.pi / 720, 200, minLineLength=350, maxLineGap=6)
        for x1, y1, x2, y2 in ([] if segments is None else segments.reshape(-1, 4)):
            d = np.array([x2 - x1, y2 - y1], float)
            length = np.linalg.norm(d)
            d /= length
            rel = pixels - [x1, y1]
            P = pixels[(rel @ d > 0) & (rel @ d < length) & (np.abs(rel @ [-d[1], d[0]]) < 4)]
            if len(P) < 300 or np.hypot(P[:, 0] / 544 - 1, P[:, 1] / 960 - 1).max() < 0.7:
                continue
            for name, cams in readings.items():
                U = cams[k].undistort_points(P)
                U = U - U.mean(axis=0)
                rms[name].append(np.sqrt(np.mean((U @ np.linalg.svd(U, full_matrices=False)[2][1]) ** 2)))
    assert len(rms["default"]) >= 10
    assert np.mean(rms["default"]) < 0.8 * np.mean(rms["raw"])
