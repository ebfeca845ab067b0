import numpy as np
import pandas as pd
import pytest

import arkit
from arkit import datasets, read_expmap
from arkit.errors import DataFormatError, UnknownOptionError
from arkit.io.expmap import CMU_EXPMAP_JOINTS, CMU_EXPMAP_PARENTS

from _samples import shared_file

# frame counts from shared/datasets/README.md
SHARED_EXPMAP = {"walking_1": 344, "walking_2": 599, "walking_3": 495, "walking_4": 317, "walking_5": 330,
                 "running_1": 168, "running_2": 190, "running_3": 163, "running_4": 166, "running_5": 151,
                 "directing_traffic_1": 3029, "jumping_2": 1505}
# End Sites, and the joints the CMU BVH files also hold at zero
ALWAYS_ZERO = {"LeftToeBase_end", "RightToeBase_end", "Head_end", "LeftHandIndex1_end", "LThumb_end",
               "RightHandIndex1_end", "RThumb_end", "LHipJoint", "RHipJoint", "LeftShoulder", "RightShoulder"}


def raw(path):
    return np.array([[float(v) for v in line.split(",")] for line in path.read_text().splitlines() if line.strip()])


def rodrigues(r):
    theta = np.linalg.norm(r)
    if theta == 0:
        return np.eye(3)
    k = r / theta
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K


def elementary(axis, degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


@pytest.mark.parametrize("name", sorted(SHARED_EXPMAP))
def test_shared_files(name):
    path = shared_file(f"cmu_expmap/train/{name}.txt")
    frame = read_expmap(path)
    assert frame.shape == (SHARED_EXPMAP[name], 117)
    np.testing.assert_array_equal(frame.to_numpy(), raw(path))
    zero = {j for j in CMU_EXPMAP_JOINTS if (frame[j] == 0).all().all()}
    assert zero == ALWAYS_ZERO


def test_bundled_walk_columns_and_tpose():
    path = datasets.path("cmu_expmap_walking_1")
    frame = read_expmap(path)
    assert frame.shape == (344, 117) and frame.attrs["frame_rate"] == 120.0
    assert frame.columns[:4].tolist() == [("Hips", "Xposition"), ("Hips", "Yposition"),
                                          ("Hips", "Zposition"), ("Hips", "x")]
    assert frame.columns.get_level_values("joint").unique().tolist() == list(CMU_EXPMAP_JOINTS)
    assert frame.index[1] - frame.index[0] == pd.Timedelta(seconds=1 / 120)
    np.testing.assert_array_equal(frame.to_numpy(), raw(path))
    # the first row is the converter's T-pose: every angle a whole number of degrees
    degrees = np.degrees(frame.iloc[0, 3:].to_numpy())
    np.testing.assert_allclose(degrees, np.round(degrees), atol=1e-6)
    assert not np.allclose(np.degrees(frame.iloc[1, 3:].to_numpy()), np.round(np.degrees(frame.iloc[1, 3:].to_numpy())))
    dropped = read_expmap(path, drop_tpose=True)
    pd.testing.assert_frame_equal(dropped, frame.iloc[1:])
    assert dropped.attrs["parents"]["LThumb"] == "LeftHand"
    assert dropped.attrs["parents"]["Hips"] is None


def test_tree_matches_the_bvh_hierarchy():
    """The names follow the CMU BVH joints: parents agree with the bundled 02_01 skeleton."""
    sk = datasets.load("cmu_02_01").attrs["skeleton"]
    for name, parent in zip(CMU_EXPMAP_JOINTS, CMU_EXPMAP_PARENTS):
        if name.endswith("_end"):
            assert sk[CMU_EXPMAP_JOINTS[parent]].end_site is not None
        else:
            expected = sk.parent_of(name)
            assert (None if parent < 0 else CMU_EXPMAP_JOINTS[parent]) == expected, name


@pytest.mark.parametrize("order", ["ZYX", "ZXY"])
def test_euler_is_the_transposed_rodrigues_matrix(order):
    path = datasets.path("cmu_expmap_running_1")
    rv = read_expmap(path)
    eu = read_expmap(path, euler=order)
    assert eu.shape == rv.shape
    assert eu["LeftArm"].columns.tolist() == [f"{a}rotation" for a in order]
    assert eu["Hips"].columns.tolist() == ["Xposition", "Yposition", "Zposition"] + [f"{a}rotation" for a in order]
    np.testing.assert_array_equal(eu.iloc[:, :3], rv.iloc[:, :3])
    for k in (1, 50, 167):
        for joint in ("Hips", "LeftUpLeg", "RightForeArm", "Head"):
            r = rv[joint][["x", "y", "z"]].iloc[k].to_numpy()
            a = eu[joint][[f"{axis}rotation" for axis in order]].iloc[k].to_numpy()
            from_euler = elementary(order[0], a[0]) @ elementary(order[1], a[1]) @ elementary(order[2], a[2])
            np.testing.assert_allclose(from_euler, rodrigues(r).T, atol=1e-10)


def test_euler_tpose_sign_agrees_with_the_cmu_bvh_convention():
    tpose = read_expmap(datasets.path("cmu_expmap_walking_1"), euler="ZYX").iloc[0]
    assert tpose["LeftUpLeg", "Zrotation"] == pytest.approx(-21.0)
    assert tpose["RightUpLeg", "Zrotation"] == pytest.approx(21.0)
    assert tpose["LeftArm", "Zrotation"] == pytest.approx(-8.0)


def test_malformed(tmp_path):
    good = datasets.path("cmu_expmap_running_1").read_text().splitlines()
    cases = {
        "short line": (2, good[1].rsplit(",", 1)[0], "116 values, expected 117"),
        "not a number": (3, good[2].replace(",", ",x", 1), "value 2 is not a number: 'x"),
        "nan": (4, "nan," + good[3].split(",", 1)[1], "value 1 is 'nan'"),
    }
    for label, (line, text, words) in cases.items():
        lines = list(good)
        lines[line - 1] = text
        path = tmp_path / "bad.txt"
        path.write_text("\n".join(lines) + "\n")
        with pytest.raises(DataFormatError, match=f"bad.txt, line {line}: ") as info:
            read_expmap(path)
        assert words in str(info.value), (label, str(info.value))
    path.write_text("1,2,3,4\n")
    with pytest.raises(DataFormatError, match="4 values"):
        read_expmap(path)
    with pytest.raises(UnknownOptionError, match="euler"):
        read_expmap(datasets.path("cmu_expmap_running_1"), euler="ZZX")


def test_other_widths_get_generic_names(tmp_path):
    path = tmp_path / "h36m.txt"
    path.write_text("1,2,3,0.1,0.2,0.3,0,0,0.5\n1,2,3,0.1,0.2,0.3,0,0,0.6\n")
    frame = read_expmap(path, frame_rate=50)
    assert frame.columns.get_level_values("joint").unique().tolist() == ["joint00", "joint01"]
    assert frame.attrs["frame_rate"] == 50.0 and "parents" not in frame.attrs


def test_exported():
    assert arkit.read_expmap is read_expmap
