"""Joint angles from any supported file: BVH, CSV (a time column in seconds) or OpenSim ``.mot``."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import check_path
from ..errors import ArkitTypeError, DataFormatError
from .bvh import frame_rate_from_time, read_bvh

__all__ = ["read_angles", "read_angles_csv"]


#: Time steps and times a ``TimedeltaIndex`` holds (nanosecond resolution, about +-292 years),
#: with room to spare: a step below a microsecond or a time beyond 1e9 s is refused.
MIN_STEP, MAX_TIME = 1e-6, 1e9


def _on_time_index(values: pd.DataFrame, seconds: np.ndarray, source: str,
                   lines: np.ndarray | None = None) -> pd.DataFrame:
    """Put ``values`` on a TimedeltaIndex from ``seconds``; ``lines[i]`` is the file line of row i."""
    where = (lambda i: f"line {int(lines[i])}") if lines is not None else (lambda i: f"row {i + 1}")
    if seconds.size < 2:
        raise DataFormatError(f"{source}: needs at least two rows of data")
    if not np.all(np.isfinite(seconds)):
        raise DataFormatError(f"{source}: the time column has a non-numeric or missing value at "
                              f"{where(int(np.argmax(~np.isfinite(seconds))))}")
    step = np.diff(seconds)
    if np.any(step <= 0):
        raise DataFormatError(f"{source}: time is not increasing at {where(int(np.argmax(step <= 0)) + 1)}")
    dt = float(np.median(step))
    if not np.allclose(step, dt, rtol=1e-3, atol=1e-6):
        bad = int(np.argmax(~np.isclose(step, dt, rtol=1e-3, atol=1e-6))) + 1
        raise DataFormatError(f"{source}: time steps are not uniform ({where(bad)}); resample the data to a "
                              "fixed rate first")
    if dt < MIN_STEP or np.abs(seconds).max() > MAX_TIME:
        raise DataFormatError(f"{source}: the time column must be in seconds, with steps of at least "
                              f"{MIN_STEP:g} s and times within +-{MAX_TIME:g} s; got a step of {dt:g} s "
                              f"and times up to {np.abs(seconds).max():g} s")
    rate = frame_rate_from_time(dt)
    values.index = pd.timedelta_range(pd.to_timedelta(seconds[0], unit="s"), periods=len(values),
                                      freq=pd.Timedelta(seconds=1 / rate), name="time")
    values.attrs.update(frame_rate=rate, source=source)
    return values


def read_angles_csv(path: str | os.PathLike, *, time_column: str = "time") -> pd.DataFrame:
    """Read a CSV of joint angles: a ``time`` column in seconds and one numeric column per channel.

    An empty cell (or ``NaN``) is a missing value, e.g. a frame where the tracker lost the
    joint; it comes back as NaN.

    Raises
    ------
    arkit.errors.DataFormatError
        Naming the file and the problem: missing time column, a duplicated column name, a row
        with more or fewer fields than the header (with its line), a non-numeric or infinite
        value (with its line and column), non-uniform or non-increasing time, a time step below
        a microsecond.

    Examples
    --------
    >>> from arkit import datasets
    >>> frame = read_angles_csv(datasets.path("cmu_02_01_right_side"))
    >>> frame.attrs["frame_rate"], frame.shape
    (120.0, (343, 12))
    """
    path = check_path(path)
    if not isinstance(time_column, str):
        raise ArkitTypeError(f"time_column must be a column name (a string), got {time_column!r}")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"{path.name}: cannot read it as CSV ({exc})") from None
    lines = _check_fields(text, path.name)
    try:
        table = pd.read_csv(io.StringIO(text), index_col=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise DataFormatError(f"{path.name}: cannot read it as CSV ({exc})") from None
    if time_column not in table.columns:
        raise DataFormatError(f"{path.name}: no {time_column!r} column (found {list(table.columns)[:6]})")
    if table.shape[1] < 2:
        raise DataFormatError(f"{path.name}: no angle columns beside {time_column!r}")
    numeric = table.apply(pd.to_numeric, errors="coerce")
    bad = (numeric.isna() & table.notna()).to_numpy() | np.isinf(numeric.to_numpy(dtype=float))
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataFormatError(f"{path.name}: {'infinite' if np.isinf(numeric.iat[row, col]) else 'non-numeric'} "
                              f"value {str(table.iat[row, col])!r} in column {table.columns[col]!r}, line "
                              f"{lines[row]}; values must be finite numbers (leave a cell "
                              "empty for a missing value)")
    seconds = numeric.pop(time_column).to_numpy(dtype=float)
    return _on_time_index(numeric.astype(float), seconds, path.name, lines)


def _check_fields(text: str, source: str) -> np.ndarray:
    """Every row has as many fields as the header, and the header names each column once.

    pandas would silently fill a short row with NaN, or take a long row's first field as an
    index and shift every column; both are malformed files here, reported by line. Returns
    the file line of each data row (pandas skips blank lines, so rows and lines differ).
    """
    import csv

    lines = []
    try:
        rows = csv.reader(io.StringIO(text))
        header = next(rows, None)
        if header is None:
            return np.zeros(0, int)  # empty: pandas says so
        seen = set()
        for name in header:
            if name in seen:
                raise DataFormatError(f"{source}, line 1: the column name {name!r} appears twice")
            seen.add(name)
        for row in rows:
            if row and len(row) != len(header):
                raise DataFormatError(f"{source}, line {rows.line_num}: {len(row)} fields, expected "
                                      f"{len(header)} (one per header column)")
            if row:
                lines.append(rows.line_num)
    except csv.Error as exc:
        raise DataFormatError(f"{source}: cannot read it as CSV ({exc})") from None
    return np.array(lines, dtype=int)


def _read_mot(path: Path) -> pd.DataFrame:
    lines = path.read_text(errors="replace").splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise DataFormatError(f"{path.name}: no 'endheader' line (not an OpenSim .mot file)") from None
    from io import StringIO

    try:
        table = pd.read_csv(StringIO("\n".join(lines[end + 1:])), sep=r"\s+")
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise DataFormatError(f"{path.name}: {exc}") from None
    if "time" not in table.columns:
        raise DataFormatError(f"{path.name}: no 'time' column after the header")
    seconds = pd.to_numeric(table.pop("time"), errors="coerce").to_numpy(dtype=float)
    values = table.apply(pd.to_numeric, errors="coerce")
    bad = ~np.isfinite(values.to_numpy(dtype=float))
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataFormatError(f"{path.name}: non-numeric or infinite value in column {values.columns[col]!r}, "
                              f"line {end + 3 + row}")
    return _on_time_index(values.astype(float), seconds, path.name)


def read_angles(path: str | os.PathLike) -> pd.DataFrame:
    """Read joint angles from a ``.bvh``, ``.csv`` or OpenSim ``.mot`` file, by its extension.

    Examples
    --------
    >>> from arkit import datasets
    >>> read_angles(datasets.path("cmu_02_01")).attrs["frame_rate"]
    120.0
    """
    path = check_path(path)
    suffix = path.suffix.lower()
    if suffix == ".bvh":
        return read_bvh(path)
    if suffix == ".csv":
        return read_angles_csv(path)
    if suffix == ".mot":
        return _read_mot(path)
    raise DataFormatError(f"{path.name}: unknown file type {suffix!r}; arkit reads .bvh, .csv and .mot")
