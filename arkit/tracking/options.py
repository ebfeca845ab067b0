"""The settings of the gradient tracker, as one frozen, validated value.

:class:`TrackerOptions` holds every number :class:`~arkit.tracking.GradientTracker`
works with apart from the body, the cameras, the tracked DOFs, the predictor and
the joint limits. ``GradientTracker(body, camera, levels=3)`` and
``GradientTracker(body, camera, options=TrackerOptions(levels=3))`` are the same.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from .._validate import check_flag, check_option, check_order, check_positive
from ..errors import ArkitTypeError, ArkitValueError
from .gradient import LOSSES

__all__ = ["TrackerOptions"]


def _fraction(value, name: str) -> float:
    """A share between 0 and 1."""
    value = check_positive(value, name)
    if value > 1:
        raise ArkitValueError(f"{name} is a fraction of a segment's points, between 0 and 1; got {value:g}")
    return value


@dataclass(frozen=True)
class TrackerOptions:
    """How :class:`~arkit.tracking.GradientTracker` solves, judges and hands off.

    Attributes
    ----------
    levels : int
        Gaussian pyramid levels (coarse to fine).
    iterations : int or sequence of int
        Gauss-Newton iterations per level, coarsest first (a single count is used
        on every level; stored as a tuple with one count per level).
    loss : {"huber", "tukey", "l2"}
        Robust loss of the iteratively reweighted least squares.
    lose_support, regain_support : float
        A segment is declared occluded when the fraction of its visible points that
        are inliers falls below ``lose_support``; an occluded one is tracked again
        once a trial solve reaches ``regain_support``.
    min_points : int
        A segment with fewer visible sample points than this counts as occluded.
    inlier, min_inlier : float
        A point is an inlier when its residual is within ``inlier`` times the typical
        noise level of the track (but at least ``min_inlier`` grey levels).
    previous_weight, memory_weight : float
        Weights of the rows against the previous frame and against the keyframes.
    keyframe_every, keyframes : int
        Every ``keyframe_every`` frames the points' grey levels are kept as a keyframe
        (at most ``keyframes`` of them; see :mod:`arkit.tracking.appearance`).
    velocity : float
        Share of the last frame's change used to extrapolate the starting pose.
    sigma : float
        Gaussian smoothing (pixels) of the finest pyramid level.
    min_radius : float
        A segment's points give rows on a pyramid level only if its radius spans at
        least this many pixels there.
    min_facing : float
        Points whose normal makes a cosine below this with the line of sight (the
        rims of the limbs) are not used.
    min_history : int
        With fewer tracked frames than this, an occluded DOF is extrapolated at its
        last velocity instead of asking the predictor.
    regain_step : float
        The trial solves to regain a segment start from the prediction, the last
        tracked value, and the prediction plus and minus this.
    shading : bool
        Correct the templates for Lambertian shading with a light fitted to the
        tracked points' brightness changes.
    light_memory : float
        Forgetting factor per frame of that fit.
    memory_slack : float
        Keyframe residuals are inliers within ``memory_slack`` times the threshold.

    Examples
    --------
    >>> opts = TrackerOptions(levels=3, iterations=2)
    >>> opts.iterations
    (2, 2, 2)
    >>> opts.replace(loss="tukey").loss
    'tukey'
    """

    levels: int = 2
    iterations: tuple = (2, 3)
    loss: str = "huber"
    lose_support: float = 0.5
    regain_support: float = 0.75
    min_points: int = 10
    inlier: float = 3.0
    min_inlier: float = 12.0
    previous_weight: float = 1.0
    memory_weight: float = 1.0
    keyframe_every: int = 2
    keyframes: int = 240
    velocity: float = 0.8
    sigma: float = 0.0
    min_radius: float = 2.0
    min_facing: float = 0.3
    min_history: int = 30
    regain_step: float = 8.0
    shading: bool = True
    light_memory: float = 0.97
    memory_slack: float = 2.0

    def __post_init__(self) -> None:
        put = object.__setattr__
        levels = check_order(self.levels, "levels", minimum=1)
        put(self, "levels", levels)
        its = self.iterations
        if isinstance(its, (str, bytes)):
            raise ArkitTypeError(f"iterations must be a count or one count per level, got {its!r}")
        its = [check_order(its, "iterations", minimum=1)] * levels if np.isscalar(its) \
            else [check_order(i, "iterations", minimum=1) for i in its]
        if len(its) != levels:
            raise ArkitValueError(f"iterations must give one count per level ({levels}), got {self.iterations!r}")
        put(self, "iterations", tuple(its))
        put(self, "loss", check_option(self.loss, "loss", LOSSES))
        for name in ("lose_support", "regain_support"):
            put(self, name, _fraction(getattr(self, name), name))
        for name, minimum in (("min_points", 1), ("keyframe_every", 1), ("keyframes", 2), ("min_history", 1)):
            put(self, name, check_order(getattr(self, name), name, minimum=minimum))
        for name in ("inlier", "memory_slack"):
            put(self, name, check_positive(getattr(self, name), name, strict=True))
        for name in ("min_inlier", "previous_weight", "memory_weight", "velocity", "sigma", "min_radius",
                     "min_facing", "regain_step", "light_memory"):
            put(self, name, check_positive(getattr(self, name), name))
        put(self, "shading", check_flag(self.shading, "shading"))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names (the keyword arguments :class:`GradientTracker` accepts for them).

        Examples
        --------
        >>> "levels" in TrackerOptions.names()
        True
        """
        return tuple(f.name for f in fields(cls))

    def replace(self, **changes) -> "TrackerOptions":
        """A copy with some options changed (validated again)."""
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            raise ArkitTypeError(f"unknown tracker option(s) {unknown}; the options are {sorted(self.names())}")
        if "levels" in changes and "iterations" not in changes and len(self.iterations) != changes["levels"]:
            changes["iterations"] = self.iterations[-1]
        return replace(self, **changes)
