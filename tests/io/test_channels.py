"""One channel naming: every spelling names the same column, whatever the frame's own spelling."""

import pandas as pd
import pytest

from arkit import datasets, read_bvh
from arkit.errors import UnknownNameError
from arkit.io import resolve_channel, resolve_channels

SPELLINGS = [("RightArm", "Xrotation"), "RightArm/Xrotation", "RightArm_Xrotation"]


@pytest.fixture(scope="module")
def bvh_columns():
    return read_bvh(datasets.path("cmu_02_01")).columns


@pytest.mark.parametrize("want", SPELLINGS)
def test_every_spelling_names_the_multiindex_column(bvh_columns, want):
    assert resolve_channel(bvh_columns, want) == [("RightArm", "Xrotation")]


@pytest.mark.parametrize("want", SPELLINGS)
@pytest.mark.parametrize("spelling", ["/", "_"])
def test_every_spelling_names_a_flat_column(want, spelling):
    cols = [f"RightArm{spelling}Zrotation", f"RightArm{spelling}Xrotation", f"Hips{spelling}Xposition"]
    assert resolve_channel(cols, want) == [f"RightArm{spelling}Xrotation"]


def test_a_bare_joint_is_its_rotation_channels_in_column_order(bvh_columns):
    assert resolve_channel(bvh_columns, "Hips") == [("Hips", "Zrotation"), ("Hips", "Yrotation"),
                                                    ("Hips", "Xrotation")]
    csv = datasets.load("cmu_02_01_right_side").columns
    assert resolve_channel(csv, "RightUpLeg") == ["RightUpLeg_Zrotation", "RightUpLeg_Yrotation",
                                                  "RightUpLeg_Xrotation"]


def test_joint_names_with_underscores_split_at_the_last_one():
    cols = ["Right_Up_Leg_Xrotation", "Right_Up_Leg_Yrotation"]
    assert resolve_channel(cols, "Right_Up_Leg") == cols
    assert resolve_channel(cols, ("Right_Up_Leg", "Yrotation")) == cols[1:]


def test_resolve_channels_keeps_order_and_drops_repeats(bvh_columns):
    got = resolve_channels(bvh_columns, ["RightArm/Xrotation", "RightArm", ("Hips", "Xposition")])
    assert got == [("RightArm", "Xrotation"), ("RightArm", "Zrotation"), ("RightArm", "Yrotation"),
                   ("Hips", "Xposition")]


@pytest.mark.parametrize("want,close", [("RightArmm", "RightArm"), ("RightArm/Xrot", "RightArm/Xrotation"),
                                        ("rightarm_xrotation", "RightArm/Xrotation")])
def test_unknown_names_suggest_close_matches(bvh_columns, want, close):
    with pytest.raises(UnknownNameError, match="did you mean") as info:
        resolve_channel(bvh_columns, want)
    assert close in str(info.value) and isinstance(info.value, KeyError)


def test_ambiguous_and_position_only_joints_are_errors():
    with pytest.raises(UnknownNameError, match="ambiguous"):
        resolve_channel(["a/Xrotation", "a_Xrotation"], ("a", "Xrotation"))
    with pytest.raises(UnknownNameError, match="no rotation channel"):
        resolve_channel(pd.MultiIndex.from_tuples([("Hips", "Xposition")]), "Hips")


def test_plain_labels_still_work():
    assert resolve_channel(["arm", "leg"], "leg") == ["leg"]
    assert resolve_channel([0, 1, 2], 1) == [1]


def test_occlusion_groups_and_plot_channels_take_every_spelling():
    import matplotlib

    matplotlib.use("Agg")
    import numpy as np

    from arkit import plot, predict_gaps
    from arkit.evaluate import baselines, occlusion_benchmark
    from arkit.evaluate.predictors import inertial

    walk = read_bvh(datasets.path("cmu_02_01")).iloc[::4]
    zv = {"zero velocity": inertial(baselines.zero_velocity)}
    runs = [occlusion_benchmark([walk], {"arm": group}, gaps=(6,), seed_frames=20, step=20, predictors=zv, n_boot=5)
            for group in (["RightArm"], ["RightArm_Zrotation", "RightArm/Yrotation", ("RightArm", "Xrotation")])]
    timing = ["seconds"]  # wall time per window, the one column that differs run to run
    pd.testing.assert_frame_equal(runs[0].errors.drop(columns=timing), runs[1].errors.drop(columns=timing))
    hidden = walk.copy()
    hidden.iloc[40:50, 5] = np.nan
    gp = predict_gaps(hidden[[("Hips", "Zrotation"), ("Hips", "Yrotation")]], max_order=4)
    for name in (("Hips", "Zrotation"), "Hips/Zrotation", "Hips_Zrotation"):
        assert plot.plot_gap_forecast(gp, channel=name).lines
