"""Every Kalman engine against the plain textbook recursions, on the same data (issue 12).

The reference below is eqs. (10)-(15) written out step by step in plain numpy, independent of
arkit's code: predict, then update with the observed entries of the row (their rows of H and
block of R), Joseph form, the Gaussian log-likelihood of the innovations. The smoother's
reference is the Rauch-Tung-Striebel recursion through a pseudo-inverse of V_{t+1|t} (exact for
the singular covariances of exact observations, since the smoothed correction lies in the range
of V_{t+1|t}). The smoother is compared from the stationary start only: from a diffuse one
(variance 1e6) any form of it cancels ~1e6 against O(1) in its first steps and keeps only
about 1e-5 of relative precision there, the reference as much as the engines. Each engine arkit has (exact R = 0, steady state R > 0, dense) is forced onto the
same random AR and VAR models and missing-data patterns, and must agree to 1e-10.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from arkit import ARModel, VARModel
from arkit.kalman.filter import INITS, _initial_state, run_engine

LOG2PI = np.log(2 * np.pi)


def plain_filter(ss, Y, x0, P0):
    """Eqs. (10)-(15) one step at a time, for one series Y (n, k), zero-mean."""
    n, k = Y.shape
    F, H, R = ss.F, ss.H, ss.R
    GQG = ss.G @ ss.Q @ ss.G.T
    m = F.shape[0]
    x, P = x0.copy(), P0.copy()
    out = {name: [] for name in ("x_pred", "P_pred", "x_filt", "P_filt", "innov", "S")}
    ll = 0.0
    for t in range(n):
        out["x_pred"].append(x.copy())
        out["P_pred"].append(P.copy())
        S = H @ P @ H.T + R
        e = Y[t] - H @ x
        w = np.isfinite(Y[t]) & (np.diag(S) > 1e-13 * max(np.abs(GQG).max(), np.abs(R).max()))
        out["innov"].append(np.where(np.isfinite(Y[t]), e, np.nan))
        out["S"].append(S)
        if w.any():
            Hw, Rw, Sw, ew = H[w], R[np.ix_(w, w)], S[np.ix_(w, w)], e[w]
            K = P @ Hw.T @ np.linalg.inv(Sw)
            x = x + K @ ew
            IKH = np.eye(m) - K @ Hw
            P = IKH @ P @ IKH.T + K @ Rw @ K.T
            P = 0.5 * (P + P.T)
            _, logdet = np.linalg.slogdet(Sw)
            ll += -0.5 * (w.sum() * LOG2PI + logdet + ew @ np.linalg.solve(Sw, ew))
        out["x_filt"].append(x.copy())
        out["P_filt"].append(P.copy())
        x = F @ x
        P = F @ P @ F.T + GQG
        P = 0.5 * (P + P.T)
    res = {name: np.array(v) for name, v in out.items()}
    res["loglike"] = ll
    return res


def plain_smoother(ss, ref):
    """Rauch-Tung-Striebel: x_{t|N} = x_{t|t} + J_t (x_{t+1|N} - x_{t+1|t}), J_t = V_{t|t} F' V_{t+1|t}^+."""
    F = ss.F
    xs, Vs = ref["x_filt"].copy(), ref["P_filt"].copy()
    for t in range(len(xs) - 2, -1, -1):
        J = ref["P_filt"][t] @ F.T @ np.linalg.pinv(ref["P_pred"][t + 1], rcond=1e-12, hermitian=True)
        xs[t] = ref["x_filt"][t] + J @ (xs[t + 1] - ref["x_pred"][t + 1])
        Vs[t] = ref["P_filt"][t] + J @ (Vs[t + 1] - ref["P_pred"][t + 1]) @ J.T
    return xs, Vs


def _random_ar(rng, p):
    roots = rng.uniform(0.3, 0.9, p) * np.exp(1j * rng.uniform(0, np.pi, p))
    roots[p // 2 * 2:] = roots[p // 2 * 2:].real  # an odd root is real
    poly = np.poly(np.r_[roots[: p // 2], roots[: p // 2].conj(), roots[p // 2 * 2:].real]).real
    return ARModel(-poly[1:], sigma2=rng.uniform(0.5, 2.0), mean=rng.uniform(-3, 3))


def _random_var(rng, p, k):
    while True:
        A = rng.normal(0, 0.35 / np.sqrt(k * p), (p, k, k))
        B = rng.normal(size=(k, k))
        model = VARModel(A, B @ B.T / k + 0.5 * np.eye(k), mean=rng.uniform(-3, 3, k))
        if model.is_stable:
            return model


def _missing(rng, n, k, pattern):
    Y = np.zeros((n, k), dtype=bool)  # True = missing
    if pattern == "none":
        return Y
    for s in rng.choice(np.arange(5, n - 10), size=4, replace=False):
        Y[s:s + rng.integers(1, 12)] = True
    if pattern == "partial" and k > 1:
        rows = rng.choice(n, size=n // 6, replace=False)
        Y[rows, rng.integers(0, k, rows.size)] = True
    Y[:2] = pattern == "start"
    return Y


CASES = [("ar", p, 1, pat) for p in (1, 3, 6) for pat in ("none", "gaps", "start")] + \
        [("var", p, k, pat) for p, k in ((1, 2), (2, 3)) for pat in ("gaps", "partial")]


@pytest.mark.parametrize("obs_var", [0.0, 0.3])
@pytest.mark.parametrize("kind, p, k, pattern", CASES)
def test_every_engine_matches_the_plain_recursions(kind, p, k, pattern, obs_var):
    rng = np.random.default_rng(zlib.crc32(repr((kind, p, k, pattern, obs_var)).encode()))
    model = _random_ar(rng, p) if kind == "ar" else _random_var(rng, p, k)
    ss = model.to_statespace(obs_var)
    n = 90
    y = model.simulate(n, seed=rng)
    Y = (y.reshape(n, -1) - ss.mean).copy()
    Y[_missing(rng, n, k, pattern)] = np.nan
    engines = ["dense"] + (["exact"] if obs_var == 0 else ["steady"])
    for init in ("stationary", "diffuse"):
        x0, P0 = _initial_state(ss, INITS[init], None, None, 1e6 if init == "diffuse" else 1.0)
        ref = plain_filter(ss, Y, x0, P0)
        sx, sV = plain_smoother(ss, ref) if init == "stationary" else (None, None)
        scale = np.abs(ref["P_pred"]).max()
        tol = 1e-10 * max(1.0, np.abs(ref["x_filt"]).max())  # the diffuse start's pre-sample lags are large
        for engine in engines:
            run = run_engine([ss], [(x0, P0)], Y[None], engine=engine)
            what = f"{engine} engine, init={init}"
            np.testing.assert_allclose(run.predicted_obs[0], ref["x_pred"] @ ss.H.T, rtol=0, atol=1e-10,
                                       err_msg=what)
            np.testing.assert_allclose(run.innov[0], ref["innov"], rtol=0, atol=1e-10, err_msg=what)
            np.testing.assert_allclose(run.S[0], ref["S"], rtol=1e-10, atol=1e-10 * scale, err_msg=what)
            assert run.loglike[0] == pytest.approx(ref["loglike"], rel=1e-10, abs=1e-10), what
            pred, filt = run.means(0)
            np.testing.assert_allclose(pred, ref["x_pred"], rtol=0, atol=tol, err_msg=what)
            np.testing.assert_allclose(filt, ref["x_filt"], rtol=0, atol=tol, err_msg=what)
            Ppred, Pfilt = run.covs(0)
            np.testing.assert_allclose(Ppred, ref["P_pred"], rtol=0, atol=1e-10 * scale, err_msg=what)
            np.testing.assert_allclose(Pfilt, ref["P_filt"], rtol=0, atol=1e-10 * scale, err_msg=what)
            np.testing.assert_allclose(run.x_last[0, :ss.k_states], ref["x_filt"][-1], atol=tol, err_msg=what)
            np.testing.assert_allclose(run.P_last[0, :ss.k_states, :ss.k_states], ref["P_filt"][-1],
                                       atol=1e-10 * scale, err_msg=what)
            if init == "stationary":
                xs, Vs = run.smooth(0)
                np.testing.assert_allclose(xs, sx, rtol=0, atol=1e-9 * max(1.0, np.abs(sx).max()), err_msg=what)
                np.testing.assert_allclose(Vs, sV, rtol=0, atol=1e-9 * max(1.0, np.abs(sV).max()), err_msg=what)


def test_a_forced_engine_that_does_not_apply_is_refused():
    from arkit.errors import ArkitValueError

    ss = ARModel([0.5], 1.0).to_statespace(0.5)
    x0, P0 = _initial_state(ss, "stationary", None, None, 1.0)
    with pytest.raises(ArkitValueError, match="exact engine"):
        run_engine([ss], [(x0, P0)], np.zeros((1, 10, 1)), engine="exact")
    ss0 = ARModel([0.5], 1.0).to_statespace(0.0)
    with pytest.raises(ArkitValueError, match="steady-state engine"):
        run_engine([ss0], [(x0, P0)], np.zeros((1, 10, 1)), engine="steady")


@pytest.mark.parametrize("obs_var", [0.0, 0.3])
def test_series_of_very_different_orders_filter_as_one_by_one(obs_var):
    """filter_batch bins the exact engine's series by order; every bin gives each series' own filter."""
    from arkit import KalmanFilter
    from arkit.kalman import filter_batch

    rng = np.random.default_rng(7)
    models = [_random_ar(rng, p) for p in (1, 2, 7, 12)]
    Y = np.column_stack([m.simulate(150, seed=j) for j, m in enumerate(models)])
    Y[40:55, 0] = Y[90:93, 2] = Y[100:130, 3] = np.nan
    sss = [m.to_statespace(obs_var) for m in models]
    batch = filter_batch(sss, Y)
    fc = batch.forecast(5)
    for j, ss in enumerate(sss):
        one = KalmanFilter(ss).filter(Y[:, j])
        assert batch.loglike[j] == pytest.approx(one.loglike, rel=1e-12)
        np.testing.assert_allclose(batch.predicted_obs[:, j], one.predicted_obs, rtol=0, atol=1e-10)
        np.testing.assert_allclose(fc.mean[:, j], one.forecast(5).mean, rtol=0, atol=1e-10)
        np.testing.assert_allclose(batch[j].smooth().smoothed_obs, one.smooth().smoothed_obs, rtol=0, atol=1e-10)
        np.testing.assert_allclose(batch[j].filtered_cov, one.filtered_cov, rtol=0, atol=1e-10)
