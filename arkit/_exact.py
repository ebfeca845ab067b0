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

from ._filtering import LOG2PI, Forward, forward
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


def _embed(A: np.ndarray, M: int) -> np.ndarray:
    out = np.zeros(A.shape[:-2] + (M, M))
    out[..., : A.shape[-2], : A.shape[-1]] = A
    return out


def _lag_windows(Yz: np.ndarray, p: int, shift: int) -> np.ndarray:
    """(n, p k): block i of row t is y_{t-shift-i} (0 before the start)."""
    n, k = Yz.shape
    pad = np.concatenate([np.zeros((p + shift, k)), Yz])
    out = np.empty((n, p, k))
    for i in range(p):
        out[:, i] = pad[p - i: p - i + n]
    return out.reshape(n, p * k)


@dataclass
class ExactRun:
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
    seg_P0: np.ndarray  # (b, M, M)
    seg_Y: np.ndarray  # (b, T, k)
    fw: Forward
    predicted_obs: np.ndarray  # (c, n, k) H x_{t|t-1}, zero-mean
    innov: np.ndarray  # (c, n, k)
    S: np.ndarray  # (c, n, k, k)
    loglike: np.ndarray  # (c,)
    x_last: np.ndarray  # (c, M)
    P_last: np.ndarray  # (c, M, M)
    _cov_cache: dict = field(default_factory=dict, repr=False)

    @property
    def R(self) -> np.ndarray:
        k = self.H.shape[0]
        return np.zeros((self.F.shape[0], k, k))

    @property
    def m(self) -> np.ndarray:
        return self.p * self.H.shape[0]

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
        inst, tau, t = self._seg_steps(idx)
        pred[t] = self.fw.x_pred[idx[inst], tau, :m]
        keep = ~self.collapsed[j, t]
        filt[t[keep]] = self.fw.x_filt[idx[inst[keep]], tau[keep], :m]
        return pred, filt

    def _segment_forward(self, idx: np.ndarray) -> Forward:
        key = ("fw", tuple(idx.tolist()))
        if key not in self._cov_cache:
            self._cov_cache.clear()
            s = self.seg_series[idx]
            k = self.H.shape[0]
            self._cov_cache[key] = forward(
                self.F[s], self.GQG[s], self.H, np.zeros((idx.size, k, k)), self.seg_x0[idx],
                self.seg_P0[idx], self.seg_Y[idx][:, : int(self.seg_len[idx].max(initial=1))],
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
    """F X for companion matrices F (b, M, M) and states X (b, M): eq. (10) as a shift."""
    out = np.empty_like(X)
    out[:, :k] = (F[:, :k] @ X[:, :, None])[:, :, 0]
    out[:, k:] = X[:, : X.shape[1] - k]
    return out


def _two_phase(F, GQG, H, Q, sj, head, x0, P0, Y, L) -> Forward:
    """:func:`forward` over the segments, with their leading missing rows done cheaply.

    A segment that starts after a known state starts with ``V = G Q G'``, so its
    covariances through the leading missing rows depend only on the series, not
    on the segment: they are computed once per series (eq. 11 repeated), and the
    means of all segments are shifted along (eq. 10). The full recursions run
    only from the first observed row of each segment.
    """
    b, T, k = Y.shape
    M = F.shape[-1]
    missing = ~np.isfinite(Y).any(axis=2)
    lead = np.where(missing.all(axis=1), T, np.argmax(~missing, axis=1))
    lead = np.minimum(lead, L)
    lead[head] = 0
    Hmax = int(lead.max(initial=0))
    x_pred = np.zeros((b, T, M))
    S_all = np.zeros((b, T, k, k))
    # covariances per series through Hmax predict-only steps
    series, row = np.unique(sj[lead > 0], return_inverse=True)
    rows = np.zeros(b, dtype=int)
    rows[lead > 0] = row
    Pg = np.zeros((series.size, Hmax + 1, M, M))
    if series.size:
        Pcur = GQG[series].copy()
        Fs = F[series]
        for h in range(Hmax + 1):
            Pg[:, h] = Pcur
            if h < Hmax:
                top = Fs[:, :k] @ Pcur
                Pn = np.empty_like(Pcur)
                Pn[:, :k, :k] = top @ np.swapaxes(Fs[:, :k], 1, 2) + GQG[series, :k, :k]
                Pn[:, :k, k:] = top[:, :, : M - k]
                Pn[:, k:, :k] = np.swapaxes(top[:, :, : M - k], 1, 2)
                Pn[:, k:, k:] = Pcur[:, : M - k, : M - k]
                Pn[:, :k, :k] = 0.5 * (Pn[:, :k, :k] + np.swapaxes(Pn[:, :k, :k], 1, 2))
                Pcur = Pn
    startB = x0.copy()
    cur = x0.copy()
    Fb = F[sj]
    for h in range(Hmax + 1):
        sel = lead == h
        startB[sel] = cur[sel]
        if h < Hmax:
            act = lead > h
            x_pred[act, h] = cur[act]
            S_all[act, h] = Pg[rows[act], h, :k, :k]
            cur = _shift(Fb, cur, k)
    P0B = P0.copy()
    g = lead > 0
    P0B[g] = Pg[rows[g], lead[g]]
    x_filt = x_pred.copy()
    innov = np.full((b, T, k), np.nan)
    ll = np.zeros(b)
    x_last = np.zeros((b, M))
    P_last = np.zeros((b, M, M))
    LB = L - lead
    iB = np.flatnonzero(LB > 0)
    if iB.size:
        TB = int(LB.max())
        taus = np.arange(TB)
        tY = np.minimum(lead[iB, None] + taus[None, :], T - 1)
        YB = np.where((taus[None, :] < LB[iB, None])[:, :, None], Y[iB[:, None], tY], np.nan)
        fw = forward(F[sj[iB]], GQG[sj[iB]], H, np.zeros((iB.size, k, k)), startB[iB], P0B[iB], YB,
                     LB[iB], r_zero=True, tol=_tol(Q), companion=True)
        inst, tau = np.nonzero(taus[None, :] < LB[iB, None])
        ii, tt = iB[inst], lead[iB][inst] + tau
        x_pred[ii, tt] = fw.x_pred[inst, tau]
        x_filt[ii, tt] = fw.x_filt[inst, tau]
        innov[ii, tt] = fw.innov[inst, tau]
        S_all[ii, tt] = fw.S[inst, tau]
        ll[iB] = fw.loglike
        x_last[iB], P_last[iB] = fw.x_last, fw.P_last
    iA = np.flatnonzero(LB == 0)  # segments that end while still missing (a gap at the end)
    if iA.size:
        x_last[iA] = x_pred[iA, L[iA] - 1]
        P_last[iA] = Pg[rows[iA], L[iA] - 1]
    return Forward(x_pred, x_filt, innov, S_all, ll, x_last, P_last)


def run_exact(models, p: np.ndarray, Y: np.ndarray, x0: list[np.ndarray], P0: list[np.ndarray]) -> ExactRun:
    """Filter c series (``Y`` (c, n, k), zero-mean, NaN missing) with exact-observation companion models.

    ``x0[j]``, ``P0[j]`` are the predicted state and covariance of the first step of series j,
    in its own dimension ``p[j] k``.
    """
    c, n, k = Y.shape
    p = np.asarray(p, dtype=int)
    P = int(p.max())
    M = P * k
    GQG = np.stack([_embed(ss.G @ ss.Q @ ss.G.T, M) for ss in models])
    Q = np.stack([ss.Q for ss in models])
    for j, ss in enumerate(models):
        if np.linalg.eigvalsh(ss.Q).min() <= 0:
            raise ArkitValueError("the innovation covariance Q (sigma2) must be positive definite for "
                                  f"the Kalman filter; model {j} has Q = {ss.Q.tolist()}")
    A = np.zeros((c, P, k, k))
    for j, ss in enumerate(models):
        A[j, : p[j]] = ss.F[:k, : p[j] * k].reshape(k, p[j], k).transpose(1, 0, 2)
    # every model as the companion form of its coefficients padded with zeros to order P: the
    # extra lags carry older values that never feed back (zero coefficients)
    F = np.zeros((c, M, M))
    F[:, :k, :] = A.transpose(0, 2, 1, 3).reshape(c, k, M)
    F[:, k:, : M - k] = np.eye(M - k)
    H = np.zeros((k, M))
    H[:, :k] = np.eye(k)
    x0p = np.zeros((c, M))
    P0p = np.zeros((c, M, M))
    for j in range(c):
        m = p[j] * k
        x0p[j, :m] = x0[j]
        P0p[j, :m, :m] = P0[j]

    W = np.isfinite(Y)
    Yz = np.where(W, Y, 0.0)
    full = W.all(axis=2)
    tt = np.arange(n)
    last_bad = np.maximum.accumulate(np.where(full, -1, tt[None, :]), axis=1)
    collapsed = (tt[None, :] - last_bad) >= p[:, None]
    trivial = np.zeros_like(collapsed)
    trivial[:, 1:] = collapsed[:, 1:] & collapsed[:, :-1]

    # one-step predictions of the trivial steps: sum_i A_i y_{t-i}
    yhat = np.zeros((c, n, k))
    for i in range(1, min(P, n - 1) + 1):
        if k == 1:
            yhat[:, i:, 0] += A[:, i - 1, 0, 0][:, None] * Yz[:, :-i, 0]
        else:
            yhat[:, i:] += np.einsum("cab,ctb->cta", A[:, i - 1], Yz[:, :-i])

    # segments: maximal runs of non-trivial steps, cut after every known state
    nt = ~trivial
    prev_c = np.zeros_like(collapsed)
    prev_c[:, 1:] = collapsed[:, :-1]
    start = nt & (prev_c | (tt == 0)[None, :])
    end = nt & (collapsed | (tt == n - 1)[None, :])
    sj, st = np.nonzero(start)
    ej, et = np.nonzero(end)
    if not (np.array_equal(sj, ej) and np.all(et >= st)):
        raise AssertionError("segment bookkeeping failed")  # pragma: no cover
    L = et - st + 1
    b = sj.size
    T = int(L.max(initial=0))

    # start of each segment: the prior (head) or one step after a known state
    head = st == 0
    seg_x0 = np.zeros((b, M))
    seg_P0 = np.zeros((b, M, M))
    seg_x0[head] = x0p[sj[head]]
    seg_P0[head] = P0p[sj[head]]
    rest = np.flatnonzero(~head)
    if rest.size:
        lag = np.arange(P)
        times = st[rest, None] - 1 - lag[None, :]
        win = Yz[sj[rest, None], np.maximum(times, 0)]  # (r, P, k)
        win = np.where((lag[None, :] < p[sj[rest], None])[:, :, None], win, 0.0).reshape(rest.size, M)
        seg_x0[rest] = (F[sj[rest]] @ win[:, :, None])[:, :, 0]
        seg_P0[rest] = GQG[sj[rest]]
    taus = np.arange(T)
    seg_t = np.minimum(st[:, None] + taus[None, :], n - 1)
    seg_Y = np.where((taus[None, :] < L[:, None])[:, :, None], Y[sj[:, None], seg_t], np.nan)

    fw = _two_phase(F, GQG, H, Q, sj, head, seg_x0, seg_P0, seg_Y, L)

    # trivial steps
    innov = np.where(W, Y - yhat, np.nan)
    predicted_obs = yhat.copy()
    S = np.broadcast_to(Q[:, None], (c, n, k, k)).copy()
    if k == 1:
        q = Q[:, 0, 0][:, None]
        ll_t = -0.5 * (LOG2PI + np.log(q) + innov[:, :, 0] ** 2 / q)
    else:
        Lq = np.linalg.cholesky(Q)
        z = np.linalg.solve(Lq[:, None], np.where(W, innov, 0.0)[..., None])[..., 0]
        ll_t = -0.5 * (k * LOG2PI + 2 * np.log(np.diagonal(Lq, axis1=1, axis2=2)).sum(1)[:, None]
                       + np.sum(z ** 2, axis=2))
    loglike = np.where(trivial, ll_t, 0.0).sum(axis=1)

    # segment steps
    valid = taus[None, :] < L[:, None]
    inst, tau = np.nonzero(valid)
    jj, t = sj[inst], st[inst] + tau
    predicted_obs[jj, t] = fw.x_pred[inst, tau, :k]
    innov[jj, t] = fw.innov[inst, tau]
    S[jj, t] = fw.S[inst, tau]
    loglike += np.bincount(sj, weights=fw.loglike, minlength=c)

    # final filtered state: the data window when known, else the last segment's
    x_last = np.zeros((c, M))
    P_last = np.zeros((c, M, M))
    for j in range(c):
        m = p[j] * k
        if collapsed[j, n - 1]:
            x_last[j, :m] = _lag_windows(Yz[j, n - p[j]:], p[j], 0)[-1]
        else:
            i = np.flatnonzero((sj == j) & (et == n - 1))[0]
            x_last[j], P_last[j] = fw.x_last[i], fw.P_last[i]
    return ExactRun(F, GQG, H, A, Q, p, Y, Yz, yhat, collapsed, trivial, sj, st, L, seg_x0, seg_P0,
                    seg_Y, fw, predicted_obs, innov, S, loglike, x_last, P_last)
