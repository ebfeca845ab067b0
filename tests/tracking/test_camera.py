import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from arkit.errors import ArkitValueError, ShapeError
from arkit.tracking import Body, Camera


def test_projection_is_K_R_t():
    R = Rotation.from_euler("xyz", [10, -20, 30], degrees=True).as_matrix()
    t = np.array([0.3, -0.2, 8.0])
    cam = Camera(420.0, 160.0, 118.0, R=R, t=t)
    X = np.random.default_rng(1).normal(size=(20, 3))
    K = np.array([[420.0, 0, 160.0], [0, 420.0, 118.0], [0, 0, 1]])
    h = (K @ (R @ X.T + t[:, None])).T
    expected = h[:, :2] / h[:, 2:]
    np.testing.assert_allclose(cam.project(X), expected, rtol=1e-12)
    uv, z = cam.project(X, depth=True)
    np.testing.assert_allclose(z, (R @ X.T).T[:, 2] + 8.0)
    np.testing.assert_allclose(cam.center, -R.T @ t)


def test_points_behind_the_camera_get_nan():
    cam = Camera(100.0, 50.0, 50.0)
    assert np.isnan(cam.project([[0.0, 0.0, -1.0]])).all()


def test_look_at_orientation():
    cam = Camera.look_at([-10.0, 1.0, 0.0], [0.0, 1.0, 0.0], f=300.0, size=(320, 240))
    np.testing.assert_allclose(cam.center, [-10.0, 1.0, 0.0], atol=1e-12)
    centre, above, ahead = cam.project([[0.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.0, 1.0, 1.0]])
    np.testing.assert_allclose(centre, [159.5, 119.5])
    assert above[1] < centre[1]  # image y points down
    assert ahead[0] > centre[0]  # seen from -x, world +z is to the right
    np.testing.assert_allclose(cam.R @ cam.R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(cam.R) == pytest.approx(1.0)


def test_projection_jacobian_matches_finite_differences():
    R = Rotation.from_euler("zyx", [5, 40, -15], degrees=True).as_matrix()
    cam = Camera(300.0, 10.0, 20.0, R=R, t=[0.1, 0.2, 6.0])
    X = np.random.default_rng(3).normal(size=(5, 3))
    A = cam.projection_jacobian(cam.to_camera(X))
    eps = 1e-6
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps
        fd = (cam.project(X + d) - cam.project(X - d)) / (2 * eps)
        np.testing.assert_allclose(A[:, :, j], fd, rtol=1e-6, atol=1e-6)


def test_scaled_keeps_pixel_centres():
    cam = Camera(200.0, 159.5, 119.5, t=[0, 0, 5.0], size=(320, 240))
    half = cam.scaled(0.5)
    X = np.array([[0.3, -0.4, 1.0]])
    np.testing.assert_allclose(half.project(X), (cam.project(X) + 0.5) * 0.5 - 0.5)
    assert half.size == (160, 120)


def test_side_view_frames_the_body():
    body = Body.human()
    cam = Camera.side_view(body, (320, 240))
    uv = cam.project(body.points(body.rest_pose()))
    assert (uv[:, 0] > 0).all() and (uv[:, 0] < 320).all()
    assert (uv[:, 1] > 0).all() and (uv[:, 1] < 240).all()
    assert np.ptp(uv[:, 1]) > 0.6 * 240
    # from the right: the right hip is nearer than the left one
    _, z = cam.project(body.joint_positions(body.rest_pose()).loc[["RightUpLeg", "LeftUpLeg"]].to_numpy(),
                       depth=True)
    assert z[0] < z[1]


def test_bad_cameras():
    with pytest.raises(ShapeError, match="rotation"):
        Camera(100.0, 0.0, 0.0, R=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ArkitValueError, match="f must be positive"):
        Camera(0.0, 0.0, 0.0)
    with pytest.raises(ShapeError, match="t must have 3"):
        Camera(1.0, 0.0, 0.0, t=[1.0, 2.0])


def test_sphere_outline_radius_is_f_r_over_sqrt_d2_minus_r2():
    """A sphere of radius r at distance d on the optical axis: a circle of radius f tan(asin(r/d))."""
    cam = Camera(300.0, 80.0, 60.0, t=[0.0, 0.0, 0.0])
    r, d = 0.5, 4.0
    x0, S, valid = cam.project_ellipsoids([[0.0, 0.0, d]], [r * np.eye(3)])
    assert valid.all()
    np.testing.assert_allclose(x0[0], [80.0, 60.0], atol=1e-9)
    np.testing.assert_allclose(S[0], (300.0 * r / np.sqrt(d ** 2 - r ** 2)) ** 2 * np.eye(2), rtol=1e-9)
    # behind the camera: not valid
    assert not cam.project_ellipsoids([[0.0, 0.0, -d]], [r * np.eye(3)])[2][0]


def test_body_outlines_are_the_projected_ellipses():
    body = Body.human()
    cam = Camera.side_view(body, (320, 240))
    pose = body.rest_pose()
    pose[("RightArm", "Xrotation")] = -50.0
    table = body.outlines(pose, cam)
    centres, E = body.ellipsoids(pose)
    x0, S, valid = cam.project_ellipsoids(centres, E)
    assert len(table) == valid.sum() == len(body.shapes)
    assert list(table["segment"]) == [body.segments[s] for s in body.shape_segment]
    a = np.radians(table["angle"].to_numpy())
    rot = np.stack([np.stack([np.cos(a), -np.sin(a)], -1), np.stack([np.sin(a), np.cos(a)], -1)], -2)
    D = np.zeros((len(a), 2, 2))
    D[:, 0, 0], D[:, 1, 1] = table["major"] ** 2, table["minor"] ** 2
    np.testing.assert_allclose(rot @ D @ np.transpose(rot, (0, 2, 1)), S, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(table[["u", "v"]].to_numpy(), x0)
    arm = body.outlines(pose, cam, segments=["RightArm"])
    assert arm["segment"].tolist() == ["RightArm"]
    with pytest.raises(ArkitValueError, match="not segments"):
        body.outlines(pose, cam, segments=["Tail"])
    assert body.bones[0] == ("Hips", "LeftUpLeg") and len(body.bones) == len(body.names) - 1
