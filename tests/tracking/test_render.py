import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitTypeError, ArkitValueError, ShapeError
from arkit.tracking import Body, Camera, Occluder, render_motion
from arkit.tracking.gradient import sample
from arkit.tracking.render import _world_ellipsoids, ellipse_params, render_pose


@pytest.fixture(scope="module")
def human():
    return Body.human()


@pytest.fixture(scope="module")
def cam(human):
    return Camera.side_view(human, (160, 120))


def test_ellipse_outline_is_the_projected_ellipsoid(human, cam):
    pose = human.rest_pose()
    pose[("RightArm", "Xrotation")] = -40.0
    Rg, pg = human.transforms(pose)
    centres, E = _world_ellipsoids(human, Rg, pg)
    x0, S, valid = ellipse_params(cam, centres, E)
    assert valid.all()
    y = np.random.default_rng(0).normal(size=(40000, 3))
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    for s in range(len(centres)):
        uv = cam.project(centres[s] + y @ E[s].T)
        # the silhouette's extent along x and y is the outline's, and every point lies inside it
        half = np.sqrt(np.diag(S[s]))
        np.testing.assert_allclose(uv.min(axis=0), x0[s] - half, atol=2e-2 * max(half.max(), 1))
        np.testing.assert_allclose(uv.max(axis=0), x0[s] + half, atol=2e-2 * max(half.max(), 1))
        d = uv - x0[s]
        inside = np.einsum("ni,ij,nj->n", d, np.linalg.inv(S[s]), d)
        assert inside.max() < 1.0 + 1e-6


def test_render_motion_output(human, cam):
    angles = pd.DataFrame([human.rest_pose()] * 4, index=pd.timedelta_range(0, periods=4, freq="40ms"))
    video = render_motion(human, angles, cam, (160, 120))
    assert video.frames.shape == (4, 120, 160) and video.frames.dtype == np.uint8
    assert video.frame_rate == pytest.approx(25.0)
    assert list(video.visibility.columns) == list(human.segments)
    assert video.visibility.index.equals(angles.index)
    assert video.visibility["RightUpLeg"].all()
    # the body is drawn: plenty of pixels differ from the background
    empty = render_motion(human, angles.iloc[:1], cam, (160, 120))
    assert empty.frames[0].std() > 10


def test_texture_is_fixed_to_the_surface(human, cam):
    """The grey level of a surface point stays the same when its limb moves (no shading, no noise)."""
    a, b = human.rest_pose(), human.rest_pose()
    b[("RightUpLeg", "Xrotation")] = -12.0
    frames = render_motion(human, pd.DataFrame([a, b]).reset_index(drop=True), cam, (160, 120),
                           noise=0.0, ambient=1.0).frames.astype(np.float32)
    sel = human.point_segments == "RightLeg"
    values = []
    for frame, pose in zip(frames, (a, b)):
        p, n = human.points(pose, normals=True)
        facing = np.einsum("ij,ij->i", n, cam.center - p) > 0.6 * np.linalg.norm(cam.center - p, axis=1)
        values.append((sample(frame[:, :, None], cam.project(p))[0][:, 0], facing & sel))
    both = values[0][1] & values[1][1]
    assert both.sum() > 30
    same = np.corrcoef(values[0][0][both], values[1][0][both])[0, 1]
    # the same image positions in the second frame no longer show those points
    p0 = human.points(a)
    moved = sample(frames[1][:, :, None], cam.project(p0))[0][:, 0]
    stale = np.corrcoef(values[0][0][both], moved[both])[0, 1]
    assert same > 0.9 and stale < same - 0.3


def test_z_buffer_hides_the_far_limb(human, cam):
    """Seen from the right, the left arm is behind the trunk; the right arm in front of it."""
    image, seg, outline = render_pose(human, human.rest_pose(), cam, (160, 120))
    shown = np.bincount(seg[seg >= 0], minlength=len(human.segments))
    far, near = human.segments.index("LeftArm"), human.segments.index("RightArm")
    assert outline[far] > 20 and shown[far] < 0.3 * outline[far]
    assert shown[near] > 0.8 * outline[near]
    video = render_motion(human, pd.DataFrame([human.rest_pose()]), cam, (160, 120))
    assert not video.visibility["LeftArm"].iloc[0] and video.visibility["RightArm"].iloc[0]


def test_occluder_covers_the_segment(human, cam):
    angles = pd.DataFrame([human.rest_pose()] * 4).reset_index(drop=True)
    plain = render_motion(human, angles, cam, (160, 120), noise=0.0)
    hidden = render_motion(human, angles, cam, (160, 120), Occluder("RightForeArm", 1, 3), noise=0.0)
    assert hidden.visibility["RightForeArm"].tolist() == [True, False, False, True]
    np.testing.assert_array_equal(hidden.frames[0], plain.frames[0])
    np.testing.assert_array_equal(hidden.frames[3], plain.frames[3])
    p = human.points(angles.iloc[1])[human.point_segments == "RightForeArm"]
    uv = np.rint(cam.project(p)).astype(int)
    changed = hidden.frames[1][uv[:, 1], uv[:, 0]] != plain.frames[1][uv[:, 1], uv[:, 0]]
    assert changed.mean() > 0.9
    assert (hidden.frames[1] != plain.frames[1]).mean() < 0.1  # only a box


def test_render_errors(human, cam):
    angles = pd.DataFrame([human.rest_pose()])
    with pytest.raises(ArkitValueError, match="not a segment"):
        render_motion(human, angles, cam, (160, 120), Occluder("Tail", 0, 1))
    with pytest.raises(ArkitValueError, match="lacks 1 channel"):
        render_motion(human, angles.drop(columns=[("RightLeg", "Xrotation")]), cam, (160, 120))
    with pytest.raises(ShapeError, match="does not match the camera"):
        render_motion(human, angles, cam, (320, 240))
    with pytest.raises(ArkitValueError, match="stop"):
        Occluder("RightLeg", 5, 5)


def test_segment_map_window_and_visibility_match_the_full_map():
    """A window of the segment map is the full map's pixels, exactly; visibility of a few points
    from that window is the visibility from the full map."""
    from arkit.tracking.render import segment_map
    from arkit.tracking.visibility import visible_points

    body = Body.human()
    cam = Camera.side_view(body, (320, 240))
    rng = np.random.default_rng(7)
    rot = body.channel_is_rotation.copy()
    rot[:3] = False
    for _ in range(25):
        q = body.vector(body.rest_pose())
        q[rot] += rng.normal(scale=25.0, size=rot.sum())
        full = segment_map(body, q, cam, (320, 240))
        for _ in range(4):
            u0, v0 = rng.integers(-10, 300), rng.integers(-10, 220)
            win = (u0, v0, u0 + rng.integers(1, 150), v0 + rng.integers(1, 150))
            part = segment_map(body, q, cam, (320, 240), window=win)
            c0, c1 = np.clip([win[0], win[2]], 0, 320)
            r0, r1 = np.clip([win[1], win[3]], 0, 240)
            np.testing.assert_array_equal(part, full[r0:max(r1, r0), c0:max(c1, c0)])
        some = np.isin(body.point_segments, rng.choice(body.segments, 3, replace=False))
        np.testing.assert_array_equal(visible_points(body, q, cam, (240, 320), candidates=some),
                                      visible_points(body, q, cam, (240, 320), candidates=some, labels=full))


def test_cover_edges_in_the_box_are_the_full_transform():
    """cover_edges(reach=) gives the full map's distances wherever they are up to ``reach`` (inf
    only where they are larger), the exact Euclidean ones (brute force; OpenCV's full transform is
    a float32 step off them on some image sizes)."""
    from arkit.tracking.render import segment_map
    from arkit.tracking.visibility import cover_edges

    body = Body.human()
    rng = np.random.default_rng(11)
    rot = body.channel_is_rotation.copy()
    rot[:3] = False
    for size in ((320, 240), (161, 97)):
        cam = Camera.side_view(body, size)
        for _ in range(8):
            q = body.vector(body.rest_pose())
            q[rot] += rng.normal(scale=30.0, size=rot.sum())
            lab = segment_map(body, q, cam, size)
            reach = rng.choice([0.0, 3.0, 12.0])
            full, box = cover_edges(lab), cover_edges(lab, reach=reach)
            inside = np.isfinite(box)
            assert (lab[~inside] < 0).all() and inside[lab >= 0].all() and (full[~inside] > reach).all()
            np.testing.assert_allclose(box[inside], full[inside], rtol=2e-7, atol=0)
            ey, ex = np.nonzero(full == 0)
            yy, xx = np.nonzero(inside)
            pick = rng.choice(len(yy), 200)
            brute = np.sqrt(((yy[pick, None] - ey) ** 2 + (xx[pick, None] - ex) ** 2).min(axis=1))
            np.testing.assert_array_equal(box[yy[pick], xx[pick]], brute.astype(np.float32))
    assert np.isinf(cover_edges(np.full((4, 5), -1), reach=2.0)).all()


@pytest.mark.parametrize("window, error", [((1, 2, 3), ShapeError), ("abcd", ArkitTypeError),
                                           ((0, 0, 10.5, 10), ArkitValueError),
                                           ((0, 0, np.nan, 10), ArkitValueError)])
def test_segment_map_refuses_a_bad_window(window, error):
    from arkit.tracking.render import segment_map

    body = Body.human()
    cam = Camera.side_view(body, (80, 60))
    with pytest.raises(error, match="window"):
        segment_map(body, body.vector(body.rest_pose()), cam, (80, 60), window=window)
