"""``GapPrediction``: the values, variances and mask of a prediction through gaps."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._wrap import interval

__all__ = ["GapPrediction"]


@dataclass(frozen=True, eq=False)
class GapPrediction:
    """The output of :func:`predict_gaps` and :func:`predict_gaps_var`, on the input's index and columns.

    Attributes
    ----------
    values : Series, DataFrame or ndarray
        The input with its gaps filled by the predictions.
    variance : same type
        The prediction variance: 0 where observed.
    mask : same type, bool
        True where a value was predicted.
    models : dict
        Keyed by channel (column name, the Series' name, or position for array
        input), for every channel: a list of ``(start, stop, model)``, one per gap
        of that channel that was predicted, in time order: the positions
        ``start:stop`` and the model that predicted it. From :func:`predict_gaps`,
        an :class:`~arkit.ARModel` per channel (for ``on="velocity"``, the model of
        the velocities; with ``causal=False`` every gap of a channel shares one
        model). From :func:`predict_gaps_var`, the :class:`~arkit.VARModel` of the
        episode (the frames ``start:stop`` in which any channel was hidden), listed
        under every channel it predicted; with ``causal=False``, an
        :class:`~arkit.gaps.offline.OfflineFit` per gap of the channel (how its
        candidate fills were weighted). A channel with nothing predicted has ``[]``.

    Examples
    --------
    >>> import numpy as np, pandas as pd, arkit
    >>> y = pd.Series(arkit.ARModel([0.9], 1.0).simulate(200, seed=1), name="knee")
    >>> y[150:160] = np.nan
    >>> gp = arkit.predict_gaps(y, order=1)
    >>> [(start, stop, model.order) for start, stop, model in gp.models["knee"]]
    [(150, 160, 1)]
    >>> gp.conf_int(0.05).iloc[150:152].round(2)
         lower  upper
    150  -4.05   0.26
    151  -4.61   1.18
    """

    values: pd.DataFrame | pd.Series | np.ndarray
    variance: pd.DataFrame | pd.Series | np.ndarray
    mask: pd.DataFrame | pd.Series | np.ndarray
    models: dict = field(default_factory=dict, repr=False)

    def conf_int(self, alpha: float = 0.05):
        """Gaussian ``1 - alpha`` intervals ``values -/+ z_{1-alpha/2} sqrt(variance)``.

        A DataFrame with columns ``lower`` and ``upper`` for a Series, ``(channel,
        lower|upper)`` for a DataFrame, an array of shape (..., 2) for array input
        (:func:`arkit._wrap.interval`). Observed entries have zero width; entries
        left unpredicted are NaN.
        """
        return interval(self.values, self.variance, alpha)
