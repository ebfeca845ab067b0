"""Real joint-angle data bundled with arkit (CMU Graphics Lab motion capture).

The files live in the repository's ``datasets/`` folder, which the wheel ships
as ``arkit/_data``. See ``datasets/README.md`` for sources and licences.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .errors import UnknownOptionError
from .io import read_bvh, read_expmap

__all__ = ["data_dir", "available", "load", "path"]

# name -> (file, reader, description); reader is "csv", "bvh" or "expmap"
_FILES = {
    "cmu_02_01_right_side": ("cmu_02_01_right_side.csv", "csv",
                             "CMU subject 2 trial 1 (walk), right arm and leg rotations, 120 fps"),
    "cmu_02_01": ("cmu/02_01.bvh", "bvh",
                  "CMU 02_01 (walk), BVH, 343 frames at 120 fps, 31 joints, ZYX"),
    "cmu_131_01": ("cmu/131_01.bvh", "bvh",
                   "CMU 131_01 (start, walk, stop), BVH, 994 frames at 120 fps, arms ZXY, rest ZYX"),
    "cmu_expmap_walking_1": ("cmu_expmap/walking_1.txt", "expmap",
                             "CMU walking, exponential maps, 344 frames at 120 fps, first row T-pose"),
    "cmu_expmap_running_1": ("cmu_expmap/running_1.txt", "expmap",
                             "CMU running, exponential maps, 168 frames at 120 fps, first row T-pose"),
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
    return {name: desc for name, (_, _, desc) in _FILES.items()}


def path(name: str) -> Path:
    """The file behind a bundled dataset.

    Examples
    --------
    >>> path("cmu_02_01").name
    '02_01.bvh'
    """
    if not isinstance(name, str) or name not in _FILES:
        raise UnknownOptionError(f"unknown dataset {name!r}; choose one of {sorted(_FILES)}")
    return data_dir() / _FILES[name][0]


def load(name: str, **options) -> pd.DataFrame:
    """Load a bundled dataset as a DataFrame of joint angles on a TimedeltaIndex.

    BVH datasets come from :func:`arkit.read_bvh` (columns ``(joint, channel)``, degrees),
    exponential-map ones from :func:`arkit.read_expmap` (radians, or degrees with
    ``euler="ZYX"``; their first row is a T-pose, ``drop_tpose=True`` drops it); ``options`` go to
    that reader. ``cmu_02_01_right_side`` is a small CSV with flat ``joint_channel`` columns.

    Examples
    --------
    >>> frame = load("cmu_02_01_right_side")
    >>> frame.shape
    (343, 12)
    >>> frame.attrs["frame_rate"]
    120.0
    >>> load("cmu_02_01")["RightArm"].columns.tolist()
    ['Zrotation', 'Yrotation', 'Xrotation']
    """
    file = path(name)
    kind = _FILES[name][1]
    if kind in ("bvh", "expmap"):
        import inspect

        reader = read_bvh if kind == "bvh" else read_expmap
        accepted = set(inspect.signature(reader).parameters) - {"path"}
        unknown = sorted(set(options) - accepted)
        if unknown:
            raise UnknownOptionError(f"unknown option {unknown[0]!r} for dataset {name!r}; it takes "
                                     f"{sorted(accepted)} ({reader.__name__})")
        return reader(file, **options)
    if options:
        raise UnknownOptionError(f"dataset {name!r} takes no options, got {sorted(options)}")
    table = pd.read_csv(file)
    time = pd.to_timedelta(table.pop("time"), unit="s")
    dt = float(time.diff().dropna().dt.total_seconds().median())
    rate = round(1.0 / dt, 2)
    table.index = pd.timedelta_range(0, periods=len(table), freq=pd.Timedelta(seconds=1 / rate), name="time")
    table.attrs["frame_rate"] = rate
    table.attrs["source"] = name
    return table
