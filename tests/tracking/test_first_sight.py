"""First sight of a limb that was never seen: the foreground the rest of the model leaves unexplained."""

import numpy as np
import pytest

from arkit.tracking import GradientTracker, render_motion
from arkit.tracking.background import BackgroundModel
from arkit.tracking.first_sight import (first_sight_foreground, hit_rates, median_agreement, pattern_search,
                                        residual_foreground)


def test_residual_foreground_leaves_out_what_other_segments_cover():
    fg = np.array([[1.0, 1.0, 1.0, 0.0, np.nan]])
    labels = np.array([[0, 1, -1, -1, -1]])
    out = residual_foreground(fg, labels, np.array([False, True]))  # segment 1 is the limb looked for
    assert np.isnan(out[0, 0])  # covered by segment 0: cannot tell
    assert out[0, 1:4].tolist() == [1.0, 1.0, 0.0]
    assert np.isnan(out[0, 4])


def test_median_agreement_counts_frames_near_the_median():
    rng = np.random.default_rng(1)
    clip = 100 + rng.normal(0, 1.0, (40, 3, 3))
    clip[:10, 0, 0] = 200.0  # something over this pixel in a quarter of the frames
    share = median_agreement(clip, np.median(clip[np.unique(np.linspace(0, 39, 31).astype(int))], axis=0))
    rows = np.unique(np.linspace(0, 39, 31).astype(int))
    assert share[0, 0] == pytest.approx(np.mean(rows >= 10))
    assert share[1, 1] == 1.0


def test_first_sight_foreground_uses_the_median_only_where_something_passed():
    bg = BackgroundModel((6, 8), margin=0)
    bg.median = np.full((6, 8), 50.0)  # the running background is unknown everywhere
    frame = np.full((6, 8), 50.0)
    frame[2:5, 2:5] = 150.0
    agreement = np.full((6, 8), 0.6)  # something passed over these pixels in 40% of the frames
    agreement[0, :2] = 0.9            # a person who stayed put: the median is the person
    agreement[5, :2] = 0.3            # no majority: the median is no one thing
    out = first_sight_foreground(bg, frame, agreement)
    assert out[3, 3] == 1.0 and out[0, 6] == 0.0
    assert np.isnan(out[0, :2]).all() and np.isnan(out[5, :2]).all()
    assert np.isnan(first_sight_foreground(bg, frame)).all()  # without the agreement: nothing known


def test_pattern_search_finds_the_maximum_of_a_smooth_score_within_bounds():
    target = np.array([12.3, -40.7])
    best, score = pattern_search(lambda x: -float(np.sum((x - target) ** 2)), np.array([0.0, 0.0]), 16.0,
                                 np.array([-90.0, -30.0]), np.array([90.0, 90.0]), min_step=0.25)
    assert best[0] == pytest.approx(12.3, abs=0.25)
    assert best[1] == -30.0  # the bound
    assert score == pytest.approx(-float(np.sum((best - target) ** 2)))


def test_hit_rates_are_clipped_away_from_0_and_1():
    assert hit_rates(np.ones(5), np.zeros(5)) == (0.99, 0.01)
    assert np.isnan(hit_rates(np.array([np.nan]), np.zeros(3))[0])


def test_a_leg_hidden_at_the_first_frame_is_tracked_once_it_comes_into_view(walk_body, walk_angles, side_camera,
                                                                             side_dofs):
    """The walk from a frame where the far thigh is behind the near one: its appearance was never
    seen, and before first sight it stayed predicted (held) for good (13 and 43 degrees over the
    last 20 of 60 frames); now it is found on the foreground once it shows (0.8 and 3.2 degrees)."""
    angles = walk_angles.iloc[25:85]
    video = render_motion(walk_body, angles, side_camera)
    result = GradientTracker(walk_body, side_camera, dofs=side_dofs).track(video, angles.iloc[0], known=angles)
    far = side_dofs[4:]
    assert (result.status[far].iloc[0] == "unobservable").all()
    err = result.angles[far].to_numpy()[-20:] - angles[far].to_numpy()[-20:]
    rmse = np.sqrt(np.mean(err ** 2, axis=0))
    print(f"\nfar hip, knee RMSE over the last 20 frames {np.round(rmse, 2)}")
    assert (rmse <= 5.0).all()
    assert (result.status[far].to_numpy()[-20:] == "tracked").mean() >= 0.8


@pytest.mark.parametrize("step, min_step, high", [(8.0, 0.0, 90.0), (0.0, 1.0, 90.0), (8.0, -1.0, 90.0)])
def test_pattern_search_refuses_settings_under_which_it_would_not_end(step, min_step, high):
    from arkit.errors import ArkitValueError
    from arkit.tracking.first_sight import pattern_search

    with pytest.raises(ArkitValueError, match="step"):
        pattern_search(lambda x: -abs(x[0] - 7.3), np.array([0.0]), step, np.array([-90.0]), np.array([high]),
                       min_step=min_step)
