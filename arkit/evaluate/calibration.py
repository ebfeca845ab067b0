"""Intervals calibrated on the history: rescale a predictor's variance by its own errors there.

A model's forecast variance assumes the model is right and its coefficients known. On real
motion neither holds: the coefficients are estimated from a two-second seed (parameter
uncertainty, growing with the horizon) and the motion drifts. :class:`HistoryCalibrated`
measures how wrong the variance is where the truth is known, inside the history: it cuts
``folds`` pseudo-gaps from the end of the history, runs the same predictor on each (fitted
only on the frames before that pseudo-gap, with the visible channels as the real window
has them), and rescales the real window's variance by the mean squared standardised error
over those pseudo-gaps (split-conformal scaling, on the variance instead of a quantile so
that a handful of pseudo-gaps give a stable factor):

    c = mean_{k, h, j} (e_{k,h,j}^2 / var_{k,h,j}),        var <- c var.

The pseudo-gaps are ``length`` frames long (default 30: one second at 30 fps, the longest gap
of the occlusion protocol), at most a third of the history, and each keeps at least half of the
history before it; the predictor never sees the frames it is scored on.
The factor includes parameter uncertainty for free (each pseudo-fit is on a shorter history
than the real one, so it errs toward wide), and misspecification that no formula has.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_order
from ..errors import ArkitError, ArkitTypeError
from .window import Window

__all__ = ["HistoryCalibrated", "pseudo_windows"]


def pseudo_windows(window: Window, folds: int, length: int = 30) -> list[tuple[Window, np.ndarray]]:
    """Up to ``folds`` windows cut from the end of ``window.history``, each with its truth.

    Pseudo-gap length ``s = min(length, n // 3)``; origins ``n - s, n - 2 s, ...`` while at
    least ``n // 2`` frames stay before them. The length does not depend on the real gap's, so
    that the prediction ``i`` frames into a gap does not either (``occlusion_benchmark``'s
    ``reuse``).

    Examples
    --------
    >>> import pandas as pd
    >>> h = pd.DataFrame({"a": np.arange(60.0), "b": np.zeros(60)})
    >>> w = Window(h, ["a"], pd.DataFrame({"b": np.zeros(10)}), 10)
    >>> [(len(p.history), p.steps) for p, _ in pseudo_windows(w, 3)]
    [(40, 20)]
    """
    H = window.history
    n = len(H)
    s = min(int(length), n // 3)
    if s < 1:
        return []
    others = [c for c in window.visible.columns if c in H.columns]
    out = []
    for k in range(1, folds + 1):
        o = n - k * s
        if o < n // 2 or o < 3:
            break
        pw = Window(H.iloc[:o], list(window.hidden), H[others].iloc[o:o + s], s)
        out.append((pw, H[list(window.hidden)].to_numpy(dtype=float)[o:o + s]))
    return out


class HistoryCalibrated:
    """Wrap a predictor that returns a variance; rescale it by the history's pseudo-gaps.

    Parameters
    ----------
    predictor : callable Window -> (mean, var)
    folds : int
        Pseudo-gaps cut from the end of the history (each costs one more call).
    length : int
        Frames in a pseudo-gap (at most a third of the history).

    Examples
    --------
    >>> import pandas as pd, pickle
    >>> from arkit.evaluate.predictors import ARKalman
    >>> rng = np.random.default_rng(0)
    >>> y = np.cumsum(rng.standard_normal(120))
    >>> frame = pd.DataFrame({"a": y, "b": -y})
    >>> w = Window(frame.iloc[:90], ["a"], frame[["b"]].iloc[90:], 30)
    >>> mean, var = HistoryCalibrated(ARKalman())(w)
    >>> bool(np.allclose(mean, ARKalman()(w)[0])), var.shape
    (True, (30, 1))
    >>> pickle.loads(pickle.dumps(HistoryCalibrated(ARKalman())))
    HistoryCalibrated(ARKalman(method='burg', on='angle'), folds=2)
    """

    def __init__(self, predictor, folds: int = 2, length: int = 30):
        if not callable(predictor):
            raise ArkitTypeError(f"predictor must be callable, got {type(predictor).__name__}")
        self.predictor = predictor
        self.folds = check_order(folds, "folds", minimum=1)
        self.length = check_order(length, "length", minimum=1)

    def __repr__(self) -> str:
        return f"HistoryCalibrated({self.predictor!r}, folds={self.folds})"

    def factor(self, window: Window) -> float:
        """The variance factor ``c`` of this window (1 when no pseudo-gap fits or scores)."""
        z2 = []
        for pw, truth in pseudo_windows(window, self.folds, self.length):
            try:
                m, v = self.predictor(pw)
            except (ArkitError, np.linalg.LinAlgError):   # a pseudo-history too short to fit: skip it
                continue
            if v is None:
                continue
            m, v = np.asarray(m, dtype=float), np.asarray(v, dtype=float)
            ok = v > 0
            z2.append(((truth - m) ** 2)[ok] / v[ok])
        z2 = np.concatenate(z2) if z2 else np.zeros(0)
        z2 = z2[np.isfinite(z2)]
        return float(z2.mean()) if z2.size else 1.0

    def __call__(self, window: Window):
        mean, var = self.predictor(window)
        if var is None:
            return mean, var
        return mean, np.asarray(var, dtype=float) * self.factor(window)
