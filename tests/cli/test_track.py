"""``arkit track`` on a short rendered clip of a real CMU walk, written to a video file."""

import json

import cv2
import numpy as np
import pandas as pd
import pytest

import arkit
from arkit.cli import main
from arkit.datasets import data_dir
from arkit.io import read_angles_csv
from arkit.tracking import Body, Camera, render_motion

WALK_LOOP = data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh"
DOFS = [("RightArm", "Yrotation"), ("RightForeArm", "Yrotation"), ("RightUpLeg", "Xrotation"),
        ("RightLeg", "Xrotation")]
N = 36


def _name(col):
    return f"{col[0]}/{col[1]}"


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    """36 frames of CMU 02_01 rendered at 320x240 from the right side, in an FFV1 .avi, and its init file."""
    angles = arkit.read_bvh(WALK_LOOP).iloc[:N]
    body = Body.from_bvh(angles.attrs["skeleton"])
    cam = Camera.side_view(body, (320, 240), pose=angles)
    video = render_motion(body, angles, cam)
    folder = tmp_path_factory.mktemp("clip")
    path = folder / "walk.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 30.0, (320, 240), isColor=False)
    for frame in video.frames:
        writer.write(frame)
    writer.release()
    truth = video.angles
    untracked = [c for c in truth.columns if tuple(c) not in DOFS]
    init = {
        "size": [320, 240],
        "body": str(WALK_LOOP),
        "camera": {"f": cam.f, "cx": cam.cx, "cy": cam.cy, "R": cam.R.tolist(), "t": cam.t.tolist()},
        "initial": {_name(c): float(v) for c, v in truth.iloc[0].items()},
        "dofs": [_name(d) for d in DOFS],
        "known": {_name(c): truth[c].round(6).tolist() for c in untracked},
    }
    init_path = folder / "init.json"
    init_path.write_text(json.dumps(init))
    return path, init_path, truth


def _run(clip, out, *extra):
    video, init, _ = clip
    return main(["track", str(video), "--init", str(init), "--out", str(out), *extra])


def test_tracks_the_clip_and_writes_angles_status_overlays(clip, tmp_path, capsys):
    out = tmp_path / "out"
    assert _run(clip, out, "--every", "10") == 0
    text = capsys.readouterr().out
    assert "frames 0..35 at 30 fps, tracked at 320x240; 4 DOF(s)" in text and "wrote" in text
    angles = read_angles_csv(out / "angles.csv")  # the library reads what the CLI writes
    assert list(angles.columns) == [_name(d) for d in DOFS]
    assert len(angles) == N and angles.attrs["frame_rate"] == pytest.approx(30.0)
    assert angles.index[0].total_seconds() == 0.0
    truth = clip[2]
    err = angles.to_numpy() - truth[DOFS].to_numpy()
    assert np.sqrt(np.mean(err ** 2, axis=0)).max() < 2.0  # degrees, against the rendered truth
    status = pd.read_csv(out / "status.csv")
    assert status.shape == (N, 1 + len(DOFS)) and set(status.iloc[:, 1:].to_numpy().ravel()) == {"tracked"}
    variance = read_angles_csv(out / "variance.csv")
    assert (variance.to_numpy() >= 0).all()
    pngs = sorted(p.name for p in (out / "overlay").glob("*.png"))
    assert pngs == ["frame_0000.png", "frame_0010.png", "frame_0020.png", "frame_0030.png"]
    image = cv2.imread(str(out / "overlay" / "frame_0010.png"))
    assert image.shape == (240, 320, 3)
    green = (image[..., 1] > 200) & (image[..., 0] < 100) & (image[..., 2] < 100)
    assert green.sum() > 200  # the model's outlines are drawn
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left behind


def test_refuses_a_non_empty_folder_without_force(clip, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert _run(clip, out, "--max-frames", "8") == 1
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert _run(clip, out, "--max-frames", "8", "--force", "--overlay", "video") == 0
    assert (out / "notes.txt").read_text() == "mine"
    cap = cv2.VideoCapture(str(out / "overlay.mp4"))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    assert n == 8
    assert len(read_angles_csv(out / "angles.csv")) == 8


def test_scale_tracks_at_a_smaller_size(clip, tmp_path, capsys):
    assert _run(clip, tmp_path / "out", "--max-frames", "6", "--scale", "0.5", "--overlay", "none") == 0
    assert "tracked at 160x120" in capsys.readouterr().out
    assert not (tmp_path / "out" / "overlay").exists()


def test_progress_bar_for_long_videos(clip, tmp_path, capsys, monkeypatch):
    from arkit.cli import track

    monkeypatch.setattr(track, "LONG_VIDEO", 10)
    assert _run(clip, tmp_path / "out", "--max-frames", "12", "--overlay", "none") == 0
    err = capsys.readouterr().err
    assert "tracking [" in err and "12/12" in err
    monkeypatch.setattr(track, "LONG_VIDEO", 100)
    assert _run(clip, tmp_path / "out2", "--max-frames", "12", "--overlay", "none") == 0
    assert "tracking [" not in capsys.readouterr().err


def test_a_failed_run_leaves_no_output(clip, tmp_path, capsys, monkeypatch):
    from arkit.errors import DataFormatError
    from arkit.tracking import video

    def broken(*args, **kwargs):
        (args[4] / "frame_0000.png").parent.mkdir(parents=True, exist_ok=True)
        (args[4] / "frame_0000.png").write_bytes(b"half")
        raise DataFormatError("disk full")

    monkeypatch.setattr(video, "write_overlays", broken)
    assert _run(clip, tmp_path / "out", "--max-frames", "4") == 1
    assert "disk full" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # neither the output nor the staging folder


def test_missing_video_is_a_data_error(clip, tmp_path, capsys):
    _, init, _ = clip
    assert main(["track", str(tmp_path / "none.mp4"), "--init", str(init), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "none.mp4" in err and "does not exist" in err
    assert not (tmp_path / "out").exists()


def test_unreadable_video_is_a_data_error(clip, tmp_path, capsys):
    _, init, _ = clip
    fake = tmp_path / "fake.mp4"
    fake.write_text("not a video")
    assert main(["track", str(fake), "--init", str(init), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "fake.mp4" in err and ("could not be opened" in err or "no readable frames" in err)


@pytest.mark.parametrize("content, message", [
    ('{"camera": {"f": 300}, ', "not valid JSON"),
    ('{"initial": {"Hips/Xrotation": 0}}', "no 'camera' entry"),
    ('{"camera": {"f": 300, "cx": 1, "cy": 1}, "initial": {"Hips": 0}}', "is not a channel name"),
    ('{"camera": {"f": 300, "cx": 1, "cy": 1}, "initial": {"Hips/Xrotation": "zero"}}', "finite number"),
    ('{"camera": {"f": 300, "cx": 1, "cy": 1}, "initial": {"Hips/Xrotation": 0}, "tracker": {"speed": 2}}',
     "unknown option(s) ['speed']"),
])
def test_bad_init_file_is_a_data_error(clip, tmp_path, capsys, content, message):
    video, _, _ = clip
    init = tmp_path / "init.json"
    init.write_text(content)
    assert main(["track", str(video), "--init", str(init), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "init.json" in err and message in err


def test_the_wrong_body_for_the_init_file_is_a_data_error(clip, tmp_path, capsys):
    assert _run(clip, tmp_path / "out", "--body", "human", "--max-frames", "4") == 1
    err = capsys.readouterr().err  # the human and the CMU pose do not share their joints
    assert "lacks" in err or "not channels of the body" in err


def test_usage_errors_exit_2(clip, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        _run(clip, tmp_path / "out", "--predictor", "kalman")
    assert stop.value.code == 2
    with pytest.raises(SystemExit) as stop:
        _run(clip, tmp_path / "out", "--scale", "-1")
    assert stop.value.code == 2


def test_help_has_an_example(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["track", "--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    assert "example:" in text and "arkit track" in text and "--init" in text and "--max-frames" in text


def test_a_camera_without_size_is_for_the_video_size(clip, tmp_path, capsys):
    video, init_path, _ = clip
    spec = json.loads(init_path.read_text())
    del spec["size"]
    init = tmp_path / "nosize.json"
    init.write_text(json.dumps(spec))
    out = tmp_path / "out"
    assert main(["track", str(video), "--init", str(init), "--out", str(out), "--max-frames", "5",
                 "--scale", "0.5", "--overlay", "none"]) == 0
    assert "tracked at 160x120" in capsys.readouterr().out
