"""What the tracker returns: angles, status, variance and support per frame."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

__all__ = ["TrackResult", "STATES"]

#: what ``TrackResult.status`` says of a DOF in a frame
STATES = ("tracked", "predicted", "lost", "unobservable")
TRACKED, PREDICTED, LOST, UNOBSERVABLE = STATES


@dataclass(frozen=True, eq=False)
class TrackResult:
    """The output of :meth:`GradientTracker.track`.

    Attributes
    ----------
    angles : DataFrame
        The tracked DOFs per frame, columns (joint, channel), on a TimedeltaIndex.
    status : DataFrame
        Per frame and DOF: ``"tracked"`` (solved from the image); ``"predicted"``
        (its segment is in view of the model but covered: the value is the AR /
        Kalman prediction); ``"lost"`` (in view but not found where predicted:
        predicted while the tracker searches for it); ``"unobservable"`` (no camera
        can see enough of the segment, e.g. the far arm in a side view: predicted,
        or held where there is no history).
    variance : DataFrame
        Variance of each value: the predictor's where predicted, the least-squares
        estimate ``s^2 (G^T W G)^{-1}`` where tracked.
    support : DataFrame
        Per frame and segment, the fraction of the segment's visible sample points
        that fit (inliers); NaN where the model shows no points of it.

    Examples
    --------
    >>> import numpy as np
    >>> idx = pd.timedelta_range(0, periods=3, freq="33ms")
    >>> cols = pd.MultiIndex.from_tuples([("RightLeg", "Xrotation")])
    >>> angles = pd.DataFrame(np.zeros((3, 1)), index=idx, columns=cols)
    >>> status = pd.DataFrame([["tracked"], ["predicted"], ["tracked"]], index=idx, columns=cols)
    >>> print(TrackResult(angles, status, angles, pd.DataFrame(index=idx)).summary())
    3 frames
      RightLeg Xrotation: 2 tracked, 1 predicted
    """

    angles: pd.DataFrame
    status: pd.DataFrame
    variance: pd.DataFrame
    support: pd.DataFrame

    def to_frame(self) -> pd.DataFrame:
        """Angles, status and variance side by side (a column level ``field``)."""
        return pd.concat({"angle": self.angles, "status": self.status, "variance": self.variance},
                         axis=1, names=["field"])

    def summary(self) -> str:
        """One line per DOF: how many frames had each status (the ones that occur)."""
        lines = [f"{len(self.angles)} frames"]
        for col in self.status.columns:
            counts = self.status[col].value_counts()
            parts = [f"{int(counts.get(s, 0))} {s}" for s in STATES if s in (TRACKED, PREDICTED) or counts.get(s, 0)]
            lines.append(f"  {col[0]} {col[1]}: " + ", ".join(parts))
        return "\n".join(lines)
