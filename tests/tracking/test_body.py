import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from arkit.errors import ArkitValueError, ShapeError
from arkit.io.skeleton import Joint, Skeleton
from arkit.tracking import Body

ROOT = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")


def mixed_skeleton() -> Skeleton:
    """A small tree with every kind of channel list: ZYX, ZXY (the 3dsMax CMU arms), XYZ, 1 and 2 channels."""
    return Skeleton((
        Joint("Hips", None, [0.0, 0.0, 0.0], ROOT),
        Joint("Spine", "Hips", [0.0, 2.0, 0.1], ("Zrotation", "Yrotation", "Xrotation")),
        Joint("RightShoulder", "Spine", [-1.5, 1.8, 0.0], ("Zrotation", "Xrotation", "Yrotation")),
        Joint("RightElbow", "RightShoulder", [0.0, -3.0, 0.0], ("Zrotation", "Xrotation", "Yrotation")),
        Joint("RightWrist", "RightElbow", [0.0, -2.5, 0.0], ("Xrotation",), end_site=[0.0, -0.8, 0.0]),
        Joint("LeftHip", "Hips", [1.0, -1.0, 0.2], ("Xrotation", "Yrotation", "Zrotation")),
        Joint("LeftKnee", "LeftHip", [0.0, -4.0, 0.0], ("Yrotation", "Xrotation"), end_site=[0.0, -4.0, 0.5]),
    ))


def reference_positions(sk: Skeleton, pose: pd.Series) -> dict:
    """Forward kinematics written independently with scipy (intrinsic, upper-case Euler order)."""
    out, rot = {}, {}
    for j in sk.joints:
        order = j.rotation_order
        angles = [pose[(j.name, f"{a}rotation")] for a in order]
        R = Rotation.from_euler(order, angles, degrees=True).as_matrix() if order else np.eye(3)
        if j.parent is None:
            pos = np.array([pose[(j.name, c)] for c in ROOT[:3]])
            rot[j.name] = R
        else:
            pos = out[j.parent] + rot[j.parent] @ j.offset
            rot[j.name] = rot[j.parent] @ R
        out[j.name] = pos
    return out


def random_pose(body: Body, seed: int) -> pd.Series:
    rng = np.random.default_rng(seed)
    pose = body.rest_pose()
    pose[:] = rng.uniform(-60, 60, len(pose))
    return pose


def test_forward_kinematics_matches_scipy_for_every_channel_order():
    sk = mixed_skeleton()
    body = Body.from_bvh(sk)
    for seed in range(3):
        pose = random_pose(body, seed)
        got = body.joint_positions(pose)
        ref = reference_positions(sk, pose)
        for name, pos in ref.items():
            np.testing.assert_allclose(got.loc[name].to_numpy(), pos, atol=1e-10)


def test_channel_order_matters():
    sk = mixed_skeleton()
    swapped = Skeleton(tuple(Joint(j.name, j.parent, j.offset,
                                   ("Zrotation", "Yrotation", "Xrotation") if j.name == "RightShoulder" else j.channels,
                                   j.end_site) for j in sk.joints))
    a, b = Body.from_bvh(sk), Body.from_bvh(swapped)
    pose = random_pose(a, 5)
    pa = a.joint_positions(pose).loc["RightWrist"].to_numpy()
    pb = b.joint_positions(pose.reindex(pd.MultiIndex.from_tuples(b.channels))).loc["RightWrist"].to_numpy()
    assert np.linalg.norm(pa - pb) > 0.1


@pytest.mark.parametrize("seed", [0, 1])
def test_jacobian_matches_finite_differences(seed):
    body = Body.from_bvh(mixed_skeleton())
    pose = random_pose(body, seed)
    J = body.jacobian(pose)  # every channel, rotations per degree, positions per unit
    eps = 1e-5
    for k, dof in enumerate(body.dofs):
        up, down = pose.copy(), pose.copy()
        up[dof] += eps
        down[dof] -= eps
        fd = (body.points(up) - body.points(down)) / (2 * eps)
        np.testing.assert_allclose(J[:, :, k], fd, atol=1e-7, err_msg=str(dof))


def test_segments_are_named_by_their_proximal_joint(walk_body, walk_angles):
    body = walk_body
    assert {"RightForeArm", "RightArm", "RightUpLeg", "RightLeg"} <= set(body.segments)
    pose = walk_angles.iloc[40]
    joints = body.joint_positions(pose)
    elbow, wrist = joints.loc["RightForeArm"].to_numpy(), joints.loc["RightHand"].to_numpy()
    pts = body.points(pose)[body.point_segments == "RightForeArm"]
    # every forearm sample lies near the elbow-wrist line, within the ellipsoid's reach
    u = (wrist - elbow) / np.linalg.norm(wrist - elbow)
    rel = pts - elbow
    along = rel @ u
    across = np.linalg.norm(rel - np.outer(along, u), axis=1)
    length = np.linalg.norm(wrist - elbow)
    assert along.min() > -0.3 * length and along.max() < 1.3 * length
    assert across.max() < 0.3 * length
    # and only the forearm's and its children's points move with the elbow
    moved = body.jacobian(pose, dofs=[("RightForeArm", "Yrotation")])[:, :, 0]
    moving = set(body.point_segments[np.linalg.norm(moved, axis=1) > 0])
    assert "RightForeArm" in moving and "RightArm" not in moving and "LeftForeArm" not in moving


def test_position_channels_replace_the_offset():
    sk = Skeleton((Joint("Root", None, [5.0, 6.0, 7.0], ("Xposition", "Zrotation")),
                   Joint("Tip", "Root", [1.0, 0.0, 0.0], ("Zrotation",), end_site=[1.0, 0.0, 0.0])))
    body = Body.from_bvh(sk)
    pose = pd.Series({("Root", "Xposition"): 2.0, ("Root", "Zrotation"): 90.0, ("Tip", "Zrotation"): 0.0})
    got = body.joint_positions(pose)
    np.testing.assert_allclose(got.loc["Root"], [2.0, 6.0, 7.0], atol=1e-12)
    np.testing.assert_allclose(got.loc["Tip"], [2.0, 7.0, 7.0], atol=1e-12)
    assert body.rest_pose()[("Root", "Xposition")] == 5.0


def test_built_in_human():
    body = Body.human()
    rest = body.rest_pose()
    pts = body.points(rest)
    assert 1.6 < np.ptp(pts[:, 1]) < 1.95
    assert abs(pts[:, 1].min()) < 0.05  # standing on the ground
    left = body.joint_positions(rest).loc["LeftHand"].to_numpy()
    right = body.joint_positions(rest).loc["RightHand"].to_numpy()
    np.testing.assert_allclose(left * [-1, 1, 1], right)
    # Xrotation is flexion: a negative hip angle brings the knee forward (+z), as in the CMU data
    pose = rest.copy()
    pose[("RightUpLeg", "Xrotation")] = -30.0
    knee = body.joint_positions(pose).loc["RightLeg"]
    assert knee["z"] > 0.1


def test_dof_and_pose_validation():
    body = Body.human()
    with pytest.raises(ArkitValueError, match="unknown joint 'Tail'"):
        body.with_dofs([("Tail", "Xrotation")])
    with pytest.raises(ArkitValueError, match="has no channel 'Xposition'"):
        body.with_dofs([("RightLeg", "Xposition")])
    with pytest.raises(ArkitValueError, match="listed twice"):
        body.with_dofs([("RightLeg", "Xrotation"), ("RightLeg", "Xrotation")])
    partial = body.rest_pose().drop(("RightLeg", "Xrotation"))
    with pytest.raises(ArkitValueError, match="RightLeg"):
        body.points(partial)
    with pytest.raises(ArkitValueError, match="no segments"):
        Body([("Root", None, (0.0, 0.0, 0.0), ("Xrotation",))])


def test_3dsmax_release_names_the_forearm_right_elbow():
    """CMU's 3dsMax release: the forearm is RightElbow and the arms rotate Z, X, Y."""
    import arkit
    from arkit.datasets import data_dir

    angles = arkit.read_bvh(data_dir() / "cmu" / "131_01.bvh").iloc[::200]
    sk = angles.attrs["skeleton"]
    body = Body.from_bvh(sk)
    assert "RightElbow" in body.segments and "RightForeArm" not in body.segments
    assert body.joint_channels[body.names.index("RightElbow")] == ("Zrotation", "Xrotation", "Yrotation")
    for _, pose in angles.iterrows():
        got = body.joint_positions(pose)
        ref = reference_positions(sk, pose)
        for name in ("RightWrist", "LeftAnkle", "Head"):
            np.testing.assert_allclose(got.loc[name].to_numpy(), ref[name], atol=1e-9)


@pytest.mark.parametrize("method", ["surface", "kinematics", "transforms"])
def test_a_pose_vector_of_the_wrong_length_is_refused(method):
    body = Body.human()
    with pytest.raises(ShapeError, match=f"{body.n_channels} entries"):
        getattr(body, method)(np.zeros(3))
    with pytest.raises(ShapeError, match=f"{body.n_channels} entries"):
        body.surface_of(np.zeros(body.n_channels + 1), np.arange(3))


def test_pose_memos_keep_the_poses_used_last():
    """The forward-kinematics and surface memos drop the pose used longest ago: a pose asked for
    again between many others stays memoised (the same read-only arrays come back)."""
    from arkit.tracking.kinematics import FK_MEMO
    from arkit.tracking.surface import SURFACE_MEMO

    body = Body.human()
    q = body.vector(body.rest_pose())
    first_fk, first_surface = body.kinematics(q), body.surface(q)
    for i in range(3 * max(FK_MEMO, SURFACE_MEMO)):
        other = q.copy()
        other[5] += 1.0 + i
        body.surface(other)
        assert body.kinematics(q)[0] is first_fk[0] and body.surface(q)[0] is first_surface[0]
    assert len(body._fk_cache) <= FK_MEMO and len(body._surface_cache) <= SURFACE_MEMO
    for i in range(FK_MEMO + SURFACE_MEMO):  # not used any more: dropped
        other = q.copy()
        other[6] += 1.0 + i
        body.surface(other)
    assert body.surface(q)[0] is not first_surface[0]
    np.testing.assert_array_equal(body.surface(q)[0], first_surface[0])
