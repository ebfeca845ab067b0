"""Preparing joint-angle series for modelling: unwrapping Euler angles and resampling.

Fit AR and Kalman models on unwrapped angles. An Euler channel that crosses +-180 degrees jumps
by a whole turn between two frames (CMU ``131_*`` and most Bandai Namco files do); such a jump is
no motion, but an AR model fitted across it sees a huge step, and a prediction through a gap
that straddles it is meaningless. :func:`unwrap_angles` removes the jumps; do it before
:func:`resample`, whose low-pass filter would smear a jump over several frames.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pandas as pd

from .._validate import as_frame_2d, check_finite, check_index, check_positive
from ..errors import ArkitValueError, InsufficientDataError, ShapeError
from .bvh import frame_rate_from_time
from .channels import resolve_channels

__all__ = ["unwrap_angles", "resample", "frame_rate_of"]


def _is_position(label) -> bool:
    last = label[-1] if isinstance(label, tuple) else label
    return isinstance(last, str) and "position" in last.lower()


def unwrap_angles(frame, *, columns=None, period: float = 360.0):
    """Remove the whole-turn jumps of Euler-angle channels.

    Wherever an angle changes by more than half a turn from one valid sample to the next, a
    multiple of ``period`` is added to it and to every later sample, so that the step becomes
    the short way round (:func:`numpy.unwrap`). The first sample is kept as it is, so values may
    leave +-180 degrees; nothing else changes. NaN entries (hidden frames) stay NaN and are
    skipped: the step is taken between the valid samples on either side.

    Parameters
    ----------
    frame : DataFrame, Series or array_like
        Angles over time, one column per channel.
    columns : label or list of labels, optional
        The columns to unwrap, named in any form :func:`arkit.io.resolve_channel` accepts
        (``("RightArm", "Xrotation")``, ``"RightArm/Xrotation"``, ``"RightArm_Xrotation"``,
        or a joint for its rotation channels). By default every column except position channels (those whose
        label, or last label level, contains "position", such as ``("Hips", "Xposition")``).
    period : float
        One turn in the data's units: 360 for degrees (BVH), ``2 * np.pi`` for radians.

    Returns
    -------
    DataFrame, Series or ndarray
        Same type, shape, index and ``attrs`` as the input.

    Examples
    --------
    >>> s = pd.Series([170.0, 179.0, -172.0, -165.0], name="Zrotation")
    >>> unwrap_angles(s).tolist()
    [170.0, 179.0, 188.0, 195.0]
    """
    period = check_positive(period, "period", strict=True)
    values, pandas_frame = as_frame_2d(frame, "frame", allow_nan=True)
    values = values.astype(float, copy=True)
    if pandas_frame is not None:
        labels = list(pandas_frame.columns)
        if columns is None:
            chosen = [k for k, label in enumerate(labels) if not _is_position(label)]
        else:
            wanted = set(resolve_channels(labels, columns, name="columns"))
            chosen = [k for k, label in enumerate(labels) if label in wanted]
    else:
        chosen = list(range(values.shape[1])) if columns is None else (
            [columns] if isinstance(columns, (int, np.integer)) else list(columns))
        width = values.shape[1]
        for c in chosen:
            if isinstance(c, (bool, np.bool_)) or not isinstance(c, (int, np.integer)) or not -width <= c < width:
                raise ShapeError(f"columns: {c!r} is not a column position of an array with {width} "
                                 "column(s); arrays take integer positions, DataFrames their labels")
    for k in chosen:
        x = values[:, k]
        ok = ~np.isnan(x)
        x[ok] = np.unwrap(x[ok], period=period)
    return _like(frame, values)


def _like(template, values: np.ndarray):
    if isinstance(template, pd.DataFrame):
        out = pd.DataFrame(values, index=template.index, columns=template.columns)
    elif isinstance(template, pd.Series):
        out = pd.Series(values[:, 0], index=template.index, name=template.name)
    else:
        return values[:, 0] if np.ndim(template) == 1 else values
    out.attrs.update(template.attrs)
    return out


def frame_rate_of(frame) -> float:
    """A frame's rate in frames per second: ``attrs["frame_rate"]``, else its time index.

    A rate from the index is snapped to a whole number when within 0.01% of one.

    Examples
    --------
    >>> f = pd.DataFrame({"a": range(4)}, index=pd.timedelta_range(0, periods=4, freq="20ms"))
    >>> frame_rate_of(f)
    50.0
    """
    rate = getattr(frame, "attrs", {}).get("frame_rate")
    if rate is not None:
        return check_positive(rate, 'attrs["frame_rate"]', strict=True)
    index = getattr(frame, "index", None)
    if isinstance(index, (pd.TimedeltaIndex, pd.DatetimeIndex)) and len(index) >= 2:
        check_index(index, "frame")
        step = (index[-1] - index[0]).total_seconds() / (len(index) - 1)
        return frame_rate_from_time(step)  # nanosecond steps: 1/120 s is stored as 8333333 ns
    raise ShapeError("frame has no attrs['frame_rate'] and no time index; pass from_fps")


def resample(frame, fps: float, *, from_fps: float | None = None):
    """Change the frame rate with an anti-aliasing, zero-phase polyphase filter.

    The series is upsampled by ``up``, low-pass filtered below the lower of the two Nyquist
    frequencies and downsampled by ``down``, where ``up / down = fps / from_fps``
    (:func:`scipy.signal.resample_poly`: a Kaiser-windowed FIR, zero phase, so nothing is
    delayed). Beyond its ends the series is taken to continue the straight line through its first
    and last samples (``padtype="line"``), so the ends of a series with a nonzero mean do not
    sag towards zero. From 120 to 30 fps, motion below about 12 Hz passes unchanged and motion
    above 15 Hz, which decimation alone would fold onto slower motion, is removed.

    Unwrap Euler channels first (:func:`unwrap_angles`).

    Parameters
    ----------
    frame : DataFrame, Series or array_like
        Complete series (no NaN), one column per channel.
    fps : float
        The new frame rate.
    from_fps : float, optional
        The current rate. By default ``frame.attrs["frame_rate"]``, else the time index.
        Required for arrays.

    Returns
    -------
    DataFrame, Series or ndarray
        Pandas input keeps its columns and ``attrs`` (``frame_rate`` and, if present,
        ``frame_time`` updated) on a new ``TimedeltaIndex`` at the new rate, starting where the
        old one started; sample ``k`` is at ``start + k / fps``. There are
        ``ceil(n * up / down)`` samples.

    Examples
    --------
    >>> t = np.arange(240) / 120
    >>> f = pd.DataFrame({"a": np.sin(2 * np.pi * t)},
    ...                  index=pd.to_timedelta(t, unit="s")).rename_axis("time")
    >>> f.attrs["frame_rate"] = 120.0
    >>> g = resample(f, 30)
    >>> g.shape, g.attrs["frame_rate"]
    ((60, 1), 30.0)
    """
    fps = check_positive(fps, "fps", strict=True)
    if from_fps is None:
        if not isinstance(frame, (pd.Series, pd.DataFrame)):
            raise ArkitValueError("from_fps is required when frame is not a pandas object")
        old = frame_rate_of(frame)
    else:
        old = check_positive(from_fps, "from_fps", strict=True)
    values, pandas_frame = as_frame_2d(frame, "frame")
    n = len(values)
    if n < 2:
        raise InsufficientDataError(f"frame needs at least 2 samples to resample, got {n}")
    ratio = Fraction(fps / old).limit_denominator(1000)
    if abs(float(ratio) - fps / old) > 1e-9 * fps / old or ratio.numerator > 1000:
        raise ArkitValueError(f"cannot resample from {old:g} to {fps:g} fps: the ratio is not "
                              "a fraction with numerator and denominator up to 1000")
    up, down = ratio.numerator, ratio.denominator
    from scipy import signal  # lazy: scipy.signal costs ~1 s of `import arkit`

    out = values.copy() if up == down else signal.resample_poly(values, up, down, axis=0, padtype="line")
    check_finite(out, "resampled frame")
    if not isinstance(frame, (pd.Series, pd.DataFrame)):
        return out[:, 0] if np.ndim(frame) == 1 else out
    old_index, step = frame.index, pd.Timedelta(seconds=1 / fps)
    if isinstance(old_index, pd.DatetimeIndex):
        index = pd.date_range(old_index[0], periods=len(out), freq=step, name=old_index.name)
    elif isinstance(old_index, pd.TimedeltaIndex):
        index = pd.timedelta_range(old_index[0], periods=len(out), freq=step, name=old_index.name)
    else:
        index = pd.timedelta_range(0, periods=len(out), freq=step, name="time")
    if isinstance(frame, pd.DataFrame):
        result = pd.DataFrame(out, index=index, columns=frame.columns)
    else:
        result = pd.Series(out[:, 0], index=index, name=frame.name)
    result.attrs.update(frame.attrs)
    result.attrs["frame_rate"] = fps
    if "frame_time" in result.attrs:
        result.attrs["frame_time"] = 1.0 / fps
    return result
