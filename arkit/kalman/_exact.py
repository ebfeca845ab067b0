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
all segments of all series run together through :func:`arkit.kalman._recursions.forward`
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

from ..errors import ArkitValueError
from ..statespace import companion_order
from ._exact_segments import Companions, segment_filter, zero_tol
from ._recursions import FilterOutput, Forward, backward, companion_predict, divergence_error, forward, gaussian_loglike
from ._segments import Segments, lag_windows, step_masks

__all__ = ["exact_order", "ExactRun", "run_exact"]


def exact_order(ss) -> int | None:
    """The order p when ``ss`` is a companion model with exact observations (R = 0), else None."""
    return companion_order(ss) if not np.any(ss.R) else None


class _ExactShapes:
    """What exact-observation runs derive from their F, H and orders p: R = 0 and the state sizes."""

    @property
    def R(self) -> np.ndarray:
        k = self.H.shape[0]
        return np.zeros((self.F.shape[0], k, k))

    @property
    def m(self) -> np.ndarray:
        return self.p * self.H.shape[0]


@dataclass(eq=False)
class ExactRun(_ExactShapes):
    """The filter of c series, each an exact-observation companion model (the :class:`Engine`)."""

    model: Companions
    Yz: np.ndarray  # (c, n, k) zero-mean data, NaN -> 0
    settled: np.ndarray  # (c, n): x_{t|t} known exactly
    seg: Segments  # the segments, with each one's start state x0
    P0: np.ndarray  # (c, M, M) the prior covariance of each series
    out: FilterOutput  # (c, n, ...) every step's output, and the last state
    _cov_cache: dict = field(default_factory=dict, repr=False)

    F = property(lambda self: self.model.F)
    GQG = property(lambda self: self.model.GQG)
    H = property(lambda self: self.model.H)
    Q = property(lambda self: self.model.Q)
    p = property(lambda self: self.model.p)
    predicted_obs = property(lambda self: self.out.predicted_obs)
    innov = property(lambda self: self.out.innov)
    S = property(lambda self: self.out.S)
    loglike = property(lambda self: self.out.loglike)
    x_last = property(lambda self: self.out.x_last)
    P_last = property(lambda self: self.out.P_last)

    # -- per-series views, in each model's own state dimension ------------------------------
    def means(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """x_{t|t-1} and x_{t|t} of series j, (n, m_j) each."""
        p, k = int(self.p[j]), self.H.shape[0]
        m = p * k
        Yz = self.Yz[j]
        filt = lag_windows(Yz, p, 0)
        pred = np.empty_like(filt)
        pred[:, :k] = self.out.predicted_obs[j]
        if p > 1:
            pred[:, k:] = lag_windows(Yz, p - 1, 1)
        idx = self.seg.of(j)
        if idx.size:
            fw = self._segment_forward(idx)
            inst, tau, t = self.seg.steps(idx)
            pred[t] = fw.x_pred[inst, tau, :m]
            keep = ~self.settled[j, t]
            filt[t[keep]] = fw.x_filt[inst[keep], tau[keep], :m]
        return pred, filt

    def _segment_forward(self, idx: np.ndarray) -> Forward:
        key = ("fw", tuple(idx.tolist()))
        if key not in self._cov_cache:
            self._cov_cache.clear()
            seg, s = self.seg, self.seg.series[idx]
            k = self.H.shape[0]
            self._cov_cache[key] = forward(
                self.F[s], self.GQG[s], self.H, np.zeros((idx.size, k, k)), seg.x0[idx],
                np.where(seg.head[idx][:, None, None], self.P0[s], self.GQG[s]),
                seg.Y[idx][:, : int(seg.length[idx].max(initial=1))],
                seg.length[idx], keep_cov=True, r_zero=True, tol=zero_tol(self.Q[s]), companion=True)
        return self._cov_cache[key]

    def covs(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """V_{t|t-1} and V_{t|t} of series j, (n, m_j, m_j) each."""
        p, k = int(self.p[j]), self.H.shape[0]
        m = p * k
        n = self.Yz.shape[1]
        pred = np.broadcast_to(self.GQG[j, :m, :m], (n, m, m)).copy()
        filt = np.zeros((n, m, m))
        idx = self.seg.of(j)
        if idx.size:
            fw = self._segment_forward(idx)
            inst, tau, t = self.seg.steps(idx)
            pred[t] = fw.P_pred[inst, tau, :m, :m]
            keep = ~self.settled[j, t]
            filt[t[keep]] = fw.P_filt[inst[keep], tau[keep], :m, :m]
        return pred, filt

    def smooth(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """x_{t|n} and V_{t|n} of series j."""
        p, k = int(self.p[j]), self.H.shape[0]
        m = p * k
        n = self.Yz.shape[1]
        xs = lag_windows(self.Yz[j], p, 0)
        Vs = np.zeros((n, m, m))
        idx = self.seg.of(j)
        if idx.size:
            fw = self._segment_forward(idx)
            sx, sV = backward(self.F[self.seg.series[idx]], self.H, fw)
            inst, tau, t = self.seg.steps(idx)
            keep = ~self.settled[j, t]
            xs[t[keep]] = sx[inst[keep], tau[keep], :m]
            Vs[t[keep]] = sV[inst[keep], tau[keep], :m, :m]
        return xs, Vs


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


def _trivial_loglike(Q: np.ndarray, innov: np.ndarray, trivial: np.ndarray) -> np.ndarray:
    """Each series' log-likelihood terms of its trivial steps (S = Q)."""
    k = innov.shape[-1]
    e = np.where(trivial[:, :, None], innov, 0.0)
    return gaussian_loglike(e, Q[:, None], trivial * k).sum(axis=1)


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

    model = Companions(F, GQG, H, Q, p)
    W, settled, trivial = step_masks(Y, p)
    Yz = np.where(W, Y, 0.0)
    yhat = _lag_predictions(A, Yz)
    seg = Segments.between(settled, trivial, Y)
    sj, st, L, head = seg.series, seg.start, seg.length, seg.head
    b = sj.size

    # start of each segment: the prior (head) or one step after a known state
    seg_x0 = np.zeros((b, M))
    seg_x0[head] = x0p[sj[head]]
    rest = np.flatnonzero(~head)
    if rest.size:
        lag = np.arange(P)
        times = st[rest, None] - 1 - lag[None, :]
        win = Yz[sj[rest, None], np.maximum(times, 0)]  # (r, P, k)
        win = np.where((lag[None, :] < p[sj[rest], None])[:, :, None], win, 0.0).reshape(rest.size, M)
        seg_x0[rest] = companion_predict(F[sj[rest], :k], win)[0]
    seg.x0 = seg_x0
    fw = segment_filter(model, seg, P0p)

    # trivial steps, then the segments' steps on top
    innov = np.where(W, Y - yhat, np.nan)
    loglike = _trivial_loglike(Q, innov, trivial)
    predicted_obs = yhat
    S = np.empty((c, n, k, k))
    S[:] = Q[:, None]
    inst, tau = np.nonzero(seg.valid)
    jj, t = sj[inst], st[inst] + tau
    predicted_obs[jj, t] = fw.predicted_obs[inst, tau]
    innov[jj, t] = fw.innov[inst, tau]
    S[jj, t] = fw.S[inst, tau]
    loglike += np.bincount(sj, weights=fw.loglike, minlength=c)

    # final filtered state: the data window when known, else the last segment's
    x_last = np.zeros((c, M))
    P_last = np.zeros((c, M, M))
    known = settled[:, n - 1]
    if known.any():
        lag = np.arange(P)
        win = Yz[:, np.maximum(n - 1 - lag, 0)]  # (c, P, k)
        win = np.where((lag[None, :] < p[:, None])[:, :, None], win, 0.0).reshape(c, M)
        x_last[known] = win[known]
    tail = np.flatnonzero(st + L == n)
    tail = tail[~known[sj[tail]]]
    x_last[sj[tail]], P_last[sj[tail]] = fw.x_last[tail], fw.P_last[tail]
    return ExactRun(model=model, Yz=Yz, settled=settled, seg=seg, P0=P0p,
                    out=FilterOutput(predicted_obs, innov, S, loglike, x_last, P_last))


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
        n = runs[0].Yz.shape[1]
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
