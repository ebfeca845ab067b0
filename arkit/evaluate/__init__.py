"""Evaluation of prediction through occlusion on real motion (``occlusion_benchmark``)."""

from . import baselines
from .limbs import limb_frame, limb_groups
from .occlusion import OcclusionResult, Window, occlusion_benchmark, pooled_summary
from .protocol import PROTOCOL_V2, OcclusionProtocol, load_protocol
from .predictors import ARKalman, VARKalman, default_predictors, inertial, small_sample_factor

__all__ = ["ARKalman", "OcclusionProtocol", "OcclusionResult", "PROTOCOL_V2", "VARKalman", "Window", "baselines", "default_predictors", "inertial",
           "limb_frame", "limb_groups", "load_protocol", "occlusion_benchmark", "pooled_summary", "small_sample_factor"]
