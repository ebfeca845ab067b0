import json

import numpy as np
import pytest

from arkit.datasets import data_dir
from arkit.errors import DataFormatError
from arkit.tracking import Body, Camera, read_init
from arkit.tracking.initfile import make_body

WALKER = data_dir() / "sports2d_walker_init.json"


def write(tmp_path, spec, name="init.json"):
    path = tmp_path / name
    path.write_text(json.dumps(spec) if not isinstance(spec, str) else spec)
    return path


def test_the_committed_walker_file_gives_a_complete_human_pose():
    init = read_init(WALKER)
    body = Body.human()
    assert body.vector(init.initial).shape == (body.n_channels,)  # every channel is given
    assert set(init.dofs) <= set(body.channels) and set(init.limits) == set(init.dofs)
    assert list(init.known.columns) == [("Hips", "Zposition")] and len(init.known) == init.stop - init.start
    assert init.options == {"sigma": 1.0, "lose_support": 0.3, "regain_support": 0.5, "min_inlier": 15.0}
    assert init.body == "human" and init.camera.size == (640, 360)


def test_both_camera_forms(tmp_path):
    eye, target = [-6.0, 1.4, 0.5], [0.0, 1.0, 0.0]
    init = read_init(write(tmp_path, {"size": [320, 240], "camera": {"f": 300, "eye": eye, "target": target},
                                      "initial": {"Hips/Xrotation": 1.5}}))
    expected = Camera.look_at(eye, target, f=300.0, size=(320, 240))
    X = np.random.default_rng(0).normal(size=(10, 3))
    np.testing.assert_allclose(init.camera.project(X), expected.project(X))
    assert init.initial[("Hips", "Xrotation")] == 1.5
    cam = Camera(250.0, 100.0, 80.0, R=expected.R, t=[0.1, 0.2, 7.0], size=(200, 160))
    init = read_init(write(tmp_path, {"camera": {"f": 250, "cx": 100, "cy": 80, "R": cam.R.tolist(),
                                                 "t": [0.1, 0.2, 7.0], "size": [200, 160]},
                                      "initial": {"Hips/Xrotation": 0}}))
    np.testing.assert_allclose(init.camera.project(X), cam.project(X))
    assert init.camera.size == (200, 160) and init.dofs is None and init.known is None and init.start == 0


def test_a_bvh_body_is_found_beside_the_file(tmp_path):
    import shutil

    shutil.copy(data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh", tmp_path / "walk.bvh")
    init = read_init(write(tmp_path, {"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"Hips/Xrotation": 0},
                                      "body": "walk.bvh"}))
    assert init.body == str(tmp_path / "walk.bvh")
    assert "RightForeArm" in make_body(init.body).segments
    assert make_body(None).segments == Body.human().segments


@pytest.mark.parametrize("spec, message", [
    ("[1, 2]", "JSON object"),
    ("{\"camera\": {\"f\": 1, \"cx\": 0, \"cy\": 0}}", "no 'initial' entry"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"Hips/Xrotation": 0}, "cameras": []}, "unknown key(s)"),
    ({"camera": {"f": 1, "eye": [0, 0, 0]}, "initial": {"Hips/Xrotation": 0}}, "both 'eye' and 'target'"),
    ({"camera": {"f": 1, "eye": [0, 0, 0], "target": [1, 0, 0]}, "initial": {"a/b": 0}}, "needs the image 'size'"),
    ({"camera": {"cx": 0, "cy": 0}, "initial": {"a/b": 0}}, "focal length 'f'"),
    ({"camera": {"f": -3, "cx": 0, "cy": 0}, "initial": {"a/b": 0}}, "camera:"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0, "R": [[1, 0], [0, 1]]}, "initial": {"a/b": 0}}, "camera R must be 3 rows"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"a/b": 0}, "dofs": "a/b"}, "dofs must be"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"a/b": 0}, "limits": {"a/b": [1]}}, "limits a/b"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"a/b": 0}, "known": {"a/b": [1, 2], "c/d": [1]}},
     "different lengths"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"a/b": 0}, "known": {"a/b": [1, None]}}, "known a/b[1]"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"a/b": 0}, "start": 5, "stop": 5}, "must be after"),
    ({"camera": {"f": 1, "cx": 0, "cy": 0}, "initial": {"a/b": 0}, "start": -1}, "frame number"),
])
def test_bad_files_name_the_problem(tmp_path, spec, message):
    with pytest.raises(DataFormatError, match="init.json") as err:
        read_init(write(tmp_path, spec))
    assert message in str(err.value)


def test_missing_file(tmp_path):
    with pytest.raises(DataFormatError, match="does not exist"):
        read_init(tmp_path / "none.json")
