"""Property-based checks of the Kalman filter, forecasts and smoother (hypothesis; issue 7).

* the covariances stay symmetric and positive semi-definite through gaps (up to 1e5 steps);
* with R = 0 and full data the filter reproduces the data;
* the forecast variance is non-decreasing in the horizon and bounded by the process variance
  for a stable model;
* a partly missing row gives the result of dropping its missing entries: checked against a
  plain textbook filter written here, which drops them explicitly.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arkit import ARModel, KalmanFilter, StateSpace
from arkit.var import VARModel

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def stable_ar(draw, max_order=4, max_radius=0.97):
    """A stable AR(p) from drawn poles (complex pairs and real ones)."""
    p = draw(st.integers(1, max_order))
    poles = []
    while len(poles) < p:
        r = draw(st.floats(0.05, max_radius))
        t = draw(st.floats(0.0, np.pi))
        if len(poles) + 2 <= p and 0.05 < t < np.pi - 0.05:
            poles += [r * np.exp(1j * t), r * np.exp(-1j * t)]
        else:
            poles.append(r if t < np.pi / 2 else -r)
    coef = -np.real(np.poly(poles))[1:]
    return ARModel(coef, sigma2=draw(st.floats(0.01, 100.0)), mean=draw(st.floats(-100, 100)))


def _assert_psd(C, what):
    scale = max(float(np.abs(C).max()), 1e-300)
    np.testing.assert_allclose(C, np.swapaxes(C, -1, -2), rtol=0, atol=1e-12 * scale, err_msg=f"{what} not symmetric")
    lo = np.linalg.eigvalsh(C).min()
    assert lo >= -1e-9 * scale, f"{what}: eigenvalue {lo:.3g} at scale {scale:.3g}"


# ---- covariances through gaps --------------------------------------------------------------

@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(model=stable_ar(), obs_var=st.sampled_from([0.0, 0.01, 1.0]), gap=st.integers(1, 3000),
       where=st.integers(0, 40), seed=st.integers(0, 2**31))
def test_covariances_stay_symmetric_psd_through_gaps(model, obs_var, gap, where, seed):
    y = model.simulate(80, seed=seed)
    y = np.r_[y[:where], np.full(gap, np.nan), y[where:]]
    res = KalmanFilter(model.to_statespace(obs_var)).filter(y)
    for what in ("predicted_cov", "filtered_cov"):
        C = getattr(res, what)
        assert np.isfinite(C).all()
        _assert_psd(C, what)
    sm = res.smooth()
    assert np.isfinite(sm.smoothed_cov).all()
    _assert_psd(sm.smoothed_cov, "smoothed_cov")
    assert (np.asarray(sm.smoothed_obs_variance) >= 0).all()


@pytest.mark.parametrize("case", ["AR(3), R = 0, stationary", "random walk, R > 0, diffuse"])
def test_covariances_stay_symmetric_psd_through_a_gap_of_1e5_steps(case):
    if case.startswith("AR(3)"):
        model, init = ARModel([1.2, -0.5, 0.1], 1.0, mean=3.0).to_statespace(), "stationary"
    else:
        model, init = ARModel([1.0], 1.0).to_statespace(0.5), "diffuse"
    y = ARModel([0.5], 1.0, mean=3.0).simulate(80, seed=0)
    y = np.r_[y[:60], np.full(100_000, np.nan), y[60:]]
    res = KalmanFilter(model, init=init).filter(y)
    P = res.predicted_cov
    assert np.isfinite(P).all() and np.isfinite(res.loglike)
    _assert_psd(P, "predicted_cov")
    _assert_psd(res.filtered_cov, "filtered_cov")
    v = np.asarray(res.predicted_obs_variance)[60:100_060]
    assert (np.diff(v) >= -1e-9 * v.max()).all()  # growing (or settled) through the gap
    if init == "diffuse":  # a random walk: the variance grows by sigma2 per step
        np.testing.assert_allclose(v[-1] - v[0], 99_999.0, rtol=1e-9)


# ---- exact observations reproduce the data --------------------------------------------------

@SETTINGS
@given(model=stable_ar(), seed=st.integers(0, 2**31), n=st.integers(5, 200))
def test_exact_observations_and_full_data_reproduce_the_data(model, seed, n):
    y = model.simulate(n, seed=seed)
    res = KalmanFilter(model.to_statespace(0.0)).filter(y)
    scale = np.abs(y).max()
    np.testing.assert_allclose(res.filtered_obs, y, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(res.smooth().smoothed_obs, y, rtol=0, atol=1e-9 * scale)
    V = res.filtered_cov
    assert np.abs(V[:, 0, 0]).max() <= 1e-9 * model.sigma2 * max(1.0, np.abs(res.predicted_cov).max())
    p = model.order
    assert np.abs(V[p - 1:]).max() <= 1e-9 * np.abs(res.predicted_cov).max()  # the state is known after p rows


def test_exact_observations_reproduce_a_var_panel():
    model = VARModel(np.array([[[0.5, 0.2, 0.0], [-0.3, 0.4, 0.1], [0.0, 0.2, 0.6]]]), np.eye(3), mean=[1, 2, 3])
    Y = model.simulate(150, seed=4)
    res = KalmanFilter(model.to_statespace(0.0)).filter(Y)
    np.testing.assert_allclose(res.filtered_obs, Y, atol=1e-10)


# ---- forecast variance ---------------------------------------------------------------------

@SETTINGS
@given(model=stable_ar(max_radius=0.95), obs_var=st.sampled_from([0.0, 0.5]), gap=st.integers(0, 20),
       seed=st.integers(0, 2**31))
def test_forecast_variance_grows_to_the_process_variance(model, obs_var, gap, seed):
    y = model.simulate(60, seed=seed)
    y = np.r_[y, np.full(gap, np.nan)] if gap else y  # a forecast from inside a gap, too
    fc = KalmanFilter(model.to_statespace(obs_var)).filter(y).forecast(400)
    v = np.asarray(fc.variance)
    process = model.acov(0)[0] + obs_var
    assert (np.diff(v) >= -1e-9 * process).all()
    assert (v <= process * (1 + 1e-9)).all()
    np.testing.assert_allclose(v[-1], process, rtol=1e-6)  # roots <= 0.95: settled after 400 steps
    np.testing.assert_allclose(np.asarray(fc.mean)[-1], model.mean, atol=1e-5 * np.sqrt(process) + 1e-9)


# ---- partly missing rows -------------------------------------------------------------------

def reference_filter(ss: StateSpace, Y: np.ndarray, x0: np.ndarray, P0: np.ndarray):
    """The textbook filter (eqs. 10-15) that drops the missing entries of each row explicitly."""
    x, P = x0.copy(), P0.copy()
    GQG = ss.G @ ss.Q @ ss.G.T
    xs, Ps, ll = [], [], 0.0
    for y in Y - ss.mean:
        obs = np.isfinite(y)
        if obs.any():
            H, R = ss.H[obs], ss.R[np.ix_(obs, obs)]
            e = y[obs] - H @ x
            S = H @ P @ H.T + R
            K = np.linalg.solve(S, H @ P).T
            x, P = x + K @ e, P - K @ S @ K.T
            ll -= 0.5 * (obs.sum() * np.log(2 * np.pi) + np.linalg.slogdet(S)[1] + e @ np.linalg.solve(S, e))
        xs.append(x)
        Ps.append(P)
        x, P = ss.F @ x, ss.F @ P @ ss.F.T + GQG
    return np.array(xs), np.array(Ps), ll


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), obs_var=st.sampled_from([0.0, 0.2]), order=st.integers(1, 2),
       missing=st.floats(0.05, 0.6))
def test_partly_missing_rows_equal_dropping_the_entries(seed, obs_var, order, missing):
    rng = np.random.default_rng(seed)
    k = 3
    A = np.stack([0.4 * np.eye(k) + 0.1 * rng.uniform(-1, 1, (k, k)) for _ in range(order)]) / order
    model = VARModel(A, np.eye(k) + 0.3 * np.ones((k, k)), mean=rng.uniform(-5, 5, k))
    Y = model.simulate(60, seed=seed)
    Y[rng.random(Y.shape) < missing] = np.nan
    Y[0, 0] = 1.0  # keep at least one observed entry
    ss = model.to_statespace(obs_var)
    kf = KalmanFilter(ss)
    res = kf.filter(Y)
    xs, Ps, ll = reference_filter(ss, Y, kf.x0, kf.P0)
    scale = np.abs(Ps).max()
    np.testing.assert_allclose(res.filtered_mean, xs, rtol=1e-7, atol=1e-8 * np.sqrt(scale))
    np.testing.assert_allclose(res.filtered_cov, Ps, rtol=1e-7, atol=1e-8 * scale)
    np.testing.assert_allclose(res.loglike, ll, rtol=1e-8)
