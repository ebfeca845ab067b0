"""The dense engine: the plain recursions (eqs. 10-15) at every step, for any state-space model.

It serves models with observation noise whose steady-state engine does not
apply (:mod:`arkit.kalman._steady`), and models that are not in companion form.
"""

from __future__ import annotations

import numpy as np

from ._recursions import Forward, backward, forward

__all__ = ["DenseRun"]


class DenseRun:
    """The general filter of c series (any state-space models embedded in one dimension M).

    Every step runs the full recursions (eqs. 10-15); the covariances, kept only
    on request, are recomputed by a second forward pass when first needed.
    """

    def __init__(self, F, GQG, H, R, x0, P0, Y, m, tol, companion=False):
        self.F, self.GQG, self.H, self.R = F, GQG, H, R
        self.x0, self.P0, self.Y, self.m, self.tol = x0, P0, Y, np.asarray(m), tol
        self.companion = companion
        r_zero = not np.any(R)
        fw = forward(F, GQG, H, R, x0, P0, Y, r_zero=r_zero, tol=tol, companion=companion)
        self.fw = fw
        self.predicted_obs = fw.x_pred @ H.T
        self.innov, self.S, self.loglike = fw.innov, fw.S, fw.loglike
        self.x_last, self.P_last = fw.x_last, fw.P_last
        self._kept: tuple[int, Forward] | None = None

    def _full(self, j: int) -> Forward:
        if self._kept is None or self._kept[0] != j:
            s = slice(j, j + 1)
            self._kept = (j, forward(self.F[s], self.GQG[s], self.H, self.R[s], self.x0[s], self.P0[s],
                                     self.Y[s], keep_cov=True, r_zero=not np.any(self.R[s]), tol=self.tol,
                                     companion=self.companion))
        return self._kept[1]

    def means(self, j: int):
        m = int(self.m[j])
        return self.fw.x_pred[j, :, :m].copy(), self.fw.x_filt[j, :, :m].copy()

    def covs(self, j: int):
        m = int(self.m[j])
        fw = self._full(j)
        return fw.P_pred[0, :, :m, :m].copy(), fw.P_filt[0, :, :m, :m].copy()

    def smooth(self, j: int):
        m = int(self.m[j])
        xs, Vs = backward(self.F[j:j + 1], self.H, self._full(j))
        return xs[0, :, :m], Vs[0, :, :m, :m]
