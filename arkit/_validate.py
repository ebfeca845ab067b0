"""Input checks, in one place.

Every public entry point validates through these helpers so that bad input
always gets the same kind of error, naming the argument and the problem.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from .errors import (
    ArkitTypeError,
    ArkitValueError,
    ConstantSeriesError,
    DataFormatError,
    InsufficientDataError,
    NonFiniteError,
    OrderError,
    ShapeError,
    UnknownOptionError,
)


#: The largest magnitude arkit accepts in data: the square root of the largest float64, so that
#: squares, variances and sums of squares of the data stay representable.
MAX_MAGNITUDE = float(np.sqrt(np.finfo(float).max))

_TEXT_HINT = "arkit never parses text as numbers: convert it first, e.g. with pd.to_numeric"


def _text_error(where: str, example, position) -> ArkitTypeError:
    return ArkitTypeError(f"{where} must be numeric, but holds text ({example!r} at {position}); {_TEXT_HINT}")


def _is_number_type(t: type) -> bool:
    return issubclass(t, numbers.Real) and not issubclass(t, (np.datetime64, np.timedelta64))


def _object_values(arr: np.ndarray, where: str) -> np.ndarray:
    """An object array of numbers and missing values (None, NaN, pd.NA) as float64; text is refused."""
    flat = arr.ravel()
    missing = np.asarray(pd.isna(flat), dtype=bool) if flat.size else np.zeros(0, bool)
    if not all(_is_number_type(t) for t in set(map(type, flat[~missing]))):
        for i, v in enumerate(flat):
            if missing[i] or _is_number_type(type(v)):
                continue
            pos = np.unravel_index(i, arr.shape)
            pos = int(pos[0]) if len(pos) == 1 else tuple(int(k) for k in pos)
            if isinstance(v, (str, bytes)):
                raise _text_error(where, v, f"position {pos}")
            if isinstance(v, numbers.Complex):
                raise ArkitTypeError(f"{where} must be real-valued, got complex data ({v!r} at position {pos})")
            raise ArkitTypeError(f"{where} must be numeric, got non-numeric objects ({type(v).__name__} "
                                 f"{v!r} at position {pos})")
    out = np.full(arr.shape, np.nan)
    try:
        out.reshape(-1)[~missing] = np.asarray(flat[~missing], dtype=float) if (~missing).any() else []
    except OverflowError:
        raise ArkitValueError(f"{where} holds an integer too large for float64") from None
    return out


def _column_values(col: pd.Series, where: str) -> np.ndarray:
    """One pandas column as float64, by its dtype (the one rule, see :func:`as_numeric`)."""
    dtype = col.dtype
    if isinstance(dtype, pd.CategoricalDtype):
        raise ArkitTypeError(f"{where} must be numeric, got a categorical column; categories are labels, "
                             "not measurements (convert with .astype(float) if they are numbers)")
    if pd.api.types.is_complex_dtype(dtype):
        raise ArkitTypeError(f"{where} must be real-valued, got complex data")
    if pd.api.types.is_bool_dtype(dtype) or pd.api.types.is_numeric_dtype(dtype):
        return col.to_numpy(dtype=float, na_value=np.nan)
    if dtype == object:
        return _object_values(col.to_numpy(), where)
    if pd.api.types.is_string_dtype(dtype):
        first = col.first_valid_index()
        example = col.loc[first] if first is not None else ""
        raise _text_error(where, example, f"row {first!r}")
    raise ArkitTypeError(f"{where} must be numeric, got dtype {dtype}")


def _numeric_array(values, name: str) -> np.ndarray:
    """Convert to a float64 array; pandas and numpy inputs follow one rule (:func:`as_numeric`)."""
    if isinstance(values, (str, bytes)):
        raise ArkitTypeError(f"{name} must be numeric array-like, got a string")
    if values is None:
        raise ArkitTypeError(f"{name} must be numeric array-like, got None")
    if isinstance(values, (pd.api.extensions.ExtensionArray, pd.Index)) and not isinstance(values, pd.MultiIndex):
        values = pd.Series(values)
    if isinstance(values, pd.Series):
        return _column_values(values, name)
    if isinstance(values, pd.DataFrame):
        if values.shape[1] == 0:
            return np.empty(values.shape)
        if all(isinstance(d, np.dtype) and d.kind in "biuf" for d in values.dtypes):
            return values.to_numpy(dtype=float)
        out = np.empty(values.shape, order="F")  # column by column, each by its dtype
        for j in range(values.shape[1]):
            out[:, j] = _column_values(values.iloc[:, j], f"{name} column {values.columns[j]!r}")
        return out
    try:
        arr = np.asarray(values)
    except Exception as exc:  # ragged lists and the like
        raise ArkitTypeError(f"{name} could not be converted to an array: {exc}") from None
    if arr.dtype.kind == "c":
        raise ArkitTypeError(f"{name} must be real-valued, got complex data")
    if arr.dtype.kind == "O":
        return _object_values(arr, name)
    if arr.dtype.kind in "US":
        raise _text_error(name, arr.flat[0] if arr.size else "", "position 0")
    if arr.dtype.kind not in "biuf":
        raise ArkitTypeError(f"{name} must be numeric, got dtype {arr.dtype}")
    return arr.astype(float, copy=False)


def as_numeric(values, name: str = "y") -> np.ndarray:
    """The one input normalisation: any numeric array-like or pandas object as a float64 array.

    The rule, the same for numpy and pandas inputs, at every public entry point:

    - numbers are accepted whatever their dtype: numpy ints, unsigned ints and floats,
      pandas' nullable ``Int64``/``UInt8``/``Float64``..., sparse numeric columns, and object
      arrays of Python numbers; booleans (numpy ``bool`` and pandas ``boolean``) count as 0/1,
      as in numpy and statsmodels;
    - ``pd.NA``, ``None`` and NaN are all a missing value, NaN in the result (entry points
      that need complete data then refuse it, naming the position);
    - text is never parsed: a pandas ``string``/``str`` column, an object column holding a
      string, and a numpy string array are all refused with :class:`ArkitTypeError`, whether
      or not the text looks like a number (convert it yourself with ``pd.to_numeric``);
    - categorical, complex, datetime and timedelta values are refused.

    Examples
    --------
    >>> as_numeric(pd.Series([1.5, pd.NA], dtype="Float64"))
    array([1.5, nan])
    >>> as_numeric(pd.Series(["1.5"], dtype="string"))
    Traceback (most recent call last):
    arkit.errors.ArkitTypeError: y must be numeric, but holds text ('1.5' at row 0); arkit never parses text as numbers: convert it first, e.g. with pd.to_numeric
    """
    return _numeric_array(values, name)


def _finite_sum(arr: np.ndarray) -> bool:
    """True when the sum is finite, which proves every element finite (False may be an overflow)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.isfinite(np.add.reduce(arr, axis=None)))


def check_finite(arr: np.ndarray, name: str) -> None:
    """Raise :class:`NonFiniteError` naming the position of the first NaN or inf."""
    if arr.dtype.kind == "f" and _finite_sum(arr):
        return  # a finite sum has no NaN or inf in it (one pass, no temporary)
    bad = ~np.isfinite(arr)
    if bad.any():
        pos = tuple(int(i) for i in np.argwhere(bad)[0])
        where = pos[0] if len(pos) == 1 else pos
        kind = "NaN" if np.isnan(arr[bad].flat[0]) else "inf"
        raise NonFiniteError(f"{name} contains {kind} at position {where}; "
                             f"{int(bad.sum())} non-finite value(s) in all")


def check_magnitude(arr: np.ndarray, name: str) -> None:
    """Refuse data whose squares overflow float64, giving the largest magnitude found."""
    if arr.size and arr.dtype.kind == "f" and _finite_sum(arr) \
            and max(-float(np.min(arr)), float(np.max(arr))) <= MAX_MAGNITUDE:
        return  # all finite and small enough: two passes, no copies
    finite = arr[np.isfinite(arr)]
    if finite.size:
        big = float(np.max(np.abs(finite)))
        if big > MAX_MAGNITUDE:
            pos = tuple(int(i) for i in np.argwhere(np.abs(np.where(np.isfinite(arr), arr, 0)) == big)[0])
            raise ArkitValueError(f"{name} has magnitude {big:.3g} (at position {pos[0] if len(pos) == 1 else pos}); "
                                  f"arkit squares the data, so values must stay below {MAX_MAGNITUDE:.3g}; "
                                  "rescale the data (e.g. to degrees or radians)")


def _time_kind(index: pd.Index) -> str | None:
    """'time' for a datetime (naive or tz-aware), timedelta or period index, 'numeric' for a
    numeric one (RangeIndex, ints, floats, nullable), None for labels (text, categories, ...)."""
    if isinstance(index, pd.MultiIndex):
        return None
    if isinstance(index, (pd.DatetimeIndex, pd.TimedeltaIndex, pd.PeriodIndex)):
        return "time"
    dtype = index.dtype
    if isinstance(dtype, pd.CategoricalDtype) or pd.api.types.is_bool_dtype(dtype):
        return None
    return "numeric" if pd.api.types.is_numeric_dtype(dtype) else None


def check_index(index: pd.Index, name: str) -> None:
    """A time index must be complete, sorted, unique and uniformly spaced.

    The same checks for every kind of time axis: ``DatetimeIndex`` (tz-aware ones in absolute
    time, so a daylight-saving change is no jump), ``TimedeltaIndex``, ``PeriodIndex`` (in
    periods) and numeric indexes (``RangeIndex``, ints, floats, nullable ``Int64``). Other
    indexes (text labels, categories, a MultiIndex) are labels and are not checked.
    """
    kind = _time_kind(index)
    if kind is None:
        return
    if index.hasnans:
        where = int(np.argmax(np.asarray(index.isna())))
        raise ShapeError(f"{name} has a missing value (NaN/NaT) in its time index at position {where}")
    if len(index) < 2:
        return
    if kind == "time":
        values = np.asarray(index.asi8, dtype=np.int64)
    else:
        values = index.to_numpy(dtype=float)
        if not np.all(np.isfinite(values)):
            raise ShapeError(f"{name} has an infinite time index entry")
    if index.has_duplicates:
        raise ShapeError(f"{name} has a duplicated time index entry ({index[index.duplicated()][0]!r})")
    if not index.is_monotonic_increasing:
        raise ShapeError(f"{name} has an unsorted time index; sort it first (e.g. .sort_index())")
    step = np.diff(values).astype(float)
    if step.size and not np.allclose(step, step[0], rtol=1e-6, atol=0):
        raise ShapeError(f"{name} has a non-uniform time index; resample it to a fixed rate "
                         "(arkit.resample) before fitting")


def check_columns(columns: pd.Index, name: str) -> None:
    """Column names must be unique: results are keyed by column. A MultiIndex is fine."""
    if columns.has_duplicates:
        dups = list(dict.fromkeys(columns[columns.duplicated()]))
        raise ArkitValueError(f"{name} has duplicated column name(s) {dups[:5]}; arkit keys its results by "
                              "column, so each name must appear once (rename them, e.g. with "
                              "frame.set_axis([...], axis=1))")


def as_series_1d(y, name: str = "y", allow_nan: bool = False) -> tuple[np.ndarray, pd.Series | None]:
    """Validate a 1-D series. Returns the float array and the pandas Series, if one was given."""
    series = None
    if isinstance(y, pd.DataFrame):
        if y.shape[1] != 1:
            raise ShapeError(f"{name} must be 1-D; got a DataFrame with {y.shape[1]} columns "
                             "(use select_order or fit_var for several channels)")
        y = y.iloc[:, 0]
    if isinstance(y, pd.Series):
        series = y
        check_index(y.index, name)
    arr = _numeric_array(y, name)
    if arr.ndim == 2 and 1 in arr.shape and arr.size > 0:
        if arr.shape[1] != 1:
            raise ShapeError(f"{name} must be 1-D; got shape {arr.shape}")
        arr = arr[:, 0]
    if arr.ndim != 1:
        raise ShapeError(f"{name} must be 1-D; got an array of shape {arr.shape}")
    if arr.size == 0:
        raise InsufficientDataError(f"{name} is empty")
    if not allow_nan:
        check_finite(arr, name)
    else:
        if np.isinf(arr).any():
            check_finite(np.where(np.isnan(arr), 0.0, arr), name)
    check_magnitude(arr, name)
    return arr, series


def as_frame_2d(y, name: str = "y", allow_nan: bool = False) -> tuple[np.ndarray, pd.DataFrame | None]:
    """Validate a (n, k) panel. A 1-D input is the k = 1 case."""
    frame = None
    if isinstance(y, pd.Series):
        y = y.to_frame()
    if isinstance(y, pd.DataFrame):
        frame = y
        check_index(y.index, name)
        check_columns(y.columns, name)
    arr = _numeric_array(y, name)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ShapeError(f"{name} must be 1-D or 2-D (time, channel); got shape {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InsufficientDataError(f"{name} is empty (shape {arr.shape})")
    if not allow_nan:
        check_finite(arr, name)
    elif np.isinf(arr).any():
        check_finite(np.where(np.isnan(arr), 0.0, arr), name)
    check_magnitude(arr, name)
    return arr, frame


def check_not_constant(arr: np.ndarray, name: str = "y") -> None:
    """Zero variance, or variance at rounding level, cannot identify an AR model."""
    x = arr[np.isfinite(arr)] if arr.ndim == 1 and not _finite_sum(arr) else arr
    lo, hi = (np.min(x), np.max(x)) if x.size else (0.0, 0.0)  # ptp and max |x| from two passes
    if x.size == 0 or hi - lo <= 1e-13 * max(abs(lo), abs(hi), 1e-300):
        raise ConstantSeriesError(f"{name} is constant (every value equals {x.flat[0]:g}); "
                                  "an AR model needs a varying series")


def unit_scale(xc: np.ndarray, name: str = "y") -> tuple[np.ndarray, float]:
    """Divide a demeaned series (or a (c, n) batch, per row) by its largest magnitude.

    The estimators then work on values of order one, so that squares neither
    underflow (a series of size 1e-200) nor overflow (1e200); variances are
    scaled back by ``scale**2``. Raises when even that cannot be represented.
    """
    scale = np.maximum(-np.min(xc, axis=-1, keepdims=xc.ndim > 1), np.max(xc, axis=-1, keepdims=xc.ndim > 1))
    if np.any(scale == 0):
        raise ConstantSeriesError(f"{name} is constant after removing its mean")
    if not np.all(np.isfinite(scale)):
        raise ArkitValueError(f"{name} overflowed float64 when its mean was removed (values beyond "
                              f"{MAX_MAGNITUDE:.3g}); rescale the data (e.g. to degrees or radians)")
    with np.errstate(over="ignore"):
        ok = np.isfinite(scale**2) & (scale**2 > np.finfo(float).tiny)
    if not np.all(ok):
        raise ArkitValueError(f"{name} has magnitude {float(np.max(scale)):.3g}, whose square cannot be "
                              "represented in float64; rescale the data (e.g. to degrees or radians)")
    return xc / scale, (float(scale) if xc.ndim == 1 else scale)


def check_order(value, name: str, *, allow_none: bool = False, minimum: int = 0) -> int | None:
    """An order is an integer >= minimum. Floats, even 2.0, and bools are refused."""
    if value is None:
        if allow_none:
            return None
        raise OrderError(f"{name} must be an integer, got None")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise OrderError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    value = int(value)
    if value < minimum:
        raise OrderError(f"{name} must be >= {minimum}, got {value}")
    return value


def check_option(value, name: str, choices: dict[str, str] | Iterable[str]) -> str:
    """Map a string option (with aliases) to its canonical name, or raise naming the choices."""
    mapping = choices if isinstance(choices, dict) else {c: c for c in choices}
    if not isinstance(value, str):
        raise UnknownOptionError(f"{name} must be a string, one of {sorted(set(mapping))}; got {value!r}")
    key = value.strip().lower()
    if key not in mapping:
        raise UnknownOptionError(f"unknown {name} {value!r}; choose one of {sorted(set(mapping))}")
    return mapping[key]


def check_seed(seed, steps, *, horizon: int, frames: int = 1, width: int | None = None,
               name: str = "the predictor") -> tuple[np.ndarray, int]:
    """A forecaster's call, validated: ``seed`` a finite (frames, width) array with at least
    ``frames`` rows (and ``width`` columns, if given), ``steps`` an integer in ``1..horizon``.

    Examples
    --------
    >>> seed, steps = check_seed([[0.0, 1.0], [0.5, 1.5]], 3, horizon=25, width=2)
    >>> seed.shape, steps
    ((2, 2), 3)
    """
    seed = np.asarray(seed, dtype=float)
    if seed.ndim != 2 or len(seed) < frames or (width is not None and seed.shape[1] != width):
        raise ShapeError(f"{name}: the seed must be 2-D, at least {frames} frames x "
                         f"{'any number of' if width is None else width} channels, got shape {seed.shape}")
    steps = check_order(steps, "steps")
    if not 1 <= steps <= horizon:
        raise ArkitValueError(f"steps must be in 1..{horizon}, got {steps}")
    if not np.isfinite(seed).all():
        raise NonFiniteError(f"{name}: the seed has NaN or inf values; give a complete seed")
    return seed, steps


def check_flag(value, name: str) -> bool:
    """A boolean switch: True or False (numpy bools too), never a string such as "no"."""
    if not isinstance(value, (bool, np.bool_)):
        raise ArkitTypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_probability(value, name: str) -> float:
    """A level strictly between 0 and 1 (an interval's alpha, say)."""
    value = check_positive(value, name, strict=True)
    if value >= 1.0:
        raise ArkitValueError(f"{name} must lie strictly between 0 and 1, got {value:g}")
    return value


#: The smallest interval alpha accepted: its two-sided normal quantile is 37.1 standard deviations.
#: Below it ``alpha / 2`` leaves the normal doubles and the quantile would be infinite.
MIN_ALPHA = 1e-300


def two_sided_z(alpha, name: str = "alpha") -> float:
    """The normal quantile ``z_{1 - alpha/2}`` of a ``1 - alpha`` interval, finite for every accepted alpha.

    Computed as the upper-tail quantile of ``alpha / 2`` (``norm.isf``), so that a tiny alpha
    (1e-20, where ``1 - alpha / 2`` rounds to 1 and ``norm.ppf`` gives inf) keeps its quantile.
    alpha must lie in ``[MIN_ALPHA, 1)``.

    Examples
    --------
    >>> round(two_sided_z(0.05), 4), round(two_sided_z(1e-20), 2)
    (1.96, 9.34)
    """
    from scipy.stats import norm

    alpha = check_probability(alpha, name)
    if alpha < MIN_ALPHA:
        raise ArkitValueError(f"{name} must be at least {MIN_ALPHA:g} (a 37.1-sigma interval), got {alpha:g}; "
                              "smaller levels have no finite normal quantile in float64")
    return float(norm.isf(alpha / 2))


def make_rng(seed, name: str = "seed") -> np.random.Generator:
    """``numpy.random.default_rng(seed)``, with a bad seed reported as an arkit error."""
    if isinstance(seed, (bool, np.bool_, str, bytes, float)):
        raise ArkitTypeError(f"{name} must be None, an integer or a numpy Generator, got {seed!r}")
    try:
        return np.random.default_rng(seed)
    except (TypeError, ValueError) as exc:
        raise ArkitTypeError(f"{name} must be None, a non-negative integer or a numpy Generator, "
                             f"got {seed!r} ({exc})") from None


def check_path(path, name: str = "path", *, must_exist: bool = True) -> Path:
    """A str or path-like naming an existing regular file (with ``must_exist``)."""
    if not isinstance(path, (str, os.PathLike)):
        raise ArkitTypeError(f"{name} must be a str or path-like, got {type(path).__name__}")
    path = Path(path)
    if must_exist and not path.is_file():
        raise DataFormatError(f"{path}: {'is a folder, not a file' if path.is_dir() else 'no such file'}")
    return path


def check_size(value, name: str = "size") -> tuple[int, int]:
    """An image size ``(width, height)``: two positive integers."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ShapeError(f"{name} must be (width, height), got {value!r}")
    value = tuple(value)
    if len(value) != 2:
        raise ShapeError(f"{name} must be (width, height) with positive entries, got {value!r}")
    return tuple(check_order(v, f"{name} ({'width' if i == 0 else 'height'})", minimum=1)
                 for i, v in enumerate(value))


def check_real(value, name: str) -> float:
    """A finite real scalar (any sign)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ArkitTypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise NonFiniteError(f"{name} must be finite, got {value}")
    return value


def check_positive(value, name: str, *, strict: bool = False) -> float:
    """A finite real scalar >= 0 (or > 0 with strict)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ArkitTypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise NonFiniteError(f"{name} must be finite, got {value}")
    if value < 0 or (strict and value == 0):
        raise ArkitValueError(f"{name} must be {'positive' if strict else 'non-negative'}, got {value}")
    return value
