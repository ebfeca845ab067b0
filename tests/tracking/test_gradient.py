import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitValueError
from arkit.tracking import Body, Camera, render_motion
from arkit.tracking.gradient import ViewTerms, build_pyramid, gauss_newton, robust_weights, sample


@pytest.mark.parametrize("operator", ["scharr", "sobel"])
def test_pyramid_gradients_of_a_plane(operator):
    yy, xx = np.mgrid[0:96, 0:128].astype(np.float32)
    plane = 3.0 * xx - 2.0 * yy + 40.0
    pyr = build_pyramid(plane, Camera(100.0, 63.5, 47.5), levels=3, sigma=1.0, operator=operator)
    for level, image in enumerate(pyr.images):
        h, w = image.shape[:2]
        core = image[6:h - 6, 6:w - 6]
        np.testing.assert_allclose(core[..., 1], 3.0 * 2 ** level, rtol=1e-3)
        np.testing.assert_allclose(core[..., 2], -2.0 * 2 ** level, rtol=1e-3)


def test_pyramid_cameras_follow_pyrdown():
    """A bright dot at the projection of a point stays at its projection on every level."""
    cam = Camera(200.0, 80.0, 60.0, t=[0, 0, 10.0], size=(160, 120))
    X = np.array([[1.3, -0.7, 0.0]])
    u, v = cam.project(X)[0]
    image = np.zeros((120, 160), np.float32)
    yy, xx = np.mgrid[0:120, 0:160]
    image += np.exp(-((xx - u) ** 2 + (yy - v) ** 2) / (2 * 3.0 ** 2)).astype(np.float32)
    pyr = build_pyramid(image, cam, levels=3, sigma=0.0)
    for img, c in zip(pyr.images, pyr.cameras):
        uu, vv = c.project(X)[0]
        I = img[..., 0]
        m = np.unravel_index(np.argmax(I), I.shape)
        win = I[m[0] - 2:m[0] + 3, m[1] - 2:m[1] + 3]
        gy, gx = np.mgrid[-2:3, -2:3]
        cx, cy = m[1] + (win * gx).sum() / win.sum(), m[0] + (win * gy).sum() / win.sum()
        assert abs(cx - uu) < 0.15 and abs(cy - vv) < 0.15


def test_sample_is_bilinear():
    yy, xx = np.mgrid[0:20, 0:30].astype(np.float32)
    image = (2.0 * xx + 5.0 * yy)[:, :, None]
    uv = np.array([[3.25, 4.5], [0.0, 0.0], [29.0, 19.0], [-1.0, 3.0]])
    vals, inside = sample(image, uv)
    np.testing.assert_allclose(vals[:3, 0], 2.0 * uv[:3, 0] + 5.0 * uv[:3, 1], rtol=1e-5)
    assert inside.tolist() == [True, True, True, False]


def test_robust_weights():
    r = np.array([0.0, 1.0, -3.0, 10.0])
    w, s = robust_weights(r, "huber", scale=2.0)
    np.testing.assert_allclose(w, [1.0, 1.0, 1.345 * 2 / 3, 1.345 * 2 / 10])
    w, s = robust_weights(r, "tukey", scale=1.0)
    c = 4.685
    np.testing.assert_allclose(w, [1.0, (1 - (1 / c) ** 2) ** 2, (1 - (3 / c) ** 2) ** 2, 0.0])
    _, s = robust_weights(np.array([1.0, -1.0, 2.0, -2.0, 100.0]))
    assert s == pytest.approx(1.4826 * 2.0)


def two_frames(body, cam, dof, delta, size):
    a = body.rest_pose()
    a[("RightArm", "Xrotation")] = -25.0
    b = a.copy()
    b[dof] += delta
    video = render_motion(body, pd.DataFrame([a, b]).reset_index(drop=True), cam, size, noise=0.5, ambient=1.0)
    return video, body.vector(a), body.vector(b)


def views_for(body, cams, videos, qa, levels=3):
    views = []
    for cam, video in zip(cams, videos):
        pyr0 = build_pyramid(video.frames[0], cam, levels)
        pyr1 = build_pyramid(video.frames[1], cam, levels)
        p, n = body.points(qa, normals=True)
        facing = np.einsum("ij,ij->i", n, cam.center - p) > 0.3 * np.linalg.norm(cam.center - p, axis=1)
        idx = np.flatnonzero(facing & np.isin(body.point_segments, ["RightLeg", "RightFoot"]))
        template = np.column_stack([sample(img, c.project(p[idx]))[0][:, 0]
                                    for img, c in zip(pyr0.images, pyr0.cameras)])
        views.append(ViewTerms(pyr1, idx, [template], [1.0], radius=body.shape_radius[body.point_shape[idx]]))
    return views


def test_gauss_newton_recovers_a_known_rotation():
    body = Body.human()
    cam = Camera.side_view(body, (240, 180))
    dof = ("RightLeg", "Xrotation")
    video, qa, qb = two_frames(body, cam, dof, 6.0, (240, 180))
    views = views_for(body, [cam], [video], qa)
    k = body.channels.index(dof)
    result = gauss_newton(body, qa, [k], views)
    assert result.q[k] - qa[k] == pytest.approx(6.0, abs=0.3)
    assert result.hessian.shape == (1, 1) and result.hessian[0, 0] > 0


def test_rows_of_two_cameras_stack():
    body = Body.human()
    side = Camera.side_view(body, (240, 180))
    front = Camera.look_at([-2.0, 1.0, 3.5], [0.0, 0.9, 0.0], f=300.0, size=(240, 180))
    dof = ("RightLeg", "Xrotation")
    videos, qa = [], None
    for c in (side, front):
        video, qa, qb = two_frames(body, c, dof, 5.0, (240, 180))
        videos.append(video)
    k = body.channels.index(dof)
    both = gauss_newton(body, qa, [k], views_for(body, [side, front], videos, qa))
    one = gauss_newton(body, qa, [k], views_for(body, [side], videos[:1], qa))
    assert both.q[k] - qa[k] == pytest.approx(5.0, abs=0.3)
    assert np.trace(both.hessian) > np.trace(one.hessian)  # the second view adds information
    assert len(both.residuals) == 2


def test_gauss_newton_needs_a_dof():
    body = Body.human()
    with pytest.raises(ArkitValueError, match="at least one"):
        gauss_newton(body, body.vector(body.rest_pose()), [], [])


def test_sample_at_no_points_gives_no_samples():
    """A segment with no visible point samples nothing (OpenCV's remap refuses an empty map)."""
    image = np.zeros((12, 16, 3), np.float32)
    values, inside = sample(image, np.zeros((0, 2)))
    assert values.shape == (0, 3) and inside.shape == (0,)


@pytest.mark.parametrize("dist", [None, [-0.28, 0.09, 0.002, -0.003, 0.02]])
def test_rows_follow_the_lens(dist):
    """Eq. (1) rows for a camera with lens distortion (and fy != fx): the points are sampled at
    cv2.projectPoints' pixels, and each row is the image gradient times the derivative of those
    pixels by the DOF (central differences of cv2.projectPoints), through the distortion."""
    import cv2

    from arkit.tracking.gradient import Pyramid, _project_rows

    body = Body.human()
    q = body.vector(body.rest_pose())
    for dof, value in ((("RightLeg", "Xrotation"), 40.0), (("RightUpLeg", "Xrotation"), -30.0),
                       (("RightArm", "Zrotation"), 25.0), (("RightForeArm", "Xrotation"), -50.0)):
        q[body.channel_index(dof)] = value
    side = Camera.side_view(body, (320, 240), side="right")
    cam = Camera(side.f * 1.3, 150.0, 128.0, R=side.R, t=side.t, size=(320, 240), fy=side.f * 1.36, dist=dist)
    dofs = [("RightLeg", "Xrotation"), ("RightUpLeg", "Xrotation"), ("RightArm", "Zrotation"),
            ("Hips", "Xposition"), ("Hips", "Yrotation")]
    ids = body.channel_ids(dofs)
    # a plane I = a u + b v + c: a sample gives the pixel it was taken at, and (Ex, Ey) = (a, b)
    a, b, c = 0.7, -0.4, 120.0
    yy, xx = np.mgrid[0:240, 0:320].astype(np.float64)
    image = np.dstack([a * xx + b * yy + c, np.full_like(xx, a), np.full_like(xx, b)]).astype(np.float32)

    def pixels(qq):
        P = body.points(qq)[idx]
        return cv2.projectPoints(P, cam.rvec, cam.t, cam.K, cam.dist)[0].reshape(-1, 2) if dist else \
            cv2.projectPoints(P, cam.rvec, cam.t, cam.K, None)[0].reshape(-1, 2)

    idx = np.arange(len(body.local_points))
    uv = pixels(q)
    idx = idx[(uv[:, 0] > 2) & (uv[:, 0] < 317) & (uv[:, 1] > 2) & (uv[:, 1] < 237)]
    uv = uv[(uv[:, 0] > 2) & (uv[:, 0] < 317) & (uv[:, 1] > 2) & (uv[:, 1] < 237)]
    assert len(idx) > 500
    view = ViewTerms(Pyramid([image], [cam]), idx)
    vals, ok, G = _project_rows(body, q, ids, view, 0, True)
    assert ok.all()
    np.testing.assert_allclose(vals[:, 0], a * uv[:, 0] + b * uv[:, 1] + c, atol=0.01)  # float32 image
    for k, i in enumerate(ids):
        step = 1e-3 if body.channel_is_rotation[i] else 1e-5
        qp, qm = q.copy(), q.copy()
        qp[i] += step
        qm[i] -= step
        d = (pixels(qp) - pixels(qm)) / (2 * step)
        expected = a * d[:, 0] + b * d[:, 1]
        assert np.abs(expected).max() > 0.1  # the DOF moves these points
        np.testing.assert_allclose(G[:, k], expected, rtol=1e-5, atol=1e-5 * np.abs(expected).max())


def test_a_replaced_field_of_a_solved_view_is_used():
    """A view keeps what does not depend on the pose between solves; replacing a field must not
    leave the old one in use (the solve equals one on a fresh view with the new field)."""
    body = Body.human()
    cam = Camera.side_view(body, (240, 180))
    dof = ("RightLeg", "Xrotation")
    video, qa, _ = two_frames(body, cam, dof, 6.0, (240, 180))
    k = body.channels.index(dof)
    view = views_for(body, [cam], [video], qa)[0]
    blank = np.full_like(view.templates[0], 200.0)  # a template that pulls toward another grey level
    view.templates = [view.templates[0], blank]
    view.template_weights = [1.0, 0.0]
    first = gauss_newton(body, qa, [k], [view])
    view.template_weights = [0.2, 1.0]  # replaced after a solve
    again = gauss_newton(body, qa, [k], [view])
    fresh_view = views_for(body, [cam], [video], qa)[0]
    fresh_view.templates, fresh_view.template_weights = [fresh_view.templates[0], blank], [0.2, 1.0]
    fresh = gauss_newton(body, qa, [k], [fresh_view])
    np.testing.assert_allclose(again.q, fresh.q, rtol=0, atol=1e-12)
    assert abs(again.q[k] - first.q[k]) > 1e-6  # the weights did change the solve


def test_points_ruled_out_on_a_level_give_no_rows_there():
    """A level's normal equations over a view whose start levels (or cover edges) rule out some
    points equal those of a view that holds only the other points: the ruled-out points are
    left out of that level's projection, and every other point's rows are the same."""
    from arkit.tracking.gradient import _normal_equations

    body = Body.human()
    cam = Camera.side_view(body, (240, 180))
    video, qa, _ = two_frames(body, cam, ("RightLeg", "Xrotation"), 6.0, (240, 180))
    view = views_for(body, [cam], [video], qa)[0]
    n = len(view.points)
    start = np.where(np.arange(n) % 3 == 0, 0, 2)  # a third of the points only on level 0
    edge = np.where(np.arange(n) % 5 == 0, 1.0, 50.0)  # a fifth next to a cover edge
    masked = ViewTerms(view.pyramid, view.points, view.templates, view.template_weights, radius=view.radius,
                       start_level=start, edge_distance=edge)
    ids = body.channel_ids([("RightLeg", "Xrotation"), ("RightUpLeg", "Xrotation"), ("Hips", "Zposition")])
    for level in (0, 1, 2):
        keep = (level <= start) & ((level == 0) | (edge >= 1.5 * 2.0 ** level))
        alone = ViewTerms(view.pyramid, view.points[keep], [t[keep] for t in view.templates],
                          view.template_weights, radius=view.radius[keep])
        H, g, s = _normal_equations(body, qa, ids, [masked], level, "huber", 1.0, 2.0)
        H2, g2, s2 = _normal_equations(body, qa, ids, [alone], level, "huber", 1.0, 2.0)
        assert 0 < keep.sum() < n or (level == 0 and keep.all())
        np.testing.assert_array_equal(H, H2)
        np.testing.assert_array_equal(g, g2)
        assert s == s2
    none = ViewTerms(view.pyramid, view.points, view.templates, view.template_weights, start_level=np.zeros(n, int))
    assert _normal_equations(body, qa, ids, [none], 1, "huber", 1.0, 2.0)[0] is None  # no point on level 1


def test_jacobian_rows_with_a_kept_mask():
    """``jacobian_rows(..., moved=)`` with the caller's mask gives the rows it computes itself."""
    body = Body.human()
    q = body.vector(body.rest_pose())
    q[body.channel_index(("RightLeg", "Xrotation"))] = 30.0
    Rg, pg, axes = body.kinematics(q)
    idx = np.arange(0, len(body.local_points), 7)
    p = body.point_positions(Rg, pg, idx)
    w = np.random.default_rng(3).normal(size=(len(idx), 3))
    ids = body.channel_ids([("RightLeg", "Xrotation"), ("Hips", "Xposition"), ("LeftArm", "Zrotation")])
    moved = body.descendants[body.channel_joint[ids]][:, body.point_joint[idx]].T
    rows = body.jacobian_rows(w, p, idx, pg, axes, ids, moved=moved)
    np.testing.assert_array_equal(rows, body.jacobian_rows(w, p, idx, pg, axes, ids))
    J = body.jacobian(q, dofs=[body.channels[i] for i in ids])[idx]  # (n, 3, K), eq. (3)
    np.testing.assert_allclose(rows, np.einsum("ni,nik->nk", w, J), atol=1e-12)
