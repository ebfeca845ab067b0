"""Joint angles from any supported file: BVH, CSV (a time column in seconds) or OpenSim ``.mot``."""

from __future__ import annotations

import io
import logging
import os
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import check_path, check_positive
from ._text import content_lines, decode
from ..errors import ArkitTypeError, DataFormatError
from .bvh import frame_rate_from_time, read_bvh

__all__ = ["read_angles", "read_angles_csv"]

log = logging.getLogger(__name__)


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


def read_angles_csv(path: str | os.PathLike, *, time_column: str = "time",
                    frame_rate: float | None = None) -> pd.DataFrame:
    """Read a CSV of joint angles: a time column and one numeric column per channel.

    What it accepts (the rules are listed in docs/io.md):

    - the time in a ``time`` column (``time_column``), in seconds or as pandas' timedelta
      text (``0 days 00:00:00.008333``), or a datetime column (ISO 8601, with or without a UTC
      offset); or, with no such column, the unnamed first column that ``DataFrame.to_csv()``
      writes for the index: seconds, timedelta or datetime text, or row numbers
      ``0, 1, 2, ...`` (a time axis then needs ``frame_rate``; without it the frame keeps
      the row numbers as its index);
    - the files :func:`arkit.io.write_angles` writes: a ``# arkit: {...}`` line before the
      header restores the MultiIndex columns, the index kind and the JSON-able ``attrs``
      (``frame_rate``, ``units``, ``source``...);
    - UTF-8 with or without a byte-order mark (or UTF-16 with one), any line ends, blank
      lines and ``#`` comment lines before the header, spaces around fields, and a trailing
      comma on every line (pandas would add an empty "Unnamed" column);
    - an empty cell (or ``NaN``) as a missing value, e.g. a frame where the tracker lost the
      joint; it comes back as NaN.

    ``attrs["time_from"]`` says how the time was read (also logged at INFO level).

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
    rate = None if frame_rate is None else check_positive(frame_rate, "frame_rate", strict=True)
    try:
        text = decode(path.read_bytes())
    except OSError as exc:
        raise DataFormatError(f"{path.name}: cannot read it as CSV ({exc.strerror or exc})") from None
    meta, body, offset = _preamble(text, path.name)
    header, lines, drop_last = _check_fields(body, path.name, offset)
    if not header:
        raise DataFormatError(f"{path.name}: cannot read it as CSV (the file is empty)")
    names = [h.strip() for h in header[: len(header) - drop_last]]
    try:
        table = pd.read_csv(io.StringIO(body), index_col=False, header=0, names=names,
                            usecols=range(len(names)), skipinitialspace=True, dtype=str,
                            keep_default_na=False, skip_blank_lines=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise DataFormatError(f"{path.name}: cannot read it as CSV ({exc})") from None
    time_col = meta.get("time", time_column)
    if time_col not in names:
        if names[0] == "":
            time_col = ""
        else:
            raise DataFormatError(f"{path.name}: no {time_column!r} column (found {names[:6]}); a CSV needs a "
                                  f"time column in seconds, or the unnamed index column that "
                                  "DataFrame.to_csv() writes first")
    if len(names) < 2:
        raise DataFormatError(f"{path.name}: no angle columns beside {time_col!r}")
    times = table.pop(time_col).str.strip()
    numeric = _channel_values(table, lines, path.name)
    frame = _on_time(numeric, times, lines, path.name, meta, rate, time_col)
    levels = meta.get("levels")
    if isinstance(levels, list) and len(levels) > 1:
        parts = [tuple(str(c).split(LEVEL_SEP, len(levels) - 1)) for c in frame.columns]
        if all(len(t) == len(levels) for t in parts):
            frame.columns = pd.MultiIndex.from_tuples(parts, names=levels)
    if "index_name" in meta:
        frame.index = frame.index.rename(meta["index_name"])
    for key, value in meta.get("attrs", {}).items():
        frame.attrs.setdefault(key, value)
    frame.attrs["source"] = meta.get("attrs", {}).get("source", path.name)
    log.info("%s: %s", path.name, frame.attrs["time_from"])
    return frame


#: cells that mean "missing" (pandas' usual ones), beside the empty cell
MISSING = ("", "nan", "-nan", "na", "n/a", "#n/a", "null", "none", "<na>")
#: the line before a CSV header that carries what the header cannot: ``# arkit: {json}``
META_PREFIX = "# arkit:"
#: how the levels of MultiIndex columns are joined in a CSV header
LEVEL_SEP = "/"


def _preamble(text: str, source: str) -> tuple[dict, str, int]:
    """Skip blank and ``#`` lines before the header; parse arkit's metadata line if there."""
    import json

    lines, skipped = content_lines(text)
    meta, k = {}, 0
    while k < len(lines) and (not lines[k].strip() or lines[k].lstrip().startswith("#")):
        line = lines[k].strip()
        if line.startswith(META_PREFIX):
            try:
                meta = json.loads(line[len(META_PREFIX):])
            except ValueError as exc:
                raise DataFormatError(f"{source}, line {skipped + k + 1}: unreadable arkit metadata ({exc})") from None
            if not isinstance(meta, dict):
                raise DataFormatError(f"{source}, line {skipped + k + 1}: arkit metadata must be a JSON object")
        k += 1
    body = ["" if not line.strip() else line for line in lines[k:]]  # whitespace-only lines: blank
    return meta, "\n".join(body) + "\n", skipped + k


def _channel_values(table: pd.DataFrame, lines: np.ndarray, source: str) -> pd.DataFrame:
    """Every channel cell a finite number or empty (missing); the error names line and column."""
    cells = table.apply(lambda c: c.str.strip())
    numeric = cells.apply(pd.to_numeric, errors="coerce").astype(float)
    blank = cells.apply(lambda c: c.str.lower().isin(MISSING)).to_numpy(dtype=bool)
    bad = (numeric.isna().to_numpy() & ~blank) | np.isinf(numeric.to_numpy(dtype=float))
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataFormatError(f"{source}: {'infinite' if np.isinf(numeric.iat[row, col]) else 'non-numeric'} "
                              f"value {str(cells.iat[row, col])!r} in column {table.columns[col]!r}, line "
                              f"{lines[row]}; values must be finite numbers (leave a cell "
                              "empty for a missing value)")
    return numeric


def _on_time(values: pd.DataFrame, times: pd.Series, lines: np.ndarray, source: str, meta: dict,
             rate: float | None, column: str) -> pd.DataFrame:
    """Put the channels on the time axis the time column describes, and say how it was read."""
    what = f"column {column!r}" if column else "the unnamed first column (a to_csv() index)"
    seconds = pd.to_numeric(times, errors="coerce").to_numpy(dtype=float)
    blank = times.str.lower().isin(MISSING).to_numpy()
    numbers = np.isfinite(seconds) | blank
    if meta.get("index") == "period":
        try:
            values.index = pd.PeriodIndex(times, freq=meta.get("freq"))
        except (ValueError, TypeError) as exc:
            raise DataFormatError(f"{source}: {what} does not hold periods of {meta.get('freq')!r} ({exc})") from None
        values.attrs["time_from"] = f"{what} as periods ({meta.get('freq')})"
        return values
    if meta.get("index") == "number" or (numbers.all() and not column and _row_numbers(seconds) and rate is None):
        if not np.isfinite(seconds).all():
            raise DataFormatError(f"{source}: {what} has a missing value at line "
                                  f"{lines[int(np.argmax(~np.isfinite(seconds)))]}")
        index = pd.Index(seconds.astype(np.int64) if np.all(seconds == np.round(seconds)) else seconds)
        values.index = index
        values.attrs["time_from"] = f"{what} as row numbers (no time axis; pass frame_rate for one)"
        return values
    if numbers.all():
        if not column and _row_numbers(seconds) and rate is not None:
            values.attrs["time_from"] = f"{what} as row numbers at {rate:g} frames per second"
            return _on_time_index(values, seconds / rate, source, lines)
        values.attrs["time_from"] = f"{what} in seconds"
        return _on_time_index(values, seconds, source, lines)
    delta = None
    if times[~blank].str.contains(":").all():  # "0 days 00:00:00.008333", "00:00:01.5"
        try:
            delta = pd.to_timedelta(times.where(~blank, None))
        except (ValueError, TypeError):
            pass
    if delta is not None:
        values.attrs["time_from"] = f"{what} as timedelta text"
        return _on_time_index(values, delta.dt.total_seconds().to_numpy(dtype=float), source, lines)
    stamps = _datetimes(times, meta.get("tz")) if times[~blank].str.contains(":").all() else None
    if stamps is None:
        bad = int(np.argmax(~numbers))
        raise DataFormatError(f"{source}: the time {what} has a non-numeric value {times.iloc[bad]!r} at line "
                              f"{lines[bad]}; give time in seconds, as timedelta or as ISO 8601 datetime text")
    ns = stamps.as_unit("ns").asi8
    frame = _on_time_index(values, (ns - ns[0]) / 1e9, source, lines)
    frame.index = stamps.rename(frame.index.name)
    frame.attrs["time_from"] = f"{what} as datetimes" + (f" ({stamps.tz})" if stamps.tz is not None else "")
    return frame


def _row_numbers(x: np.ndarray) -> bool:
    """0, 1, 2, ... (or 1, 2, 3, ...): what to_csv() writes for a default RangeIndex."""
    return x.size > 1 and np.all(np.isfinite(x)) and x[0] in (0.0, 1.0) and np.all(np.diff(x) == 1.0)


def _datetimes(times: pd.Series, tz) -> pd.DatetimeIndex | None:
    for utc in (False, True):  # offsets that change (a daylight-saving change) need utc=True
        try:
            stamps = pd.DatetimeIndex(pd.to_datetime(times, format="ISO8601", utc=utc))
        except (ValueError, TypeError):
            continue
        if tz is not None:
            try:
                stamps = stamps.tz_convert(tz) if stamps.tz is not None else stamps.tz_localize(tz)
            except (ValueError, TypeError, KeyError):
                pass
        return stamps
    return None


def _check_fields(text: str, source: str, offset: int = 0) -> tuple[list[str], np.ndarray, bool]:
    """Every row has as many fields as the header, and the header names each column once.

    pandas would silently fill a short row with NaN, or take a long row's first field as an
    index and shift every column; both are malformed files here, reported by line. A trailing
    comma on the header and on every row is one empty field too many, dropped (``drop_last``).
    Returns the header, the file line of each data row (blank lines are skipped, so rows and
    lines differ) and ``drop_last``.
    """
    import csv

    lines, rows_seen = [], []
    try:
        rows = csv.reader(io.StringIO(text))
        header = next(rows, None)
        if header is None:
            return [], np.zeros(0, int), False  # empty
        for row in rows:
            if row:
                rows_seen.append(row)
                lines.append(offset + rows.line_num)
    except csv.Error as exc:
        raise DataFormatError(f"{source}: cannot read it as CSV ({exc})") from None
    drop_last = len(header) > 1 and not header[-1].strip() and all(
        len(r) == len(header) and not r[-1].strip() for r in rows_seen)
    width = len(header) - drop_last
    seen = set()
    for name in (h.strip() for h in header[:width]):
        if name in seen:
            raise DataFormatError(f"{source}, line {offset + 1}: the column name {name!r} appears twice")
        seen.add(name)
    for row, line in zip(rows_seen, lines):
        if len(row) != len(header):
            raise DataFormatError(f"{source}, line {line}: {len(row)} fields, expected "
                                  f"{len(header)} (one per header column)")
    return header, np.array(lines, dtype=int), drop_last


def _read_mot(path: Path) -> pd.DataFrame:
    try:
        lines = decode(path.read_bytes()).split("\n")
    except OSError as exc:
        raise DataFormatError(f"{path.name}: cannot read it ({exc.strerror or exc})") from None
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
