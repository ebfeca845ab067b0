"""arkit: predict human joint angles through occlusion.

AR models of joint-angle series (Levinson-Durbin, least squares, Burg), their
companion state-space form and Kalman filter, and prediction through the gaps
where a limb is hidden, after Ota, Hayami, Kawada and Yamamoto.
"""

from . import errors
from .ar import ARFit, ARModel, fit_ar, select_order
from .io import Skeleton, read_angles, read_bvh, read_expmap, resample, unwrap_angles, write_angles
from .statespace import StateSpace
from .var import VARFit, VARModel, fit_var
from . import kalman
from .kalman import Forecast, KalmanFilter, KalmanResult, SmootherResult
from .gaps import GapPrediction, predict_gaps, predict_gaps_var
from .errors import (
    ArkitError,
    BVHFormatError,
    GapWarning,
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
    "predict_gaps_var",
    "BVHFormatError",
    "GapWarning",
    "IllConditionedWarning",
    "Skeleton",
    "UnstableModelWarning",
    "VARFit",
    "VARModel",
    "errors",
    "fit_ar",
    "fit_var",
    "read_angles",
    "read_bvh",
    "read_expmap",
    "resample",
    "select_order",
    "tracking",
    "unwrap_angles",
    "write_angles",
]


def __getattr__(name: str):
    """``arkit.tracking`` loads on first use, so that ``import arkit`` does not import OpenCV."""
    if name == "tracking":
        import importlib

        return importlib.import_module(".tracking", __name__)
    raise AttributeError(f"module 'arkit' has no attribute {name!r}")
