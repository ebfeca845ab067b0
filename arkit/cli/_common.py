"""Shared pieces of the command line: reading input, channel selection, progress, output."""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy and pandas load when a command runs, not for --help
    import numpy as np
    import pandas as pd


__all__ = ["HISTORY_PER_ORDER", "Progress", "baseline_fill", "flatten", "group_warnings", "jobs_arg", "load_angles", "order_arg", "pick_channels",
           "rate_arg", "rmse"]

#: frames of history per AR coefficient below which a fit is reported as resting on a short history
HISTORY_PER_ORDER = 10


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
    import pandas as pd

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
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive frame rate, got {text}")
    return value


def _varies(x: np.ndarray) -> bool:
    """Some finite values differ. A channel with NaN is kept, so that fitting it reports the NaN
    (np.ptp would be NaN and drop the channel without a word)."""
    import numpy as np

    x = x[np.isfinite(x)]
    return x.size > 0 and x.max() > x.min()


def pick_channels(frame: pd.DataFrame, channels: list[str] | None) -> list[str]:
    """Resolve ``--channels`` by :func:`arkit.io.resolve_channels`: ``joint/channel``,
    ``joint_channel`` or a joint (its rotation channels), whatever the file's own spelling;
    an unknown name is an error listing the closest names.

    Without ``--channels``: every varying non-position channel.
    """
    from ..io import resolve_channels

    cols = [str(c) for c in frame.columns]
    if not channels:
        return [c for c in cols if "position" not in c.lower() and _varies(frame[c].to_numpy(dtype=float))]
    return [str(c) for c in resolve_channels(frame.columns, list(channels), name="channels")]


def group_warnings(caught) -> list[tuple[str, int, str]]:
    """(category, count, first message) for each category of the recorded warnings, most frequent first.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     for k in range(3):
    ...         warnings.warn(f"channel {k} is short", UserWarning)
    >>> group_warnings(caught)
    [('UserWarning', 3, 'channel 0 is short')]
    """
    groups: dict[str, list[str]] = {}
    for w in caught:
        groups.setdefault(w.category.__name__, []).append(str(w.message))
    return sorted(((k, len(v), v[0]) for k, v in groups.items()), key=lambda g: (-g[1], g[0]))


def baseline_fill(truth: pd.DataFrame, mask: pd.DataFrame, rule: str) -> pd.DataFrame:
    """``truth`` with each masked run replaced by the zero- or constant-velocity prediction from the
    frames before it (:mod:`arkit.evaluate.baselines`)."""
    import numpy as np
    import pandas as pd

    from ..evaluate.baselines import constant_velocity, zero_velocity

    predict, need = {"zero": (zero_velocity, 1), "constant": (constant_velocity, 2)}[rule]
    values, m = truth.to_numpy(dtype=float).copy(), mask.to_numpy(dtype=bool)
    for j in range(values.shape[1]):
        d = np.diff(np.r_[0, m[:, j].astype(int), 0])
        for s, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
            history = values[max(s - need, 0):s, j, None]
            if s >= need and np.isfinite(history).all():
                values[s:e, j] = predict(history, e - s)[:, 0]
            else:
                values[s:e, j] = np.nan
    return pd.DataFrame(values, index=truth.index, columns=truth.columns)


def rmse(pred: pd.DataFrame, truth: pd.DataFrame, mask: pd.DataFrame) -> float:
    """Root mean square of ``pred - truth`` over the masked entries."""
    import numpy as np

    err = (pred.to_numpy(dtype=float) - truth.to_numpy(dtype=float))[mask.to_numpy(dtype=bool)]
    return float(np.sqrt(np.mean(err**2))) if err.size else float("nan")
