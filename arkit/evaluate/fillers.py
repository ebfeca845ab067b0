"""Offline gap fillers as predictors for ``occlusion_benchmark(mode="offline")``.

An offline filler maps a :class:`~arkit.evaluate.Window` that carries the frames after the gap
(``window.after``) to ``(mean, var)``, arrays of shape (gap frames, hidden channels); ``var`` is
None for fillers without one. Each is a small picklable class, like the causal predictors.

* :class:`Interpolation` wraps the practitioners' fillers of :mod:`arkit.evaluate.baselines`:
  linear, cubic spline, PCHIP, Akima, the Butterworth-filtered spline of Pose2Sim, and the donor
  pattern fill.
* :class:`ARSmoother` is the univariate AR model and smoother of
  ``arkit.predict_gaps(causal=False)``.
* :class:`VARSmoother` is ``arkit.predict_gaps_var(causal=False)``: arkit's offline default,
  the model-based candidate fills of :mod:`arkit.gaps.offline` (integrated VAR of velocities with
  and without visible donors, stationary AR of the angles) stacked by their score on
  pseudo-gaps inside the data, one set of weights for the hidden limb's channels;
  ``VARSmoother(candidates=("velocity",))`` keeps the velocity VARs only.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
import pandas as pd

from .._validate import check_option, check_order, check_positive
from ..errors import ArkitError, ArkitValueError, ArkitWarning
from . import baselines
from .occlusion import Window

__all__ = ["Interpolation", "ARSmoother", "VARSmoother", "offline_fillers"]

log = logging.getLogger(__name__)


def _sides(window: Window) -> tuple[np.ndarray, np.ndarray]:
    if window.after is None:
        raise ArkitValueError("an offline filler needs the frames after the gap (window.after); run "
                              "occlusion_benchmark(..., mode='offline')")
    cols = list(window.hidden)
    return window.history[cols].to_numpy(dtype=float), window.after[cols].to_numpy(dtype=float)


def _filled_frame(window: Window) -> pd.DataFrame:
    """Every channel over history, gap and after, NaN where the hidden channels are hidden."""
    gap = window.visible.reindex(columns=window.history.columns)
    return pd.concat([window.history, gap, window.after[window.history.columns]])


class Interpolation:
    """A practitioners' filler of :data:`arkit.evaluate.baselines.FILLERS`, by name.

    Parameters
    ----------
    name : {"linear", "cubic spline", "PCHIP", "Akima", "Butterworth spline", "pattern fill"}
    fps : float
        The frame rate (only the Butterworth filter needs it).

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import Window
    >>> f = pd.DataFrame({"arm": np.arange(20.0), "leg": np.zeros(20)})
    >>> w = Window(f.iloc[:8], ["arm"], f[["leg"]].iloc[8:12], 4, f.iloc[12:])
    >>> Interpolation("linear")(w)[0].ravel().tolist()
    [8.0, 9.0, 10.0, 11.0]
    """

    def __init__(self, name: str, fps: float = 30.0):
        self.name = check_option(name, "name", {k.lower(): k for k in baselines.FILLERS})
        self.fps = check_positive(fps, "fps", strict=True)

    def __repr__(self) -> str:
        return f"Interpolation({self.name!r})"

    def __call__(self, window: Window):
        before, after = _sides(window)
        rule = baselines.FILLERS[self.name]
        if self.name == "pattern fill":
            others = list(window.visible.columns)
            mean = rule(before, window.steps, after, donors_before=window.history[others].to_numpy(dtype=float),
                        donors_gap=window.visible.to_numpy(dtype=float),
                        donors_after=window.after[others].to_numpy(dtype=float))
        elif self.name == "Butterworth spline":
            mean = rule(before, window.steps, after, fps=self.fps)
        else:
            mean = rule(before, window.steps, after)
        return mean, None


class ARSmoother:
    """Univariate AR smoother of each hidden channel: ``arkit.predict_gaps(causal=False)``.

    One AR model per channel (order by AIC) on its longest observed run, and the
    Rauch-Tung-Striebel smoother through the gap, using the frames after it.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import Window
    >>> y = 10 * np.sin(2 * np.pi * np.arange(160) / 23)
    >>> f = pd.DataFrame({"arm": y, "leg": -y})
    >>> mean, var = ARSmoother("lsq")(Window(f.iloc[:100], ["arm"], f[["leg"]].iloc[100:110], 10, f.iloc[110:]))
    >>> bool(np.allclose(mean[:, 0], y[100:110], atol=1e-6))
    True
    """

    def __init__(self, method: str = "burg", on: str = "angle"):
        from ..ar.fit import METHODS
        from ..gaps.univariate import ON

        self.method = check_option(method, "method", METHODS)
        self.on = check_option(on, "on", ON)

    def __repr__(self) -> str:
        return f"ARSmoother(method={self.method!r}, on={self.on!r})"

    def __call__(self, window: Window):
        from ..gaps import predict_gaps

        _sides(window)
        data = _filled_frame(window)[list(window.hidden)]
        gap = slice(len(window.history), len(window.history) + window.steps)
        mean = np.full((window.steps, data.shape[1]), np.nan)
        var = np.zeros_like(mean)
        for j, col in enumerate(data.columns):
            with warnings.catch_warnings():  # arkit's own notes on the fit (the benchmark scores the fill)
                warnings.filterwarnings("ignore", category=ArkitWarning)
                try:
                    gp = predict_gaps(data[[col]], method=self.method, on=self.on, causal=False)
                except ArkitError as exc:  # the channel is bridged below, and the reason logged
                    log.info("ARSmoother: channel %s not smoothed: %s", col, exc)
                    continue
            mean[:, j], var[:, j] = gp.values[col].to_numpy()[gap], gp.variance[col].to_numpy()[gap]
        if not np.all(np.isfinite(mean)):  # a channel no model fits: bridge it with a straight line
            before, after = _sides(window)
            line = baselines.linear_fill(before, window.steps, after)
            bad = ~np.isfinite(mean)
            mean, var = np.where(bad, line, mean), np.where(bad, 0.0, var)
        return mean, var


class VARSmoother:
    """The integrated vector AR smoother with visible donors: ``arkit.predict_gaps_var(causal=False)``.

    Parameters
    ----------
    max_donors : int
        The largest number of visible donors per hidden channel (chosen by pseudo-gaps).
    max_order : int
        The largest velocity-VAR order AICc may choose.
    candidates : sequence of str, optional
        The candidate families to stack (default :data:`arkit.gaps.offline.DEFAULT_CANDIDATES`).

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import Window
    >>> t = np.arange(200.0)
    >>> f = pd.DataFrame({"arm": 3 + 0.5 * t, "leg": np.sin(t / 5)})  # a straight line is exact
    >>> mean, var = VARSmoother()(Window(f.iloc[:100], ["arm"], f[["leg"]].iloc[100:110], 10, f.iloc[110:]))
    >>> bool(np.allclose(mean[:, 0], 3 + 0.5 * t[100:110]))
    True
    """

    def __init__(self, max_donors: int = 1, max_order: int = 8, candidates=None):
        from ..gaps.offline import DEFAULT_CANDIDATES, check_candidates

        self.max_donors = check_order(max_donors, "max_donors")
        self.max_order = check_order(max_order, "max_order")
        self.candidates = check_candidates(DEFAULT_CANDIDATES if candidates is None else candidates)

    def __repr__(self) -> str:
        return (f"VARSmoother(max_donors={self.max_donors}, max_order={self.max_order}, "
                f"candidates={self.candidates!r})")

    def __call__(self, window: Window):
        from ..gaps.offline import fill_offline

        _sides(window)
        data = _filled_frame(window)
        gap = slice(len(window.history), len(window.history) + window.steps)
        with warnings.catch_warnings():  # arkit's own notes (flips, a gap left unfilled: bridged below)
            warnings.filterwarnings("ignore", category=ArkitWarning)
            try:
                gp = fill_offline(data, max_order=self.max_order, max_donors=self.max_donors,
                                  candidates=self.candidates)
            except ArkitError as exc:  # bridged below, and the reason logged
                log.info("VARSmoother: window not smoothed: %s", exc)
                gp = None
        cols = list(window.hidden)
        if gp is None:
            mean = np.full((window.steps, len(cols)), np.nan)
            var = np.zeros_like(mean)
        else:
            mean, var = gp.values[cols].to_numpy()[gap], gp.variance[cols].to_numpy()[gap]
        if not np.all(np.isfinite(mean)):  # a channel no model fits: bridge it with a straight line
            before, after = _sides(window)
            line = baselines.linear_fill(before, window.steps, after)
            bad = ~np.isfinite(mean)
            mean, var = np.where(bad, line, mean), np.where(bad, 0.0, var)
        return mean, var


def offline_fillers(fps: float = 30.0) -> dict:
    """The practitioners' fillers and arkit's, by name, for ``occlusion_benchmark(mode="offline")``."""
    out = {name: Interpolation(name, fps) for name in baselines.FILLERS}
    out["AR smoother"] = ARSmoother("burg")
    out["AR smoother on velocity"] = ARSmoother("burg", on="velocity")
    out["VAR smoother"] = VARSmoother(candidates=("velocity",))
    out["stacked smoother"] = VARSmoother()
    return out
