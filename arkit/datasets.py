"""Real joint-angle data bundled with arkit (CMU Graphics Lab motion capture).

The files live in the repository's ``datasets/`` folder, which the wheel ships
as ``arkit/_data``. See ``datasets/README.md`` for sources and licences.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .errors import UnknownOptionError

__all__ = ["data_dir", "available", "load", "path"]

_CSV = {
    "cmu_02_01_right_side": ("cmu_02_01_right_side.csv",
                             "CMU subject 2 trial 1 (walk), right arm and leg rotations, 120 fps"),
}


def data_dir() -> Path:
    """The folder holding the bundled files (installed package, or the source tree)."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "_data", here.parent / "datasets"):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError("arkit's bundled datasets are missing; reinstall the package")


def available() -> dict[str, str]:
    """Names of the bundled datasets, with a one-line description each.

    Examples
    --------
    >>> "cmu_02_01_right_side" in available()
    True
    """
    return {name: desc for name, (_, desc) in _CSV.items()}


def path(name: str) -> Path:
    """The file behind a bundled dataset."""
    if name not in _CSV:
        raise UnknownOptionError(f"unknown dataset {name!r}; choose one of {sorted(_CSV)}")
    return data_dir() / _CSV[name][0]


def load(name: str) -> pd.DataFrame:
    """Load a bundled dataset as a DataFrame of joint angles (degrees) on a TimedeltaIndex.

    Examples
    --------
    >>> frame = load("cmu_02_01_right_side")
    >>> frame.shape
    (343, 12)
    >>> frame.attrs["frame_rate"]
    120.0
    """
    table = pd.read_csv(path(name))
    time = pd.to_timedelta(table.pop("time"), unit="s")
    dt = float(time.diff().dropna().dt.total_seconds().median())
    rate = round(1.0 / dt, 2)
    table.index = pd.timedelta_range(0, periods=len(table), freq=pd.Timedelta(seconds=1 / rate), name="time")
    table.attrs["frame_rate"] = rate
    table.attrs["source"] = name
    return table
