"""Forecast indexes continue by the sampling interval in absolute time, across DST either way."""

import numpy as np
import pandas as pd
import pytest

from arkit import ARModel, KalmanFilter
from arkit._index import continue_index

ZONES = ["Europe/Berlin", "America/New_York", "Australia/Sydney"]
#: instants (UTC) a few seconds before a daylight-saving change in each zone, each direction
CHANGES = {"Europe/Berlin": ["2021-03-28 00:59:58", "2021-10-31 00:59:58"],
           "America/New_York": ["2021-03-14 06:59:58", "2021-11-07 05:59:58"],
           "Australia/Sydney": ["2021-04-03 15:59:58", "2021-10-02 15:59:58"]}


@pytest.mark.parametrize("zone,start", [(z, s) for z, starts in CHANGES.items() for s in starts])
@pytest.mark.parametrize("step", ["10ms", "1s"])
def test_tz_aware_index_continues_in_absolute_time_across_dst(zone, start, step):
    index = pd.date_range(start, periods=150, freq=step, tz="UTC").tz_convert(zone)
    out = continue_index(index, len(index), 400)
    assert out.tz is not None and str(out.tz) == zone
    expected = pd.date_range(index[-1].tz_convert("UTC"), periods=401, freq=step)[1:]
    np.testing.assert_array_equal(out.tz_convert("UTC").as_unit("ns").asi8, expected.as_unit("ns").asi8)
    # the reference computed independently: UTC seconds advance by exactly one step per entry
    assert set(np.diff(out.as_unit("ns").asi8)) == {pd.Timedelta(step).value}


def test_forecast_across_dst_has_no_nonexistent_time_and_constant_steps():
    y = ARModel([0.6, -0.2], 1.0).simulate(300, seed=0)
    index = pd.date_range("2021-03-28 00:59:58", periods=300, freq="10ms", tz="UTC").tz_convert("Europe/Berlin")
    kf = KalmanFilter(ARModel([0.6, -0.2], 1.0).to_statespace())
    fc = kf.filter(pd.Series(y, index=index)).forecast(300)
    assert fc.index[0] == index[-1] + pd.Timedelta("10ms")
    assert (np.diff(fc.index.as_unit("ns").asi8) == 10_000_000).all()
    assert np.isfinite(fc.conf_int(1e-300).to_numpy()).all()


@pytest.mark.parametrize("index,expected", [
    (pd.period_range("2020-01", periods=3, freq="M"), pd.period_range("2020-04", periods=2, freq="M")),
    (pd.Index([0, 2, 4], dtype="Int64"), pd.Index([6, 8])),
    (pd.Index([0.0, 0.5, 1.0]), pd.Index([1.5, 2.0])),
    (pd.RangeIndex(5), pd.Index([5, 6])),
    (pd.Index(["a", "b", "c"]), pd.RangeIndex(3, 5)),
    (pd.DatetimeIndex(["2021-01-01"]), pd.RangeIndex(1, 3)),
])
def test_other_indexes(index, expected):
    pd.testing.assert_index_equal(continue_index(index, len(index), 2), expected, exact=False)
