"""Regression tests for bugs of the reliability work whose fix is not an error (see
docs/reliability.md, "Bugs found and fixed"); the errors are in the battery (_battery.py)."""

import numpy as np
import pandas as pd
import pytest

from _watchdog import watchdog  # noqa: F401 (autouse)

from arkit import ARModel, datasets
from arkit.batch import fit_many
from arkit.evaluate import baselines, occlusion_benchmark

WALK = pd.DataFrame({"arm_Xrotation": 20 * np.sin(np.arange(200) / 5), "leg_Xrotation": 30 * np.cos(np.arange(200) / 7),
                     "const_Xrotation": np.ones(200)})


def test_fit_many_takes_one_channel_name_as_a_string():
    """B41: channels='arm' used to be iterated character by character (an empty table)."""
    table = fit_many([WALK], method="burg", channels="arm_Xrotation", n_jobs=1)
    assert table["channel"].tolist() == ["arm_Xrotation"] and table["error"].isna().all()


def test_fit_many_reports_an_absent_channel_and_a_channel_with_nan():
    """B41: an absent channel was skipped and a channel with NaN dropped, without a word."""
    frame = WALK.assign(leg_Xrotation=np.r_[np.nan, WALK["leg_Xrotation"].to_numpy()[1:]])
    table = fit_many([frame], method="burg", channels=["nope", "leg_Xrotation"], n_jobs=1).set_index("channel")
    assert "no channel 'nope'" in table.loc["nope", "error"]
    assert "NaN" in table.loc["leg_Xrotation", "error"]
    default = fit_many([frame], method="burg", n_jobs=1)  # default channels: the varying rotations
    assert set(default["channel"]) == {"arm_Xrotation", "leg_Xrotation"}


def test_fit_many_reports_a_sequence_without_rotation_channels():
    """B53: no rotation channel gave a table without columns, and arkit batch a KeyError."""
    table = fit_many([pd.DataFrame({"a": np.arange(50.0) % 7})], method="burg", n_jobs=1)
    assert len(table) == 1 and "no varying rotation channel" in table.loc[0, "error"]


def test_occlusion_benchmark_takes_a_single_gap():
    """B33: gaps=10 used to raise TypeError (an int is not iterable)."""
    zv = {"zv": lambda w: (baselines.zero_velocity(w.history[w.hidden].to_numpy(), w.steps), None)}
    one = occlusion_benchmark([WALK], {"arm": ["arm_Xrotation"]}, gaps=10, predictors=zv, n_boot=5)
    assert set(one.errors["gap"]) == {10}


def test_read_expmap_takes_a_numpy_frame_rate():
    """B24: frame_rate=np.float32(120) was refused."""
    from arkit.io import read_expmap

    frame = read_expmap(datasets.path("cmu_expmap_running_1"), frame_rate=np.float32(120))
    assert frame.attrs["frame_rate"] == 120.0


def test_an_explosive_model_simulates_while_it_fits_in_float64():
    """B5: the overflow check must not refuse an unstable model whose short path is finite."""
    path = ARModel([1.05], 1.0).simulate(100, seed=0, burn=0)
    assert np.isfinite(path).all() and abs(path[-1]) > 1


def test_a_skeleton_lookup_error_is_still_a_key_error():
    """B26: UnknownNameError is an ArkitValueError and a KeyError (mapping code keeps working)."""
    sk = datasets.load("cmu_02_01").attrs["skeleton"]
    with pytest.raises(KeyError):
        sk["Nope"]
    assert sk.get("Nope") is None if hasattr(sk, "get") else True
