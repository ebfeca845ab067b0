"""The support test on a person who walks out of the model: nothing off the person is tracked (issue 11)."""

import numpy as np
import pytest

from arkit.tracking import Camera, GradientTracker, render_motion
from arkit.tracking.background import BackgroundModel
from arkit.tracking.render import segment_map
from arkit.tracking.silhouette_fit import distance_to_foreground

LEG = [("RightUpLeg", "Xrotation"), ("RightLeg", "Xrotation")]


@pytest.fixture(scope="module")
def walking_away(walk_body, walk_angles):
    """The CMU walk moved forward 0.6 units a frame, and the same walk held where it started."""
    truth = walk_angles.iloc[:36].copy()
    truth[("Hips", "Zposition")] += 0.6 * np.arange(len(truth))
    stuck = truth.copy()
    stuck[("Hips", "Zposition")] = truth[("Hips", "Zposition")].iloc[0]
    camera = Camera.side_view(walk_body, (320, 240), pose=truth)
    return truth, stuck, camera, render_motion(walk_body, truth, camera)


def _overlap(body, camera, truth, model, segment) -> float:
    """The share of the model segment's pixels on the true person (from the renderer's geometry)."""
    s = body.segments.index(segment)
    a = segment_map(body, body.vector(model), camera, camera.size) == s
    b = segment_map(body, body.vector(truth), camera, camera.size) >= 0
    return np.count_nonzero(a & b) / max(np.count_nonzero(a), 1)


def test_a_model_the_person_walked_out_of_is_never_tracked(walk_body, walking_away):
    truth, stuck, camera, video = walking_away
    result = GradientTracker(walk_body, camera, dofs=LEG).track(video, truth.iloc[0], known=stuck)
    model = stuck.copy()
    model[LEG] = result.angles[LEG].to_numpy()  # the tracker's pose: its legs on the stuck root
    checked = tracked = 0
    for dof in LEG:
        status = result.status[dof].to_numpy()
        off = np.array([_overlap(walk_body, camera, truth.iloc[t], model.iloc[t], dof[0]) < 0.2
                        for t in range(len(truth))])
        # the support test judges over a few frames (3): count the frames of runs of 3 or more
        # frames in which the segment is off the person
        for t in range(len(truth)):
            run = off[max(t - 2, 0):t + 3]
            if off[t] and any(run[i:i + 3].all() for i in range(len(run) - 2)):
                checked += 1
                tracked += status[t] == "tracked"
    assert checked >= 20  # the person has left the model for most of the clip
    # not a guarantee: a shin that swings back over the person's legs (where the background is
    # not known yet) can stay tracked for a few frames; measured 0 of 38 frames with the per-frame
    # silhouette test (4 of 43 before it)
    assert tracked <= 0.05 * checked, (tracked, checked)
    assert (result.status.iloc[:3] == "tracked").all().all()  # and was tracked while there


def test_the_person_in_the_model_stays_tracked_with_the_silhouette_step(walk_body, walking_away):
    truth, _, camera, video = walking_away
    result = GradientTracker(walk_body, camera, dofs=LEG).track(video, truth.iloc[0], known=truth)
    err = result.angles[LEG].to_numpy() - truth[LEG].to_numpy()
    assert np.sqrt(np.mean(err ** 2, axis=0)).max() < 1.5
    assert (result.status == "tracked").to_numpy().mean() > 0.9


def test_background_seed_keeps_only_what_the_clip_agrees_on():
    clip = np.full((9, 6, 16), 60.0)  # columns 8-15: background only
    clip[0, :, :2] = 200.0           # someone at the left who walks away after frame 0
    clip[::2, :, 4] = 180.0          # a limb that swings over column 4 in 5 of 9 frames
    clip[:, :, 6] = 120.0            # a person who stays put in column 6
    labels = np.full((6, 16), -1)
    labels[:, :2] = 0                # the model covers the walker ...
    labels[:, 6] = 1                 # ... and the one who stays
    bg = BackgroundModel((6, 16), margin=0)
    bg.seed(clip, labels)
    row = bg.image[0]
    assert row[0] == 60.0 and row[3] == 60.0     # the walker's background, and free background
    assert np.isnan(row[4]) and np.isnan(row[6])  # a half-covered pixel, and a person the clip never left
    frame = clip[1].copy()
    fg = bg.foreground(frame, spread=0)
    assert np.isnan(fg[0, 4]) and fg[0, 0] == 0.0
    frame[:, 1:4] = 200.0           # someone new, three columns wide (specks are removed)
    assert bg.foreground(frame, spread=0)[2, 2] == 1.0


def test_background_learns_the_foreground_slowly():
    bg = BackgroundModel((4, 4), margin=0, rate=0.5, slow=0.01)
    free = np.full((4, 4), -1)
    bg.update(np.full((4, 4), 50.0), free)
    frame = np.full((4, 4), 50.0)
    frame[0, 0] = 250.0              # someone the model does not cover
    frame[1, 1] = 52.0               # noise
    bg.update(frame, free)
    assert bg.image[0, 0] == pytest.approx(52.0)  # 50 + 0.01 * 200
    assert bg.image[1, 1] == pytest.approx(51.0)  # 50 + 0.5 * 2


def test_distance_to_foreground_counts_unknown_as_foreground():
    fg = np.zeros((5, 9))
    fg[:, 0] = 1.0
    fg[:, 8] = np.nan
    D = distance_to_foreground(fg)
    assert D[2, 0, 0] == 0.0 and D[2, 8, 0] == 0.0
    assert D[2, 4, 0] == pytest.approx(4.0, abs=0.1)


def test_correlation_by_segment_matches_numpy():
    from arkit.tracking.background import _ncc_by_segment

    rng = np.random.default_rng(3)
    seg = rng.integers(0, 5, 400)
    a = rng.normal(100, 20, 400)
    b = 0.5 * a + rng.normal(0, 10, 400)
    a[rng.random(400) < 0.1] = np.nan
    b[rng.random(400) < 0.1] = np.nan
    b[seg == 3] = 7.0                 # a constant: no correlation
    seg[:5] = 4                       # segment 4: fewer than min_points (below)
    seg[5:][seg[5:] == 4] = 0
    got = _ncc_by_segment(a, b, seg, 6, 10)
    for s in (0, 1, 2):
        ok = (seg == s) & np.isfinite(a) & np.isfinite(b)
        assert got[s] == pytest.approx(np.corrcoef(a[ok], b[ok])[0, 1], abs=1e-12)
    assert np.isnan(got[3]) and np.isnan(got[4]) and np.isnan(got[5])


def test_background_seed_knows_where_the_model_overhangs_a_person_who_moved():
    clip = np.full((9, 6, 12), 60.0)
    clip[0, :, 2:5] = 200.0          # a walker in columns 2-4 in frame 0 only
    labels = np.full((6, 12), -1)
    labels[:, 2:7] = 0               # the model overhangs her by two columns (5, 6)
    bg = BackgroundModel((6, 12), margin=0)
    bg.seed(clip, labels)
    assert bg.image[0, 5] == 60.0 and bg.image[0, 6] == 60.0  # the median is the background there
    assert bg.image[0, 3] == 60.0                              # and where she was


@pytest.mark.parametrize("name, bad", [("foreground_share", 1.5), ("known_share", -0.1), ("silhouette_gate", 2.0),
                                       ("silhouette_cap", 0.0), ("silhouette_steps", -1), ("foreground_frames", 0)])
def test_foreground_options_are_checked(name, bad):
    from arkit.errors import ArkitValueError
    from arkit.tracking import TrackerOptions

    with pytest.raises(ArkitValueError, match=name):
        TrackerOptions(**{name: bad})
    assert TrackerOptions().replace(**{name: TrackerOptions().__getattribute__(name)}) == TrackerOptions()


def test_person_silhouette_joins_a_speckled_limb_and_not_the_space_between_legs():
    bg = BackgroundModel((40, 40), margin=0)
    bg.update(np.full((40, 40), 50.0), np.full((40, 40), -1))
    frame = np.full((40, 40), 50.0)
    frame[5:35:2, 5:9] = 120.0         # a textured limb: every other row differs from the background
    frame[5:35, 20:24] = 120.0         # two legs 8 px apart, joined at the top
    frame[5:35, 32:36] = 120.0
    frame[5:9, 20:36] = 120.0
    frame[38, 2] = 200.0               # a speck
    out = bg.silhouette(frame)
    assert out[6:34, 6:9].all()        # the limb is whole (an opening first would erase every stripe)
    assert not out[12:34, 25:31].any() # the space between the legs stays open
    assert out[38, 2] == 0.0


def test_background_behind_a_person_who_stood_still_is_learnt_once_he_leaves():
    clip = np.full((41, 6, 12), 60.0)
    clip[:22, :, 6:8] = 150.0        # he stands in columns 6-7 for 22 frames, then walks off the image
    labels = np.full((6, 12), -1)
    labels[:, 6:8] = 0               # the model on him
    bg = BackgroundModel((6, 12), margin=0)
    bg.seed(clip, labels)
    assert np.isnan(bg.image[0, 6])  # the clip's median is him: unknown
    for t in range(1, 41):
        bg.update(clip[t], labels if t < 22 else np.full((6, 12), -1))
        if t < 22 + BackgroundModel.min_free - 1:
            assert np.isnan(bg.image[0, 6]), t  # not learnt from his own pixels, nor too early
    assert bg.image[0, 6] == 60.0 and bg.image[3, 7] == 60.0


def test_a_still_person_the_model_slips_off_is_not_learnt_as_background():
    clip = np.full((41, 6, 12), 60.0)
    clip[:, :, 6:8] = 150.0          # he never moves
    labels = np.full((6, 12), -1)
    labels[:, 6:8] = 0
    bg = BackgroundModel((6, 12), margin=0)
    bg.seed(clip, labels)
    beside = np.full((6, 12), -1)
    beside[:, 9:11] = 0              # the model slipped two columns off him
    for t in range(1, 41):
        bg.update(clip[t], beside)
    assert np.isnan(bg.image[0, 6]) and np.isnan(bg.image[2, 7])  # still unknown, not him


def test_background_seed_asks_each_segment_whether_it_is_in_the_median():
    # a person walking on the spot: the trunk (segment 0, columns 6-7) never moves, the leg joined
    # to it (segment 1, columns 8-12) swings away after frame 0; the model is one connected blob
    clip = np.full((9, 6, 16), 60.0)
    clip[:, :, 6:8] = 150.0           # the trunk, in every frame: the clip's median there
    clip[0, :, 8:13] = 200.0          # the leg, in frame 0 only
    labels = np.full((6, 16), -1)
    labels[:, 6:8] = 0
    labels[:, 8:13] = 1
    bg = BackgroundModel((6, 16), margin=0)
    bg.seed(clip, labels)
    assert np.isnan(bg.image[0, 6]) and np.isnan(bg.image[3, 7])  # the trunk is no background
    assert bg.image[0, 10] == 60.0                                # behind the leg that moved it is


def test_the_recent_frames_are_kept_as_given_not_as_float_copies():
    clip = np.full((9, 6, 12), 60, dtype=np.uint8)
    labels = np.full((6, 12), -1)
    bg = BackgroundModel((6, 12), margin=0)
    bg.seed(clip, labels)
    bg.update(clip[1], labels)
    kept = bg._recent[-1][0]
    assert kept.dtype == np.uint8 and np.shares_memory(kept, clip)  # 4x smaller than a float32 copy, no copy at all
