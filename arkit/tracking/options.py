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
        The most Gaussian pyramid levels a frame's solve may use (coarse to fine).
        Each frame uses as many as its fastest segment needs (see ``basin``), at
        least ``min_levels``.
    iterations : int or sequence of int
        Gauss-Newton iterations per level, coarsest first (a single count is used
        on every level; stored as a tuple with one count per level). Default 2 on
        every level but the finest, 3 there. A frame that uses ``n`` levels runs
        the last ``n`` counts.
    min_levels : int
        The fewest levels a frame uses.
    basin : float
        The image displacement (pixels) the solve still captures on the finest
        level; a segment predicted to move ``d`` pixels starts on level
        ``ceil(log2(d / basin))`` (:mod:`arkit.tracking.capture`).
    hypotheses : bool
        Start from several poses (constant velocity, held, the AR one-step
        forecast) and keep, per limb, the best fit (:mod:`arkit.tracking.starts`).
    min_visible : float
        A segment counts as seen only if at least this share of its sample points
        (and ``min_points``) is visible; otherwise its DOFs are ``unobservable``.
    static_cameras : bool
        The cameras do not move: learn their background and reject fits that the
        background explains (:mod:`arkit.tracking.background`).
    background_share : float
        A segment is off the person when the image at its points correlates with
        the learnt background by more than this (normalised correlation), and
        better than with the limb's remembered appearance.
    regain_budget : int
        At most this many occluded or lost groups are tried each frame (in turn).
    foreground_share : float
        With static cameras: a tracked segment with less than this share of its
        visible points on the person's silhouette (the frame's foreground, holes
        filled, not widened) is ``lost`` in that frame; one under it for
        ``foreground_frames`` frames in a row is declared lost. A lost group is
        regained only with this share back on the foreground
        (:mod:`arkit.tracking.support`).
    foreground_frames : int
        See ``foreground_share``.
    known_share : float
        The foreground test judges a segment only where the background is known at
        this share of its visible points or more (a person who never leaves his
        place leaves the background behind him unknown).
    silhouette_cap : float
        The silhouette step pulls points up to this many pixels off the foreground
        into it (farther ones give no pull; :mod:`arkit.tracking.silhouette_fit`).
    silhouette_steps : int
        Gauss-Newton steps of the silhouette step per frame (0: no silhouette step).
    silhouette_gate : float
        With more than this share of the points off the foreground the photometric
        fit is not trusted and the silhouette alone moves the pose.
    search_step : float
        Grid step (degrees) of the re-acquisition search over a lost group's joint
        range (:mod:`arkit.tracking.reacquire`).
    search_after : int
        An occluded group is searched for too (not only a lost one) once this many
        regain trials in a row have failed (an occluder may have passed while the
        prediction drifted), and then after every ``search_after`` further failures.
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

    levels: int = 4
    iterations: tuple | int | None = None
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
    min_levels: int = 2
    basin: float = 3.0
    hypotheses: bool = True
    min_visible: float = 0.0
    static_cameras: bool = True
    background_share: float = 0.7
    regain_budget: int = 2
    search_step: float = 15.0
    search_after: int = 1
    foreground_share: float = 0.5
    foreground_frames: int = 3
    known_share: float = 0.25
    silhouette_cap: float = 12.0
    silhouette_steps: int = 2
    silhouette_gate: float = 0.25

    def __post_init__(self) -> None:
        put = object.__setattr__
        levels = check_order(self.levels, "levels", minimum=1)
        put(self, "levels", levels)
        its = self.iterations
        if its is None:
            its = (2,) * (levels - 1) + (3,)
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
        for name, minimum in (("min_points", 1), ("keyframe_every", 1), ("keyframes", 2), ("min_history", 1),
                              ("min_levels", 1), ("regain_budget", 0),
                              ("search_after", 1), ("foreground_frames", 1), ("silhouette_steps", 0)):
            put(self, name, check_order(getattr(self, name), name, minimum=minimum))
        for name in ("inlier", "memory_slack", "basin", "search_step", "silhouette_cap"):
            put(self, name, check_positive(getattr(self, name), name, strict=True))
        for name in ("min_inlier", "previous_weight", "memory_weight", "velocity", "sigma", "min_radius",
                     "min_facing", "regain_step", "light_memory"):
            put(self, name, check_positive(getattr(self, name), name))
        for name in ("min_visible", "background_share", "foreground_share", "known_share", "silhouette_gate"):
            put(self, name, _fraction(getattr(self, name), name))
        for name in ("shading", "hypotheses", "static_cameras"):
            put(self, name, check_flag(getattr(self, name), name))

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
