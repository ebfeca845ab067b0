"""Joint angles from any supported file: BVH, CSV (a time column in seconds) or OpenSim ``.mot``."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import DataFormatError
from .bvh import frame_rate_from_time, read_bvh

__all__ = ["read_angles", "read_angles_csv"]


def _on_time_index(values: pd.DataFrame, seconds: np.ndarray, source: str) -> pd.DataFrame:
    if seconds.size < 2:
        raise DataFormatError(f"{source}: needs at least two rows of data")
    if not np.all(np.isfinite(seconds)):
        raise DataFormatError(f"{source}: the time column has a non-numeric or missing value at row "
                              f"{int(np.argmax(~np.isfinite(seconds))) + 1}")
    step = np.diff(seconds)
    if np.any(step <= 0):
        raise DataFormatError(f"{source}: time is not increasing at row {int(np.argmax(step <= 0)) + 2}")
    dt = float(np.median(step))
    if not np.allclose(step, dt, rtol=1e-3, atol=1e-6):
        bad = int(np.argmax(~np.isclose(step, dt, rtol=1e-3, atol=1e-6))) + 2
        raise DataFormatError(f"{source}: time steps are not uniform (row {bad}); resample the data to a "
                              "fixed rate first")
    rate = frame_rate_from_time(dt)
    values.index = pd.timedelta_range(pd.to_timedelta(seconds[0], unit="s"), periods=len(values),
                                      freq=pd.Timedelta(seconds=1 / rate), name="time")
    values.attrs.update(frame_rate=rate, source=source)
    return values


def read_angles_csv(path: str | os.PathLike, *, time_column: str = "time") -> pd.DataFrame:
    """Read a CSV of joint angles: a ``time`` column in seconds and one numeric column per channel.

    Raises
    ------
    arkit.errors.DataFormatError
        Naming the file and the problem: missing time column, a non-numeric
        value (with its row and column), non-uniform or non-increasing time.

    Examples
    --------
    >>> from arkit import datasets
    >>> frame = read_angles_csv(datasets.path("cmu_02_01_right_side"))
    >>> frame.attrs["frame_rate"], frame.shape
    (120.0, (343, 12))
    """
    path = Path(path)
    try:
        table = pd.read_csv(path)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise DataFormatError(f"{path.name}: cannot read it as CSV ({exc})") from None
    if time_column not in table.columns:
        raise DataFormatError(f"{path.name}: no {time_column!r} column (found {list(table.columns)[:6]})")
    if table.shape[1] < 2:
        raise DataFormatError(f"{path.name}: no angle columns beside {time_column!r}")
    numeric = table.apply(pd.to_numeric, errors="coerce")
    bad = numeric.isna() & table.notna()
    if bad.to_numpy().any():
        row, col = np.argwhere(bad.to_numpy())[0]
        raise DataFormatError(f"{path.name}: non-numeric value {table.iat[row, col]!r} in column "
                              f"{table.columns[col]!r}, line {row + 2}")
    seconds = numeric.pop(time_column).to_numpy(dtype=float)
    return _on_time_index(numeric.astype(float), seconds, path.name)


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
    if values.isna().to_numpy().any():
        row, col = np.argwhere(values.isna().to_numpy())[0]
        raise DataFormatError(f"{path.name}: non-numeric value in column {values.columns[col]!r}, "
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
    path = Path(path)
    if not path.is_file():
        raise DataFormatError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".bvh":
        return read_bvh(path)
    if suffix == ".csv":
        return read_angles_csv(path)
    if suffix == ".mot":
        return _read_mot(path)
    raise DataFormatError(f"{path.name}: unknown file type {suffix!r}; arkit reads .bvh, .csv and .mot")
