"""The Kalman filter with observation noise (R > 0), using the steady-state gain between gaps.

With noisy observations the state is never known exactly, but on a run of
fully observed rows the covariance converges to the steady state of the
Riccati recursion (eqs. 11, 12, 14) ``V*``, with gain ``K*``. For a stable model
every covariance the filter can reach after a gap lies between ``V*`` and the
stationary covariance (missing data only add uncertainty, and a predict-only
step maps the stationary covariance to itself), and the Riccati map is
monotone; so ``Lc`` fully observed rows, the number that takes the recursion from
the stationary covariance to within ``1e-13`` of ``V*``, bring *any* gap back to
the steady state. From then on the filter is linear and time-invariant:

    x_{t+1|t} = A* x_{t|t-1} + B* y_t,   A* = F (I - K* H),   B* = F K*,

computed for whole chunks of rows at once with the powers of ``A*`` (block
matrix products instead of one step at a time). The stretches between (from a
gap to ``Lc`` rows after it) run the full recursions, all together as one
batch; their covariances do not depend on the data. The means are then chained
through the pieces (each piece is an affine map of its start state), and the
means of every piece are filled in at once.

The covariance of a steady step is taken as ``V*`` (a relative error below
``1e-13``). The engine needs a stable model whose Riccati recursion converges;
otherwise the caller uses the plain recursions (:class:`arkit.kalman._dense.DenseRun`).
"""

from __future__ import annotations

import numpy as np

from ._recursions import Forward, backward, forward, gaussian_loglike, observed_block, symmetrize
from ._segments import Segments, step_masks

__all__ = ["SteadyRun", "run_steady", "CHUNK"]

#: Rows per block of the steady-state (time-invariant) recursion.
CHUNK = 64
#: Distance to the steady state (relative, max-norm) at which a covariance counts as converged.
CONVERGED = 1e-13


def _riccati_step(F, GQG, H, R, P):
    """One fully observed step of the predicted covariance (eqs. 11, 12, 14), batched."""
    PHt = P @ H.T
    S = H @ PHt + R
    K = np.linalg.solve(S, np.swapaxes(PHt, 1, 2))  # (c, k, M) = S^{-1} H P
    K = np.swapaxes(K, 1, 2)
    A = np.eye(P.shape[-1]) - K @ H
    Pf = A @ P @ np.swapaxes(A, 1, 2) + K @ R @ np.swapaxes(K, 1, 2)
    return symmetrize(F @ Pf @ np.swapaxes(F, 1, 2) + GQG)


def steady_state(F, GQG, H, R, P_bound, max_iter: int = 20000):
    """The steady predicted covariance of each model and the number of fully observed steps
    ``Lc`` that bring ``P_bound`` to within :data:`CONVERGED` of it; ``None`` where the
    recursion does not settle within ``max_iter`` steps."""
    c = F.shape[0]
    P = P_bound.copy()
    done = np.zeros(c, dtype=bool)
    for _ in range(max_iter):
        Pn = _riccati_step(F, GQG, H, R, P)
        delta = np.abs(Pn - P).max(axis=(1, 2)) / np.maximum(np.abs(Pn).max(axis=(1, 2)), 1e-300)
        P = np.where(done[:, None, None], P, Pn)
        done |= delta <= 4 * np.finfo(float).eps
        if done.all():
            break
    if not done.all():
        return None, None
    Pstar = P
    Lc = np.zeros(c, dtype=int)
    P = P_bound.copy()
    far = np.ones(c, dtype=bool)
    steps = 0
    while far.any() and steps < max_iter:
        dist = np.abs(P - Pstar).max(axis=(1, 2)) / np.abs(Pstar).max(axis=(1, 2))
        far = dist > CONVERGED
        Lc[far] += 1
        P = _riccati_step(F, GQG, H, R, P)
        steps += 1
    return Pstar, np.maximum(Lc, 1)


class SteadyRun:
    """c series with observation noise, filtered by steady-state pieces (see the module docstring)."""

    def __init__(self, F, GQG, H, R, x0, P0, Y, m, Pstar, Lc, tol):
        c, n, k = Y.shape
        M = F.shape[-1]
        I = np.eye(M)
        self.F, self.GQG, self.H, self.R, self.x0, self.P0, self.Y = F, GQG, H, R, x0, P0, Y
        self.m, self.tol = np.asarray(m), tol
        HT = H.T
        # the steady state of each series: gain, innovation covariance, closed loop
        S_star = H @ Pstar @ HT + R
        K_star = Pstar @ HT @ np.linalg.inv(S_star)  # (c, M, k)
        IKH = I - K_star @ H
        Pf_star = symmetrize(IKH @ Pstar @ np.swapaxes(IKH, 1, 2) + K_star @ R @ np.swapaxes(K_star, 1, 2))
        A_star, B_star = F @ IKH, F @ K_star
        self.Pstar, self.Pf_star, self.K_star, self.S_star = Pstar, Pf_star, K_star, S_star

        W, steady, trivial = step_masks(Y, Lc)
        self.seg = seg = Segments.between(steady, trivial, Y)
        sj, st, L, head, seg_Y, valid = seg.series, seg.start, seg.length, seg.head, seg.Y, seg.valid
        b = sj.size
        T = seg_Y.shape[1]
        seg.P0 = np.where(head[:, None, None], P0[sj], Pstar[sj])

        # 1. covariances and gains: they depend only on the series, the start and the pattern of
        #    missing entries, so each distinct (series, start, pattern) is computed once
        pattern = np.where(valid[:, :, None], np.isfinite(seg_Y), False).reshape(b, -1)
        keys = np.column_stack([sj, np.where(head, -1, 0), L, pattern.astype(np.int64)])
        ukeys, rep, inv = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        inv = inv.reshape(-1)
        u = rep.size
        fw = forward(F[sj[rep]], GQG[sj[rep]], H, R[sj[rep]], np.zeros((u, M)), seg.P0[rep],
                     np.where(pattern[rep].reshape(u, T, k), 0.0, np.nan), L[rep], keep_gain=True, tol=tol)
        self._fw_u, self._inv = fw, inv
        # Psi_t: the predicted state at step t of a segment is Psi_t x_start + z_t
        Fu = F[sj[rep]]
        Psi = np.zeros((u, T + 1, M, M))
        Psi[:, 0] = I
        for t in range(T):
            Psi[:, t + 1] = Fu @ (Psi[:, t] - fw.K[:, t] @ (H @ Psi[:, t]))
        # 2. the zero-start means of every segment (z_t), with those gains
        Kseg = fw.K[inv]  # (b, T, M, k)
        e = np.where(np.isfinite(seg_Y), seg_Y, 0.0)
        used = fw.used[inv]
        z = np.zeros((b, T + 1, M))
        Fs = F[sj]
        for t in range(T):
            v = np.where(used[:, t], e[:, t] - z[:, t] @ HT, 0.0)
            zf = z[:, t] + (Kseg[:, t] @ v[:, :, None])[:, :, 0]
            z[:, t + 1] = (Fs @ zf[:, :, None])[:, :, 0]
        z_end = z[np.arange(b), L]
        Phi = Psi[inv, L[np.arange(b)]] if b else np.zeros((0, M, M))

        # 3. the steady runs (trivial steps), in chunks of at most CHUNK rows
        tj, tt = np.nonzero(trivial)
        brk = np.r_[True, (np.diff(tt) != 1) | (np.diff(tj) != 0)] if tt.size else np.zeros(0, bool)
        run_id = np.cumsum(brk) - 1
        first = np.flatnonzero(brk)
        pos = np.arange(tt.size) - first[run_id] if tt.size else np.zeros(0, int)
        chunk_new = brk | (pos % CHUNK == 0)
        chunk_id = np.cumsum(chunk_new) - 1
        ch_first = np.flatnonzero(chunk_new)
        ch_series, ch_start = tj[ch_first], tt[ch_first]
        ch_len = np.diff(np.r_[ch_first, tt.size])
        within = np.arange(tt.size) - ch_first[chunk_id] if tt.size else np.zeros(0, int)
        nch = ch_first.size
        Ych = np.zeros((nch, CHUNK, k))
        Ych[chunk_id, within] = Y[tj, tt]
        Apow = np.empty((c, CHUNK + 1, M, M))
        Apow[:, 0] = I
        for j in range(CHUNK):
            Apow[:, j + 1] = A_star @ Apow[:, j]
        conv = np.zeros((nch, CHUNK + 1, M))  # sum_{i<j} A*^{j-1-i} B* y_i
        ch_sets = {int(s_): np.flatnonzero(ch_series == s_) for s_ in np.unique(ch_series)}
        lag = np.arange(CHUNK + 1)[None, :] - 1 - np.arange(CHUNK)[:, None]  # j - 1 - i
        causal = (lag >= 0)[:, None, :, None]
        for s_, idx in ch_sets.items():
            GT = np.swapaxes(Apow[s_, :CHUNK] @ B_star[s_], 1, 2)  # (CHUNK, k, M): (A*^d B*)'
            Tm = np.where(causal, GT[np.maximum(lag, 0)].transpose(0, 2, 1, 3), 0.0)  # [i, k, j, M]
            conv[idx] = (Ych[idx].reshape(idx.size, CHUNK * k) @ Tm.reshape(CHUNK * k, -1)).reshape(
                idx.size, CHUNK + 1, M)

        # 4. chain the pieces of each series in time order: x_end = Phi x_start + c
        kinds = np.r_[np.zeros(b, dtype=int), np.ones(nch, dtype=int)]
        ids = np.r_[np.arange(b), np.arange(nch)]
        series = np.r_[sj, ch_series]
        order = np.lexsort((np.r_[st, ch_start], series))
        kinds, ids, series = kinds[order], ids[order], series[order]
        piece_pos = np.arange(order.size) - np.searchsorted(series, series, side="left")
        by_pos = np.argsort(piece_pos, kind="stable")
        bounds = np.searchsorted(piece_pos[by_pos], np.arange(int(piece_pos.max(initial=-1)) + 2))
        Phi_all = np.concatenate([Phi, np.zeros((nch, M, M))])
        c_all = np.concatenate([z_end, np.zeros((nch, M))])
        if nch:
            Phi_all[b:] = Apow[ch_series, ch_len]
            c_all[b:] = conv[np.arange(nch), ch_len]
        x_start = np.zeros((b + nch, M))
        cur = x0.copy()
        for i in range(bounds.size - 1):
            sel = by_pos[bounds[i]: bounds[i + 1]]
            sr, pid = series[sel], ids[sel] + b * kinds[sel]
            x_start[pid] = cur[sr]
            cur[sr] = (Phi_all[pid] @ cur[sr][:, :, None])[:, :, 0] + c_all[pid]
        seg.x0 = seg_x0 = x_start[:b]
        ch_x0 = x_start[b:]

        # 5. every state from its piece's start
        x_pred = np.zeros((c, n, M))
        innov = np.where(W, 0.0, np.nan)
        S = np.empty((c, n, k, k))
        S[:] = S_star[:, None]
        loglike = np.zeros(c)
        if b:
            Xs = z[:, :T].copy()
            for q in range(u):
                members = np.flatnonzero(inv == q)
                Xs[members] += (seg_x0[members] @ Psi[q, :T].reshape(T * M, M).T).reshape(-1, T, M)
            ii, tau = np.nonzero(valid)
            Xp = Xs[ii, tau]
            v_raw = seg_Y[ii, tau] - Xp @ HT
            ok = used[ii, tau]
            v = np.where(ok, v_raw, 0.0)
            Kq = Kseg[ii, tau]
            x_pred[sj[ii], st[ii] + tau] = Xp
            gain = np.broadcast_to(K_star[:, None], (c, n, M, k)).copy()  # K_t of every step
            gain[sj[ii], st[ii] + tau] = Kq
            innov[sj[ii], st[ii] + tau] = v_raw
            S[sj[ii], st[ii] + tau] = fw.S[inv[ii], tau]
            ll = gaussian_loglike(v, observed_block(fw.S[inv[ii], tau], ok), ok.sum(1))
            np.add.at(loglike, sj[ii], ll)
        for s_, idx in ch_sets.items():  # the steady chunks: x_{t0+j} = A*^j x_{t0} + conv_j
            X = (ch_x0[idx] @ Apow[s_, :CHUNK].reshape(CHUNK * M, M).T).reshape(-1, CHUNK, M)
            X += conv[idx, :CHUNK]
            sel = np.flatnonzero(tj == s_)
            Xp = X[np.searchsorted(idx, chunk_id[sel]), within[sel]]
            v = Y[s_, tt[sel]] - Xp @ HT
            x_pred[s_, tt[sel]] = Xp
            innov[s_, tt[sel]] = v
            loglike[s_] += gaussian_loglike(v, S_star[s_], np.full(sel.size, k)).sum()

        if not b:
            gain = np.broadcast_to(K_star[:, None], (c, n, M, k))
        self.x_pred_all, self._gain = x_pred, gain
        self.predicted_obs = x_pred @ HT
        self.innov, self.S, self.loglike = innov, S, loglike
        e_last = np.where(np.isfinite(innov[:, -1]), innov[:, -1], 0.0)
        self.x_last = x_pred[:, -1] + (gain[:, -1] @ e_last[:, :, None])[:, :, 0]
        self.P_last = np.where(trivial[:, -1, None, None], Pf_star, 0.0)
        P_last_seg = fw.P_last[inv] if b else np.zeros((0, M, M))
        tail = np.flatnonzero(st + L == n)
        tail = tail[~trivial[sj[tail], -1]]
        self.P_last[sj[tail]] = P_last_seg[tail]
        # every segment that ends at a steady point must be back at the steady state (the
        # caller falls back to the plain recursions otherwise)
        ends = steady[sj, st + L - 1]
        Pend = Fs @ P_last_seg @ np.swapaxes(Fs, 1, 2) + GQG[sj]
        dist = np.abs(Pend - Pstar[sj]).max(axis=(1, 2), initial=0.0) / np.abs(Pstar[sj]).max(
            axis=(1, 2), initial=1e-300)
        self.ok = bool(np.all(dist[ends] <= 100 * CONVERGED))
        self._kept = None

    # -- lazy per-series views -------------------------------------------------------------------
    def means(self, j: int):
        m = int(self.m[j])
        pred = self.x_pred_all[j]
        e = np.where(np.isfinite(self.innov[j]), self.innov[j], 0.0)
        filt = pred + (self._gain[j] @ e[:, :, None])[:, :, 0]  # x_{t|t} = x_{t|t-1} + K_t e_t
        return pred[:, :m].copy(), filt[:, :m]

    def _segment_cov(self, j: int) -> tuple[int, np.ndarray, Forward]:
        if self._kept is None or self._kept[0] != j:
            seg = self.seg
            idx = seg.of(j)
            s = seg.series[idx]
            T = int(seg.length[idx].max(initial=1))
            self._kept = (j, idx, forward(self.F[s], self.GQG[s], self.H, self.R[s], seg.x0[idx],
                                          seg.P0[idx], seg.Y[idx][:, :T], seg.length[idx],
                                          keep_cov=True, tol=self.tol))
        return self._kept

    def covs(self, j: int):
        m = int(self.m[j])
        n = self.Y.shape[1]
        pred = np.broadcast_to(self.Pstar[j, :m, :m], (n, m, m)).copy()
        filt = np.broadcast_to(self.Pf_star[j, :m, :m], (n, m, m)).copy()
        _, idx, fw = self._segment_cov(j)
        inst, tau, t = self.seg.steps(idx)
        pred[t] = fw.P_pred[inst, tau, :m, :m]
        filt[t] = fw.P_filt[inst, tau, :m, :m]
        return pred, filt

    def smooth(self, j: int):
        """The smoother runs the plain recursions over the whole series (sequential in time)."""
        m = int(self.m[j])
        s = slice(j, j + 1)
        fw = forward(self.F[s], self.GQG[s], self.H, self.R[s], self.x0[s], self.P0[s], self.Y[s],
                     keep_cov=True, tol=self.tol)
        xs, Vs = backward(self.F[s], self.H, fw)
        return xs[0, :, :m], Vs[0, :, :m, :m]


def run_steady(F, GQG, H, R, x0, P0, Y, m, tol, P_stat) -> SteadyRun | None:
    """The steady-state engine, or None when it does not apply (see the module docstring)."""
    Pstar, Lc = steady_state(F, GQG, H, R, P_stat + P0)
    if Pstar is None:
        return None
    with np.errstate(over="ignore", invalid="ignore"):
        run = SteadyRun(F, GQG, H, R, x0, P0, Y, m, Pstar, Lc, tol)
    ok = run.ok and np.isfinite(run.loglike).all() and np.isfinite(run.P_last).all()
    return run if ok else None
