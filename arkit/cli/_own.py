"""Files the arkit commands wrote themselves, recognised by their columns, so that ``arkit batch``
does not fit predictions, interval bounds, variances or error tables as if they were motion.

Each command's tables have a signature that a motion file does not:

* ``arkit predict``: columns ``CH lower95``, ``CH upper95`` and ``CH predicted`` for each channel;
* ``arkit demo``: ``errors.csv`` starts with a ``predictor`` column, ``aic_table.csv`` has the
  columns ``channel,method,order,aic``;
* ``arkit batch``: its CSV table starts with ``sequence,channel,nobs``;
* ``arkit track``: ``status.csv`` and ``variance.csv`` beside an ``angles.csv`` with the same
  header (``angles.csv`` itself is joint angles, and is read).
"""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["arkit_output_kind"]

PREDICT_SUFFIXES = (" lower95", " upper95", " predicted")
TABLES = {("predictor",): "arkit demo errors table", ("channel", "method", "order", "aic"): "arkit demo AIC table",
          ("sequence", "channel", "nobs"): "arkit batch table"}


def _header(path: Path) -> list[str] | None:
    """The first non-blank line of a CSV file, split into fields (None if unreadable)."""
    try:
        with open(path, encoding="utf-8-sig", errors="replace", newline="") as f:
            for _, line in zip(range(50), f):
                if line.strip():
                    return [c.strip() for c in next(csv.reader([line]))]
    except (OSError, csv.Error):
        return None
    return None


def arkit_output_kind(path: str | Path) -> str | None:
    """What arkit command wrote ``path`` (e.g. ``'arkit predict output'``), or None for other files.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "arm.csv"
    >>> _ = f.write_text("time,a,a lower95,a upper95,a predicted\\n0,1,1,1,False\\n")
    >>> arkit_output_kind(f)
    'arkit predict output'
    >>> _ = f.write_text("time,a\\n0,1\\n")
    >>> arkit_output_kind(f) is None
    True
    """
    path = Path(path)
    if path.suffix.lower() != ".csv":
        return None
    header = _header(path)
    if not header:
        return None
    if all(any(c.endswith(s) for c in header) for s in PREDICT_SUFFIXES):
        return "arkit predict output"
    for start, kind in TABLES.items():
        if tuple(header[: len(start)]) == start and (len(start) > 1 or len(header) > 1):
            return kind
    if path.name in ("status.csv", "variance.csv") and header[:1] == ["time"]:
        if _header(path.with_name("angles.csv")) == header:
            return f"arkit track {path.stem} table"
    return None
