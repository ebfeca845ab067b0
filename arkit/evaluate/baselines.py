"""Baselines for prediction through occlusion, and the fillers practitioners use offline.

Causal baselines take the visible history of the hidden channels (frames before the gap,
oldest first) and the gap length, and return the predicted angles.

Offline fillers (:func:`linear_fill`, :func:`cubic_fill`, :func:`pchip_fill`,
:func:`akima_fill`, :func:`butterworth_fill`, :func:`pattern_fill`) also take the frames
*after* the gap, as when a recording is cleaned. Frame ``i`` of ``before`` (``m`` frames) is at
time ``i - m``, the gap is at ``0 .. steps - 1`` and frame ``j`` of ``after`` at ``steps + j``.
With no frame after the gap there is nothing to interpolate towards, and every filler holds the
last seen pose (:func:`zero_velocity`), the causal answer.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_frame_2d, check_order, check_positive
from ..errors import ArkitValueError, InsufficientDataError

__all__ = ["zero_velocity", "constant_velocity", "damped_velocity", "linear_fill", "cubic_fill", "pchip_fill",
           "akima_fill", "butterworth_fill", "pattern_fill", "FILLERS"]


def _checked(history, steps, need: int) -> tuple[np.ndarray, int]:
    """The history as a finite (frames, channels) array with at least ``need`` frames."""
    values, _ = as_frame_2d(history, "history")
    if len(values) < need:
        raise InsufficientDataError(f"history needs at least {need} frame(s), got {len(values)}")
    return values, check_order(steps, "steps", minimum=1)


def zero_velocity(history: np.ndarray, steps: int) -> np.ndarray:
    """Hold the last seen pose: ``y_{n+i} = y_n``.

    Examples
    --------
    >>> zero_velocity(np.array([[0.0], [1.0], [3.0]]), 2)
    array([[3.],
           [3.]])
    """
    history, steps = _checked(history, steps, 1)
    return np.repeat(history[-1:], steps, axis=0)


def constant_velocity(history: np.ndarray, steps: int) -> np.ndarray:
    """The paper's inertial baseline: ``y_{n+i} = y_n + i (y_n - y_{n-1})``.

    Examples
    --------
    >>> constant_velocity(np.array([[0.0], [1.0], [3.0]]), 2)
    array([[5.],
           [7.]])
    """
    history, steps = _checked(history, steps, 2)
    v = history[-1] - history[-2]
    return history[-1] + np.arange(1, steps + 1)[:, None] * v


def damped_velocity(history: np.ndarray, steps: int, damping: float = 0.9) -> np.ndarray:
    """Velocity that decays geometrically: ``y_{n+i} = y_n + v sum_{j=1}^i d^j``.

    ``damping`` is per frame; 0.9 halves the velocity in about 6.6 frames (0.22 s
    at 30 fps), a fixed choice made before looking at any evaluation.

    Examples
    --------
    >>> damped_velocity(np.array([[0.0], [1.0]]), 2, damping=0.5)
    array([[1.5 ],
           [1.75]])
    """
    history, steps = _checked(history, steps, 2)
    damping = check_positive(damping, "damping")
    if damping > 1:
        raise ArkitValueError(f"damping must lie in [0, 1] (a per-frame velocity factor), got {damping:g}")
    v = history[-1] - history[-2]
    gain = np.cumsum(damping ** np.arange(1, steps + 1))
    return history[-1] + gain[:, None] * v


def _sides(before, after, steps) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, np.ndarray]:
    """``before`` and ``after`` as arrays with the same channels, the gap length, and the times
    of the known frames and of the gap."""
    before, steps = _checked(before, steps, 1)
    if after is None or np.size(after) == 0:
        after = np.empty((0, before.shape[1]))
    else:
        after, _ = as_frame_2d(after, "after")
    if after.shape[1] != before.shape[1]:
        raise ArkitValueError(f"after has {after.shape[1]} channel(s) and before {before.shape[1]}; "
                              "give the same channels on both sides of the gap")
    t_known = np.r_[np.arange(-len(before), 0), steps + np.arange(len(after))].astype(float)
    return before, after, steps, t_known, np.arange(steps, dtype=float)


def _interpolate(kind, before, after, steps, need: int) -> np.ndarray:
    before, after, steps, t, gap = _sides(before, after, steps)
    if len(after) == 0:
        return zero_velocity(before, steps)
    y = np.vstack([before, after])
    if len(y) < need:
        raise InsufficientDataError(f"{kind.__name__ if hasattr(kind, '__name__') else kind} needs at least "
                                    f"{need} known frames around the gap, got {len(y)}")
    return kind(t, y)(gap)


def linear_fill(before, steps: int, after=None) -> np.ndarray:
    """Straight line from the last frame before the gap to the first frame after it.

    Examples
    --------
    >>> linear_fill(np.array([[0.0], [1.0]]), 2, after=np.array([[4.0]]))
    array([[2.],
           [3.]])
    """
    before, after, steps, t, gap = _sides(before, after, steps)
    if len(after) == 0:
        return zero_velocity(before, steps)
    return np.column_stack([np.interp(gap, t, y) for y in np.vstack([before, after]).T])


def cubic_fill(before, steps: int, after=None) -> np.ndarray:
    """A cubic spline through every known frame (``scipy.interpolate.CubicSpline``, not-a-knot ends).

    Examples
    --------
    >>> y = (np.arange(-4, 6.0) ** 3)[:, None]  # a cubic is reproduced exactly
    >>> cubic_fill(y[:4], 2, after=y[6:]).ravel().round(9).tolist()
    [0.0, 1.0]
    """
    from scipy.interpolate import CubicSpline

    return _interpolate(lambda t, y: CubicSpline(t, y, axis=0), before, after, steps, 2)


def pchip_fill(before, steps: int, after=None) -> np.ndarray:
    """Shape-preserving piecewise cubic Hermite interpolation (``scipy.interpolate.PchipInterpolator``).

    Examples
    --------
    >>> pchip_fill(np.array([[0.0], [1.0]]), 1, after=np.array([[2.0], [3.0]])).ravel().tolist()
    [1.5]
    """
    from scipy.interpolate import PchipInterpolator

    return _interpolate(lambda t, y: PchipInterpolator(t, y, axis=0), before, after, steps, 2)


def akima_fill(before, steps: int, after=None) -> np.ndarray:
    """Akima's local cubic interpolation (``scipy.interpolate.Akima1DInterpolator``).

    Examples
    --------
    >>> y = np.arange(8.0)[:, None]  # a straight line is reproduced exactly
    >>> akima_fill(y[:3], 2, after=y[5:]).ravel().tolist()
    [3.0, 4.0]
    """
    from scipy.interpolate import Akima1DInterpolator

    return _interpolate(lambda t, y: Akima1DInterpolator(t, y, axis=0), before, after, steps, 3)


def butterworth_fill(before, steps: int, after=None, *, fps: float = 30.0, cutoff: float = 6.0,
                     order: int = 4) -> np.ndarray:
    """The Pose2Sim recipe: interpolate the gap with a cubic spline, then low-pass the whole series
    with a zero-phase Butterworth filter, and keep the filtered gap.

    ``scipy.signal.filtfilt`` runs the filter forward and backward, which doubles its order, so
    the filter designed has order ``order // 2`` and the result the stated ``order``. Pose2Sim's
    defaults are 6 Hz and order 4 (its guide: 3-6 Hz for walking, higher for fast motion).

    Examples
    --------
    A slow sinusoid (1 Hz, far below the cut-off) passes almost unchanged, so the fill is
    nearly the cubic spline's:

    >>> t = np.arange(90) / 30
    >>> y = np.sin(2 * np.pi * t)[:, None]
    >>> fill = butterworth_fill(y[:40], 10, after=y[50:])
    >>> bool(np.abs(fill - cubic_fill(y[:40], 10, after=y[50:])).max() < 0.01)
    True
    """
    from scipy import signal

    fps = check_positive(fps, "fps", strict=True)
    cutoff = check_positive(cutoff, "cutoff", strict=True)
    if cutoff >= fps / 2:
        raise ArkitValueError(f"cutoff ({cutoff:g} Hz) must be below the Nyquist frequency ({fps / 2:g} Hz)")
    order = check_order(order, "order", minimum=2)
    before, after, steps, t, gap = _sides(before, after, steps)
    if len(after) == 0:
        return zero_velocity(before, steps)
    y = np.vstack([before, cubic_fill(before, steps, after), after])
    b, a = signal.butter(order // 2, cutoff / (fps / 2))
    pad = 3 * max(len(a), len(b))
    if len(y) <= pad:
        raise InsufficientDataError(f"the Butterworth filter needs more than {pad} frames around the gap, got {len(y)}")
    return signal.filtfilt(b, a, y, axis=0)[len(before):len(before) + steps]


def pattern_fill(before, steps: int, after=None, *, donors_before, donors_gap, donors_after=None) -> np.ndarray:
    """Copy the shape of the most correlated visible channel ("pattern fill", as in Vicon Nexus).

    For each hidden channel the donor is the visible channel whose frame-to-frame changes have
    the largest absolute correlation with the channel's over the known frames. The fill is the
    donor scaled by the least-squares slope of those changes, plus an offset that runs linearly
    from the gap's last known frame before to its first known frame after, so the fill meets
    both ends. Without frames after the gap the offset is held at its value before it.

    Parameters
    ----------
    before, steps, after :
        The hidden channels, as for the other fillers.
    donors_before, donors_gap, donors_after : array_like
        The visible channels before, during and after the gap.

    Examples
    --------
    >>> t = np.arange(20.0)
    >>> arm, leg = 2 * np.sin(t / 3), np.sin(t / 3)  # the arm is twice the leg
    >>> fill = pattern_fill(arm[:8, None], 4, arm[12:, None], donors_before=leg[:8, None],
    ...                     donors_gap=leg[8:12, None], donors_after=leg[12:, None])
    >>> bool(np.allclose(fill[:, 0], arm[8:12]))
    True
    """
    before, after, steps, _, _ = _sides(before, after, steps)
    db, da_, _, _, _ = _sides(donors_before, donors_after, len(after) or 1)
    if len(db) != len(before) or len(da_) != len(after):
        raise ArkitValueError("the donors must have as many frames before and after the gap as the hidden channels")
    dg, _ = as_frame_2d(donors_gap, "donors_gap")
    if dg.shape != (steps, db.shape[1]):
        raise ArkitValueError(f"donors_gap must have shape ({steps}, {db.shape[1]}), got {dg.shape}")
    if len(before) < 3:
        raise InsufficientDataError("pattern_fill needs at least 3 frames before the gap to choose a donor")
    # frame-to-frame changes inside each known run (never across the gap)
    dy = np.vstack([np.diff(before, axis=0), np.diff(after, axis=0)])
    dd = np.vstack([np.diff(db, axis=0), np.diff(da_, axis=0)])
    dyc, ddc = dy - dy.mean(0), dd - dd.mean(0)
    sy, sd = np.sqrt((dyc**2).sum(0)), np.sqrt((ddc**2).sum(0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(sd[:, None] * sy[None, :] > 0, (ddc.T @ dyc) / (sd[:, None] * sy[None, :]), 0.0)
    out = np.empty((steps, before.shape[1]))
    for j in range(before.shape[1]):
        d = int(np.argmax(np.abs(corr[:, j])))
        slope = float(ddc[:, d] @ dyc[:, j] / sd[d] ** 2) if sd[d] > 0 else 0.0
        shape = slope * dg[:, d]
        start = before[-1, j] - slope * db[-1, d]
        if len(after):
            stop = after[0, j] - slope * da_[0, d]
            w = np.arange(1, steps + 1) / (steps + 1)
            out[:, j] = shape + start + w * (stop - start)
        else:
            out[:, j] = shape + start
    return out


#: The practitioners' offline fillers by name (``pattern_fill`` needs the visible channels too).
FILLERS = {"linear": linear_fill, "cubic spline": cubic_fill, "PCHIP": pchip_fill, "Akima": akima_fill,
           "Butterworth spline": butterworth_fill, "pattern fill": pattern_fill}
