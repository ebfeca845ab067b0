"""Combine predictors by their score inside the history, and calibrate the combination there.

No model wins everywhere: the joint model helps where the visible limbs carry the hidden one
(gait), the univariate AR where the hidden limb moves on its own, and holding the last angle
where the motion is erratic. :class:`Stacked` runs every candidate on pseudo-gaps cut from the
end of the history (:func:`arkit.evaluate.calibration.pseudo_windows`; the candidates are fitted
only on the frames before each pseudo-gap), weighs each candidate by the inverse of its mean
squared error there (Bates and Granger 1969: the optimal weights of uncorrelated forecasts), and
gives the combination the weighted mean of the candidates' variances, each rescaled by that
candidate's own standardised errors on the same pseudo-gaps (the factor of
:class:`arkit.evaluate.calibration.HistoryCalibrated`; a candidate without a variance gets its
pseudo-gap mean squared error at each step). The weighted mean of the variances, not the variance
of the weighted mean, is conservative on purpose: the weights are chosen on those same pseudo-gaps.
Nothing is tuned on the window being scored.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_order
from ..errors import ArkitError, ArkitTypeError, ArkitValueError
from .calibration import pseudo_windows
from .window import Window

__all__ = ["Stacked"]


def _call(p, w: Window):
    mean, var = p(w)
    mean = np.asarray(mean, dtype=float)
    var = np.full_like(mean, np.nan) if var is None else np.asarray(var, dtype=float)
    return mean, var


class Stacked:
    """Inverse-MSE combination of ``candidates``, weighed and calibrated on the history.

    Parameters
    ----------
    candidates : mapping name -> predictor
        Predictors ``Window -> (mean, var)``; a ``None`` variance is taken from the
        pseudo-gaps' squared errors of that candidate at each step.
    folds : int
        Pseudo-gaps cut from the end of the history.
    length : int
        Frames in a pseudo-gap (at most a third of the history), as in
        :func:`arkit.evaluate.calibration.pseudo_windows`.

    Examples
    --------
    >>> import numpy as np, pandas as pd, pickle
    >>> from arkit.evaluate import inertial, baselines
    >>> from arkit.evaluate.predictors import ARKalman
    >>> y = 10 * np.sin(2 * np.pi * np.arange(130) / 23)
    >>> frame = pd.DataFrame({"a": y, "b": -y})
    >>> w = Window(frame.iloc[:100], ["a"], frame[["b"]].iloc[100:], 30)
    >>> s = Stacked({"AR": ARKalman("lsq"), "hold": inertial(baselines.zero_velocity)})
    >>> mean, var = s(w)
    >>> bool(np.abs(mean[:, 0] - y[100:]).max() < 1e-3)
    True
    >>> pickle.loads(pickle.dumps(s)).weights(w)["AR"] > 0.999
    True
    """

    def __init__(self, candidates, folds: int = 1, length: int = 30):
        if not isinstance(candidates, dict) or not candidates:
            raise ArkitValueError("candidates must be a non-empty dict name -> predictor")
        for name, p in candidates.items():
            if not callable(p):
                raise ArkitTypeError(f"candidate {name!r} is not callable")
        self.candidates = dict(candidates)
        self.folds = check_order(folds, "folds", minimum=1)
        self.length = check_order(length, "length", minimum=1)

    def __repr__(self) -> str:
        return f"Stacked({', '.join(self.candidates)}; folds={self.folds})"

    def _pseudo(self, window: Window):
        """Per candidate: the pseudo-gaps' (mean, var) and their truths."""
        runs = []
        for pw, truth in pseudo_windows(window, self.folds, self.length):
            out = {}
            try:
                for name, p in self.candidates.items():
                    out[name] = _call(p, pw)
            except (ArkitError, np.linalg.LinAlgError):
                continue
            runs.append((out, truth))
        return runs

    def _weights(self, runs) -> dict:
        names = list(self.candidates)
        if not runs:
            return {n: 1.0 / len(names) for n in names}
        mse = np.array([np.mean([np.mean((truth - out[n][0]) ** 2) for out, truth in runs]) for n in names])
        if not np.all(np.isfinite(mse)):
            mse = np.where(np.isfinite(mse), mse, np.inf)
        if np.any(mse == 0):
            w = (mse == 0).astype(float)
        else:
            w = 1.0 / mse
        return dict(zip(names, (w / w.sum()).tolist()))

    def weights(self, window: Window) -> dict:
        """The candidates' weights for this window."""
        return self._weights(self._pseudo(window))

    @staticmethod
    def _combine(outs: dict, w: dict, fallback_var: dict):
        mean = sum(w[n] * outs[n][0] for n in w)
        var = sum(w[n] * np.where(np.isnan(outs[n][1]), fallback_var[n], outs[n][1]) for n in w)
        return mean, var

    def __call__(self, window: Window):
        runs = self._pseudo(window)
        w = self._weights(runs)
        outs = {n: _call(p, window) for n, p in self.candidates.items() if w[n] > 0}
        w = {n: w[n] for n in outs}
        steps = window.steps
        # a candidate with no variance: its pseudo-gap squared errors per step (held past their end)
        fallback = {}
        for n in w:
            if runs:
                e2 = np.mean([np.mean((truth - out[n][0]) ** 2, axis=1) for out, truth in runs], axis=0)
                e2 = np.r_[e2, np.full(max(steps - e2.size, 0), e2[-1])][:steps]
            else:
                e2 = np.full(steps, np.nan)
            fallback[n] = e2[:, None]
        # calibrate each candidate by its own standardised pseudo-gap errors (not by the
        # combination's: its weights were chosen on those errors, which would be optimistic)
        factor = {}
        for n in w:
            z2 = [((truth - out[n][0]) ** 2 / out[n][1])[np.isfinite(out[n][1]) & (out[n][1] > 0)]
                  for out, truth in runs]
            z2 = np.concatenate(z2) if z2 else np.zeros(0)
            z2 = z2[np.isfinite(z2)]
            factor[n] = float(z2.mean()) if z2.size else 1.0
        mean, var = self._combine({n: (outs[n][0], outs[n][1] * factor[n]) for n in w}, w, fallback)
        return mean, var
