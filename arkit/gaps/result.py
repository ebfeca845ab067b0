"""``GapPrediction``: the values, variances and mask of a prediction through gaps."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._validate import two_sided_z

__all__ = ["GapPrediction"]


@dataclass(frozen=True, eq=False)
class GapPrediction:
    """The output of :func:`predict_gaps`, on the input's index and columns.

    Attributes
    ----------
    values : Series, DataFrame or ndarray
        The input with its gaps filled by the predictions.
    variance : same type
        The prediction variance: 0 where observed.
    mask : same type, bool
        True where a value was predicted.
    models : dict
        For each channel (column name, or position for array input), a list of
        ``(start, stop, model)``: the positions ``start:stop`` of a gap and the
        :class:`~arkit.ARModel` that predicted it (for ``on="velocity"``, the
        model of the velocities). With ``causal=False`` every gap of a channel
        shares one model.
    """

    values: pd.DataFrame | pd.Series | np.ndarray
    variance: pd.DataFrame | pd.Series | np.ndarray
    mask: pd.DataFrame | pd.Series | np.ndarray
    models: dict = field(default_factory=dict, repr=False)

    def conf_int(self, alpha: float = 0.05):
        """Gaussian ``1 - alpha`` intervals ``values -/+ z sqrt(variance)`` as (lower, upper)."""
        z = two_sided_z(alpha)
        sd = self.variance ** 0.5
        return self.values - z * sd, self.values + z * sd
