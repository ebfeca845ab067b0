"""The Kalman filter for exact observations of a (block-)companion model, by segments.

For the companion form of an AR(p) or VAR(p) model (eqs. 5-9) with exact
observations (R = 0, the paper's ``w_n = 0``) the state
``x_n = (y_n, ..., y_{n-p+1})`` is *known* once p consecutive rows have been
observed: then ``x_{n|n}`` is those rows and ``V_{n|n} = 0`` exactly. The next
fully observed row is a trivial step of the filter (eqs. 10-15 reduce to)

    x_{n|n-1} = (sum_i A_i y_{n-i}, y_{n-1}, ..., y_{n-p+1})   (the companion shift)
    V_{n|n-1} = G Q G',   e_n = y_n - sum_i A_i y_{n-i},   S_n = Q,
    K_n = G,   x_{n|n} = (y_n, ..., y_{n-p+1}),   V_{n|n} = 0,

which needs no matrix algebra and is computed for all such steps at once (a
finite-impulse-response filter over the data). Only the *segments* between two
known states, from a missing row to the p-th consecutive observed row after it
(and the stretch from the start of the series to its first known state), need
the full recursions. Segments are independent of each other given the data, so
all segments of all series run together through :func:`arkit._filtering.forward`
as one batch, in as many steps as the longest segment has rows.

The same holds for the smoother: a known state separates the past from the
future, so each segment is smoothed on its own, and a known state is its own
smoothed value.

Series of different orders share a batch: each model becomes the companion
form of its coefficients padded with zeros to the largest order. The extra
lags only carry older values and never feed back, so each model's own state
(the leading block) evolves exactly as without padding.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from ._filtering import LOG2PI, Forward, divergence_error, forward
from .errors import ArkitValueError

__all__ = ["companion_order", "exact_order", "ExactRun", "run_exact"]


def companion_order(ss) -> int | None:
    """The order p when ``ss`` has the (block-)companion form of eqs. 5-9, else None.

    That is ``H = [I_k, 0]``, ``G = [I_k; 0]`` and ones (identity blocks) on the
    block subdiagonal of ``F``; ``R`` may be anything.
    """
    k, m = ss.k_obs, ss.k_states
    if k == 0 or m == 0 or m % k or ss.k_noise != k:
        return None
    p = m // k
    H = np.zeros((k, m))
    H[:, :k] = np.eye(k)
    if not (np.array_equal(ss.H, H) and np.array_equal(ss.G, H.T)):
        return None
    F = ss.F
    if p > 1 and not (np.array_equal(F[k:, : m - k], np.eye(m - k)) and not np.any(F[k:, m - k:])):
        return None
    return p


def exact_order(ss) -> int | None:
    """The order p when ``ss`` is a companion model with exact observations (R = 0), else None."""
    return companion_order(ss) if not np.any(ss.R) else None


def _lag_windows(Yz: np.ndarray, p: int, shift: int) -> np.ndarray:
    """(n, p k): block i of row t is y_{t-shift-i} (0 before the start)."""
    n, k = Yz.shape
    pad = np.concatenate([np.zeros((p + shift, k)), Yz])
    out = np.empty((n, p, k))
    for i in range(p):
        out[:, i] = pad[p - i: p - i + n]
    return out.reshape(n, p * k)


class _ExactShapes:
    """What exact-observation runs derive from their F, H and orders p: R = 0 and the state sizes."""

    @property
    def R(self) -> np.ndarray:
        k = self.H.shape[0]
        return np.zeros((self.F.shape[0], k, k))

    @property
    def m(self) -> np.ndarray:
        return self.p * self.H.shape[0]


@dataclass
class ExactRun(_ExactShapes):
    """The filter of c series, each an exact-observation companion model."""

    F: np.ndarray  # (c, M, M) embedded
    GQG: np.ndarray  # (c, M, M)
    H: np.ndarray  # (k, M)
    A: np.ndarray  # (c, P, k, k) lag coefficients, zero beyond each order
    Q: np.ndarray  # (c, k, k)
    p: np.ndarray  # (c,)
    Y: np.ndarray  # (c, n, k) zero-mean, NaN missing
    Yz: np.ndarray  # (c, n, k) NaN -> 0
    yhat: np.ndarray  # (c, n, k) one-step predictions of the trivial steps
    collapsed: np.ndarray  # (c, n): x_{t|t} known exactly
    trivial: np.ndarray  # (c, n): collapsed[t-1] and collapsed[t]
    seg_series: np.ndarray  # (b,)
    seg_start: np.ndarray
    seg_len: np.ndarray
    seg_x0: np.ndarray  # (b, M)
    P0: np.ndarray  # (c, M, M) the prior covariance of each series
    seg_Y: np.ndarray  # (b, T, k)
    fw: SegmentOutput
    predicted_obs: np.ndarray  # (c, n, k) H x_{t|t-1}, zero-mean
    innov: np.ndarray  # (c, n, k)
    S: np.ndarray  # (c, n, k, k)
    loglike: np.ndarray  # (c,)
    x_last: np.ndarray  # (c, M)
    P_last: np.ndarray  # (c, M, M)
    _cov_cache: dict = field(default_factory=dict, repr=False)

    # -- per-series views, in each model's own state dimension ------------------------------
    def _segments_of(self, j: int) -> np.ndarray:
        return np.flatnonzero(self.seg_series == j)

    def _seg_steps(self, idx: np.ndarray):
        """(instance, tau, time) of every step of the given segments."""
        L = self.seg_len[idx]
        inst = np.repeat(np.arange(idx.size), L)
        tau = np.arange(L.sum()) - np.repeat(np.cumsum(L) - L, L)
        return inst, tau, self.seg_start[idx][inst] + tau

    def means(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """x_{t|t-1} and x_{t|t} of series j, (n, m_j) each."""
        p, k = int(self.p[j]), self.H.shape[0]
        m = p * k
        Yz = self.Yz[j]
        filt = _lag_windows(Yz, p, 0)
        pred = np.empty_like(filt)
        pred[:, :k] = self.yhat[j]
        if p > 1:
            pred[:, k:] = _lag_windows(Yz, p - 1, 1)
        idx = self._segments_of(j)
        if idx.size:
            fw = self._segment_forward(idx)
            inst, tau, t = self._seg_steps(idx)
            pred[t] = fw.x_pred[inst, tau, :m]
            keep = ~self.collapsed[j, t]
            filt[t[keep]] = fw.x_filt[inst[keep], tau[keep], :m]
        return pred, filt

    def _segment_forward(self, idx: np.ndarray) -> Forward:
        key = ("fw", tuple(idx.tolist()))
        if key not in self._cov_cache:
            self._cov_cache.clear()
            s = self.seg_series[idx]
            k = self.H.shape[0]
            self._cov_cache[key] = forward(
                self.F[s], self.GQG[s], self.H, np.zeros((idx.size, k, k)), self.seg_x0[idx],
                np.where((self.seg_start[idx] == 0)[:, None, None], self.P0[s], self.GQG[s]),
                self.seg_Y[idx][:, : int(self.seg_len[idx].max(initial=1))],
                self.seg_len[idx], keep_cov=True, r_zero=True, tol=_tol(self.Q[s]), companion=True)
        return self._cov_cache[key]

    def covs(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """V_{t|t-1} and V_{t|t} of series j, (n, m_j, m_j) each."""
        p, k = int(self.p[j]), self.H.shape[0]
        m = p * k
        n = self.Y.shape[1]
        pred = np.broadcast_to(self.GQG[j, :m, :m], (n, m, m)).copy()
        filt = np.zeros((n, m, m))
        idx = self._segments_of(j)
        if idx.size:
            fw = self._segment_forward(idx)
            inst, tau, t = self._seg_steps(idx)
            pred[t] = fw.P_pred[inst, tau, :m, :m]
            keep = ~self.collapsed[j, t]
            filt[t[keep]] = fw.P_filt[inst[keep], tau[keep], :m, :m]
        return pred, filt

    def smooth(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """x_{t|n} and V_{t|n} of series j."""
        from .smoother import backward

        p, k = int(self.p[j]), self.H.shape[0]
        m = p * k
        n = self.Y.shape[1]
        xs = _lag_windows(self.Yz[j], p, 0)
        Vs = np.zeros((n, m, m))
        idx = self._segments_of(j)
        if idx.size:
            fw = self._segment_forward(idx)
            sx, sV = backward(self.F[self.seg_series[idx]], self.H, fw)
            inst, tau, t = self._seg_steps(idx)
            keep = ~self.collapsed[j, t]
            xs[t[keep]] = sx[inst[keep], tau[keep], :m]
            Vs[t[keep]] = sV[inst[keep], tau[keep], :m, :m]
        return xs, Vs


def _tol(Q: np.ndarray) -> float:
    """Predicted variances at or below this are zero (a known entry)."""
    return 1e-13 * float(np.max(np.diagonal(Q, axis1=-2, axis2=-1), initial=0.0))


def _shift(F: np.ndarray, X: np.ndarray, k: int) -> np.ndarray:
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
        X[:nxt] = _shift(F[:nxt], X[:nxt], k)
    inv = np.empty_like(order)
    inv[order] = np.arange(b)
    return pred_obs[inv], innov[inv], S_all[inv], ll[inv], xf_last[inv], Pf_last[inv]


def _segment_filter(F, GQG, H, Q, p, sj, head, x0, P0p, Y, L) -> SegmentOutput:
    """The filter through every segment: eqs. (10)-(15), in three phases.

    1. The leading missing rows of a segment that starts after a known state
       (predict only): it starts with ``V = G Q G'``, so its covariances depend
       only on the series and are computed once per series; the means of all
       segments are shifted along (eq. 10).
    2. The observed rows that follow, up to the next known state (or to a
       missing row): :func:`_observed_rows`, on the shrinking compact matrix.
    3. Anything else (the stretch from the prior at the start of a series, or
       a segment with several gaps): the general recursions of
       :func:`arkit._filtering.forward`.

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
        cur = _shift(Fk, cur, k)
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
            X1[j3] = _shift(Fk[j3], xf[more], k)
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
                     r_zero=True, tol=_tol(Q), companion=True)
        ii, tau = np.nonzero(taus[None, :T3] < L3[:, None])
        dst = off[ii] + tau
        pred_obs[i3[ii], dst] = fw.x_pred[ii, tau, :k]
        innov[i3[ii], dst] = fw.innov[ii, tau]
        S_all[i3[ii], dst] = fw.S[ii, tau]
        ll[i3] += fw.loglike
        x_last[i3], P_last[i3] = fw.x_last, fw.P_last
    return SegmentOutput(pred_obs, innov, S_all, ll, x_last, P_last)


def _masks(Y: np.ndarray, p: np.ndarray):
    """Which states are known (``collapsed``) and which steps are trivial, per series and time."""
    c, n, k = Y.shape
    W = np.isfinite(Y)
    full = W[:, :, 0] if k == 1 else W.all(axis=2)
    tt = np.arange(n)
    last_bad = np.maximum.accumulate(np.where(full, -1, tt[None, :]), axis=1)
    collapsed = (tt[None, :] - last_bad) >= p[:, None]
    trivial = np.zeros_like(collapsed)
    trivial[:, 1:] = collapsed[:, 1:] & collapsed[:, :-1]
    return W, collapsed, trivial


def _lag_predictions(A: np.ndarray, Yz: np.ndarray) -> np.ndarray:
    """``sum_i A_i y_{t-i}`` for every t (the companion shift's first block, eq. 10)."""
    c, n, k = Yz.shape
    P = A.shape[1]
    if k == 1:  # windows (y_{t-P}, ..., y_{t-1}) of every t, times the reversed coefficients
        yp = np.concatenate([np.zeros((c, P)), Yz[:, :, 0]], axis=1)
        windows = sliding_window_view(yp, P, axis=1)[:, :n]
        return np.matmul(windows, A[:, ::-1, 0, :])
    out = np.zeros((c, n, k))
    for i in range(1, min(P, n - 1) + 1):
        out[:, i:] += np.einsum("cab,ctb->cta", A[:, i - 1], Yz[:, :-i])
    return out


def _segments(collapsed: np.ndarray, trivial: np.ndarray):
    """(series, start, length) of the maximal runs of non-trivial steps, cut after known states."""
    c, n = collapsed.shape
    tt = np.arange(n)
    nt = ~trivial
    prev_c = np.zeros_like(collapsed)
    prev_c[:, 1:] = collapsed[:, :-1]
    start = nt & (prev_c | (tt == 0)[None, :])
    end = nt & (collapsed | (tt == n - 1)[None, :])
    sj, st = np.nonzero(start)
    ej, et = np.nonzero(end)
    if not (np.array_equal(sj, ej) and np.all(et >= st)):
        raise AssertionError("segment bookkeeping failed")  # pragma: no cover
    return sj, st, et - st + 1


def _trivial_loglike(Q: np.ndarray, innov: np.ndarray, trivial: np.ndarray) -> np.ndarray:
    """Each series' log-likelihood terms of its trivial steps (S = Q)."""
    c, n, k = innov.shape
    if k == 1:
        q = Q[:, 0, 0]
        e = np.where(trivial, innov[:, :, 0], 0.0)
        cnt = trivial.sum(axis=1)
        return -0.5 * (cnt * (LOG2PI + np.log(q)) + np.sum(e * e, axis=1) / q)
    Lq = np.linalg.cholesky(Q)
    e = np.where(trivial[:, :, None], innov, 0.0)
    z = np.linalg.solve(Lq[:, None], e[..., None])[..., 0]
    logdet = 2 * np.log(np.diagonal(Lq, axis1=1, axis2=2)).sum(1)
    return -0.5 * (trivial.sum(1) * (k * LOG2PI + logdet) + np.sum(z ** 2, axis=(1, 2)))


def _run_bin(models, p: np.ndarray, Y: np.ndarray, x0: list[np.ndarray], P0: list[np.ndarray]) -> ExactRun:
    """:func:`run_exact` for series whose orders are padded to the largest of them."""
    c, n, k = Y.shape
    p = np.asarray(p, dtype=int)
    P = int(p.max())
    M = P * k
    Q = np.stack([ss.Q for ss in models])
    if k == 1:
        bad = np.flatnonzero(Q[:, 0, 0] <= 0)
    else:
        bad = [j for j in range(c) if np.linalg.eigvalsh(Q[j]).min() <= 0]
    if len(bad):
        j = int(bad[0])
        raise ArkitValueError("the innovation covariance Q (sigma2) must be positive definite for "
                              f"the Kalman filter; model {j} has Q = {Q[j].tolist()}")
    GQG = np.zeros((c, M, M))
    GQG[:, :k, :k] = Q
    A = np.zeros((c, P, k, k))
    x0p = np.zeros((c, M))
    P0p = np.zeros((c, M, M))
    for j, ss in enumerate(models):
        m = p[j] * k
        A[j, : p[j]] = ss.F[:k, :m].reshape(k, p[j], k).transpose(1, 0, 2)
        x0p[j, :m] = x0[j]
        P0p[j, :m, :m] = P0[j]
    # every model as the companion form of its coefficients padded with zeros to order P: the
    # extra lags carry older values that never feed back (zero coefficients)
    F = np.zeros((c, M, M))
    F[:, :k, :] = A.transpose(0, 2, 1, 3).reshape(c, k, M)
    F[:, k:, : M - k] = np.eye(M - k)
    H = np.zeros((k, M))
    H[:, :k] = np.eye(k)

    W, collapsed, trivial = _masks(Y, p)
    Yz = np.where(W, Y, 0.0)
    yhat = _lag_predictions(A, Yz)
    sj, st, L = _segments(collapsed, trivial)
    b = sj.size
    T = int(L.max(initial=0))

    # start of each segment: the prior (head) or one step after a known state
    head = st == 0
    seg_x0 = np.zeros((b, M))
    seg_x0[head] = x0p[sj[head]]
    rest = np.flatnonzero(~head)
    if rest.size:
        lag = np.arange(P)
        times = st[rest, None] - 1 - lag[None, :]
        win = Yz[sj[rest, None], np.maximum(times, 0)]  # (r, P, k)
        win = np.where((lag[None, :] < p[sj[rest], None])[:, :, None], win, 0.0).reshape(rest.size, M)
        seg_x0[rest] = _shift(F[sj[rest], :k], win, k)
    taus = np.arange(T)
    valid = taus[None, :] < L[:, None]
    seg_t = np.minimum(st[:, None] + taus[None, :], n - 1)
    seg_Y = np.where(valid[:, :, None], Y[sj[:, None], seg_t], np.nan)
    fw = _segment_filter(F, GQG, H, Q, p, sj, head, seg_x0, P0p, seg_Y, L)

    # trivial steps, then the segments' steps on top
    innov = np.where(W, Y - yhat, np.nan)
    loglike = _trivial_loglike(Q, innov, trivial)
    predicted_obs = yhat
    S = np.empty((c, n, k, k))
    S[:] = Q[:, None]
    inst, tau = np.nonzero(valid)
    jj, t = sj[inst], st[inst] + tau
    predicted_obs[jj, t] = fw.pred_obs[inst, tau]
    innov[jj, t] = fw.innov[inst, tau]
    S[jj, t] = fw.S[inst, tau]
    loglike += np.bincount(sj, weights=fw.loglike, minlength=c)

    # final filtered state: the data window when known, else the last segment's
    x_last = np.zeros((c, M))
    P_last = np.zeros((c, M, M))
    known = collapsed[:, n - 1]
    if known.any():
        lag = np.arange(P)
        win = Yz[:, np.maximum(n - 1 - lag, 0)]  # (c, P, k)
        win = np.where((lag[None, :] < p[:, None])[:, :, None], win, 0.0).reshape(c, M)
        x_last[known] = win[known]
    tail = np.flatnonzero(st + L == n)
    tail = tail[~known[sj[tail]]]
    x_last[sj[tail]], P_last[sj[tail]] = fw.x_last[tail], fw.P_last[tail]
    return ExactRun(F, GQG, H, A, Q, p, Y, Yz, yhat.copy(), collapsed, trivial, sj, st, L, seg_x0, P0p,
                    seg_Y, fw, predicted_obs, innov, S, loglike, x_last, P_last)


def order_bins(p: np.ndarray, ratio: float = 1.5) -> list[np.ndarray]:
    """Group series by order so that no order is padded to more than ``ratio`` times itself (+1)."""
    order = np.argsort(p, kind="stable")
    bins, cur, lo = [], [], None
    for j in order.tolist():
        if cur and p[j] > ratio * lo + 1:
            bins.append(np.array(cur))
            cur = []
        if not cur:
            lo = p[j]
        cur.append(j)
    if cur:
        bins.append(np.array(cur))
    return bins


class ExactBatch(_ExactShapes):
    """Several :class:`ExactRun` bins (series grouped by order) behind one interface."""

    def __init__(self, runs: list[ExactRun], bins: list[np.ndarray], c: int):
        self.runs, self.bins = runs, bins
        self.where = {}
        for r, idx in enumerate(bins):
            for pos, j in enumerate(idx.tolist()):
                self.where[j] = (r, pos)
        k = runs[0].H.shape[0]
        M = max(run.F.shape[-1] for run in runs)
        n = runs[0].Y.shape[1]
        self.H = np.zeros((k, M))
        self.H[:, :k] = np.eye(k)
        self.F = np.zeros((c, M, M))
        self.GQG = np.zeros((c, M, M))
        self.x_last = np.zeros((c, M))
        self.P_last = np.zeros((c, M, M))
        self.predicted_obs = np.zeros((c, n, k))
        self.innov = np.zeros((c, n, k))
        self.S = np.zeros((c, n, k, k))
        self.loglike = np.zeros(c)
        self.p = np.zeros(c, dtype=int)
        for run, idx in zip(runs, bins):
            m = run.F.shape[-1]
            self.F[idx, :m, :m] = run.F
            if m < M:  # keep the companion shift through the padding
                self.F[idx, m:, m - k: M - k] = np.eye(M - m)
            self.GQG[idx, :m, :m] = run.GQG
            self.x_last[idx, :m] = run.x_last
            self.P_last[idx, :m, :m] = run.P_last
            self.predicted_obs[idx] = run.predicted_obs
            self.innov[idx] = run.innov
            self.S[idx] = run.S
            self.loglike[idx] = run.loglike
            self.p[idx] = run.p

    def means(self, j: int):
        r, pos = self.where[j]
        return self.runs[r].means(pos)

    def covs(self, j: int):
        r, pos = self.where[j]
        return self.runs[r].covs(pos)

    def smooth(self, j: int):
        r, pos = self.where[j]
        return self.runs[r].smooth(pos)


def run_exact(models, p: np.ndarray, Y: np.ndarray, x0: list[np.ndarray], P0: list[np.ndarray]):
    """Filter c series (``Y`` (c, n, k), zero-mean, NaN missing) with exact-observation companion models.

    ``x0[j]``, ``P0[j]`` are the predicted state and covariance of the first step of series j,
    in its own dimension ``p[j] k``. Series of very different orders run in separate bins
    (:func:`order_bins`), so that padding costs at most a factor ``1.5^2`` in the matrix work.
    """
    p = np.asarray(p, dtype=int)
    bins = order_bins(p)
    with np.errstate(over="ignore", invalid="ignore"):
        if len(bins) == 1:
            run = _run_bin(models, p, Y, x0, P0)
        else:
            run = ExactBatch([_run_bin([models[j] for j in idx], p[idx], Y[idx], [x0[j] for j in idx],
                                       [P0[j] for j in idx]) for idx in bins], bins, Y.shape[0])
    if not (np.isfinite(run.loglike).all() and np.isfinite(run.S).all() and np.isfinite(run.P_last).all()
            and np.isfinite(run.x_last).all()):
        raise divergence_error(bool(np.isfinite(run.S).all() and np.isfinite(run.P_last).all()))
    return run
