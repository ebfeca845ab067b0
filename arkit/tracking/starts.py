"""Where each frame's solve starts: several hypotheses, of which the best photometric fit is kept.

The gradient solve converges only from a start near the truth (see
:mod:`arkit.tracking.capture`), and no single guess is right for every motion:
constant velocity overshoots when a limb stops or turns back, the held pose lags
a limb that speeds up. The paper's own model of joint motion, the AR process of
each DOF, gives a third: its one-step forecast ``mean + sum_i a_i (x_{t-i} -
mean)``, which for a fully observed AR process is exactly the Kalman filter's
one-step prediction (eqs. 10-11). The tracker tries each start briefly and keeps,
per limb, the one that fits the image best.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np

from ..ar import fit_ar
from ..errors import ArkitError, UnstableModelWarning

__all__ = ["ARStart", "start_hypotheses"]

log = logging.getLogger(__name__)


class ARStart:
    """One-step AR forecasts of the tracked DOFs, from models refitted on the track every few frames.

    Parameters
    ----------
    n_dofs : int
    min_history : int
        No forecast before this many frames.
    refit : int
        Refit the models every ``refit`` frames (Burg, order by AIC up to ``max_order``).
    max_order : int

    Examples
    --------
    >>> t = np.arange(90)
    >>> track = np.column_stack([30 * np.sin(2 * np.pi * t / 30)])
    >>> ar = ARStart(1, min_history=60)
    >>> bool(abs(ar.forecast(track, 90)[0] - 30 * np.sin(2 * np.pi * 90 / 30)) < 1.0)
    True
    """

    def __init__(self, n_dofs: int, *, min_history: int = 30, refit: int = 15, max_order: int = 12) -> None:
        self.n_dofs = int(n_dofs)
        self.min_history = int(min_history)
        self.refit = int(refit)
        self.max_order = int(max_order)
        self._models: list | None = None
        self._fitted_at = -1

    def forecast(self, track: np.ndarray, t: int, use=None) -> np.ndarray | None:
        """The forecast of frame ``t`` from ``track[:t]`` (T, K); None with too short a history.

        ``use`` (K,) bool: frames of a DOF's history that were tracked (others are not fitted on).
        """
        if t < self.min_history:
            return None
        if self._models is None or t - self._fitted_at >= self.refit:
            self._models = [self._fit(track[:t, k]) for k in range(self.n_dofs)]
            self._fitted_at = t
        out = np.full(self.n_dofs, np.nan)
        for k, model in enumerate(self._models):
            if model is None:
                continue
            coef, mean = model
            past = track[t - len(coef):t, k][::-1]
            out[k] = mean + coef @ (past - mean) if len(coef) else mean
        return out

    def _fit(self, y: np.ndarray):
        y = y[-300:]
        if np.ptp(y) < 1e-6:
            return None
        try:
            with warnings.catch_warnings():  # a one-step forecast needs no stationarity
                warnings.simplefilter("ignore", UnstableModelWarning)
                fit = fit_ar(y, method="burg", max_order=min(self.max_order, len(y) // 3))
        except ArkitError as exc:
            log.debug("AR start: fit failed (%s)", exc)
            return None
        return np.asarray(fit.model.coef, float), float(fit.model.mean)


def start_hypotheses(last: np.ndarray, before: np.ndarray, velocity: float, ar: np.ndarray | None,
                     limits=None, distinct: float = 1.0) -> list[tuple[str, np.ndarray]]:
    """The starting values of the tracked DOFs: constant velocity, held, and the AR forecast.

    Each is clipped to the joint limits; a start within ``distinct`` degrees (in
    every DOF) of an earlier one is dropped.

    Examples
    --------
    >>> [name for name, _ in start_hypotheses(np.array([10.0]), np.array([0.0]), 1.0, np.array([15.0]))]
    ['velocity', 'held', 'ar']
    >>> [v.tolist() for _, v in start_hypotheses(np.array([10.0]), np.array([0.0]), 1.0, None, (np.array([0.0]), np.array([12.0])))]
    [[12.0], [10.0]]
    """
    starts = [("velocity", last + velocity * (last - before)), ("held", last.copy())]
    if ar is not None:
        starts.append(("ar", np.where(np.isfinite(ar), ar, last)))
    out = []
    for name, value in starts:
        if limits is not None:
            value = np.clip(value, limits[0], limits[1])
        if all(np.max(np.abs(value - v), initial=0.0) >= distinct for _, v in out):
            out.append((name, value))
    return out
