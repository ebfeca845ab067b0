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


# -- lens distortion, fx != fy, scaling (issue 11, item 6) ---------------------------------------
import cv2  # noqa: E402

from arkit.errors import ArkitError  # noqa: E402

LENS = dict(f=1681.2, fy=1680.5, cx=533.0, cy=948.1, size=(1088, 1920),
            dist=[-0.046, 0.14, 0.0006, 0.0007, -0.02])


def _lens_camera(**over):
    R = Rotation.from_euler("zyx", [20, -35, 10], degrees=True).as_matrix()
    spec = dict(LENS, R=R, t=[0.2, -0.1, 4.0])
    spec.update(over)
    return Camera(spec.pop("f"), spec.pop("cx"), spec.pop("cy"), **spec)


def _points_in_view(cam, n=200, seed=5):
    """World points whose pinhole images fill the frame (and a margin of 10 % around it)."""
    rng = np.random.default_rng(seed)
    w, h = cam.size
    u, v = rng.uniform(-0.1 * w, 1.1 * w, n), rng.uniform(-0.1 * h, 1.1 * h, n)
    z = rng.uniform(2.0, 8.0, n)
    Xc = np.column_stack([(u - cam.cx) / cam.f * z, (v - cam.cy) / cam.fy * z, z])
    return (Xc - cam.t) @ cam.R  # R^T (Xc - t)


def test_distortion_matches_cv2_projectPoints():
    cam = _lens_camera()
    X = _points_in_view(cam)
    expected, _ = cv2.projectPoints(X, cam.rvec, cam.t, cam.K, cam.dist)
    np.testing.assert_allclose(cam.project(X), expected.reshape(-1, 2), atol=1e-7)


def test_four_coefficients_are_opencv_k1_k2_p1_p2():
    cam = _lens_camera(dist=[0.1, -0.05, 0.002, -0.001])
    X = _points_in_view(cam, 20)
    expected, _ = cv2.projectPoints(X, cam.rvec, cam.t, cam.K, np.array([0.1, -0.05, 0.002, -0.001]))
    np.testing.assert_allclose(cam.project(X), expected.reshape(-1, 2), atol=1e-7)
    assert cam.dist.tolist() == [0.1, -0.05, 0.002, -0.001, 0.0]


def test_zero_distortion_is_the_pinhole():
    assert Camera(100.0, 5.0, 5.0, dist=[0, 0, 0, 0, 0]).dist is None


def test_undistort_points_inverts_the_distortion():
    cam = _lens_camera()
    X = _points_in_view(cam, 50)
    np.testing.assert_allclose(cam.undistort_points(cam.project(X)), cam.pinhole().project(X), atol=1e-5)
    # rays through distorted pixels point back at the world points
    uv = cam.project(X)
    d = cam.rays(uv[:, 0], uv[:, 1])
    towards = X - cam.center
    cos = np.sum(d * towards, axis=1) / np.linalg.norm(d, axis=1) / np.linalg.norm(towards, axis=1)
    np.testing.assert_allclose(cos, 1.0, atol=1e-10)


@pytest.mark.parametrize("dist", [None, [-0.046, 0.14, 0.0006, 0.0007, -0.02], [0.3, -0.2, -0.004, 0.003, 0.05]])
def test_projection_jacobian_with_distortion_matches_finite_differences(dist):
    cam = _lens_camera(dist=dist)
    X = _points_in_view(cam, 40)
    A = cam.projection_jacobian(cam.to_camera(X))
    eps = 1e-6
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps
        fd = (cam.project(X + d) - cam.project(X - d)) / (2 * eps)
        np.testing.assert_allclose(A[:, :, j], fd, rtol=1e-5, atol=1e-4)


def test_eq1_row_with_distortion_predicts_the_image_motion():
    """The tracker's row ``(Ex, Ey) . d(pixel)/dX . v`` (eq. (1)) equals the brightness change of a moving
    point: checked on a linear image, where it is exact up to the second order of the motion."""
    cam = _lens_camera()
    X = _points_in_view(cam, 30, seed=9)
    v = np.random.default_rng(2).normal(size=X.shape) * 1e-4
    gx, gy = 0.7, -1.3  # image I(u, v) = gx u + gy v
    row = np.einsum("k,nkj,nj->n", [gx, gy], cam.projection_jacobian(cam.to_camera(X)), v)
    before, after = cam.project(X), cam.project(X + v)
    change = gx * (after[:, 0] - before[:, 0]) + gy * (after[:, 1] - before[:, 1])
    np.testing.assert_allclose(row, change, rtol=1e-3, atol=1e-7)


def test_points_where_the_polynomial_folds_back_are_not_projected():
    cam = Camera(100.0, 50.0, 50.0, size=(100, 100), dist=[-0.5, 0.0, 0.0, 0.0])  # folds at r^2 = 2/3
    uv = cam.project([[0.1, 0.0, 1.0], [5.0, 0.0, 1.0]])
    assert np.isfinite(uv[0]).all() and np.isnan(uv[1]).all()


def test_distorted_ellipse_outline_follows_the_distorted_points():
    cam = _lens_camera(dist=[-0.2, 0.05, 0.001, 0.0, 0.0])
    Xc = np.array([900.0 - cam.cx, 1700.0 - cam.cy, cam.f]) / cam.f * 5.0  # near a corner, 5 m away
    centre = (Xc - cam.t) @ cam.R
    E = np.eye(3) * 0.03
    x0, S, valid = cam.project_ellipsoids([centre], [E])
    assert valid[0]
    # the silhouette points of a small sphere, distorted, lie on the first-order outline (to a few %)
    pin_x0, pin_S, _ = cam.pinhole().project_ellipsoids([centre], [E])
    lam, vec = np.linalg.eigh(pin_S[0])
    phi = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    rim = pin_x0[0][:, None] + (vec * np.sqrt(lam)) @ np.vstack([np.cos(phi), np.sin(phi)])
    rim_d = cam.project(cam.pinhole().rays(rim[0], rim[1]) * 5.0 + cam.center)  # back on the distorted image
    y = np.linalg.solve(np.linalg.cholesky(S[0]), (rim_d - x0[0]).T)
    np.testing.assert_allclose(np.linalg.norm(y, axis=0), 1.0, atol=0.02)


@pytest.mark.parametrize("factor", [0.5, 0.25, (272, 480), (544, 960)])
def test_scaled_camera_projects_like_the_resized_image(factor):
    cam = _lens_camera()
    small = cam.scaled(factor)
    sx = small.size[0] / cam.size[0]
    sy = small.size[1] / cam.size[1]
    X = _points_in_view(cam, 30)
    expected = (cam.project(X) + 0.5) * [sx, sy] - 0.5
    np.testing.assert_allclose(small.project(X), expected, atol=1e-9)
    np.testing.assert_allclose(small.dist, cam.dist)


def test_scaled_pyramid_convention_is_pyrdown():
    """A bright dot at pixel (2i, 2j) of the full image is at (i, j) after cv2.pyrDown."""
    cam = Camera(300.0, 80.0, 60.0, size=(161, 121), dist=[0.1, 0, 0, 0])
    half = cam.scaled(0.5, pyramid=True)
    image = np.zeros((121, 161), np.float32)
    image[40, 100] = 1.0
    small = cv2.pyrDown(image)
    assert small.shape == (half.size[1], half.size[0])
    assert np.unravel_index(np.argmax(small), small.shape) == (20, 50)
    assert (half.cx, half.cy) == (40.0, 30.0)


def test_scaled_to_another_aspect_ratio_is_an_error():
    with pytest.raises(ShapeError, match="aspect ratio"):
        _lens_camera().scaled((1000, 1000))
    with pytest.raises(ArkitValueError, match="needs a camera with a size"):
        Camera(100.0, 5.0, 5.0).scaled((10, 10))


def test_from_opencv_and_back():
    rvec = np.array([0.3, -0.2, 0.1])
    cam = Camera.from_opencv([[800, 0, 320], [0, 810, 240], [0, 0, 1]], [0.01, 0.02, 0.0, 0.0, 0.0],
                             rvec=rvec, tvec=[0.1, 0.2, 3.0], size=(640, 480))
    np.testing.assert_allclose(cam.rvec, rvec, atol=1e-12)
    np.testing.assert_allclose(cam.R, cv2.Rodrigues(rvec)[0])
    assert (cam.f, cam.fy) == (800.0, 810.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(dist=[0.1, 0.2, 0.3]), "4 or 5 coefficients"),
    (dict(dist=[0.1] * 8), "4 or 5 coefficients"),
    (dict(dist=[0.1, np.nan, 0, 0]), "finite"),
    (dict(fy=-3.0), "positive"),
])
def test_bad_lens_parameters(kwargs, message):
    with pytest.raises(ArkitError, match=message):
        Camera(100.0, 5.0, 5.0, **kwargs)


def test_skewed_K_is_rejected():
    with pytest.raises(ShapeError, match="no skew"):
        Camera.from_opencv([[800, 2.0, 320], [0, 800, 240], [0, 0, 1]])
