"""The Kalman recursions (the paper's eqs. 10-15), batched over independent filters.

:func:`forward` runs ``b`` independent filters with the same state dimension in
lock step: instance ``i`` has its own transition ``F[i]``, noise ``GQG'[i]``,
observation noise ``R[i]``, start ``(x0[i], P0[i])``, data ``Y[i]`` and length.
The observation matrix ``H`` is shared. Per step and instance, with the entries
of ``y_n`` that are observed (NaN marks a missing entry):

    x_{n|n-1} = F x_{n-1|n-1}                                   (10)
    V_{n|n-1} = F V_{n-1|n-1} F' + G Q G'                       (11)
    K_n       = V_{n|n-1} H' (H V_{n|n-1} H' + R)^{-1}          (12)
    x_{n|n}   = x_{n|n-1} + K_n (y_n - H x_{n|n-1})             (13)
    V_{n|n}   = (I - K_n H) V_{n|n-1} (I - K_n H)' + K_n R K_n' (14, Joseph form)
    e_n = y_n - H x_{n|n-1},  S_n = H V_{n|n-1} H' + R           (15)

A fully missing row is a predict-only step (K_n = 0); a partly missing row uses
the rows of ``H`` and the block of ``R`` of its observed entries. The Joseph
form (14) keeps ``V`` positive semi-definite for any gain, and every covariance
is symmetrised after each step. The log-likelihood adds
``-0.5 (k_n log 2 pi + log det S_n + e_n' S_n^{-1} e_n)`` over the observed
entries.

An observed entry whose predicted variance is zero (``S_ii = 0``, possible only
with ``R_ii = 0`` and a start covariance that declares that entry known) carries
no information and is left out of the update and the likelihood; if its
innovation is not zero the data contradict the known state and an error is
raised.

The fixed-interval (Rauch-Tung-Striebel) smoother, :func:`backward`, gives the
smoothed state ``x_{t|N}`` and covariance ``V_{t|N}`` from every frame, those
after a gap as well as those before it:

    x_{t|N} = x_{t|t} + J_t (x_{t+1|N} - x_{t+1|t}),  J_t = V_{t|t} F' V_{t+1|t}^{-1}
    V_{t|N} = V_{t|t} + J_t (V_{t+1|N} - V_{t+1|t}) J_t'

computed in its equivalent backward-information form (Bryson-Frazier, as in de
Jong 1989 and Durbin & Koopman 2012, sec. 4.4):

    r_{t-1} = H' S_t^{-1} e_t + L_t' r_t,       L_t = F (I - K_t H)
    N_{t-1} = H' S_t^{-1} H + L_t' N_t L_t
    x_{t|N} = x_{t|t-1} + V_{t|t-1} r_{t-1},    V_{t|N} = V_{t|t-1} - V_{t|t-1} N_{t-1} V_{t|t-1}

with ``r_N = 0``, ``N_N = 0`` and, on a missing row, ``r_{t-1} = F' r_t``,
``N_{t-1} = F' N_t F``. The two forms agree exactly in exact arithmetic; this one
never inverts the predicted covariance, which is singular in the companion
form with exact observations (the known lags have zero variance), and
ill-conditioned for the slow, smooth AR models of joint angles.

This module is numerics only: numpy in, numpy out. Every engine
(:mod:`arkit.kalman._dense`, :mod:`arkit.kalman._exact`, :mod:`arkit.kalman._steady`)
uses these functions; none writes the equations again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import ArkitValueError

__all__ = ["Forward", "forward", "backward", "companion_predict", "gaussian_loglike", "observed_block",
           "stationary_cov", "forecast_moments", "divergence_error", "symmetrize", "FilterOutput"]

LOG2PI = float(np.log(2.0 * np.pi))


def symmetrize(P: np.ndarray) -> np.ndarray:
    """``(P + P') / 2`` over the last two axes: every covariance update ends with it."""
    return 0.5 * (P + np.swapaxes(P, -1, -2))


def companion_predict(A: np.ndarray, x: np.ndarray | None = None, P: np.ndarray | None = None,
                      Q: np.ndarray | None = None) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Eqs. (10)-(11) for the (block-)companion form, as a shift: the one place they are written so.

    With ``F`` holding ``A = [A_1 ... A_p]`` in its first k rows and the block shift
    below (eq. 7), and ``G Q G'`` nonzero only in its leading k x k block,

        x_{n|n-1} = (A x, x_1, ..., x_{p-1})                                   (10)
        V_{n|n-1} = [[A V A' + Q, A V[:, :-k]], [V[:-k, :] A', V[:-k, :-k]]]   (11)

    in O(M^2 k) instead of O(M^3).

    Parameters
    ----------
    A : (b, k, M) the first k rows of each F.
    x : (b, M), optional, the filtered states.
    P : (b, M, M), optional, their (symmetric) covariances.
    Q : (b, k, k), the state noise (needed with ``P``).

    Returns
    -------
    (x_next, P_next), None where the input was None.

    Examples
    --------
    >>> A = np.array([[[0.5, 0.2]]])
    >>> x, P = companion_predict(A, np.array([[1.0, 2.0]]), np.eye(2)[None], np.ones((1, 1, 1)))
    >>> x, P[0]
    (array([[0.9, 1. ]]), array([[1.29, 0.5 ],
           [0.5 , 1.  ]]))
    """
    k = A.shape[1]
    xn = Pn = None
    if x is not None:
        M = x.shape[1]
        xn = np.empty_like(x)
        if k == 1:
            xn[:, 0] = np.einsum("bi,bi->b", A[:, 0], x)
        else:
            xn[:, :k] = (A @ x[:, :, None])[:, :, 0]
        xn[:, k:] = x[:, : M - k]
    if P is not None:
        M = P.shape[-1]
        Pn = np.empty_like(P)
        if k == 1:
            a = A[:, 0]
            top = np.einsum("bi,bij->bj", a, P)
            Pn[:, 0, 0] = np.einsum("bi,bi->b", top, a) + Q[:, 0, 0]
            Pn[:, 0, 1:] = top[:, :-1]
            Pn[:, 1:, 0] = top[:, :-1]
        else:
            top = A @ P  # the first block row of F P
            Pn[:, :k, :k] = symmetrize(top @ np.swapaxes(A, 1, 2) + Q)
            Pn[:, :k, k:] = top[:, :, : M - k]
            Pn[:, k:, :k] = np.swapaxes(top[:, :, : M - k], 1, 2)
        Pn[:, k:, k:] = P[:, : M - k, : M - k]
    return xn, Pn


def observed_block(S: np.ndarray, used: np.ndarray) -> np.ndarray:
    """``S`` restricted to the entries ``used`` (..., k), with the identity on the others.

    Its Cholesky factor, inverse and log-determinant are those of the observed block
    alone, so a partly missing row needs no reshuffling.
    """
    k = S.shape[-1]
    both = used[..., :, None] & used[..., None, :]
    return np.where(both, S, 0.0) + np.eye(k) * (~used)[..., :, None]


def gaussian_loglike(e: np.ndarray, S: np.ndarray, nobs: np.ndarray) -> np.ndarray:
    """The Gaussian log-density of innovations (eq. 15), by Cholesky: the one place it is written.

        log p(e_n) = -0.5 (k_n log 2 pi + log det S_n + e_n' S_n^{-1} e_n)

    Parameters
    ----------
    e : (..., k) innovations, 0 in the entries not used.
    S : (..., k, k) their covariances, broadcastable to ``e``'s leading shape, restricted to
        the used entries (:func:`observed_block`) when a row is partly missing.
    nobs : (...) how many entries each ``e`` uses (``k_n``); 0 gives 0.

    Raises
    ------
    numpy.linalg.LinAlgError
        If a used ``S`` is not positive definite (the caller says why).

    Examples
    --------
    >>> float(gaussian_loglike(np.array([1.0]), np.array([[2.0]]), np.array(1)))  # N(0, 2) at 1
    -1.5155121234846454
    """
    k = e.shape[-1]
    if k == 1:  # log and division on S's own shape: a constant S costs one log per instance
        s = S[..., 0, 0]
        s = np.where(s > 0, s, 1.0)
        logdet = np.log(s)
        quad = e[..., 0] ** 2 / s
    else:
        L = np.linalg.cholesky(S)
        logdet = 2.0 * np.sum(np.log(np.diagonal(L, axis1=-2, axis2=-1)), axis=-1)
        shape = np.broadcast_shapes(L.shape[:-2], e.shape[:-1])
        z = np.linalg.solve(np.broadcast_to(L, shape + (k, k)), np.broadcast_to(e, shape + (k,))[..., None])
        quad = np.sum(z[..., 0] ** 2, axis=-1)
    return np.where(nobs > 0, -0.5 * (nobs * LOG2PI + logdet + quad), 0.0)


def stationary_cov(F: np.ndarray, GQG: np.ndarray) -> np.ndarray:
    """The stationary state covariance: the solution of ``P = F P F' + G Q G'``.

    ``F`` must be stable (every eigenvalue inside the unit circle); the caller
    checks that (:func:`arkit.kalman.filter.stationary_start`).
    """
    m = F.shape[0]
    if m == 0:
        return np.zeros((0, 0))
    P = scipy.linalg.solve_discrete_lyapunov(F, GQG, method="direct" if m <= 24 else "bilinear")
    return symmetrize(P)


@dataclass(eq=False)
class Forward:
    """What :func:`forward` computed, instance first, then time (``(b, T, ...)``)."""

    x_pred: np.ndarray  # (b, T, M)  x_{n|n-1}
    x_filt: np.ndarray  # (b, T, M)  x_{n|n}
    innov: np.ndarray  # (b, T, k)  e_n, NaN where missing
    S: np.ndarray  # (b, T, k, k)  H V_{n|n-1} H' + R (every entry, observed or not)
    loglike: np.ndarray  # (b,)
    x_last: np.ndarray  # (b, M)  x_{n|n} at each instance's last step
    P_last: np.ndarray  # (b, M, M)
    P_pred: np.ndarray | None = None  # (b, T, M, M) with keep_cov
    P_filt: np.ndarray | None = None
    K: np.ndarray | None = None  # (b, T, M, k) the gain of the entries used (0 elsewhere)
    Sinv: np.ndarray | None = None  # (b, T, k, k) inverse of S on the used entries (0 elsewhere)
    used: np.ndarray | None = None  # (b, T, k) the entries used in the update


@dataclass(eq=False)
class FilterOutput:
    """The observation-space output of a filter run and its last state, instance first.

    What every engine exposes (:class:`arkit.kalman._engine.Engine`), and what a
    segment run of an engine returns.
    """

    predicted_obs: np.ndarray  # (b, T, k) H x_{t|t-1}, zero-mean
    innov: np.ndarray  # (b, T, k) e_t, NaN where missing
    S: np.ndarray  # (b, T, k, k)
    loglike: np.ndarray  # (b,)
    x_last: np.ndarray  # (b, M) x_{t|t} at each instance's last step
    P_last: np.ndarray  # (b, M, M)


def forward(F: np.ndarray, GQG: np.ndarray, H: np.ndarray, R: np.ndarray, x0: np.ndarray,
            P0: np.ndarray, Y: np.ndarray, lengths: np.ndarray | None = None, *,
            keep_cov: bool = False, r_zero: bool = False, tol: float = 0.0,
            companion: bool = False, keep_gain: bool = False) -> Forward:
    """Run ``b`` filters in lock step (eqs. 10-15).

    Parameters
    ----------
    F, GQG : (b, M, M)
    H : (k, M), shared.
    R : (b, k, k)
    x0, P0 : (b, M), (b, M, M)  the predicted state and covariance of each first step.
    Y : (b, T, k), zero-mean data, NaN where missing.
    lengths : (b,) steps of each instance (default T); steps beyond are ignored.
    keep_cov : keep every covariance and gain (for the lazy covariances and the smoother).
    keep_gain : keep the gains, inverse innovation covariances and the entries used (enough
        to rerun the means from another start).
    r_zero : R is zero (skips the ``K R K'`` term).
    tol : an observed entry with ``S_ii <= tol`` is degenerate (see the module docstring).
    companion : the model has the companion form of eqs. 5-9: F has its coefficients in its
        first k rows and the block shift below, and H = [I_k, 0]; eqs. (10)-(11) are then
        computed as a shift in O(M^2 k).

    The Joseph form (14) is computed as two rank-k updates,
    ``P1 = P - K (H P)``, ``V = P1 - (P1 H') K' + K R K'``, which is
    ``(I - K H) P (I - K H)' + K R K'`` in O(M^2 k) rather than O(M^3).
    """
    b, T, k = Y.shape
    M = F.shape[-1]
    lengths = np.full(b, T) if lengths is None else np.asarray(lengths)
    order = np.argsort(-lengths, kind="stable")
    srt = lengths[order]
    F, GQG, R, Y = F[order], GQG[order], R[order], Y[order]
    x, P = x0[order].copy(), P0[order].copy()
    FT = np.swapaxes(F, 1, 2)
    HT = H.T
    kc = k
    x_pred = np.zeros((b, T, M))
    x_filt = np.zeros((b, T, M))
    innov = np.full((b, T, k), np.nan)
    S_all = np.zeros((b, T, k, k))
    ll = np.zeros(b)
    x_last = np.zeros((b, M))
    P_last = np.zeros((b, M, M))
    keep_gain = keep_gain or keep_cov
    if keep_cov:
        P_pred = np.zeros((b, T, M, M))
        P_filt = np.zeros((b, T, M, M))
    if keep_gain:
        K_all = np.zeros((b, T, M, k))
        Sinv_all = np.zeros((b, T, k, k))
        used_all = np.zeros((b, T, k), dtype=bool)
    # active instances at step t: the first nb (sorted by decreasing length)
    n_active = np.searchsorted(-srt, -np.arange(T + 1), side="left")  # #(srt > t)
    with np.errstate(over="ignore", invalid="ignore"):
        for t in range(int(srt[0]) if b else 0):
            nb = int(n_active[t])
            X, Pt = x[:nb], P[:nb]
            x_pred[:nb, t] = X
            if companion:  # H = [I_k, 0]
                PHt = Pt[:, :, :kc]
                S = Pt[:, :kc, :kc] + R[:nb]
                v = Y[:nb, t] - X[:, :kc]
            else:
                PHt = Pt @ HT  # (nb, M, k)
                S = H @ PHt + R[:nb]
                v = Y[:nb, t] - X @ HT
            S_all[:nb, t] = S
            y = Y[:nb, t]
            w = np.isfinite(y)
            innov[:nb, t] = v
            if keep_cov:
                P_pred[:nb, t] = Pt
            if w.any():
                dS = np.diagonal(S, axis1=1, axis2=2)
                degen = w & (dS <= tol)
                if degen.any():
                    scale = np.maximum(1.0, np.abs(y[degen]))
                    if np.any(np.abs(v[degen]) > 1e-8 * scale):
                        raise ArkitValueError(
                            "an observation contradicts a state declared known: its predicted "
                            "variance is zero but it differs from the prediction (check x0/P0 of "
                            "init='known', or give the model an observation variance)")
                    w = w & ~degen
                vw = np.where(w, v, 0.0)
                if k == 1:
                    w0 = w[:, 0]
                    s = np.where(w0, S[:, 0, 0], 1.0)
                    sinv = w0 / s
                    K = PHt * sinv[:, None, None]  # (nb, M, 1)
                    Xf = X + K[:, :, 0] * vw
                    ll[:nb] += gaussian_loglike(vw, S, w0.astype(int))
                    Sinv = sinv[:, None, None]
                    KT = np.swapaxes(K, 1, 2)  # (nb, 1, M)
                    P1 = Pt - K * np.swapaxes(PHt, 1, 2)  # (I - K h') P;  h'P = (P h)'
                    P1h = P1[:, :, :1] if companion else P1 @ HT
                    Pf = P1 - P1h * KT  # (I - K h') P (I - K h')'
                    if not r_zero:
                        Pf = Pf + (K * KT) * R[:nb, 0:1, 0:1]
                else:
                    Wm = w[:, :, None] & w[:, None, :]
                    So = observed_block(S, w)
                    try:
                        ll[:nb] += gaussian_loglike(vw, So, w.sum(1))
                    except np.linalg.LinAlgError:
                        raise ArkitValueError(
                            f"the innovation covariance at step {t} is not positive definite; the "
                            "observed channels are linearly dependent given the state (give R a "
                            "positive observation variance)") from None
                    Sinv = np.where(Wm, np.linalg.inv(So), 0.0)
                    K = (PHt * w[:, None, :]) @ Sinv  # (nb, M, k)
                    Xf = X + (K @ vw[:, :, None])[:, :, 0]
                    KT = np.swapaxes(K, 1, 2)
                    P1 = Pt - K @ np.swapaxes(PHt, 1, 2)  # K has zero columns for unused entries
                    Pf = P1 - (P1 @ HT) @ KT
                    if not r_zero:
                        Pf = Pf + K @ np.where(Wm, R[:nb], 0.0) @ np.swapaxes(K, 1, 2)
                Pf = symmetrize(Pf)
                if keep_gain:
                    K_all[:nb, t] = K
                    Sinv_all[:nb, t] = Sinv
                    used_all[:nb, t] = w
            else:
                Xf, Pf = X, Pt
            x_filt[:nb, t] = Xf
            if keep_cov:
                P_filt[:nb, t] = Pf
            nxt = int(n_active[t + 1])
            if nxt < nb:  # instances whose last step was t
                x_last[nxt:nb] = Xf[nxt:]
                P_last[nxt:nb] = Pf[nxt:]
            if nxt == 0:
                break
            Xf, Pf = Xf[:nxt], Pf[:nxt]
            if companion:  # eqs. (10)-(11) as the companion shift, O(M^2 k)
                x[:nxt], P[:nxt] = companion_predict(F[:nxt, :kc], Xf, Pf, GQG[:nxt, :kc, :kc])
            else:
                x[:nxt] = (F[:nxt] @ Xf[:, :, None])[:, :, 0]
                P[:nxt] = symmetrize(F[:nxt] @ Pf @ FT[:nxt] + GQG[:nxt])
    if not (np.isfinite(ll).all() and np.isfinite(P_last).all() and np.isfinite(x_last).all()):
        raise divergence_error(bool(np.isfinite(P_last).all() and np.isfinite(S_all).all()))
    inv = np.empty_like(order)
    inv[order] = np.arange(b)
    out = Forward(x_pred[inv], x_filt[inv], innov[inv], S_all[inv], ll[inv], x_last[inv], P_last[inv])
    if keep_cov:
        out.P_pred, out.P_filt = P_pred[inv], P_filt[inv]
    if keep_gain:
        out.K, out.Sinv, out.used = K_all[inv], Sinv_all[inv], used_all[inv]
    return out


def divergence_error(covariances_finite: bool) -> ArkitValueError:
    """The error for a filter run that left float64: an explosive model, or data out of scale."""
    if covariances_finite:
        return ArkitValueError(
            "the Kalman filter overflowed float64 although its covariances are finite: the data are far "
            "out of scale for the model (an innovation squared over its variance exceeds 1e308, e.g. "
            "data of size 1e200 for a model of unit variance); rescale the data, or fit the model on "
            "data of the same scale")
    return ArkitValueError(
        "the Kalman filter diverged (a covariance overflowed): the model is explosive over "
        "the gaps in the data; use a stable model")


def forecast_moments(F: np.ndarray, GQG: np.ndarray, H: np.ndarray, R: np.ndarray, x: np.ndarray,
                     P: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Long-range prediction from a filtered state, batched over ``b`` models (eqs. 16-17).

        x_{n+j|n} = F x_{n+j-1|n}                        (16)
        V_{n+j|n} = F V_{n+j-1|n} F' + G Q G'             (17)

    and in observation space ``H x_{n+j|n}`` and ``H V_{n+j|n} H' + R``.

    Parameters
    ----------
    F, GQG : (b, M, M); H : (k, M); R : (b, k, k); x : (b, M); P : (b, M, M).

    Returns
    -------
    mean : (b, steps, k), zero-mean units.
    cov : (b, steps, k, k).
    """
    b, M = x.shape
    k = H.shape[0]
    mean = np.zeros((b, steps, k))
    cov = np.zeros((b, steps, k, k))
    FT = np.swapaxes(F, 1, 2)
    x, P = x.copy(), P.copy()
    with np.errstate(over="ignore", invalid="ignore"):
        for j in range(steps):
            x = (F @ x[:, :, None])[:, :, 0]
            P = symmetrize(F @ P @ FT + GQG)
            mean[:, j] = x @ H.T
            cov[:, j] = H @ P @ H.T + R
    if not (np.isfinite(mean).all() and np.isfinite(cov).all()):
        raise ArkitValueError(f"the {steps}-step forecast overflowed: the model is explosive; "
                              "forecast fewer steps or use a stable model")
    return mean, cov


def backward(F: np.ndarray, H: np.ndarray, fw: Forward) -> tuple[np.ndarray, np.ndarray]:
    """The backward pass over the steps of :func:`forward` run with ``keep_cov``.

    Steps beyond an instance's length hold zeros in ``fw`` and leave ``r = 0``,
    ``N = 0``, so each instance starts its backward pass at its own last step.

    Returns
    -------
    xs : (b, T, M) the smoothed states; Vs : (b, T, M, M) their covariances.
    """
    b, T, M = fw.x_pred.shape
    HT = H.T
    r = np.zeros((b, M))
    N = np.zeros((b, M, M))
    xs = np.zeros((b, T, M))
    Vs = np.zeros((b, T, M, M))
    I = np.eye(M)
    e = np.where(np.isfinite(fw.innov), fw.innov, 0.0)
    for t in range(T - 1, -1, -1):
        K, Sinv, P = fw.K[:, t], fw.Sinv[:, t], fw.P_pred[:, t]
        Lt = F @ (I - K @ H)  # (b, M, M)
        LtT = np.swapaxes(Lt, 1, 2)
        r = (HT @ (Sinv @ e[:, t, :, None]))[:, :, 0] + (LtT @ r[:, :, None])[:, :, 0]
        N = symmetrize(HT @ Sinv @ H + LtT @ N @ Lt)
        xs[:, t] = fw.x_pred[:, t] + (P @ r[:, :, None])[:, :, 0]
        Vs[:, t] = symmetrize(P - P @ N @ P)
    return xs, Vs
