"""Tracking: the articulated body, the camera, the renderer, the gradient solve and the tracker."""

from .body import Body, Shape
from .camera import Camera
from .render import Occluder, SyntheticVideo, render_motion

__all__ = ["Body", "Camera", "Occluder", "Shape", "SyntheticVideo", "render_motion"]
