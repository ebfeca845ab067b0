"""The filter through the segments of exact-observation companion models, in three phases.

A segment of :mod:`arkit.kalman._exact` runs from a missing row to the p-th
consecutive observed row after it (or from the start of a series to its first
known state). :func:`segment_filter` takes all segments of all series at once;
its phases exploit the companion form: the predict-only rows after a known
state have covariances that depend only on the model, and a run of fully
observed rows shrinks the unknown part of the state by one block per row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._recursions import FilterOutput, companion_predict, forward, gaussian_loglike, symmetrize
from ._segments import Segments

__all__ = ["Companions", "segment_filter", "zero_tol"]


def zero_tol(Q: np.ndarray) -> float:
    """Predicted variances at or below this are zero (a known entry)."""
    return 1e-13 * float(np.max(np.diagonal(Q, axis1=-2, axis2=-1), initial=0.0))


@dataclass(eq=False)
class Companions:
    """c companion models with exact observations, padded to one order P (state dimension M = P k)."""

    F: np.ndarray  # (c, M, M)
    GQG: np.ndarray  # (c, M, M), nonzero in its leading k x k block (Q)
    H: np.ndarray  # (k, M) = [I_k, 0]
    Q: np.ndarray  # (c, k, k)
    p: np.ndarray  # (c,) each model's own order

    @property
    def A(self) -> np.ndarray:
        """(c, k, M): the coefficient rows of each F, ``[A_1 ... A_P]``."""
        return self.F[:, : self.H.shape[0]]


def _gap_covariances(F, GQG, Hmax: int, k: int) -> np.ndarray:
    """(u, Hmax + 1, M, M): V after 0..Hmax predict-only steps from V = G Q G' (eq. 11 repeated)."""
    u, M = F.shape[0], F.shape[-1]
    Pg = np.zeros((u, Hmax + 1, M, M))
    Pcur = GQG.copy()
    for h in range(Hmax + 1):
        Pg[:, h] = Pcur
        if h < Hmax:
            Pcur = companion_predict(F[:, :k], P=Pcur, Q=GQG[:, :k, :k])[1]
    return Pg


def _observed_rows(F, Q, X, P, Y, c, p):
    """Eqs. (10)-(15) through ``c[i]`` consecutive fully observed rows, on the rows that can vary.

    After tau observed rows of a companion state, its blocks 1..tau in V_{t|t-1}
    are the observed values, known exactly: their rows and columns are zero. So
    the recursion works on a compact matrix over block 0 and blocks tau+1..p-1,
    which shrinks by one block per step (cost sum_tau (p - tau)^2 instead of
    p^3). The Joseph form (14) is applied to the compact matrix.

    Parameters: F (b, k, M) the coefficient rows of the companion matrices; Q (b, k, k); X (b, M), P (b, M, M) the
    predicted state and covariance before the first row; Y (b, Tc, k) the rows;
    c (b,) how many rows; p (b,) each model's own order.

    Returns per-step (pred_obs, innov, S) (b, Tc, ...), loglike (b,), and the
    filtered state and covariance after each instance's last row.
    """
    b, Tc, k = Y.shape
    M = X.shape[1]
    order = np.argsort(-c, kind="stable")
    c, p, F, Q, X, P, Y = c[order], p[order], F[order], Q[order], X[order].copy(), P[order], Y[order]
    pmax = np.maximum.accumulate(p)
    n_active = np.searchsorted(-c, -np.arange(Tc + 1), side="left")
    pred_obs = np.zeros((b, Tc, k))
    innov = np.zeros((b, Tc, k))
    S_all = np.zeros((b, Tc, k, k))
    ll = np.zeros(b)
    xf_last = np.zeros((b, M))
    Pf_last = np.zeros((b, M, M))
    nb = int(n_active[0])
    Pt = int(pmax[nb - 1]) if nb else 0
    C = P[:nb, : Pt * k, : Pt * k].copy()
    for t in range(int(c[0]) if b else 0):
        nb = int(n_active[t])
        J = np.r_[np.arange(k), np.arange((t + 1) * k, Pt * k)]
        v = Y[:nb, t] - X[:nb, :k]
        pred_obs[:nb, t] = X[:nb, :k]
        innov[:nb, t] = v
        S = C[:, :k, :k]
        S_all[:nb, t] = S
        if k == 1:
            s = S[:, 0, 0]
            K = C[:, :, 0] / s[:, None]  # (nb, d)
            X[np.arange(nb)[:, None], J[None, :]] += K * v
            ll[:nb] += gaussian_loglike(v, S, np.ones(nb, dtype=int))
            P1 = C - K[:, :, None] * C[:, None, 0, :]
            Cf = P1 - P1[:, :, 0:1] * K[:, None, :]
        else:
            ll[:nb] += gaussian_loglike(v, S, np.full(nb, k))
            K = C[:, :, :k] @ np.linalg.inv(S)
            X[np.arange(nb)[:, None], J[None, :]] += (K @ v[:, :, None])[:, :, 0]
            P1 = C - K @ C[:, :k, :]
            Cf = P1 - P1[:, :, :k] @ np.swapaxes(K, 1, 2)
        D = symmetrize(Cf[:, k:, k:])  # over blocks t+1..Pt-1
        nxt = int(n_active[t + 1])
        if nxt < nb:  # rows end here: keep the filtered state, V embedded
            xf_last[nxt:nb] = X[nxt:nb]
            Pf_last[nxt:nb, (t + 1) * k: Pt * k, (t + 1) * k: Pt * k] = D[nxt:]
        if nxt == 0:
            break
        Pn = int(pmax[nxt - 1])
        r = k * (Pn - t - 2)
        A = F[:nxt, :k, (t + 1) * k: Pt * k]  # coefficients of blocks t+1..Pt-1
        # eq. (11) on the compact matrix: the new block 0 and blocks t+2..Pn-1 (old t+1..Pn-2)
        C = companion_predict(A, P=D[:nxt], Q=Q[:nxt])[1][:, : k + r, : k + r]
        Pt = Pn
        X[:nxt] = companion_predict(F[:nxt], X[:nxt])[0]
    inv = np.empty_like(order)
    inv[order] = np.arange(b)
    return pred_obs[inv], innov[inv], S_all[inv], ll[inv], xf_last[inv], Pf_last[inv]


def segment_filter(model: Companions, seg: Segments, P0p: np.ndarray) -> FilterOutput:
    """The filter through every segment: eqs. (10)-(15), in three phases.

    1. The leading missing rows of a segment that starts after a known state
       (predict only): it starts with ``V = G Q G'``, so its covariances depend
       only on the series and are computed once per series; the means of all
       segments are shifted along (eq. 10).
    2. The observed rows that follow, up to the next known state (or to a
       missing row): :func:`_observed_rows`, on the shrinking compact matrix.
    3. Anything else (the stretch from the prior at the start of a series, or
       a segment with several gaps): the general recursions of
       :func:`arkit.kalman._recursions.forward`.

    ``P0p`` (c, M, M) holds each series' prior covariance (for its first segment);
    ``seg.x0`` each segment's predicted state at its first step.
    """
    F, GQG, H, Q, p = model.F, model.GQG, model.H, model.Q, model.p
    sj, head, x0, Y, L = seg.series, seg.head, seg.x0, seg.Y, seg.length
    b, T, k = Y.shape
    M = F.shape[-1]
    Fk = F[sj, :k]  # the coefficient rows of each segment's F
    fin = np.isfinite(Y)
    obs_row = fin[:, :, 0] if k == 1 else fin.all(axis=2)
    missing = ~fin[:, :, 0] if k == 1 else ~fin.any(axis=2)
    lead = np.where(missing.all(axis=1), T, np.argmax(~missing, axis=1))
    lead = np.minimum(lead, L)
    lead[head] = 0
    Hmax = int(lead.max(initial=0))
    pred_obs = np.zeros((b, T, k))
    innov = np.full((b, T, k), np.nan)
    S_all = np.zeros((b, T, k, k))
    ll = np.zeros(b)
    x_last = np.zeros((b, M))
    P_last = np.zeros((b, M, M))
    taus = np.arange(T)

    # 1. leading missing rows
    series, rows = np.unique(sj, return_inverse=True)
    Pg = _gap_covariances(F[series], GQG[series], Hmax, k)
    LB = L - lead
    ends_missing = LB == 0  # a gap at the end of the series: no update at all
    cur = x0.copy()
    X1 = x0.copy()
    for h in range(Hmax):
        pred_obs[:, h] = cur[:, :k]
        last = ends_missing & (L - 1 == h)
        x_last[last] = cur[last]
        cur = companion_predict(Fk, cur)[0]
        sel = lead == h + 1
        X1[sel] = cur[sel]
    gap = taus[None, :Hmax] < lead[:, None]
    pred_obs[:, :Hmax] *= gap[:, :, None]
    S_all[:, :Hmax] = np.where(gap[:, :, None, None], Pg[:, :Hmax, :k, :k][rows], 0.0)
    P_last[ends_missing] = Pg[rows[ends_missing], L[ends_missing] - 1]

    # 2. consecutive observed rows after the leading gap (not for the prior's stretch)
    shifted_t = np.minimum(lead[:, None] + taus[None, :], T - 1)
    runs = obs_row[np.arange(b)[:, None], shifted_t] & (taus[None, :] < LB[:, None])
    crun = np.where(runs.all(axis=1), T, np.argmin(runs, axis=1))
    crun = np.minimum(crun, LB)
    i2 = np.flatnonzero(~head & (crun > 0))
    cont = ~head & (LB > crun)  # steps remain after phases 1-2
    P3 = {}  # the predicted covariance at the start of phase 3, when it follows phase 2
    if i2.size:
        Tc = int(crun[i2].max())
        Y2 = Y[i2[:, None], np.minimum(lead[i2, None] + taus[None, :Tc], T - 1)]
        po, inn, S2, ll2, xf, Pf = _observed_rows(Fk[i2], Q[sj[i2]], X1[i2], Pg[rows[i2], lead[i2]], Y2,
                                                  crun[i2], p[sj[i2]])
        ii, tau = np.nonzero(taus[None, :Tc] < crun[i2, None])
        dst = lead[i2][ii] + tau
        pred_obs[i2[ii], dst] = po[ii, tau]
        innov[i2[ii], dst] = inn[ii, tau]
        S_all[i2[ii], dst] = S2[ii, tau]
        ll[i2] = ll2
        x_last[i2], P_last[i2] = xf, Pf
        more = crun[i2] < LB[i2]
        j3 = i2[more]
        if j3.size:  # predicted state and covariance for the rest of the segment
            X1[j3], Pm = companion_predict(Fk[j3], xf[more], Pf[more], Q[sj[j3]])
            P3.update(zip(j3.tolist(), Pm))
            lead[j3] += crun[j3]
    # 3. the rest: the prior's stretch at the start of a series, and segments with several gaps
    i3 = np.flatnonzero(head | cont)
    if i3.size:
        L3 = np.where(head[i3], L[i3], L[i3] - lead[i3])
        off = np.where(head[i3], 0, lead[i3])
        T3 = int(L3.max())
        src = np.minimum(off[:, None] + taus[None, :T3], T - 1)
        Y3 = np.where((taus[None, :T3] < L3[:, None])[:, :, None], Y[i3[:, None], src], np.nan)
        P1 = np.stack([P0p[sj[i]] if head[i] else P3[i] if i in P3 else Pg[rows[i], lead[i]]
                       for i in i3.tolist()])
        fw = forward(F[sj[i3]], GQG[sj[i3]], H, np.zeros((i3.size, k, k)), X1[i3], P1, Y3, L3,
                     r_zero=True, tol=zero_tol(Q), companion=True)
        ii, tau = np.nonzero(taus[None, :T3] < L3[:, None])
        dst = off[ii] + tau
        pred_obs[i3[ii], dst] = fw.x_pred[ii, tau, :k]
        innov[i3[ii], dst] = fw.innov[ii, tau]
        S_all[i3[ii], dst] = fw.S[ii, tau]
        ll[i3] += fw.loglike
        x_last[i3], P_last[i3] = fw.x_last, fw.P_last
    return FilterOutput(pred_obs, innov, S_all, ll, x_last, P_last)
