import cv2
import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitValueError, DataFormatError, ShapeError
from arkit.tracking import Camera, GradientTracker, Occluder, TrackResult, render_motion
from arkit.tracking.frames import read_frames

LEG = [("RightUpLeg", "Xrotation"), ("RightLeg", "Xrotation")]


@pytest.fixture(scope="module")
def clip(walk_body, walk_angles, side_camera):
    """The first 45 frames (1.5 s) of the looped CMU walk, rendered at 320x240."""
    return render_motion(walk_body, walk_angles.iloc[:45], side_camera)


def rmse(result, truth, dofs):
    err = result.angles[dofs].to_numpy() - truth[dofs].to_numpy()
    return np.sqrt(np.mean(err ** 2, axis=0))


def test_tracks_the_near_leg(walk_body, side_camera, clip):
    tracker = GradientTracker(walk_body, side_camera, dofs=LEG)
    result = tracker.track(clip, clip.angles.iloc[0], known=clip.angles)
    assert isinstance(result, TrackResult)
    assert (rmse(result, clip.angles, LEG) < 1.0).all()
    assert (result.status == "tracked").all().all()
    assert isinstance(result.angles.index, pd.TimedeltaIndex)
    assert result.angles.index[1] - result.angles.index[0] == pd.Timedelta(seconds=1 / 30)
    assert list(result.angles.columns) == LEG
    assert np.isfinite(result.variance.to_numpy()).all() and (result.variance.to_numpy() >= 0).all()
    frame = result.to_frame()
    assert set(frame.columns.get_level_values("field")) == {"angle", "status", "variance"}
    assert "45 frames" in result.summary()


def test_occluded_shin_is_predicted_then_regained(walk_body, walk_angles, side_camera):
    """The shin behind a box for frames 32..37 switches to prediction and comes back after."""
    video = render_motion(walk_body, walk_angles.iloc[:45], side_camera, occluder=Occluder("RightLeg", 32, 38))
    truth = video.angles[("RightLeg", "Xrotation")].to_numpy()
    calls = []

    def oracle(history, horizon):  # an injected predictor: the true future, 1.5 degrees off
        calls.append((len(history), horizon))
        start = len(history)
        future = truth[start:start + horizon] + 1.5
        future = np.r_[future, np.full(horizon - future.size, future[-1])]
        return future[:, None], np.arange(1.0, horizon + 1)[:, None]

    tracker = GradientTracker(walk_body, side_camera, dofs=LEG, predictor=oracle)
    result = tracker.track(video, video.angles.iloc[0], known=video.angles)
    status = result.status[("RightLeg", "Xrotation")]
    predicted = np.flatnonzero(status.to_numpy() == "predicted")
    assert predicted.tolist() == list(range(32, 38))
    assert calls[0][0] == 32  # fitted on the 32 tracked frames
    knee = result.angles[("RightLeg", "Xrotation")].to_numpy()
    np.testing.assert_allclose(knee[32:38], truth[32:38] + 1.5)  # the predictor's values
    np.testing.assert_allclose(result.variance[("RightLeg", "Xrotation")].to_numpy()[32:38], np.arange(1, 7))
    assert (result.status[("RightUpLeg", "Xrotation")] == "tracked").all()
    assert np.abs(knee - truth)[38:].max() < 1.5  # regained as soon as the box is gone
    assert np.isnan(result.support["RightLeg"].iloc[33])  # not solved while hidden


def test_default_predictor_fits_ar_models_on_the_track(walk_body, walk_angles, side_camera):
    video = render_motion(walk_body, walk_angles.iloc[:45], side_camera, occluder=Occluder("RightLeg", 32, 38))
    result = GradientTracker(walk_body, side_camera, dofs=LEG).track(video, video.angles.iloc[0],
                                                                   known=video.angles)
    predicted = np.flatnonzero(result.status[("RightLeg", "Xrotation")].to_numpy() == "predicted")
    assert predicted.tolist() == list(range(32, 38))
    err = np.abs(result.angles[("RightLeg", "Xrotation")] - video.angles[("RightLeg", "Xrotation")]).to_numpy()
    assert err[32:38].max() < 10.0 and err[39:].max() < 1.5


def test_video_file_input(tmp_path, walk_body, side_camera, clip):
    path = tmp_path / "walk.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (320, 240), isColor=False)
    for frame in clip.frames[:12]:
        writer.write(frame)
    writer.release()
    frames, rate = read_frames(path)
    assert frames.shape == (12, 240, 320) and rate == pytest.approx(30.0)
    tracker = GradientTracker(walk_body, side_camera, dofs=LEG)
    result = tracker.track(path, clip.angles.iloc[0], known=clip.angles)
    assert len(result.angles) == 12
    assert (rmse(result, clip.angles.iloc[:12], LEG) < 1.5).all()


def test_bad_input(tmp_path, walk_body, side_camera, clip):
    tracker = GradientTracker(walk_body, side_camera, dofs=LEG)
    initial = clip.angles.iloc[0]
    with pytest.raises(DataFormatError, match="does not exist"):
        tracker.track(tmp_path / "missing.mp4", initial)
    junk = tmp_path / "junk.mp4"
    junk.write_bytes(b"this is not a video" * 100)
    with pytest.raises(DataFormatError, match="junk.mp4"):
        tracker.track(junk, initial)
    with pytest.raises(ShapeError, match="160x120 but the camera was made for 320x240"):
        tracker.track(clip.frames[:3, ::2, ::2], initial)
    with pytest.raises(ArkitValueError, match=r"lacks 1 tracked DOF.*RightLeg"):
        tracker.track(clip.frames[:3], initial.drop(("RightLeg", "Xrotation")))
    with pytest.raises(ArkitValueError, match="neither tracked nor given by known"):
        tracker.track(clip.frames[:3], initial.drop(("LeftArm", "Zrotation")))
    away = Camera.look_at(side_camera.center, 2 * side_camera.center, f=side_camera.f, size=(320, 240))
    with pytest.raises(ArkitValueError, match="no sample point"):
        GradientTracker(walk_body, away, dofs=LEG).track(clip.frames[:3], initial)
    with pytest.raises(ArkitValueError, match="unknown joint"):
        GradientTracker(walk_body, side_camera, dofs=[("Tail", "Xrotation")])


def test_track_video_resizes_and_draws(tmp_path, walk_body, side_camera, clip):
    from arkit.tracking import track_video

    path = tmp_path / "big.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (640, 480), isColor=False)
    for frame in clip.frames[:10]:
        writer.write(cv2.resize(frame, (640, 480), interpolation=cv2.INTER_CUBIC))
    writer.release()
    result = track_video(path, walk_body, side_camera, clip.angles.iloc[0], dofs=LEG, known=clip.angles,
                         overlay_dir=tmp_path / "overlay", overlay_every=4)
    assert len(result.angles) == 10
    assert (rmse(result, clip.angles.iloc[:10], LEG) < 2.0).all()
    written = sorted(p.name for p in (tmp_path / "overlay").glob("*.png"))
    assert written == ["frame_0000.png", "frame_0004.png", "frame_0008.png"]
    wide = Camera(side_camera.f, 239.5, 119.5, R=side_camera.R, t=side_camera.t, size=(480, 240))
    with pytest.raises(ShapeError, match="aspect ratio"):
        track_video(path, walk_body, wide, clip.angles.iloc[0], dofs=LEG)


def test_joint_limits_are_enforced(walk_body, side_camera, clip):
    knee = ("RightLeg", "Xrotation")
    top = float(clip.angles[knee].iloc[:20].max()) - 10.0
    tracker = GradientTracker(walk_body, side_camera, dofs=LEG, limits={knee: (-180.0, top)})
    result = tracker.track(clip.frames[:20], clip.angles.iloc[0], known=clip.angles)
    assert result.angles[knee].max() <= top + 1e-9
    with pytest.raises(ArkitValueError, match="not a tracked DOF"):
        GradientTracker(walk_body, side_camera, dofs=LEG, limits={("LeftArm", "Xrotation"): (0, 1)})
    with pytest.raises(ShapeError, match="one per camera"):
        GradientTracker(walk_body, [side_camera, side_camera], dofs=LEG).track(clip.frames[:3], clip.angles.iloc[0])
