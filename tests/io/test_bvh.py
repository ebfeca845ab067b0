import tracemalloc

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

import arkit
from arkit import BVHFormatError, Skeleton, datasets, read_bvh
from arkit.errors import ArkitError, InsufficientDataError, ShapeError, UnknownNameError
from arkit.io.skeleton import Joint, euler_matrix

from _samples import SMALL, SMALL_VALUES, shared_file

# Numbers from shared/datasets/README.md: frames, joints, End Sites, channels, fps.
CMU = (31, 7, 96, 120.0)
BANDAI = (22, 5, 132, 30.0)
ICLONE = (101, 41, 306, 60.0)
SHARED_BVH = {
    "cmu_bvh/01_01.bvh": (2752, *CMU),
    "cmu_bvh/02_01.bvh": (343, *CMU),
    "cmu_bvh/131_01.bvh": (994, *CMU),
    "cmu_bvh/131_03.bvh": (1102, *CMU),
    "cmu_bvh_iclone_retarget/002_03.bvh": (86, *ICLONE),
    "cmu_bvh_iclone_retarget/007_01.bvh": (157, *ICLONE),
    "bandai_namco/dataset-1_walk_normal_001.bvh": (195, *BANDAI),
    "bandai_namco/dataset-1_bye_normal_001.bvh": (111, *BANDAI),
    "bandai_namco/dataset-1_punch_normal_001.bvh": (224, *BANDAI),
    "bandai_namco/dataset-2_walk_normal_001.bvh": (273, *BANDAI),
    "bandai_namco/dataset-2_run_normal_001.bvh": (68, *BANDAI),
    "bandai_namco/dataset-2_run_normal_002.bvh": (70, *BANDAI),
    "bandai_namco/dataset-2_wave-right-hand_normal_001.bvh": (187, *BANDAI),
    "bandai_namco/dataset-2_wave-both-hands_normal_001.bvh": (201, *BANDAI),
}
# 131_* (3dsMax-friendly release): the arm chain is ZXY, everything else ZYX.
ARMS_131 = {"LeftShoulder", "LeftElbow", "LeftWrist", "lhand", "LFingers", "LThumb",
            "RightShoulder", "RightElbow", "RightWrist", "rhand", "RFingers", "RThumb"}


def raw_motion(path) -> np.ndarray:
    """The MOTION table straight from the text, one Python float() per token."""
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("Frame Time")) + 1
    return np.array([[float(v) for v in line.split()] for line in lines[start:] if line.strip()])


# -- every shared file ----------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(SHARED_BVH))
def test_shared_files(name):
    path = shared_file(name)
    frames, joints, ends, channels, fps = SHARED_BVH[name]
    frame = read_bvh(path)
    sk = frame.attrs["skeleton"]
    assert frame.shape == (frames, channels)
    assert len(sk) == joints and sum(j.end_site is not None for j in sk) == ends
    assert frame.attrs["frame_rate"] == fps
    assert isinstance(frame.index, pd.TimedeltaIndex)
    assert frame.index[1] - frame.index[0] == pd.Timedelta(seconds=1 / fps)
    assert list(frame.columns.names) == ["joint", "channel"]
    np.testing.assert_array_equal(frame.to_numpy(), raw_motion(path))
    if name.startswith("bandai"):
        assert all(j.channels == ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation",
                                  "Yrotation") for j in sk)
    elif name.startswith("cmu_bvh/131"):
        for j in sk:
            assert j.rotation_order == ("ZXY" if j.name in ARMS_131 else "ZYX"), j.name
    else:
        assert {j.rotation_order for j in sk} == {"ZYX"}


def test_bundled_131_01_has_unindented_channels_and_two_orders():
    path = datasets.path("cmu_131_01")
    assert any(line.startswith("CHANNELS") for line in path.read_text().splitlines())
    frame = read_bvh(path)
    sk = frame.attrs["skeleton"]
    assert frame.shape == (994, 96)
    assert sum(sk.rotation_order(n) == "ZXY" for n in sk.names) == 12
    assert list(frame["RightElbow"].columns) == ["Zrotation", "Xrotation", "Yrotation"]
    assert list(frame["RightKnee"].columns) == ["Zrotation", "Yrotation", "Xrotation"]
    np.testing.assert_array_equal(frame.to_numpy(), raw_motion(path))


def test_bundled_02_01_matches_the_independent_csv_export():
    walk = read_bvh(datasets.path("cmu_02_01"))
    csv = datasets.load("cmu_02_01_right_side")
    for column in csv.columns:
        joint, channel = column.split("_")
        np.testing.assert_allclose(walk[joint, channel].to_numpy(), csv[column].to_numpy(),
                                   rtol=0, atol=5e-7)


def test_small_file_structure(write_bvh):
    frame = read_bvh(write_bvh(SMALL))
    sk = frame.attrs["skeleton"]
    assert sk.names == ("Hips", "Spine", "Head")
    assert sk.root == "Hips"
    assert sk.parent_of("Hips") is None and sk.parent_of("Head") == "Spine"
    assert sk.children("Hips") == ("Spine",) and sk.children("Head") == ()
    assert sk.rotation_order("Hips") == "ZYX" and sk.rotation_order("Spine") == "ZXY"
    np.testing.assert_array_equal(sk["Head"].offset, [0.0, 3.0, 1.0])
    np.testing.assert_array_equal(sk["Head"].end_site, [0.0, 2.0, 0.0])
    assert sk["Spine"].end_site is None
    assert sk["Hips"].channels[:3] == ("Xposition", "Yposition", "Zposition")
    assert frame.columns[6] == ("Spine", "Zrotation")
    np.testing.assert_array_equal(frame.to_numpy(), SMALL_VALUES)
    assert frame.attrs["frame_rate"] == 30.0 and frame.attrs["frame_time"] == 0.0333333
    assert frame.attrs["source"] == "test.bvh"
    assert frame.index.name == "time"
    with pytest.raises(KeyError, match="no joint named"):
        sk["Neck"]


def test_tolerated_layout_variants(write_bvh):
    reference = read_bvh(write_bvh(SMALL, "a.bvh"))
    variants = [
        SMALL.replace("\n", "\r\n"),
        SMALL.replace("  ", "\t"),
        "\n".join(line.strip() for line in SMALL.splitlines()),
        SMALL.replace("ROOT Hips\n{", "ROOT Hips {").replace("JOINT Head\n    {", "JOINT Head {")
             .replace("End Site\n      {", "End Site {"),
        SMALL.replace("Zrotation Xrotation Yrotation", "ZROTATION xrotation Yrotation"),
        SMALL.replace("Frames: 3", "Frames:\t3").replace("Frame Time: 0.0333333", "Frame Time:\t0.0333333"),
        SMALL + "\n\n   \n",
        "\ufeff" + SMALL,
    ]
    for k, text in enumerate(variants):
        frame = read_bvh(write_bvh(text, f"v{k}.bvh"))
        pd.testing.assert_frame_equal(frame, reference, check_flags=False)
        assert frame.attrs["skeleton"] == reference.attrs["skeleton"], k


def test_zero_frames(write_bvh):
    text = SMALL.split("Frames:")[0] + "Frames: 0\nFrame Time: 0.01\n"
    frame = read_bvh(write_bvh(text))
    assert frame.shape == (0, 12) and frame.attrs["frame_rate"] == 100.0
    with pytest.raises(InsufficientDataError, match="no frames"):
        read_bvh(write_bvh(text), drop_tpose=True)


def test_drop_tpose_keeps_file_times():
    path = shared_file("cmu_bvh/01_01.bvh")
    full = read_bvh(path)
    dropped = read_bvh(path, drop_tpose=True)
    assert len(dropped) == 2751
    pd.testing.assert_frame_equal(dropped, full.iloc[1:])
    assert dropped.index[0] == full.index[1]
    # the converter's T-pose frame: whole degrees only (README), the next frame is not
    rot = [c for c in full.columns if c[1].endswith("rotation")]
    assert np.array_equal(full.iloc[0][rot], np.round(full.iloc[0][rot]))
    assert not np.array_equal(full.iloc[1][rot], np.round(full.iloc[1][rot]))


def test_frame_rate_snapping(write_bvh):
    for text, rate in [("0.0083333", 120.0), (".0083333", 120.0), ("0.016667", 60.0), ("0.0083", 1 / 0.0083)]:
        frame = read_bvh(write_bvh(SMALL.replace("0.0333333", text)))
        assert frame.attrs["frame_rate"] == rate


def test_path_type():
    with pytest.raises(TypeError, match="path must be"):
        read_bvh(3)


# -- malformed files: each names its line -----------------------------------------------------

def _lines(text=SMALL):
    return text.splitlines()


def _join(lines):
    return "\n".join(lines) + "\n"


def _set(line_no, new, text=SMALL):
    lines = _lines(text)
    lines[line_no - 1] = new
    return _join(lines)


def _delete(line_no, text=SMALL):
    lines = _lines(text)
    del lines[line_no - 1]
    return _join(lines)


MALFORMED = {
    # name: (text, line named, words in the message)
    "frames larger than data": (SMALL.replace("Frames: 3", "Frames: 4"), 24, "only 3 line"),
    "frames smaller than data": (SMALL.replace("Frames: 3", "Frames: 2"), 28, "more data"),
    "non-numeric value": (_set(27, "1.5 17.0 -2.5 12.0 -21.0 31.0 6.5 abc -8.5 1.25 1.5 -1.75"), 27,
                          "value 8 (Spine Xrotation) is not a number: 'abc'"),
    "nan value": (_set(26, "1.0 17.5 -3.0 10.0 -20.0 30.0 5.5 6.5 -7.5 0.25 nan -0.75"), 26,
                  "value 11 (Head Yrotation) is 'nan'"),
    "inf value": (_set(28, "inf 16.5 -2.0 14.0 -22.0 32.0 7.5 8.5 -9.5 2.25 2.5 -2.75"), 28, "'inf'"),
    "too few values": (_set(27, "1.5 17.0 -2.5 12.0 -21.0 31.0 6.5 7.5 -8.5 1.25 1.5"), 27,
                       "11 values on a data line, expected 12"),
    "too many values": (_set(26, SMALL.splitlines()[25] + " 9.0"), 26, "13 values"),
    "truncated last line": (SMALL[:-20], 28, "values on a data line"),
    "blank line in data": (_set(27, ""), 27, "blank line"),
    "comma separated data": (_set(26, "1.0,17.5,-3.0,10.0,-20.0,30.0,5.5,6.5,-7.5,0.25,0.5,-0.75"), 26,
                             "1 values on a data line"),
    "missing MOTION": (SMALL.replace("MOTION\n", ""), 23, "expected MOTION"),
    "no MOTION at all": (SMALL.split("MOTION")[0], 20, "no MOTION section"),
    "missing closing brace": (_delete(20), 22, "unbalanced braces: MOTION while joint 'Hips'"),
    "file ends inside joint": (_join(_lines()[:12]), 12, "unbalanced braces: the file ends inside joint 'Head'"),
    "extra closing brace": (_set(21, "}"), 21, "unbalanced braces: '}' closes no open block"),
    "unknown channel name": (SMALL.replace("Zrotation Xrotation Yrotation", "Zrotation Xrotation Wrotation"), 9,
                             "unknown channel name 'Wrotation'"),
    "channel count mismatch": (SMALL.replace("CHANNELS 3 Zrotation Xrotation", "CHANNELS 4 Zrotation Xrotation"), 9,
                               "'CHANNELS 4' but 3 channel name(s)"),
    "duplicate channel": (SMALL.replace("Zrotation Xrotation Yrotation", "Zrotation Xrotation Zrotation"), 9,
                          "listed twice"),
    "offset with two numbers": (_set(8, "    OFFSET 0.0 5.0"), 8, "OFFSET needs 3 numbers"),
    "offset not numeric": (_set(8, "    OFFSET 0.0 five 0.0"), 8, "OFFSET values must be numbers"),
    "offset nan": (_set(8, "    OFFSET 0.0 nan 0.0"), 8, "finite"),
    "missing channels": (_delete(9), 9, "joint 'Spine' (line 6) has no CHANNELS line"),
    "missing offset": (_delete(8), 9, "has no OFFSET line"),
    "no HIERARCHY": (_delete(1), 1, "starts with 'HIERARCHY'"),
    "duplicate joint name": (SMALL.replace("JOINT Head", "JOINT Spine"), 10, "used twice"),
    "unknown keyword": (_set(9, "    CHANELS 3 Zrotation Xrotation Yrotation"), 9, "unknown keyword 'CHANELS'"),
    "joint without name": (_set(10, "    JOINT"), 10, "needs a joint name"),
    "missing open brace": (_delete(11), 11, "expected '{' to open joint 'Head' (line 10)"),
    "second root": (SMALL.replace("\n\n\nMOTION", "\nROOT Other\n{\n}\nMOTION"), 21, "second ROOT"),
    "joint inside end site": (_set(16, "        JOINT Nose"), 16, "only OFFSET may stand in an End Site"),
    "frames not a number": (SMALL.replace("Frames: 3", "Frames: three"), 24, "not a whole number"),
    "frames negative": (SMALL.replace("Frames: 3", "Frames: -1"), 24, "must not be negative"),
    "frames line missing": (SMALL.replace("Frames: 3\n", ""), 24, "expected 'Frames: <count>'"),
    "frame time missing": (SMALL.replace("Frame Time: 0.0333333\n", ""), 25, "expected 'Frame Time"),
    "frame time zero": (SMALL.replace("0.0333333", "0"), 25, "positive number of seconds"),
    "frame time not a number": (SMALL.replace("0.0333333", "fast"), 25, "not a number"),
    "empty file": ("", 1, "starts with 'HIERARCHY'"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_names_the_line(case, write_bvh):
    text, line, words = MALFORMED[case]
    with pytest.raises(BVHFormatError) as info:
        read_bvh(write_bvh(text))
    message = str(info.value)
    assert message.startswith(f"test.bvh, line {line}:"), message
    assert words in message, message
    assert isinstance(info.value, ValueError) and isinstance(info.value, ArkitError)


def test_lying_frames_header_allocates_nothing(write_bvh):
    path = write_bvh(SMALL.replace("Frames: 3", "Frames: 1000000000000000"))
    tracemalloc.start()
    try:
        with pytest.raises(BVHFormatError, match="line 24: 'Frames: 1000000000000000' but the MOTION data has only 3"):
            read_bvh(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5_000_000


def test_huge_channel_count_is_refused(write_bvh):
    path = write_bvh(SMALL.replace("CHANNELS 3 Zrotation Xrotation", "CHANNELS 999999999999 Zrotation Xrotation"))
    with pytest.raises(BVHFormatError, match="line 9:"):
        read_bvh(path)


def test_exported_from_top_level():
    assert arkit.read_bvh is read_bvh and arkit.Skeleton is Skeleton
    assert issubclass(arkit.BVHFormatError, ValueError)


# -- skeleton and forward kinematics --------------------------------------------------------

def _elementary(axis, degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


@pytest.mark.parametrize("order", ["ZYX", "ZXY", "XYZ", "YZX"])
def test_euler_matrix_is_intrinsic_product(order):
    rng = np.random.default_rng(0)
    angles = rng.uniform(-200, 200, size=(20, 3))
    R = euler_matrix(angles, order)
    np.testing.assert_allclose(R, Rotation.from_euler(order, angles, degrees=True).as_matrix(), atol=1e-12)
    a = angles[3]
    by_hand = _elementary(order[0], a[0]) @ _elementary(order[1], a[1]) @ _elementary(order[2], a[2])
    np.testing.assert_allclose(R[3], by_hand, atol=1e-12)


def test_fk_rest_pose_is_cumulative_offsets():
    frame = read_bvh(datasets.path("cmu_131_01"))
    sk = frame.attrs["skeleton"]
    rest = pd.Series(0.0, index=frame.columns)
    rest[sk.root] = 0.0
    for axis, value in zip("XYZ", sk[sk.root].offset):
        rest[sk.root, f"{axis}position"] = value
    positions = sk.forward_kinematics(rest, end_sites=True)
    for j in sk:  # walk up the tree, summing offsets
        expected, name = np.zeros(3), j.name
        while name is not None:
            expected += sk[name].offset
            name = sk.parent_of(name)
        np.testing.assert_allclose(positions.loc[j.name], expected, atol=1e-12)
        if j.end_site is not None:
            np.testing.assert_allclose(positions.loc[f"{j.name}_end"], expected + j.end_site, atol=1e-12)


def test_fk_preserves_bone_lengths_over_frames():
    frame = read_bvh(datasets.path("cmu_02_01"))
    sk = frame.attrs["skeleton"]
    pos = sk.forward_kinematics(frame)
    assert pos.shape == (343, 31 * 3) and pos.index.equals(frame.index)
    for j in sk.joints[1:]:
        bone = pos[j.name].to_numpy() - pos[j.parent].to_numpy()
        np.testing.assert_allclose(np.linalg.norm(bone, axis=1), np.linalg.norm(j.offset), atol=1e-9)
    # the root follows its position channels
    np.testing.assert_allclose(pos[sk.root].to_numpy(),
                               frame[sk.root][["Xposition", "Yposition", "Zposition"]].to_numpy())


def test_fk_of_small_skeleton_by_hand(write_bvh):
    frame = read_bvh(write_bvh(SMALL))
    sk = frame.attrs["skeleton"]
    row = frame.iloc[1]
    v = row.to_numpy()
    G_hips = _elementary("Z", v[3]) @ _elementary("Y", v[4]) @ _elementary("X", v[5])
    spine = v[:3] + G_hips @ [0, 5, 0]
    G_spine = G_hips @ _elementary("Z", v[6]) @ _elementary("X", v[7]) @ _elementary("Y", v[8])
    head = spine + G_spine @ [0, 3, 1]
    G_head = G_spine @ _elementary("Z", v[9]) @ _elementary("Y", v[10]) @ _elementary("X", v[11])
    end = head + G_head @ [0, 2, 0]
    got = sk.forward_kinematics(row, end_sites=True)
    assert list(got.index) == ["Hips", "Spine", "Head", "Head_end"]
    np.testing.assert_allclose(got.to_numpy(), [v[:3], spine, head, end], atol=1e-12)
    # the same through a 2-D array and a one-row DataFrame
    np.testing.assert_allclose(sk.forward_kinematics(frame.to_numpy(), end_sites=True)[1], got, atol=1e-12)
    np.testing.assert_allclose(sk.forward_kinematics(frame.iloc[[1]])["Head"].to_numpy()[0], head, atol=1e-12)


def test_fk_position_channels_replace_offsets():
    path = shared_file("bandai_namco/dataset-2_walk_normal_001.bvh")
    frame = read_bvh(path)
    sk = frame.attrs["skeleton"]
    pos = sk.forward_kinematics(frame.iloc[::20])
    for j in sk.joints[1:]:
        bone = pos[j.name].to_numpy() - pos[j.parent].to_numpy()
        t = frame[j.name][["Xposition", "Yposition", "Zposition"]].to_numpy()[::20]
        np.testing.assert_allclose(np.linalg.norm(bone, axis=1), np.linalg.norm(t, axis=1), atol=1e-9)
    # Bandai writes each joint's OFFSET into its position channels (so the two readings agree)
    np.testing.assert_allclose(frame["Spine"][["Xposition", "Yposition", "Zposition"]].iloc[0],
                               sk["Spine"].offset, atol=1e-4)


def test_fk_refuses_missing_channels_and_nan(write_bvh):
    frame = read_bvh(write_bvh(SMALL))
    sk = frame.attrs["skeleton"]
    with pytest.raises(UnknownNameError, match="no column"):
        sk.forward_kinematics(frame.drop(columns=[("Head", "Xrotation")]))
    with pytest.raises(ShapeError, match="12 values per frame"):
        sk.forward_kinematics(np.zeros(5))
    bad = frame.copy()
    bad.iloc[0, 4] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        sk.forward_kinematics(bad)


def test_skeleton_validation_and_equality():
    hips = Joint("Hips", None, [0, 0, 0], ("Zrotation",))
    with pytest.raises(ValueError, match="before its parent"):
        Skeleton((hips, Joint("Hand", "Arm", [1, 0, 0], ())))
    with pytest.raises(ValueError, match="used twice"):
        Skeleton((hips, Joint("Hips", "Hips", [1, 0, 0], ())))
    with pytest.raises(ValueError, match="unknown channel"):
        Joint("Arm", "Hips", [1, 0, 0], ("Wrotation",))
    with pytest.raises(ValueError, match="3 components"):
        Joint("Arm", "Hips", [1, 0], ())
    a = Skeleton((hips, Joint("Arm", "Hips", [1, 0, 0], ())))
    b = Skeleton((hips, Joint("Arm", "Hips", [1, 0, 0], ())))
    c = Skeleton((hips, Joint("Arm", "Hips", [2, 0, 0], ())))
    assert a == b and a != c
    assert a.joints[1].offset.flags.writeable is False
    assert "2 joints" in repr(a)


def test_skeleton_is_shared_not_copied_by_pandas(write_bvh):
    frame = read_bvh(write_bvh(SMALL))
    sk = frame.attrs["skeleton"]
    assert (frame + 1).attrs["skeleton"] is sk and frame.iloc[1:].attrs["skeleton"] is sk
    with pytest.raises(ValueError, match="read-only"):
        sk["Head"].offset[0] = 1.0
    with pytest.raises(AttributeError):
        sk.joints = ()
