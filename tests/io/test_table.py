import numpy as np
import pandas as pd
import pytest

from arkit import datasets
from arkit.errors import DataFormatError
from arkit.io import read_angles, read_angles_csv


def test_csv_round_trip(tmp_path):
    frame = datasets.load("cmu_02_01_right_side")
    back = read_angles_csv(datasets.path("cmu_02_01_right_side"))
    pd.testing.assert_frame_equal(back, frame, check_freq=False, check_names=False)


@pytest.mark.parametrize("text,match", [
    ("a,b\n1,2\n3,4\n", "no 'time' column"),
    ("time,a\n0,1\n0.1,x\n0.2,3\n", "non-numeric value 'x' in column 'a', line 3"),
    ("time,a\n0,1\n0.1,2\n0.3,3\n", "not uniform"),
    ("time,a\n0,1\n0,2\n", "not increasing"),
    ("time\n0\n1\n", "no angle columns"),
    ("", "cannot read"),
])
def test_malformed_csv(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(DataFormatError, match=match):
        read_angles(path)


def test_unknown_extension_and_missing_file(tmp_path):
    with pytest.raises(DataFormatError, match="unknown file type"):
        (tmp_path / "x.txt").write_text("1")
        read_angles(tmp_path / "x.txt")
    with pytest.raises(DataFormatError, match="no such file"):
        read_angles(tmp_path / "missing.bvh")


def test_bvh_dispatch():
    frame = read_angles(datasets.path("cmu_02_01"))
    assert isinstance(frame.columns, pd.MultiIndex) and np.isfinite(frame.to_numpy()).all()
