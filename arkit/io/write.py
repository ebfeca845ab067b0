"""Writing joint angles to CSV so that :func:`arkit.io.read_angles` gives the same frame back.

The file is a plain CSV that any tool reads: a ``time`` column, then one column per
channel, MultiIndex labels joined by ``/`` (``Hips/Zrotation``). One line before the
header, ``# arkit: {...}`` (JSON), carries what a CSV header cannot: the column levels'
names, the kind of index, its time zone, and the frame's JSON-able ``attrs``
(``frame_rate``, ``units``, ``source``...). Tools that do not know the line skip it as a
comment (``pd.read_csv(path, comment="#")``).
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

import pandas as pd

from .._files import OutputExistsError, atomic_write
from .._validate import as_frame_2d, check_flag
from ..errors import ArkitTypeError, ArkitValueError
from .table import LEVEL_SEP, META_PREFIX

__all__ = ["write_angles"]

log = logging.getLogger(__name__)


def _time_column(index: pd.Index) -> tuple[list[str], dict]:
    """The time column's cells and what the metadata must say to read them back."""
    if isinstance(index, pd.TimedeltaIndex):
        return [repr(float(s)) for s in index.total_seconds()], {}
    if isinstance(index, pd.DatetimeIndex):
        return [t.isoformat() for t in index], ({"tz": str(index.tz)} if index.tz is not None else {})
    if isinstance(index, pd.PeriodIndex):
        return [str(p) for p in index], {"index": "period", "freq": index.freqstr}
    if pd.api.types.is_numeric_dtype(index.dtype) and not pd.api.types.is_bool_dtype(index.dtype):
        return [repr(v) for v in index.tolist()], {"index": "number"}
    raise ArkitTypeError(f"frame must have a time index (timedelta, datetime or numeric) to be written, "
                         f"got a {type(index).__name__} of dtype {index.dtype}")


def _labels(columns: pd.Index) -> tuple[list[str], list | None]:
    if isinstance(columns, pd.MultiIndex):
        parts = [[str(v) for v in label] for label in columns]
        bad = [p for p in parts if any(LEVEL_SEP in v for v in p)]
        if bad:
            raise ArkitValueError(f"column {tuple(bad[0])!r} has a {LEVEL_SEP!r} inside a level; the CSV joins "
                                  f"levels with {LEVEL_SEP!r}, so rename it first")
        return [LEVEL_SEP.join(p) for p in parts], [str(n) if n is not None else f"level_{i}"
                                                    for i, n in enumerate(columns.names)]
    return [str(c) for c in columns], None


def write_angles(frame: pd.DataFrame | pd.Series, path: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Write a frame of joint angles to a CSV that :func:`read_angles` reads back unchanged.

    The time index, the columns (MultiIndex ones too), their order, NaN (written as an
    empty cell) and the JSON-able ``attrs`` (``frame_rate``, ``units``, ``source``, a BVH's
    ``frame_time``...) survive the round trip; attrs that JSON cannot hold (a BVH's
    ``skeleton``) are left out, and logged. The file is written to a temporary name and
    renamed into place, so a failure leaves nothing behind.

    Parameters
    ----------
    frame : DataFrame or Series
        Numeric channels on a TimedeltaIndex (what arkit's readers return), a DatetimeIndex
        (tz-aware or not), a PeriodIndex or a numeric index.
    path : str or path-like
        The ``.csv`` file to write.
    overwrite : bool
        Replace an existing file. Without it an existing ``path`` is refused.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    arkit.errors.ArkitValueError
        ``path`` exists (and ``overwrite`` is False), is a folder, or does not end in ``.csv``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from arkit import datasets
    >>> from arkit.io import read_angles
    >>> walk = datasets.load("cmu_02_01_right_side")
    >>> out = write_angles(walk, pathlib.Path(tempfile.mkdtemp()) / "walk.csv")
    >>> back = read_angles(out)
    >>> back.equals(walk), back.attrs["frame_rate"]
    (True, 120.0)
    """
    overwrite = check_flag(overwrite, "overwrite")
    if not isinstance(path, (str, os.PathLike)):
        raise ArkitTypeError(f"path must be a str or path-like, got {type(path).__name__}")
    path = Path(path)
    if path.suffix.lower() != ".csv":
        raise ArkitValueError(f"path must end in .csv (write_angles writes CSV), got {path.name!r}")
    if path.is_dir():
        raise OutputExistsError(f"{path} is a folder, not a file")
    if path.exists() and not overwrite:
        raise OutputExistsError(f"{path} exists; pass overwrite=True to replace it")
    if isinstance(frame, pd.Series):
        frame = frame.to_frame(frame.name if frame.name is not None else "value")
    if not isinstance(frame, pd.DataFrame):
        raise ArkitTypeError(f"frame must be a pandas DataFrame or Series, got {type(frame).__name__}")
    values, _ = as_frame_2d(frame, "frame", allow_nan=True)
    times, meta = _time_column(frame.index)
    labels, levels = _labels(frame.columns)
    if "time" in labels:
        raise ArkitValueError("frame has a column named 'time', which the CSV's time column would shadow; "
                              "rename it first")
    if levels:
        meta["levels"] = levels
    meta["index_name"] = None if frame.index.name is None else str(frame.index.name)
    attrs = {}
    for key, value in frame.attrs.items():
        try:
            json.dumps(value)
            attrs[str(key)] = value
        except (TypeError, ValueError):
            log.info("write_angles: attrs[%r] (%s) cannot be written to CSV and is left out", key,
                     type(value).__name__)
    attrs.pop("time_from", None)
    meta["attrs"] = attrs
    table = pd.DataFrame(values, columns=labels)
    table.insert(0, "time", times)

    def write(tmp: Path) -> None:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(f"{META_PREFIX} {json.dumps(meta)}\n")
            table.to_csv(fh, index=False, na_rep="")  # floats as repr: read back exactly

    atomic_write(path, write, force=True)
    return path
