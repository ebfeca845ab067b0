"""Prediction through occlusion gaps: one channel at a time, or all channels jointly.

:func:`predict_gaps` (``univariate.py``) fits an AR model per channel and
predicts each gap with the Kalman filter (eqs. 16-17), or fills it with the
smoother; :func:`predict_gaps_var` (``joint.py``) fits one vector AR model to all
channels, so that the visible joints inform the hidden ones. Both return a
:class:`GapPrediction` (``result.py``).
"""

from .joint import predict_gaps_var
from .result import GapPrediction
from .univariate import predict_gaps

__all__ = ["GapPrediction", "predict_gaps", "predict_gaps_var"]
