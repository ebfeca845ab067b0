"""arkit: predict human joint angles through occlusion.

AR models of joint-angle series (Levinson-Durbin, least squares, Burg), their
companion state-space form and Kalman filter, and prediction through the gaps
where a limb is hidden, after Ota, Hayami, Kawada and Yamamoto.

``import arkit`` loads only the exception types: every other public name is
imported from its subpackage on first use (PEP 562), so that a user who only
fits AR models never pays for OpenCV, matplotlib or scipy.signal, and the CLI
starts at once. ``dir(arkit)`` and tab completion list every public name.
"""

from __future__ import annotations

import importlib

from . import errors
from .errors import (
    ArkitError,
    BVHFormatError,
    GapWarning,
    IllConditionedWarning,
    UnstableModelWarning,
)

__version__ = "0.1.0"

#: public name -> the module it is imported from on first access
_LAZY = {
    "ARFit": ".ar", "ARModel": ".ar", "fit_ar": ".ar", "select_order": ".ar", "OrderSelection": ".ar",
    "Skeleton": ".io", "read_angles": ".io", "read_bvh": ".io", "read_expmap": ".io", "resample": ".io",
    "unwrap_angles": ".io", "write_angles": ".io",
    "StateSpace": ".statespace",
    "VARFit": ".var", "VARModel": ".var", "fit_var": ".var",
    "Forecast": ".kalman", "KalmanFilter": ".kalman", "KalmanResult": ".kalman",
    "SmootherResult": ".kalman",
    "GapPrediction": ".gaps", "predict_gaps": ".gaps", "predict_gaps_var": ".gaps",
}
#: subpackages reachable as attributes (``arkit.tracking`` imports OpenCV only then)
_SUBMODULES = ("ar", "batch", "datasets", "evaluate", "io", "kalman", "plot", "statespace", "tracking",
               "var", "gaps")

__all__ = sorted(["ArkitError", "BVHFormatError", "GapWarning", "IllConditionedWarning",
                  "UnstableModelWarning", "errors", "kalman", "tracking", *_LAZY])


def __getattr__(name: str):
    """Import a public name (or a subpackage) on first access, then keep it in the module."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'arkit' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__) | set(_SUBMODULES))
