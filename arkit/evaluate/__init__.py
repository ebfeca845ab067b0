"""Evaluation of prediction through occlusion on real motion (``occlusion_benchmark``)."""

from . import baselines
from .limbs import limb_frame, limb_groups
from .occlusion import OcclusionResult, Window, occlusion_benchmark, pooled_summary

__all__ = ["OcclusionResult", "Window", "baselines", "limb_frame", "limb_groups", "occlusion_benchmark", "pooled_summary"]
