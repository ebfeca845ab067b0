"""pandas at the edges: the one helper that puts the input's labels back on numpy results.

The numerics take and return arrays of shape (rows, k). :class:`Labels` remembers what the
user passed (an array, a Series or a DataFrame; its index, columns and name) and gives each
result back in the same form; :func:`interval` is every result's ``conf_int(alpha)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ._validate import two_sided_z

__all__ = ["Labels", "interval"]


@dataclass(frozen=True, eq=False)
class Labels:
    """How to report observation-space results: the input's type, index and names.

    Examples
    --------
    >>> y = pd.Series([1.0, 2.0, 3.0], index=[10, 20, 30], name="knee")
    >>> labels = Labels.of(y, np.asarray(y)[:, None])
    >>> labels.out(np.array([[4.0], [5.0], [6.0]]))
    10    4.0
    20    5.0
    30    6.0
    Name: knee, dtype: float64
    >>> Labels.of(np.zeros((3, 2)), np.zeros((3, 2))).out(np.ones((3, 2))).shape
    (3, 2)
    """

    n: int
    k: int
    ndim: int
    index: pd.Index | None
    columns: pd.Index | None
    name: object = None

    @classmethod
    def of(cls, y, arr: np.ndarray) -> "Labels":
        """The labels of ``y``, whose values are ``arr`` (n, k)."""
        if isinstance(y, pd.Series):
            return cls(arr.shape[0], 1, 1, y.index, None, y.name)
        if isinstance(y, pd.DataFrame):
            return cls(arr.shape[0], arr.shape[1], 2, y.index, y.columns)
        return cls(arr.shape[0], arr.shape[1], 1 if np.ndim(y) == 1 else 2, None, None)

    @property
    def pandas(self) -> bool:
        """True when the input was a Series or a DataFrame."""
        return self.index is not None

    @property
    def channels(self) -> list:
        """The channel names: the columns, the Series' name, or positions for arrays."""
        if self.columns is not None:
            return list(self.columns)
        if self.ndim == 1 and self.index is not None:
            return [self.name]
        return list(range(self.k))

    def out(self, arr: np.ndarray, index: pd.Index | None = None):
        """An (rows, k) array as the input's type: (rows,) / (rows, k), Series / DataFrame.

        ``index`` replaces the input's index (a forecast's continues it).
        """
        if self.ndim == 1:
            arr = arr[:, 0]
            if self.pandas:
                return pd.Series(arr, index=self.index if index is None else index, name=self.name)
            return arr
        if self.pandas:
            return pd.DataFrame(arr, index=self.index if index is None else index, columns=self.columns)
        return arr


def interval(values, variance, alpha: float):
    """Gaussian ``1 - alpha`` intervals ``values -/+ z_{1-alpha/2} sqrt(variance)``.

    The one ``conf_int`` of arkit's results. For a Series: a DataFrame with columns
    ``lower`` and ``upper`` on its index; for a DataFrame: columns ``(channel, lower|upper)``;
    for an array of shape (...): an array of shape (..., 2), the lower bound first. NaN where
    the variance is NaN (an entry not predicted); zero width where it is 0 (observed).

    Examples
    --------
    >>> interval(np.array([1.0, 2.0]), np.array([0.0, 4.0]), 0.05).round(2)
    array([[ 1.  ,  1.  ],
           [-1.92,  5.92]])
    """
    z = two_sided_z(alpha)
    mean = np.asarray(values, dtype=float)
    sd = np.sqrt(np.asarray(variance, dtype=float))
    out = np.stack([mean - z * sd, mean + z * sd], axis=-1)
    if isinstance(values, pd.Series):
        return pd.DataFrame(out, index=values.index, columns=pd.Index(["lower", "upper"]))
    if isinstance(values, pd.DataFrame):
        cols = pd.MultiIndex.from_product([values.columns, ["lower", "upper"]])
        return pd.DataFrame(out.reshape(len(values), -1), index=values.index, columns=cols)
    return out
