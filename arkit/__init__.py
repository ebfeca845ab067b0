"""arkit: predict human joint angles through occlusion.

AR models of joint-angle series (Levinson-Durbin, least squares, Burg), their
companion state-space form and Kalman filter, and prediction through the gaps
where a limb is hidden, after Ota, Hayami, Kawada and Yamamoto.
"""

from . import errors
from .ar import ARFit, ARModel, fit_ar, select_order
from .statespace import StateSpace
from . import kalman
from .forecast import Forecast
from .kalman import KalmanFilter, KalmanResult
from .smoother import SmootherResult
from .gaps import GapPrediction, predict_gaps
from .errors import (
    ArkitError,
    BVHFormatError,
    IllConditionedWarning,
    UnstableModelWarning,
)

__version__ = "0.1.0"

__all__ = [
    "ARFit",
    "ARModel",
    "ArkitError",
    "StateSpace",
    "Forecast",
    "KalmanFilter",
    "KalmanResult",
    "SmootherResult",
    "kalman",
    "GapPrediction",
    "predict_gaps",
    "BVHFormatError",
    "IllConditionedWarning",
    "UnstableModelWarning",
    "errors",
    "fit_ar",
    "select_order",
]
