"""Property: for arbitrary valid pandas input, every public entry point works or raises an arkit error.

The strategy draws frames of 1-3 channels and 2-90 rows in every numeric dtype, nullable and
not (``float64``, ``float32``, ``int64``, ``uint8``, ``bool``, ``Int64``, ``Float64``,
``boolean``, object numbers), with missing values (NaN or ``pd.NA``) where the dtype holds them,
on every kind of index (range, integer, float, nullable ``Int64``, timedelta, naive and tz-aware
datetimes starting near daylight-saving changes, period, text labels) at any step. Every entry
point of _pandas_inputs.ENTRY_POINTS must then either return output that is finite (NaN only
where it carries the input's missing values) or raise an ``ArkitError`` that is a ``ValueError``
or ``TypeError``. Nothing else may escape.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
from _pandas_inputs import ENTRY_POINTS, _RowError
from _watchdog import watchdog  # noqa: F401 (autouse)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arkit.errors import ArkitError

DTYPES = ["float64", "float32", "int64", "uint8", "bool", "Int64", "Float64", "boolean", "object"]
HOLDS_MISSING = {"float64", "float32", "Int64", "Float64", "boolean", "object"}
ZONES = [None, "UTC", "Europe/Berlin", "America/New_York", "Australia/Sydney", "Asia/Kolkata"]
#: starts a few steps before the 2021 changes in the zones above (as naive UTC instants)
STARTS = ["2021-03-28 00:59:50", "2021-10-31 00:59:50", "2021-03-14 06:59:50", "2021-11-07 05:59:50",
          "2021-04-03 15:59:50", "2021-10-02 15:59:50", "2021-06-01 12:00:00"]
STEPS = ["1ms", "10ms", "8333333ns", "1s", "1min", "1h"]


def _column(values: np.ndarray, dtype: str, missing: np.ndarray) -> pd.Series:
    if dtype in ("int64", "uint8", "Int64"):
        values = np.round(values - (values.min() if dtype == "uint8" else 0)).clip(-1e15, 255 if dtype == "uint8" else 1e15)
    if dtype in ("bool", "boolean"):
        values = values > np.median(values)
    if dtype in HOLDS_MISSING and missing.any():
        if dtype in ("Int64", "Float64", "boolean"):
            s = pd.Series(values).astype(dtype)
            s[missing] = pd.NA
            return s
        if dtype == "object":
            return pd.Series([None if m else float(v) for v, m in zip(values, missing)], dtype=object)
        out = values.astype(dtype)
        out[missing] = np.nan
        return pd.Series(out)
    if dtype == "object":
        return pd.Series([float(v) for v in values], dtype=object)
    return pd.Series(values).astype(dtype)


@st.composite
def indexes(draw, n: int) -> pd.Index:
    kind = draw(st.sampled_from(["range", "int", "float", "Int64", "timedelta", "datetime", "period", "labels"]))
    step = draw(st.sampled_from(STEPS))
    if kind == "range":
        return pd.RangeIndex(n)
    if kind == "int":
        return pd.Index(draw(st.integers(-10**6, 10**6)) + draw(st.integers(1, 1000)) * np.arange(n))
    if kind == "float":
        return pd.Index(draw(st.floats(-1e3, 1e3)) + draw(st.floats(1e-3, 10)) * np.arange(n))
    if kind == "Int64":
        return pd.Index(np.arange(n) * draw(st.integers(1, 50)), dtype="Int64")
    if kind == "timedelta":
        return pd.timedelta_range(pd.Timedelta(draw(st.integers(0, 10**6)), unit="ms"), periods=n, freq=step)
    if kind == "datetime":
        zone = draw(st.sampled_from(ZONES))
        index = pd.date_range(draw(st.sampled_from(STARTS)), periods=n, freq=step, tz="UTC")
        return index.tz_convert(zone) if zone is not None else index.tz_localize(None)
    if kind == "period":
        return pd.period_range("2021-03-28", periods=n, freq=draw(st.sampled_from(["s", "min", "h", "D", "M"])))
    return pd.Index([f"row{i}" for i in range(n)])


@st.composite
def frames(draw) -> pd.DataFrame:
    n = draw(st.integers(2, 90))
    k = draw(st.integers(1, 3))
    dtype = draw(st.sampled_from(DTYPES))
    scale = draw(st.sampled_from([1e-3, 1.0, 30.0, 1e4]))
    seed = draw(st.integers(0, 2**16))
    rng = np.random.default_rng(seed)
    values = np.cumsum(rng.standard_normal((n, k)), axis=0) * scale
    if draw(st.integers(0, 9)) == 0:
        values[:, 0] = values[0, 0]  # a constant channel, now and then
    missing = np.zeros((n, k), bool)
    if dtype in HOLDS_MISSING and draw(st.booleans()):
        start = draw(st.integers(0, n - 1))
        missing[start:start + draw(st.integers(1, max(1, n // 3))), draw(st.integers(0, k - 1))] = True
    frame = pd.DataFrame({f"c{j}": _column(values[:, j], dtype, missing[:, j]) for j in range(k)})
    frame.columns = ["a", "b", "c"][:k]
    frame.index = draw(indexes(n))
    return frame


def _check_output(result, carries_nan: bool) -> None:
    arrays = result if isinstance(result, tuple) else (result,)
    for a in arrays:
        a = np.asarray(a, dtype=float)
        assert not np.isinf(a).any(), "infinite output"
        if not carries_nan:
            assert np.isfinite(a).all(), "NaN output"


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                                  HealthCheck.function_scoped_fixture])
@given(frame=frames())
def test_every_entry_point_works_or_raises_an_arkit_error(entry, frame, tmp_path):
    ep = ENTRY_POINTS[entry]
    if "b" not in frame.columns and entry in ("fit_var", "predict_gaps_var"):
        frame = frame.assign(b=np.linspace(0.0, 1.0, len(frame)) ** 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = ep.call(frame, tmp_path)
        except _RowError:
            return  # fit_many reported the source as an error row: an arkit error
        except ArkitError as exc:
            assert isinstance(exc, (ValueError, TypeError))
            return
    _check_output(result, carries_nan=ep.missing != "refuse")
