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

from ._recursions import LOG2PI, forward

__all__ = ["SegmentOutput", "segment_filter", "shift", "zero_tol"]


def zero_tol(Q: np.ndarray) -> float:
    """Predicted variances at or below this are zero (a known entry)."""
    return 1e-13 * float(np.max(np.diagonal(Q, axis1=-2, axis2=-1), initial=0.0))


def shift(F: np.ndarray, X: np.ndarray, k: int) -> np.ndarray:
    """F X for companion matrices F (b, M, M), or their first k rows (b, k, M), and states
    X (b, M): eq. (10) as a shift."""
    out = np.empty_like(X)
    if k == 1:
        out[:, 0] = np.einsum("bi,bi->b", F[:, 0], X)
    else:
        out[:, :k] = (F[:, :k] @ X[:, :, None])[:, :, 0]
    out[:, k:] = X[:, : X.shape[1] - k]
    return out


@dataclass
class SegmentOutput:
    """The observation-space output of every segment step, (b, T, ...)."""

    pred_obs: np.ndarray  # (b, T, k) H x_{t|t-1}
    innov: np.ndarray  # (b, T, k)
    S: np.ndarray  # (b, T, k, k)
    loglike: np.ndarray  # (b,)
    x_last: np.ndarray  # (b, M) x_{t|t} at each segment's last step
    P_last: np.ndarray  # (b, M, M)


def _gap_covariances(F, GQG, Hmax: int, k: int) -> np.ndarray:
    """(u, Hmax + 1, M, M): V after 0..Hmax predict-only steps from V = G Q G' (eq. 11 repeated)."""
    u, M = F.shape[0], F.shape[-1]
    Pg = np.zeros((u, Hmax + 1, M, M))
    Pcur = GQG.copy()
    for h in range(Hmax + 1):
        Pg[:, h] = Pcur
        if h < Hmax:
            top = F[:, :k] @ Pcur
            Pn = np.empty_like(Pcur)
            tl = top @ np.swapaxes(F[:, :k], 1, 2) + GQG[:, :k, :k]
            Pn[:, :k, :k] = 0.5 * (tl + np.swapaxes(tl, 1, 2))
            Pn[:, :k, k:] = top[:, :, : M - k]
            Pn[:, k:, :k] = np.swapaxes(top[:, :, : M - k], 1, 2)
            Pn[:, k:, k:] = Pcur[:, : M - k, : M - k]
            Pcur = Pn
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
            ll[:nb] += -0.5 * (LOG2PI + np.log(s) + v[:, 0] ** 2 / s)
            P1 = C - K[:, :, None] * C[:, None, 0, :]
            Cf = P1 - P1[:, :, 0:1] * K[:, None, :]
        else:
            Lc = np.linalg.cholesky(S)
            Sinv = np.linalg.inv(S)
            K = C[:, :, :k] @ Sinv
            X[np.arange(nb)[:, None], J[None, :]] += (K @ v[:, :, None])[:, :, 0]
            quad = np.einsum("bi,bij,bj->b", v, Sinv, v)
            ll[:nb] += -0.5 * (k * LOG2PI + 2 * np.log(np.diagonal(Lc, axis1=1, axis2=2)).sum(1) + quad)
            P1 = C - K @ C[:, :k, :]
            Cf = P1 - P1[:, :, :k] @ np.swapaxes(K, 1, 2)
        D = Cf[:, k:, k:]
        D = 0.5 * (D + np.swapaxes(D, 1, 2))  # over blocks t+1..Pt-1
        nxt = int(n_active[t + 1])
        if nxt < nb:  # rows end here: keep the filtered state, V embedded
            xf_last[nxt:nb] = X[nxt:nb]
            Pf_last[nxt:nb, (t + 1) * k: Pt * k, (t + 1) * k: Pt * k] = D[nxt:]
        if nxt == 0:
            break
        Pn = int(pmax[nxt - 1])
        r = k * (Pn - t - 2)
        A = F[:nxt, :k, (t + 1) * k: Pt * k]  # coefficients of blocks t+1..Pt-1
        D = D[:nxt]
        top = A @ D
        Cn = np.empty((nxt, k + r, k + r))
        tl = top @ np.swapaxes(A, 1, 2) + Q[:nxt]
        Cn[:, :k, :k] = 0.5 * (tl + np.swapaxes(tl, 1, 2))
        Cn[:, :k, k:] = top[:, :, :r]
        Cn[:, k:, :k] = np.swapaxes(top[:, :, :r], 1, 2)
        Cn[:, k:, k:] = D[:, :r, :r]
        C, Pt = Cn, Pn
        X[:nxt] = shift(F[:nxt], X[:nxt], k)
    inv = np.empty_like(order)
    inv[order] = np.arange(b)
    return pred_obs[inv], innov[inv], S_all[inv], ll[inv], xf_last[inv], Pf_last[inv]


def segment_filter(F, GQG, H, Q, p, sj, head, x0, P0p, Y, L) -> SegmentOutput:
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

    ``P0p`` (c, M, M) holds each series' prior covariance (for its first segment).
    """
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
        cur = shift(Fk, cur, k)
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
            X1[j3] = shift(Fk[j3], xf[more], k)
            Fj = F[sj[j3]]
            Pm = Fj @ Pf[more] @ np.swapaxes(Fj, 1, 2) + GQG[sj[j3]]
            P3.update(zip(j3.tolist(), 0.5 * (Pm + np.swapaxes(Pm, 1, 2))))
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
    return SegmentOutput(pred_obs, innov, S_all, ll, x_last, P_last)
