"""Tracking: the articulated body, the camera, the renderer, the gradient solve and the tracker.

The paper's section 2: a body model ``p = f(q)`` (eq. (2)) with its Jacobian
(eq. (3)), seen by a pinhole camera (Fig. 1); the spatio-temporal gradient
constraint (eq. (1)) written for every visible body point and solved by robust
least squares; and the hand-off of occluded limbs to AR prediction.

This subpackage needs OpenCV; ``import arkit`` does not load it until
``arkit.tracking`` is used.
"""

from .appearance import KeyframeBank
from .body import Body, Shape
from .calibration import read_calibration
from .initialise import InitialPose, initial_pose
from .camera import Camera
from .frames import read_frames, video_info
from .initfile import TrackInit, make_body, read_init
from .render import Occluder, SyntheticVideo, draw_overlay, render_motion
from .tracker import GradientTracker, TrackResult
from .options import TrackerOptions
from .video import full_poses, overlay_frame, read_video_for, track_video, write_overlay_video, write_overlays

__all__ = ["Body", "Camera", "GradientTracker", "KeyframeBank", "Occluder", "Shape", "SyntheticVideo",
           "TrackInit", "TrackResult", "TrackerOptions", "draw_overlay", "full_poses", "make_body", "overlay_frame",
           "read_calibration", "initial_pose", "InitialPose", "read_frames", "read_init", "read_video_for", "render_motion", "track_video", "video_info",
           "write_overlay_video",
           "write_overlays"]
