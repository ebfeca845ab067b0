import pandas as pd
import pytest

from arkit import datasets
from arkit.errors import UnknownOptionError


def test_load_bundled_walk():
    frame = datasets.load("cmu_02_01_right_side")
    assert isinstance(frame.index, pd.TimedeltaIndex)
    assert frame.shape == (343, 12)
    assert frame.attrs["frame_rate"] == 120.0
    assert frame.index[1] - frame.index[0] == pd.Timedelta(seconds=1 / 120)


def test_unknown_dataset():
    with pytest.raises(UnknownOptionError, match="unknown dataset"):
        datasets.load("nope")


def test_load_bundled_bvh_and_expmap():
    from arkit import read_bvh, read_expmap

    walk = datasets.load("cmu_02_01")
    assert walk.shape == (343, 96) and walk.attrs["frame_rate"] == 120.0
    pd.testing.assert_frame_equal(walk, read_bvh(datasets.path("cmu_02_01")))
    stop = datasets.load("cmu_131_01")
    assert stop.shape == (994, 96)
    run = datasets.load("cmu_expmap_running_1", drop_tpose=True, euler="ZYX")
    assert run.shape == (167, 117)
    pd.testing.assert_frame_equal(run, read_expmap(datasets.path("cmu_expmap_running_1"),
                                                   drop_tpose=True, euler="ZYX"))
    assert datasets.load("cmu_expmap_walking_1").shape == (344, 117)
    assert {"cmu_02_01", "cmu_131_01", "cmu_expmap_walking_1", "cmu_expmap_running_1",
            "cmu_02_01_right_side"} <= set(datasets.available())
    for name in datasets.available():
        assert datasets.path(name).is_file()


def test_csv_dataset_takes_no_options():
    with pytest.raises(UnknownOptionError, match="takes no options"):
        datasets.load("cmu_02_01_right_side", drop_tpose=True)
