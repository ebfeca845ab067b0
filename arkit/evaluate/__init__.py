"""Evaluation of prediction through occlusion on real motion (``occlusion_benchmark``)."""

from . import baselines
from .occlusion import OcclusionResult, Window, occlusion_benchmark, pooled_summary

__all__ = ["OcclusionResult", "Window", "baselines", "occlusion_benchmark", "pooled_summary"]
