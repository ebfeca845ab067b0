"""Shared pieces of the command line: reading input, channel selection, progress, output."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import pandas as pd

from ..errors import ShapeError

__all__ = ["Progress", "flatten", "jobs_arg", "load_angles", "order_arg", "pick_channels", "rate_arg"]


class Progress:
    """A one-line progress bar on stderr, for anything longer than a few seconds."""

    def __init__(self, label: str, stream=None):
        self.label, self.stream, self.start = label, stream or sys.stderr, time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        width = 30
        filled = int(width * done / max(total, 1))
        elapsed = time.perf_counter() - self.start
        end = "\n" if done >= total else ""
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} "
                          f"{elapsed:5.1f}s{end}")
        self.stream.flush()


def flatten(frame: pd.DataFrame) -> pd.DataFrame:
    """Name MultiIndex columns ``joint/channel`` (BVH), keeping attrs."""
    if isinstance(frame.columns, pd.MultiIndex):
        attrs = dict(frame.attrs)
        frame = frame.set_axis(["/".join(map(str, c)) for c in frame.columns], axis=1)
        frame.attrs.update(attrs)
    return frame


def load_angles(path: str) -> pd.DataFrame:
    """Read a BVH/CSV/.mot file, unwrapped, with flat ``joint/channel`` column names."""
    from ..io import read_angles, unwrap_angles

    return flatten(unwrap_angles(read_angles(path)))


def order_arg(text: str) -> int:
    """argparse type of ``--max-order``: a whole number >= 0 (a usage error, exit 2, otherwise)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def jobs_arg(text: str) -> int:
    """argparse type of a count such as ``--jobs`` or ``--max-frames``: a whole number >= 1."""
    value = order_arg(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def rate_arg(text: str) -> float:
    """argparse type of ``--fps``: a positive, finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive frame rate, got {text}")
    return value


def _varies(x: np.ndarray) -> bool:
    """Some finite values differ. A channel with NaN is kept, so that fitting it reports the NaN
    (np.ptp would be NaN and drop the channel without a word)."""
    x = x[np.isfinite(x)]
    return x.size > 0 and x.max() > x.min()


def pick_channels(frame: pd.DataFrame, channels: list[str] | None) -> list[str]:
    """Resolve ``--channels``: exact names, or a joint name meaning its rotation channels.

    Without ``--channels``: every varying non-position channel.
    """
    cols = [str(c) for c in frame.columns]
    if not channels:
        return [c for c in cols if "position" not in c.lower() and _varies(frame[c].to_numpy(dtype=float))]
    out = []
    for want in channels:
        if want in cols:
            out.append(want)
            continue
        joint = [c for c in cols if c.split("/")[0] == want and "rotation" in c.lower()]
        if not joint:
            raise ShapeError(f"unknown channel {want!r}; channels look like {cols[:4]}")
        out += joint
    return list(dict.fromkeys(out))
