"""write_angles and read_angles: arkit's frames survive a CSV round trip; plain to_csv() files read."""

import logging

import numpy as np
import pandas as pd
import pytest

from arkit import datasets, read_bvh, read_expmap
from arkit._files import OutputExistsError
from arkit.errors import ArkitTypeError, ArkitValueError, DataFormatError
from arkit.io import read_angles, read_angles_csv, write_angles


def _round_trip(frame, tmp_path):
    path = write_angles(frame, tmp_path / "out.csv")
    return read_angles(path)


def test_bvh_frame_round_trips_with_its_multiindex_nan_and_attrs(tmp_path):
    frame = read_bvh(datasets.path("cmu_02_01"))
    frame.iloc[10:14, 4] = np.nan  # a hidden stretch
    back = _round_trip(frame, tmp_path)
    pd.testing.assert_frame_equal(back, frame, check_freq=False)
    assert back.columns.names == ["joint", "channel"]
    for key in ("frame_rate", "frame_time", "source"):
        assert back.attrs[key] == frame.attrs[key]
    assert "skeleton" not in back.attrs  # not JSON: the skeleton stays in the BVH


def test_expmap_and_bundled_csv_frames_round_trip(tmp_path):
    for frame in (read_expmap(datasets.path("cmu_expmap_walking_1")), datasets.load("cmu_02_01_right_side")):
        frame.attrs["units"] = "degrees"
        back = _round_trip(frame, tmp_path)
        pd.testing.assert_frame_equal(back, frame, check_freq=False)
        assert back.attrs["units"] == "degrees"
        (tmp_path / "out.csv").unlink()


@pytest.mark.parametrize("index", [
    pd.date_range("2021-03-28 01:59:59", periods=300, freq="10ms", tz="Europe/Berlin", name="when"),
    pd.date_range("2021-03-28 01:59:59", periods=300, freq="10ms"),
    pd.RangeIndex(300),
    pd.Index(np.arange(300) * 0.25, name="t"),
])
def test_other_indexes_round_trip(tmp_path, index):
    frame = pd.DataFrame({"a": np.sin(np.arange(300) / 9), "b": np.cos(np.arange(300) / 7)}, index=index)
    frame.attrs["frame_rate"] = 100.0
    pd.testing.assert_frame_equal(_round_trip(frame, tmp_path), frame, check_freq=False, check_index_type="equiv")


def test_refuses_to_overwrite_unless_asked(tmp_path):
    frame = datasets.load("cmu_02_01_right_side")
    path = write_angles(frame, tmp_path / "w.csv")
    before = path.read_bytes()
    with pytest.raises(OutputExistsError, match="overwrite=True"):
        write_angles(frame * 2, path)
    assert path.read_bytes() == before
    write_angles(frame * 2, path, overwrite=True)
    np.testing.assert_allclose(read_angles(path).to_numpy(), frame.to_numpy() * 2)


def test_bad_arguments(tmp_path):
    frame = datasets.load("cmu_02_01_right_side")
    with pytest.raises(ArkitValueError, match=".csv"):
        write_angles(frame, tmp_path / "w.txt")
    with pytest.raises(ArkitTypeError, match="overwrite"):
        write_angles(frame, tmp_path / "w.csv", overwrite="yes")
    with pytest.raises(ArkitTypeError, match="time index"):
        write_angles(frame.set_axis([f"r{i}" for i in range(len(frame))]), tmp_path / "w.csv")
    bad = frame.astype(object)
    bad.iloc[0, 0] = "x"
    with pytest.raises(ArkitTypeError, match="text"):
        write_angles(bad, tmp_path / "w.csv")
    assert not (tmp_path / "w.csv").exists()


def test_plain_to_csv_is_read_and_says_how(tmp_path, caplog):
    frame = datasets.load("cmu_02_01_right_side")
    frame.to_csv(tmp_path / "td.csv")  # the TimedeltaIndex as text
    with caplog.at_level(logging.INFO, logger="arkit.io.table"):
        back = read_angles(tmp_path / "td.csv")
    assert "timedelta" in back.attrs["time_from"] and "timedelta" in caplog.text
    pd.testing.assert_frame_equal(back, frame, check_freq=False, check_exact=False, rtol=1e-12)
    seconds = frame.set_axis(frame.index.total_seconds(), axis=0)
    seconds.to_csv(tmp_path / "s.csv")
    back = read_angles(tmp_path / "s.csv")
    assert "seconds" in back.attrs["time_from"] and back.attrs["frame_rate"] == 120.0
    rows = frame.reset_index(drop=True)
    rows.to_csv(tmp_path / "rows.csv")  # a RangeIndex: row numbers, not times
    back = read_angles(tmp_path / "rows.csv")
    assert "row numbers" in back.attrs["time_from"] and back.index.equals(rows.index)
    timed = read_angles_csv(tmp_path / "rows.csv", frame_rate=120)
    assert timed.attrs["frame_rate"] == 120.0 and timed.index[1] == pd.Timedelta(seconds=1 / 120).round("ns")


@pytest.mark.parametrize("raw", [
    b"\xef\xbb\xbftime,a\n0,1\n0.1,2\n0.2,3\n",  # BOM
    b"\n\n  \ntime,a\n0,1\n0.1,2\n0.2,3\n",  # blank lines before the header
    b"time,a,\n0,1,\n0.1,2,\n0.2,3,\n",  # a trailing comma on every line
    b"# exported by a tool\ntime , a\r\n0, 1\r\n0.1, 2\r\n0.2, 3\r\n",  # comment, spaces, CRLF
    "time,a\n0,1\n0.1,2\n0.2,3\n".encode("utf-16"),
])
def test_csv_encodings_and_whitespace(tmp_path, raw):
    path = tmp_path / "x.csv"
    path.write_bytes(raw)
    frame = read_angles(path)
    assert list(frame.columns) == ["a"] and frame["a"].tolist() == [1.0, 2.0, 3.0]
    assert frame.attrs["frame_rate"] == 10.0


def test_a_trailing_comma_on_some_lines_only_is_still_an_error(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("time,a\n0,1,\n0.1,2\n")
    with pytest.raises(DataFormatError, match="line 2"):
        read_angles(path)


def test_bom_in_expmap_bvh_and_mot(tmp_path):
    bom = b"\xef\xbb\xbf"
    raw = datasets.path("cmu_expmap_walking_1").read_bytes()
    (tmp_path / "e.txt").write_bytes(bom + b"\n" + raw)
    np.testing.assert_array_equal(read_expmap(tmp_path / "e.txt").to_numpy(),
                                  read_expmap(datasets.path("cmu_expmap_walking_1")).to_numpy())
    (tmp_path / "b.bvh").write_bytes(bom + datasets.path("cmu_02_01").read_bytes())
    np.testing.assert_array_equal(read_bvh(tmp_path / "b.bvh").to_numpy(),
                                  read_bvh(datasets.path("cmu_02_01")).to_numpy())
    (tmp_path / "m.mot").write_bytes(bom + b"name\nendheader\ntime a\n0 1\n0.1 2\n0.2 3\n")
    assert read_angles(tmp_path / "m.mot")["a"].tolist() == [1.0, 2.0, 3.0]


def test_a_row_of_empty_fields_is_a_row_not_a_blank_line(tmp_path):
    # found by the CSV fuzzer: ",,," was skipped when counting rows but read by pandas (IndexError)
    path = tmp_path / "x.csv"
    path.write_text("time,a\n0,1\n0.01,2\n,,,\n")
    with pytest.raises(DataFormatError, match="line 4: 4 fields, expected 2"):
        read_angles(path)
    path.write_text("time,a\n0,1\n0.01,2\n,\n")
    with pytest.raises(DataFormatError, match="time column has a non-numeric or missing value at line 4"):
        read_angles(path)
