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
