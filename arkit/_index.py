"""Continuing a time index past its end: the index of a forecast.

A forecast's index continues the input's by the sampling interval. For a tz-aware
``DatetimeIndex`` the step is taken in absolute time: the arithmetic is done on UTC
instants and the result converted back to the zone, so a daylight-saving change in
either direction is a change of UTC offset, not a jump of an hour, and no wall time
is "nonexistent" or "ambiguous" (pandas' errors when wall times are localized).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["continue_index"]


def _int_step(values: np.ndarray) -> float:
    return (values[-1] - values[0]) / (len(values) - 1)


def continue_index(index: pd.Index | None, n: int, steps: int) -> pd.Index:
    """The ``steps`` index values after the end of ``index`` (of length n).

    A time index (datetime, tz-aware or naive; timedelta; period) and a numeric
    one continue with their mean step; anything else (or no index, or a single
    entry) becomes ``RangeIndex(n, n + steps)``.

    Examples
    --------
    >>> continue_index(pd.RangeIndex(10), 10, 3)
    Index([10, 11, 12], dtype='int64')
    >>> list(continue_index(pd.to_timedelta([0, 1, 2], unit="s"), 3, 2).total_seconds())
    [3.0, 4.0]

    Across the end of summer time in Berlin (03:00 CEST is 02:00 CET), ten
    minutes a step:

    >>> idx = pd.date_range("2021-10-31 00:40", periods=2, freq="10min", tz="UTC").tz_convert("Europe/Berlin")
    >>> [str(t) for t in idx]
    ['2021-10-31 02:40:00+02:00', '2021-10-31 02:50:00+02:00']
    >>> [str(t) for t in continue_index(idx, 2, 2)]
    ['2021-10-31 02:00:00+01:00', '2021-10-31 02:10:00+01:00']
    """
    h = np.arange(1, steps + 1)
    if index is None or len(index) == 0:
        return pd.RangeIndex(n, n + steps)
    name = index.name
    if len(index) < 2 and not isinstance(index, pd.RangeIndex):
        return pd.RangeIndex(n, n + steps, name=name)
    if isinstance(index, (pd.DatetimeIndex, pd.TimedeltaIndex)):
        ns = np.asarray(index.as_unit("ns").asi8, dtype=np.int64)  # UTC instants when tz-aware
        values = ns[-1] + np.round(_int_step(ns) * h).astype(np.int64)
        if isinstance(index, pd.TimedeltaIndex):
            return pd.TimedeltaIndex(pd.to_timedelta(values, unit="ns"), name=name)
        if index.tz is None:
            return pd.DatetimeIndex(pd.to_datetime(values, unit="ns"), name=name)
        return pd.DatetimeIndex(pd.to_datetime(values, unit="ns", utc=True), name=name).tz_convert(index.tz)
    if isinstance(index, pd.PeriodIndex):
        ordinals = np.asarray(index.asi8, dtype=np.int64)
        values = ordinals[-1] + np.round(_int_step(ordinals) * h).astype(np.int64)
        return pd.PeriodIndex.from_ordinals(values, freq=index.freq).rename(name)
    dtype = index.dtype
    if pd.api.types.is_numeric_dtype(dtype) and not pd.api.types.is_bool_dtype(dtype) \
            and not isinstance(dtype, pd.CategoricalDtype):
        vals = index.to_numpy(dtype=float)
        step = _int_step(vals) if len(vals) > 1 else 1.0
        if pd.api.types.is_integer_dtype(dtype) and float(step).is_integer():
            return pd.Index(index.to_numpy(dtype=np.int64)[-1] + int(step) * h, name=name)
        return pd.Index(vals[-1] + step * h, name=name)
    return pd.RangeIndex(n, n + steps, name=name)
