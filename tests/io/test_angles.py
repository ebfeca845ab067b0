import numpy as np
import pandas as pd
import pytest

from arkit.errors import UnknownNameError

import arkit
from arkit import datasets, read_bvh, resample, unwrap_angles
from arkit.errors import ArkitValueError, NonFiniteError, ShapeError

from _samples import SHARED


def _wrap(x):
    """Into (-180, 180]."""
    return 180.0 - np.mod(180.0 - x, 360.0)


# -- unwrap_angles -----------------------------------------------------------------------------

def test_unwrap_recovers_a_wrapped_ramp():
    true = np.linspace(-300.0, 500.0, 400) + 20 * np.sin(np.linspace(0, 12, 400))
    wrapped = _wrap(true)
    assert np.abs(np.diff(wrapped)).max() > 300  # the wrap makes whole-turn jumps
    got = unwrap_angles(pd.Series(wrapped, name="Zrotation")).to_numpy()
    # the first sample is kept, so the result is the truth shifted by whole turns
    shift = got - true
    np.testing.assert_allclose(shift, shift[0], atol=1e-9)
    assert shift[0] % 360 == pytest.approx(0, abs=1e-9) or shift[0] % 360 == pytest.approx(360, abs=1e-9)


def test_unwrap_leaves_position_channels_and_keeps_pandas():
    index = pd.timedelta_range(0, periods=4, freq="10ms", name="time")
    columns = pd.MultiIndex.from_tuples([("Hips", "Xposition"), ("Hips", "Zrotation")], names=["joint", "channel"])
    frame = pd.DataFrame([[0.0, 170.0], [300.0, -175.0], [-300.0, 175.0], [0.0, -170.0]], index=index, columns=columns)
    frame.attrs["frame_rate"] = 100.0
    out = unwrap_angles(frame)
    assert out.index.equals(index) and out.columns.equals(columns) and out.attrs["frame_rate"] == 100.0
    np.testing.assert_array_equal(out["Hips", "Xposition"], frame["Hips", "Xposition"])
    np.testing.assert_array_equal(out["Hips", "Zrotation"], [170.0, 185.0, 175.0, 190.0])
    # explicit column choice; the input is not modified
    only = unwrap_angles(frame, columns=[("Hips", "Xposition")])
    np.testing.assert_array_equal(only["Hips", "Zrotation"], frame["Hips", "Zrotation"])
    assert frame.iloc[1, 1] == -175.0
    with pytest.raises(UnknownNameError, match="unknown column 'Hips/Yrotation'; did you mean"):
        unwrap_angles(frame, columns=[("Hips", "Yrotation")])
    # every channel spelling, and a joint for its rotation channels
    for name in ("Hips/Zrotation", "Hips_Zrotation", "Hips"):
        np.testing.assert_array_equal(unwrap_angles(frame, columns=name)["Hips", "Zrotation"],
                                      [170.0, 185.0, 175.0, 190.0])


def test_unwrap_skips_nan_and_takes_arrays_and_radians():
    x = np.array([170.0, np.nan, np.nan, -170.0, -160.0])
    np.testing.assert_array_equal(unwrap_angles(x), [170.0, np.nan, np.nan, 190.0, 200.0])
    r = np.array([3.0, -3.0, -2.9])
    np.testing.assert_allclose(unwrap_angles(r, period=2 * np.pi), [3.0, 2 * np.pi - 3.0, 2 * np.pi - 2.9])
    with pytest.raises(NonFiniteError):
        unwrap_angles(np.array([1.0, np.inf]))


def test_unwrap_bundled_131_01():
    frame = read_bvh(datasets.path("cmu_131_01"))
    out = unwrap_angles(frame)
    rot = [c for c in frame.columns if c[1].endswith("rotation")]
    turns = (out[rot] - frame[rot]).to_numpy() / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)  # whole turns only
    assert np.abs(out[rot].diff()).max().max() <= 180.0
    changed = {c for c in rot if not np.array_equal(out[c], frame[c])}
    assert changed and {joint for joint, _ in changed} == {"RThumb"}


BANDAI = sorted(SHARED.glob("bandai_namco/*.bvh")) if SHARED.is_dir() else []


@pytest.mark.skipif(not BANDAI, reason="shared Bandai Namco files not present")
def test_unwrap_removes_the_bandai_jumps():
    with_jumps = 0
    for path in BANDAI:
        frame = read_bvh(path)
        rot = [c for c in frame.columns if c[1].endswith("rotation")]
        steps = frame[rot].diff().abs().to_numpy()[1:]
        with_jumps += bool((steps > 300).any())
        out = unwrap_angles(frame)
        turns = (out[rot] - frame[rot]).to_numpy() / 360.0
        np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
        # after unwrapping every step is real motion: below 60 degrees per frame at 30 fps
        assert np.nanmax(out[rot].diff().abs().to_numpy()) < 60.0, path.name
        pos = [c for c in frame.columns if c[1].endswith("position")]
        pd.testing.assert_frame_equal(out[pos], frame[pos])
    assert with_jumps >= 7  # README: all but one of the shared files have such jumps


# -- resample ----------------------------------------------------------------------------------

def _sines(freqs, fps=120.0, seconds=4.0, offset=0.0):
    t = np.arange(int(seconds * fps)) / fps
    frame = pd.DataFrame({f"{f:g}Hz": offset + np.sin(2 * np.pi * f * t + 0.3) for f in freqs},
                         index=pd.timedelta_range(0, periods=len(t), freq=pd.Timedelta(seconds=1 / fps), name="time"))
    frame.attrs["frame_rate"] = fps
    return frame


def test_resample_keeps_slow_motion_and_removes_aliases():
    frame = _sines([2.0, 20.0], offset=15.0)
    out = resample(frame, 30)
    assert out.shape == (120, 2) and out.attrs["frame_rate"] == 30.0
    assert out.index[1] - out.index[0] == pd.Timedelta(seconds=1 / 30)
    t = out.index.total_seconds().to_numpy()
    inner = slice(10, -10)
    # 2 Hz, well below the new Nyquist (15 Hz): unchanged
    np.testing.assert_allclose(out["2Hz"].to_numpy()[inner], 15 + np.sin(2 * np.pi * 2 * t + 0.3)[inner], atol=2e-3)
    # 20 Hz, above the new Nyquist: plain decimation folds it onto 10 Hz at full amplitude...
    naive = frame["20Hz"].to_numpy()[::4] - 15
    assert np.sqrt(np.mean(naive ** 2)) > 0.6
    # ...the anti-aliasing filter removes it
    assert np.abs(out["20Hz"].to_numpy()[inner] - 15).max() < 0.01
    # the ends do not sag towards zero
    assert np.abs(out["2Hz"].to_numpy() - 15 - np.sin(2 * np.pi * 2 * t + 0.3)).max() < 0.1


def test_resample_up_and_non_integer_ratio():
    frame = _sines([1.0], fps=30.0)
    up = resample(frame, 120)
    t = up.index.total_seconds().to_numpy()
    np.testing.assert_allclose(up.iloc[20:-20, 0], np.sin(2 * np.pi * t + 0.3)[20:-20], atol=5e-3)
    odd = resample(_sines([1.0]), 50)  # 120 -> 50: up 5, down 12
    assert len(odd) == int(np.ceil(480 * 5 / 12)) and odd.attrs["frame_rate"] == 50.0
    same = resample(frame, 30)
    pd.testing.assert_frame_equal(same, frame)


def test_resample_real_walk_keeps_start_attrs_and_columns():
    frame = read_bvh(datasets.path("cmu_02_01"), drop_tpose=True)
    out = resample(unwrap_angles(frame), 30)
    assert out.columns.equals(frame.columns)
    assert out.index[0] == frame.index[0] == pd.Timedelta(seconds=1 / 120)
    assert out.attrs["skeleton"] == frame.attrs["skeleton"]
    assert out.attrs["frame_time"] == pytest.approx(1 / 30)
    assert len(out) == int(np.ceil(342 / 4))
    # hip and knee flexion of a walk live below a few Hz: resampling barely changes them
    for joint in ["RightUpLeg", "LeftUpLeg", "RightLeg", "LeftLeg"]:
        before, after = frame[joint, "Xrotation"].to_numpy(), out[joint, "Xrotation"].to_numpy()
        assert np.abs(after[5:-5] - before[::4][5:-5]).max() < 0.03 * np.ptp(before)


def test_resample_series_array_and_errors():
    frame = _sines([2.0])
    s = resample(frame["2Hz"], 30)
    assert isinstance(s, pd.Series) and s.name == "2Hz" and len(s) == 120
    a = resample(frame["2Hz"].to_numpy(), 30, from_fps=120)
    np.testing.assert_allclose(a, s.to_numpy())
    with pytest.raises(ArkitValueError, match="from_fps is required"):
        resample(frame.to_numpy(), 30)
    bad = frame.copy()
    bad.iloc[3, 0] = np.nan
    with pytest.raises(NonFiniteError):
        resample(bad, 30)
    with pytest.raises(ArkitValueError, match="cannot resample"):
        resample(frame, 30 * np.sqrt(2))
    no_rate = pd.DataFrame({"a": np.arange(5.0)})
    with pytest.raises(ShapeError, match="from_fps"):
        resample(no_rate, 30)
    # the rate may come from the index alone
    frame.attrs.clear()
    assert len(resample(frame, 30)) == 120


def test_exported():
    assert arkit.unwrap_angles is unwrap_angles and arkit.resample is resample
