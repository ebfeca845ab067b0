"""Order selection for many channels at once.

Levinson and Burg run all channels through one vectorised recursion (a leading
channel axis); least squares factorises each channel's structured Gram matrix,
which costs O(n M) per channel.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd

from .._validate import as_frame_2d, check_not_constant, unit_scale
from .burg import burg_path
from .criteria import information_criteria, select
from .levinson import levinson_path
from .lsq import lsq_path

__all__ = ["select_order_frame"]


def select_order_frame(frame: pd.DataFrame, methods: tuple[str, ...], criterion: str,
                       orders: Callable[[int], tuple[int, dict[str, int]]]) -> pd.DataFrame:
    """The ``select_order`` table of every column of ``frame``: columns ``(channel, method)``.

    ``orders(n)`` gives the table's largest order and each method's, for series of length n
    (:func:`arkit.ar.fit.select_order` passes its defaults, so that they live in one place).
    """
    X, _ = as_frame_2d(frame, "y")
    n, c = X.shape
    for j, name in enumerate(frame.columns):
        check_not_constant(X[:, j], f"channel {name!r}")
    max_order, orders_by_method = orders(n)
    Xc, scale = unit_scale((X - X.mean(axis=0)).T.copy(), "y")  # (c, n), (c, 1)
    s2 = scale**2
    values: dict[str, np.ndarray] = {}
    for method in methods:
        M = orders_by_method[method]
        if method == "levinson":
            path = levinson_path(Xc, M)
            values[method] = information_criteria(path.sigma2 * s2, path.nobs)[criterion]
        elif method == "burg":
            path = burg_path(Xc, M)
            values[method] = information_criteria(path.sigma2 * s2, path.nobs)[criterion]
        else:
            rows = []
            for j in range(c):
                path = lsq_path(Xc[j], M)
                rows.append(information_criteria(path.sigma2 * s2[j, 0], path.nobs)[criterion])
            values[method] = np.vstack(rows)
    keys = [(ch, m) for ch in frame.columns for m in methods]
    data = np.column_stack([values[m][j] for j in range(c) for m in methods])
    table = pd.DataFrame(data, index=pd.RangeIndex(max_order + 1, name="order"),
                         columns=pd.MultiIndex.from_tuples(keys, names=["channel", "method"]))
    table.attrs["selected"] = {key: select(table[key].to_numpy()) for key in keys}
    table.attrs["criterion"] = criterion
    return table
