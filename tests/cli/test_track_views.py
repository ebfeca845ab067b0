"""``arkit track`` with several videos and a calibration file: the initialiser, and every bad input."""

import json

import cv2
import numpy as np
import pandas as pd
import pytest

from arkit.cli import main
from arkit.tracking import Body, Camera, read_init, render_motion

SIZE = (160, 120)


def _write_video(path, frames, rate=30.0):
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), rate, SIZE, isColor=False)
    for frame in frames:
        writer.write(frame)
    writer.release()
    return path


def _toml(path, cameras, dist=None):
    lines = []
    for k, cam in enumerate(cameras):
        d = dist[k] if dist else [0.0, 0.0, 0.0, 0.0]
        lines += [f"[cam_{k + 1}]", f'name = "view{k + 1}"', f"size = [{cam.size[0]}, {cam.size[1]}]",
                  f"matrix = {cam.K.tolist()}", f"distortions = {list(d)}", f"rotation = {cam.rvec.tolist()}",
                  f"translation = {cam.t.tolist()}", "fisheye = false", ""]
    path.write_text("\n".join(lines))
    return path


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """Two views of the built-in human walking along +x, 12 frames, as videos plus a Calib.toml."""
    body = Body.human()
    walk = pd.DataFrame([body.rest_pose()] * 12)
    walk[("Hips", "Xposition")] = -0.6 + 0.11 * np.arange(12)
    walk[("Hips", "Yrotation")] = 90.0
    cams = [Camera.look_at([1.0, 1.2, -6.0], [0.0, 0.9, 0.0], f=200.0, size=SIZE),
            Camera.look_at([0.5, 1.4, 6.0], [0.0, 0.9, 0.0], f=200.0, size=SIZE)]
    folder = tmp_path_factory.mktemp("views")
    videos = [_write_video(folder / f"view{k + 1}.avi", render_motion(body, walk, cam, SIZE, seed=k).frames)
              for k, cam in enumerate(cams)]
    return folder, videos, _toml(folder / "Calib.toml", cams), cams, walk


def test_initialiser_then_tracker_on_two_views(scene, tmp_path, capsys):
    folder, videos, calib, _, walk = scene
    out = tmp_path / "out"
    code = main(["track", *map(str, videos), "--calibration", str(calib), "--out", str(out), "--every", "6"])
    assert code == 0, capsys.readouterr().err
    text = capsys.readouterr().out
    assert "initial pose" in text and "init.json" in text
    init = read_init(out / "init.json")  # the pose it found, as an init file the user can edit and rerun
    assert init.calibration is not None and abs(init.initial[("Hips", "Xposition")] + 0.6) < 0.15
    angles = pd.read_csv(out / "angles.csv")
    assert len(angles) == 12 and "Hips/Xposition" in angles
    assert sorted(p.name for p in (out / "overlay").iterdir())[:2] == ["view1_frame_0000.png", "view1_frame_0006.png"]
    # and rerunning from that init file works too
    again = tmp_path / "again"
    assert main(["track", *map(str, videos), "--init", str(out / "init.json"), "--out", str(again),
                 "--overlay", "none", "--max-frames", "4"]) == 0
    assert len(pd.read_csv(again / "angles.csv")) == 4


def _fails(args, capsys, message):
    code = main(args)
    err = capsys.readouterr().err
    assert code == 1, err
    assert message in err, err
    return err


def test_camera_count_must_match_the_videos(scene, tmp_path, capsys):
    _, videos, calib, _, _ = scene
    _fails(["track", str(videos[0]), "--calibration", str(calib), "--out", str(tmp_path / "o")], capsys,
           "1 video(s) but 2 camera(s)")
    assert not (tmp_path / "o").exists()


def test_videos_of_different_lengths(scene, tmp_path, capsys):
    folder, videos, calib, cams, walk = scene
    short = _write_video(tmp_path / "short.avi", render_motion(Body.human(), walk.iloc[:9], cams[1], SIZE).frames)
    _fails(["track", str(videos[0]), str(short), "--calibration", str(calib), "--out", str(tmp_path / "o")], capsys,
           "different lengths (view1.avi: 12, short.avi: 9 frames)")
    assert not (tmp_path / "o").exists()


def test_distortion_on_a_downscaled_video(scene, tmp_path, capsys):
    folder, videos, _, cams, walk = scene
    big = [Camera(c.f * 2, (c.cx + 0.5) * 2 - 0.5, (c.cy + 0.5) * 2 - 0.5, R=c.R, t=c.t, size=(320, 240))
           for c in cams]
    calib = _toml(tmp_path / "big.toml", big, dist=[[-0.1, 0.0, 0.0, 0.0]] * 2)
    _fails(["track", *map(str, videos), "--calibration", str(calib), "--out", str(tmp_path / "o")], capsys,
           "has lens distortion calibrated for 320x240")
    assert not (tmp_path / "o").exists()


def test_a_body_no_camera_sees(scene, tmp_path, capsys):
    folder, videos, calib, _, walk = scene
    init = {"calibration": str(calib), "initial": {f"{j}/{c}": float(v) for (j, c), v in walk.iloc[0].items()}}
    init["initial"]["Hips/Zposition"] = -50.0  # behind both cameras' backs... far out of every view
    init["initial"]["Hips/Xposition"] = 80.0
    path = tmp_path / "init.json"
    path.write_text(json.dumps(init))
    _fails(["track", *map(str, videos), "--init", str(path), "--out", str(tmp_path / "o")], capsys,
           "no camera sees the body")
    assert not (tmp_path / "o").exists()


def test_unreadable_calibration_and_missing_inputs(scene, tmp_path, capsys):
    _, videos, _, _, _ = scene
    bad = tmp_path / "bad.toml"
    bad.write_text("[cam_1]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsize 10\n")
    _fails(["track", *map(str, videos), "--calibration", str(bad), "--out", str(tmp_path / "o")], capsys,
           "line 3")
    _fails(["track", *map(str, videos), "--out", str(tmp_path / "o")], capsys, "2 videos need --calibration")
    _fails(["track", str(videos[0]), "--out", str(tmp_path / "o")], capsys, "give --init")
    assert not (tmp_path / "o").exists()


def test_near_must_be_a_point(scene, tmp_path, capsys):
    _, videos, calib, _, _ = scene
    _fails(["track", *map(str, videos), "--calibration", str(calib), "--near", "1,2", "--out", str(tmp_path / "o")],
           capsys, "--near must be three numbers")
    assert not (tmp_path / "o").exists()
