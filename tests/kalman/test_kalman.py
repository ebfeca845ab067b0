"""KalmanFilter / KalmanResult / filter_batch against statsmodels, R and exact theory.

statsmodels reference: ``SARIMAX(order=(p, 0, 0), trend="n")`` with the same
coefficients and sigma2. Its Kalman filter switches to a steady-state gain once
the covariance converges (``tolerance`` 1e-19); the comparisons set
``ssm.tolerance = 0`` so that it runs the exact recursions at every step, as
arkit does. With ``hamilton_representation=True`` its state is arkit's companion
state; with the default (Harvey) representation the states are compared after
the linear map between the two bases.
"""

import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import statsmodels.api as sm
from statsmodels.tsa.statespace.sarimax import SARIMAX

import arkit
from arkit import ARModel, KalmanFilter, KalmanResult, StateSpace
from arkit.errors import (ArkitError, ArkitTypeError, ArkitValueError, InsufficientDataError,
                          NonFiniteError, OrderError, ShapeError, UnknownNameError, UnknownOptionError,
                          UnstableModelError)
from arkit.kalman import filter_batch
from arkit.statespace import companion

FIXTURES = Path(__file__).parent.parent / "fixtures"
RTOL = 1e-9


def close(actual, expected, rtol=RTOL, scale=None):
    """Relative agreement, with the array's own scale for entries near zero."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    scale = np.nanmax(np.abs(expected)) if scale is None else scale
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


@pytest.fixture(scope="module")
def occluded(hip):
    """The bundled hip angle with 0.75 s (90 frames) hidden in the middle and three single frames."""
    y = hip.copy()
    y.iloc[140:230] = np.nan
    y.iloc[[30, 60, 300]] = np.nan
    return y


@pytest.fixture(scope="module")
def hip_model(hip):
    """Burg AR(p) by AIC on the complete hip series (order 25, a root at modulus 0.995)."""
    return arkit.fit_ar(hip, method="burg").model


def sarimax(y, model, **kw):
    mod = SARIMAX(np.asarray(y, dtype=float) - model.mean, order=(model.order, 0, 0), trend="n", **kw)
    mod.ssm.tolerance = 0
    return mod


def harvey_map(a: np.ndarray) -> np.ndarray:
    """T with alpha_t = T x_t: SARIMAX's default AR state from the companion state x_t = (y_t, ..., y_{t-p+1}).

    alpha_0 = y_t and alpha_i = sum_{j > i} a_j y_{t+i-j} (0-based i, 1-based a_j).
    """
    p = a.size
    T = np.zeros((p, p))
    T[0, 0] = 1.0
    for i in range(1, p):
        for lag in range(1, p - i + 1):
            T[i, lag] = a[i + lag - 1]
    return T


# ------------------------------------------------------------------------------------------------
# statsmodels, on the real joint angle with an occlusion


def test_matches_sarimax_hamilton_on_occluded_hip(occluded, hip_model):
    res = KalmanFilter(hip_model).filter(occluded)
    ref = sarimax(occluded, hip_model, hamilton_representation=True).smooth(
        np.r_[hip_model.coef, hip_model.sigma2])
    assert res.loglike == pytest.approx(ref.llf, rel=RTOL)
    close(res.predicted_obs - hip_model.mean, ref.filter_results.forecasts[0])
    close(res.innovation_variance, ref.filter_results.forecasts_error_cov[0, 0])
    close(res.innovations, ref.filter_results.forecasts_error[0])
    close(res.predicted_mean, ref.predicted_state[:, :-1].T)
    close(res.filtered_mean, ref.filtered_state.T)
    close(res.predicted_cov, np.moveaxis(ref.predicted_state_cov[:, :, :-1], 2, 0))
    close(res.filtered_cov, np.moveaxis(ref.filtered_state_cov, 2, 0))
    sm_ = res.smooth()
    close(sm_.smoothed_mean, ref.smoothed_state.T)
    close(sm_.smoothed_cov, np.moveaxis(ref.smoothed_state_cov, 2, 0))
    fc, ref_fc = res.forecast(30), ref.get_forecast(30)
    close(fc.mean - hip_model.mean, ref_fc.predicted_mean)
    close(fc.variance, ref_fc.var_pred_mean)


def test_matches_sarimax_default_representation_after_mapping(occluded, hip_model):
    res = KalmanFilter(hip_model).filter(occluded)
    ref = sarimax(occluded, hip_model).smooth(np.r_[hip_model.coef, hip_model.sigma2])
    T = harvey_map(hip_model.coef)
    assert res.loglike == pytest.approx(ref.llf, rel=RTOL)
    close(res.filtered_mean @ T.T, ref.filtered_state.T)
    close(T @ res.filtered_cov @ T.T, np.moveaxis(ref.filtered_state_cov, 2, 0))
    smoothed = res.smooth()
    close(smoothed.smoothed_mean @ T.T, ref.smoothed_state.T)
    close(smoothed.smoothed_obs, ref.smoothed_state[0] + hip_model.mean)
    fc, ref_fc = res.forecast(30), ref.get_forecast(30)
    close(fc.mean, ref_fc.predicted_mean + hip_model.mean)
    close(fc.variance, ref_fc.var_pred_mean)


def test_observation_noise_matches_sarimax_measurement_error(occluded, hip_model):
    obs_var = 0.3
    res = KalmanFilter(hip_model.to_statespace(obs_var)).filter(occluded)
    ref = sarimax(occluded, hip_model, hamilton_representation=True, measurement_error=True).smooth(
        np.r_[hip_model.coef, obs_var, hip_model.sigma2])
    assert res.loglike == pytest.approx(ref.llf, rel=RTOL)
    close(res.predicted_obs - hip_model.mean, ref.filter_results.forecasts[0])
    close(res.filtered_mean, ref.filtered_state.T)
    close(res.filtered_cov, np.moveaxis(ref.filtered_state_cov, 2, 0))
    smoothed = res.smooth()
    close(smoothed.smoothed_mean, ref.smoothed_state.T)
    close(smoothed.smoothed_cov, np.moveaxis(ref.smoothed_state_cov, 2, 0))
    fc, ref_fc = res.forecast(30), ref.get_forecast(30)
    close(fc.variance, ref_fc.var_pred_mean)


@pytest.mark.parametrize("obs", [0.0, 0.2])
def test_partly_missing_rows_match_statsmodels(obs):
    """A two-channel VAR(2) in block-companion form; rows with one channel missing update with the other."""
    rng = np.random.default_rng(0)
    A = np.array([[[0.5, 0.1], [0.2, 0.3]], [[0.2, -0.1], [0.0, 0.1]]])
    k, p = 2, 2
    F = companion(A)
    G = np.zeros((k * p, k))
    G[:k] = np.eye(k)
    Q = np.array([[1.0, 0.3], [0.3, 0.5]])
    R = obs * np.eye(k)
    ss = StateSpace(F, G, G.T, Q, R, [1.0, -2.0])
    x = np.zeros(k * p)
    y = np.empty((200, k))
    for t in range(250):
        x = F @ x + G @ rng.multivariate_normal(np.zeros(k), Q)
        if t >= 50:
            y[t - 50] = x[:k] + [1.0, -2.0]
    y[50:60] = np.nan
    y[80:90, 0] = np.nan
    y[120, 1] = np.nan
    y[150:153, 1] = np.nan
    res = KalmanFilter(ss).filter(y)
    mod = sm.tsa.statespace.MLEModel(y - [1.0, -2.0], k_states=k * p, k_posdef=k)
    for name, value in (("design", G.T), ("transition", F), ("selection", G), ("state_cov", Q),
                        ("obs_cov", R)):
        mod[name] = value
    mod.ssm.initialize_stationary()
    mod.ssm.tolerance = 0
    ref = mod.ssm.smooth()
    assert res.loglike == pytest.approx(ref.llf_obs.sum(), rel=RTOL)
    close(res.innovations, ref.forecasts_error.T)
    close(res.innovation_cov, np.moveaxis(ref.forecasts_error_cov, 2, 0))
    close(res.filtered_mean, ref.filtered_state.T)
    close(res.filtered_cov, np.moveaxis(ref.filtered_state_cov, 2, 0))
    smoothed = res.smooth()
    close(smoothed.smoothed_mean, ref.smoothed_state.T)
    close(smoothed.smoothed_cov, np.moveaxis(ref.smoothed_state_cov, 2, 0))
    assert res.predicted_obs.shape == (200, 2) and smoothed.smoothed_obs.shape == (200, 2)


@pytest.mark.parametrize("init", ["known", "diffuse"])
def test_known_and_diffuse_initialisation_match_statsmodels(occluded, init):
    model = ARModel([1.2, -0.5, 0.1], sigma2=0.5, mean=-10.0)
    m = model.order
    rng = np.random.default_rng(1)
    B = rng.normal(size=(m, m))
    x0, P0 = (rng.normal(size=m), B @ B.T) if init == "known" else (np.zeros(m), 1e6 * np.eye(m))
    y = occluded.to_numpy()
    kf = KalmanFilter(model, init=init, **({"x0": x0, "P0": P0} if init == "known" else {}))
    res = kf.filter(y)
    mod = sarimax(y, model, hamilton_representation=True)
    mod.ssm.initialize_known(x0, P0)
    ref = mod.smooth(np.r_[model.coef, model.sigma2])
    rtol = RTOL if init == "known" else 1e-7  # a 1e6 prior variance costs digits on both sides
    assert res.loglike == pytest.approx(ref.llf, rel=rtol)
    np.testing.assert_array_equal(res.predicted_mean[0], x0)
    np.testing.assert_allclose(res.predicted_cov[0], P0)
    close(res.filtered_mean, ref.filtered_state.T, rtol=rtol)
    close(res.smooth().smoothed_mean, ref.smoothed_state.T, rtol=rtol)


# ------------------------------------------------------------------------------------------------
# R fixtures (tests/fixtures/README.md says how they were made)


def _r_cases():
    return json.loads((FIXTURES / "r_kalman_missing.json").read_text())["cases"]


@pytest.mark.parametrize("case", _r_cases(), ids=lambda c: c["dataset"])
def test_r_kalman_with_missing_values(case):
    x = np.asarray(case["x"], dtype=float)
    model = ARModel(case["ar"], case["sigma2_fixed"], mean=case["x_mean"])
    res = KalmanFilter(model, init="stationary").filter(x)
    assert res.loglike == pytest.approx(case["loglik_fixed"], rel=RTOL)
    assert res.nobs == case["n_obs"]
    close(res.innovations / np.sqrt(res.innovation_variance), np.asarray(case["std_innovations"], dtype=float))
    close(res.predicted_obs, case["one_step_pred"])
    close(res.filtered_obs, case["filtered_obs"])
    smoothed = res.smooth()
    close(smoothed.smoothed_obs, case["smoothed_obs"])
    close(smoothed.smoothed_obs_variance, case["smoothed_obs_var"])
    fc = res.forecast(case["n_ahead"])
    close(fc.mean, case["forecast_mean"])
    close(fc.variance, case["forecast_var"])
    # arima()'s log-likelihood is the exact one at its concentrated sigma2
    concentrated = ARModel(case["ar"], case["arima_sigma2"], mean=case["x_mean"])
    assert KalmanFilter(concentrated).filter(x).loglike == pytest.approx(case["arima_loglik"], rel=RTOL)


def _r_forecasts():
    return json.loads((FIXTURES / "r_ar_predict.json").read_text())


@pytest.mark.parametrize("entry", _r_forecasts()["forecasts"],
                         ids=lambda e: f"{e['dataset']}-{e['method']}-{e['var_method']}")
def test_r_predict_ar_is_a_forecast_from_a_known_state(entry):
    x = np.asarray(_r_forecasts()["data"][entry["dataset"]], dtype=float)
    model = ARModel(entry["ar"], entry["var_pred"], mean=entry["x_mean"])
    res = KalmanFilter(model).filter(x)
    np.testing.assert_array_equal(res.filtered_cov[-1], 0.0)  # R = 0: the final state is known
    fc = res.forecast(entry["n_ahead"])
    close(fc.mean, entry["pred"])
    close(np.sqrt(fc.variance), entry["se"])
    # the same from the known final state x_N = (y_n, ..., y_{n-p+1}), P = 0, filtering nothing new
    p = model.order
    state = (x[::-1][:p] - model.mean)
    ss = model.to_statespace()
    known = KalmanFilter(ss, init="known", x0=ss.F @ state, P0=ss.G @ ss.Q @ ss.G.T)
    fc2 = known.forecast(entry["n_ahead"])
    close(fc2.mean, entry["pred"])
    close(np.sqrt(fc2.variance), entry["se"])


# ------------------------------------------------------------------------------------------------
# theory


def test_exact_observations_no_gaps_filtered_state_is_the_data(hip, hip_model):
    res = KalmanFilter(hip_model).filter(hip)
    y = hip.to_numpy() - hip_model.mean
    np.testing.assert_allclose(res.filtered_mean[:, 0], y, rtol=0, atol=1e-12 * np.abs(y).max())
    p = hip_model.order
    np.testing.assert_array_equal(res.filtered_mean[p:, 0], y[p:])  # known state: exactly the data
    np.testing.assert_array_equal(res.filtered_cov[p - 1:], 0.0)
    np.testing.assert_allclose(res.filtered_obs, hip.to_numpy(), rtol=1e-14)


def test_long_gap_forecast_tends_to_process_mean_and_variance():
    model = ARModel([1.5, -0.7, 0.1], sigma2=2.0, mean=7.0)
    y = model.simulate(500, seed=3)
    fc = KalmanFilter(model).filter(y).forecast(3000)
    gamma0 = model.acov(0)[0]
    assert np.all(np.diff(fc.variance) >= -1e-12)  # variance grows monotonically
    assert fc.variance[-1] == pytest.approx(gamma0, rel=1e-10)
    assert fc.mean[-1] == pytest.approx(model.mean, abs=1e-8)
    # the same through a long gap inside the series
    y2 = np.r_[y, np.full(3000, np.nan), y[:50]]
    res = KalmanFilter(model).filter(y2)
    assert res.predicted_obs_variance[3499] == pytest.approx(gamma0, rel=1e-10)
    assert res.predicted_obs[3499] == pytest.approx(model.mean, abs=1e-8)


@pytest.mark.parametrize("obs_var", [0.0, 0.5])
def test_covariances_are_symmetric_psd(occluded, hip_model, obs_var):
    res = KalmanFilter(hip_model.to_statespace(obs_var)).filter(occluded)
    smoothed = res.smooth()
    for name, C in (("predicted", res.predicted_cov), ("filtered", res.filtered_cov),
                    ("smoothed", smoothed.smoothed_cov)):
        np.testing.assert_array_equal(C, np.swapaxes(C, 1, 2), err_msg=name)
        scale = np.abs(C).max()
        assert np.linalg.eigvalsh(C).min() >= -1e-10 * scale, name
    assert np.all(smoothed.smoothed_obs_variance >= 0)
    assert np.all(smoothed.smoothed_obs_variance <= res.predicted_obs_variance + 1e-9)


# ------------------------------------------------------------------------------------------------
# pandas, shapes, batches


def test_pandas_in_pandas_out(occluded, hip_model):
    res = KalmanFilter(hip_model).filter(occluded)
    assert isinstance(res, KalmanResult)
    assert isinstance(res.predicted_obs, pd.Series) and res.predicted_obs.index.equals(occluded.index)
    assert isinstance(res.innovations, pd.Series) and res.innovations.isna().sum() == occluded.isna().sum()
    frame = res.to_frame()
    assert list(frame.columns) == ["observed", "predicted", "predicted_var", "innovation", "filtered"]
    fc = res.forecast(5)
    step = occluded.index[1] - occluded.index[0]
    assert isinstance(fc.index, pd.TimedeltaIndex)
    assert abs((fc.index[0] - occluded.index[-1]) - step) < pd.Timedelta(1, "us")
    assert isinstance(fc.mean, pd.Series) and fc.mean.index.equals(fc.index)
    ci = fc.conf_int(0.1)
    assert list(ci.columns) == ["lower", "upper"]
    np.testing.assert_allclose(ci["upper"] - fc.mean, 1.6448536269514722 * np.sqrt(fc.variance))
    assert list(fc.to_frame().columns) == ["mean", "variance", "lower", "upper"]
    arr = KalmanFilter(hip_model).filter(occluded.to_numpy())
    assert isinstance(arr.predicted_obs, np.ndarray) and arr.predicted_obs.shape == (343,)
    assert arr.forecast(3).index.equals(pd.RangeIndex(343, 346))
    assert arr.forecast(3).conf_int().shape == (3, 2)


def test_accepts_ar_fit_and_statespace(hip):
    fit = arkit.fit_ar(hip, order=4)
    a = KalmanFilter(fit).filter(hip).loglike
    b = KalmanFilter(fit.model.to_statespace()).filter(hip).loglike
    assert a == b


def test_filter_batch_matches_each_column_and_statsmodels(walk):
    frame = walk.iloc[:, :6].copy()
    rng = np.random.default_rng(2)
    for j in range(frame.shape[1]):
        s = int(rng.integers(20, 250))
        frame.iloc[s:s + int(rng.integers(5, 60)), j] = np.nan
    frame.iloc[5, 2] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        models = {c: arkit.fit_ar(walk[c], max_order=12).model for c in frame}
    batch = filter_batch(models, frame)
    assert isinstance(batch.loglike, pd.Series) and list(batch.loglike.index) == list(frame.columns)
    fc = batch.forecast(10)
    assert fc.mean.shape == (10, 6) and list(fc.mean.columns) == list(frame.columns)
    for c in frame:
        one = KalmanFilter(models[c]).filter(frame[c])
        ref = sarimax(frame[c], models[c]).filter(np.r_[models[c].coef, models[c].sigma2])
        assert batch.loglike[c] == pytest.approx(ref.llf, rel=RTOL)
        assert batch.loglike[c] == pytest.approx(one.loglike, rel=1e-12)
        close(batch.predicted_obs[c], one.predicted_obs)
        close(fc.mean[c], one.forecast(10).mean)
        close(fc.variance[c], one.forecast(10).variance)
        col = batch[c]
        close(col.filtered_mean, one.filtered_mean)
        close(col.predicted_cov, one.predicted_cov)
        close(col.smooth().smoothed_obs, one.smooth().smoothed_obs)


def test_filter_batch_with_observation_noise_and_mixed_orders():
    rng = np.random.default_rng(4)
    models = [ARModel([0.5], 1.0), ARModel([1.2, -0.4, 0.1], 0.5, mean=3.0), ARModel([], 2.0, mean=-1.0)]
    data = np.column_stack([m.simulate(300, seed=j) for j, m in enumerate(models)])
    data[100:130, 1] = np.nan
    data[rng.integers(0, 300, 10), 0] = np.nan
    sss = [m.to_statespace(0.25) for m in models]
    batch = filter_batch(sss, data)
    assert isinstance(batch.loglike, np.ndarray) and len(batch) == 3
    for j, ss in enumerate(sss):
        one = KalmanFilter(ss).filter(data[:, j])
        assert batch.loglike[j] == pytest.approx(one.loglike, rel=1e-12)
        close(batch.forecast(4).variance[:, j], one.forecast(4).variance)
        close(batch[j].filtered_cov, one.filtered_cov)


def test_filter_batch_bad_input(walk):
    frame = walk.iloc[:50, :2]
    models = [ARModel([0.5], 1.0)] * 2
    with pytest.raises(ShapeError, match="3 models for 2 columns"):
        filter_batch(models + models[:1], frame)
    with pytest.raises(UnknownNameError, match="no entry"):
        filter_batch({frame.columns[0]: models[0]}, frame)
    bad = frame.copy()
    bad.iloc[:, 1] = np.nan
    with pytest.raises(InsufficientDataError, match="every entry is NaN"):
        filter_batch(models, bad)
    with pytest.raises(UnstableModelError, match=str(frame.columns[1])):
        filter_batch([models[0], ARModel([1.0], 1.0)], frame)
    with pytest.raises(ArkitTypeError):
        filter_batch("ar", frame)
    var = StateSpace(companion(np.zeros((1, 2, 2))), np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)), [0, 0])
    with pytest.raises(ShapeError, match="univariate"):
        filter_batch([var, var], frame)
    with pytest.raises(ArkitValueError, match="known"):
        filter_batch(models, frame, init="known")


# ------------------------------------------------------------------------------------------------
# bad input: clear arkit errors, never a silent NaN


def test_shape_mismatch():
    with pytest.raises(ShapeError, match="2 channel"):
        KalmanFilter(ARModel([0.5], 1.0)).filter(np.ones((10, 2)))
    with pytest.raises(ShapeError, match=r"x0 must have shape \(2,\)"):
        KalmanFilter(ARModel([0.5, 0.1], 1.0), init="known", x0=[0.0], P0=np.eye(2))
    with pytest.raises(ShapeError, match="P0"):
        KalmanFilter(ARModel([0.5, 0.1], 1.0), init="known", x0=[0.0, 0.0], P0=np.eye(3))
    with pytest.raises(ShapeError):
        KalmanFilter(ARModel([0.5], 1.0)).filter(np.ones((3, 3, 3)))


def test_all_nan_and_non_finite_data():
    kf = KalmanFilter(ARModel([0.5], 1.0))
    with pytest.raises(InsufficientDataError, match="every entry is NaN"):
        kf.filter(np.full(10, np.nan))
    with pytest.raises(NonFiniteError, match="inf"):
        kf.filter([1.0, np.inf, 2.0])
    with pytest.raises(InsufficientDataError):
        kf.filter([])


def test_non_finite_and_negative_parameters():
    with pytest.raises(NonFiniteError):
        KalmanFilter(ARModel([np.nan], 1.0))
    with pytest.raises(NonFiniteError):
        KalmanFilter(StateSpace([[np.inf]], [[1.0]], [[1.0]], [[1.0]], [[0.0]], [0.0]))
    with pytest.raises(NonFiniteError):
        KalmanFilter(ARModel([0.5], 1.0), init="known", x0=[np.nan], P0=[[1.0]])
    with pytest.raises(ArkitValueError, match="non-negative"):
        ARModel([0.5], -1.0)
    with pytest.raises(ArkitValueError, match="negative"):
        KalmanFilter(ARModel([0.5], 1.0).to_statespace(obs_var=-0.1))
    with pytest.raises(ArkitValueError, match="negative"):
        KalmanFilter(ARModel([0.5], 1.0), init="known", x0=[0.0], P0=[[-1.0]])
    with pytest.raises(ArkitValueError, match="positive definite"):
        KalmanFilter(ARModel([0.5], 0.0)).filter([1.0, 2.0])


def test_unstable_model_with_stationary_init():
    with pytest.raises(UnstableModelError, match="init='stationary'"):
        KalmanFilter(ARModel([1.0], 1.0))
    with pytest.raises(UnstableModelError):
        KalmanFilter(ARModel([0.5, 0.6], 1.0), init="stationary")
    # other initialisations work for an integrated model
    res = KalmanFilter(ARModel([1.0], 1.0), init="diffuse").filter(np.arange(20.0))
    assert np.isfinite(res.loglike)


def test_explosive_model_overflow_is_an_error_not_nan():
    kf = KalmanFilter(ARModel([3.0], 1.0), init="diffuse")
    with pytest.raises(ArkitValueError, match="overflow|diverged"):
        kf.filter(np.r_[1.0, np.full(2000, np.nan)])
    with pytest.raises(ArkitValueError, match="overflow"):
        kf.filter([1.0, 2.0]).forecast(2000)


def test_option_errors():
    model = ARModel([0.5], 1.0)
    with pytest.raises(UnknownOptionError, match="init"):
        KalmanFilter(model, init="steady")
    with pytest.raises(ArkitValueError, match="only with init='known'"):
        KalmanFilter(model, x0=[0.0])
    with pytest.raises(ArkitValueError, match="needs both"):
        KalmanFilter(model, init="known", x0=[0.0])
    with pytest.raises(OrderError):
        KalmanFilter(model).filter([1.0, 2.0]).forecast(0)
    with pytest.raises(ArkitTypeError):
        KalmanFilter("AR(1)")
    with pytest.raises(ArkitValueError):
        KalmanFilter(model).filter([1.0, 2.0]).forecast(2).conf_int(alpha=1.5)
    assert issubclass(UnstableModelError, ArkitError) and issubclass(UnstableModelError, ValueError)


def test_contradicting_known_state_is_an_error():
    kf = KalmanFilter(ARModel([0.5], 1.0), init="known", x0=[1.0], P0=[[0.0]])
    assert kf.filter([1.0, 0.7]).loglike == pytest.approx(
        -0.5 * (np.log(2 * np.pi) + 0.2 ** 2))  # the known entry carries no information
    with pytest.raises(ArkitValueError, match="contradicts"):
        kf.filter([2.0, 0.7])


@pytest.mark.parametrize("init", ["stationary", "diffuse"])
def test_observation_noise_long_series_matches_sarimax(init):
    """With R > 0 arkit switches to the steady-state gain between gaps (arkit.kalman._steady); statsmodels
    here runs the exact recursions at every step, so the two agree only if the switch is exact."""
    model = ARModel([1.3, -0.6, 0.15], sigma2=1.0, mean=2.0)
    rng = np.random.default_rng(8)
    y = model.simulate(5000, seed=8) + rng.normal(0, 0.5, 5000)
    for s in rng.choice(4900, 25, replace=False):
        y[s:s + int(rng.integers(1, 40))] = np.nan
    y[[0, 1, 4999]] = np.nan
    ss = model.to_statespace(0.25)
    res = KalmanFilter(ss, init=init).filter(y)
    mod = sarimax(y, model, hamilton_representation=True, measurement_error=True)
    if init == "diffuse":
        mod.ssm.initialize_known(np.zeros(3), 1e6 * np.eye(3))
    ref = mod.smooth(np.r_[model.coef, 0.25, model.sigma2])
    assert res.loglike == pytest.approx(ref.llf, rel=RTOL)
    close(res.predicted_obs - model.mean, ref.filter_results.forecasts[0])
    close(res.innovation_variance, ref.filter_results.forecasts_error_cov[0, 0])
    close(res.filtered_mean, ref.filtered_state.T)
    close(res.predicted_cov, np.moveaxis(ref.predicted_state_cov[:, :, :-1], 2, 0))
    close(res.filtered_cov, np.moveaxis(ref.filtered_state_cov, 2, 0), rtol=1e-8 if init == "diffuse" else RTOL)
    fc, ref_fc = res.forecast(30), ref.get_forecast(30)
    close(fc.mean - model.mean, ref_fc.predicted_mean)
    close(fc.variance, ref_fc.var_pred_mean)
    close(res.smooth().smoothed_mean, ref.smoothed_state.T, rtol=1e-8 if init == "diffuse" else RTOL)


def test_integrated_model_with_noise_uses_the_plain_recursions():
    model = ARModel([1.5, -0.5], sigma2=1.0)  # a unit root: no steady state from a stationary bound
    y = np.cumsum(np.random.default_rng(0).normal(size=300))
    y[100:120] = np.nan
    res = KalmanFilter(model.to_statespace(0.5), init="diffuse").filter(y)
    mod = sarimax(y, model, hamilton_representation=True, measurement_error=True)
    mod.ssm.initialize_known(np.zeros(2), 1e6 * np.eye(2))
    ref = mod.filter(np.r_[model.coef, 0.5, model.sigma2])
    assert res.loglike == pytest.approx(ref.llf, rel=1e-8)
    close(res.predicted_obs, ref.forecasts[0], rtol=1e-8)


def test_var_model_runs_through_the_same_filter(walk):
    """A fitted vector AR (block-companion form): the visible channels update the hidden one."""
    frame = walk[["RightUpLeg_Xrotation", "RightLeg_Xrotation"]]
    fit = arkit.fit_var(frame, order=3, method="lsq")
    ss = fit.model.to_statespace()
    y = frame.to_numpy().copy()
    y[150:240, 1] = np.nan  # the knee hidden, the hip visible
    res = KalmanFilter(ss).filter(y)
    mod = sm.tsa.statespace.MLEModel(y - ss.mean, k_states=ss.k_states, k_posdef=ss.k_noise)
    for name, value in (("design", ss.H), ("transition", ss.F), ("selection", ss.G),
                        ("state_cov", ss.Q), ("obs_cov", ss.R)):
        mod[name] = value
    mod.ssm.initialize_stationary()
    mod.ssm.tolerance = 0
    ref = mod.ssm.smooth()
    assert res.loglike == pytest.approx(ref.llf_obs.sum(), rel=RTOL)
    close(res.predicted_obs - ss.mean, ref.forecasts.T)
    close(res.smooth().smoothed_mean, ref.smoothed_state.T)
    gap = slice(150, 240)
    both = y.copy()
    both[gap] = np.nan
    blind = KalmanFilter(ss).filter(both)
    # seeing the hip makes the knee's prediction more certain than with both hidden
    assert np.all(res.predicted_obs_variance[gap, 1] <= blind.predicted_obs_variance[gap, 1] + 1e-12)
    assert res.predicted_obs_variance[200, 1] < blind.predicted_obs_variance[200, 1]


def test_filter_accepts_anything_with_to_statespace():
    """VARModel, VARFit, ARFit and ARModel filter exactly as their StateSpace does."""
    from arkit import VARModel, fit_ar, fit_var

    A = np.array([[[0.5, 0.2], [-0.1, 0.4]]])
    var = VARModel(A, [[1.0, 0.2], [0.2, 0.5]], mean=[1.0, 2.0])
    Y = var.simulate(300, seed=4)
    Y[100:120, 0] = np.nan
    Y[200:210] = np.nan
    want = KalmanFilter(var.to_statespace()).filter(Y)
    for model in (var, fit_var(Y[:100], order=1)):
        ss = model.to_statespace() if hasattr(model, "to_statespace") else model.model.to_statespace()
        got = KalmanFilter(model).filter(Y)
        ref = KalmanFilter(ss).filter(Y)
        np.testing.assert_allclose(got.predicted_obs, ref.predicted_obs, rtol=0, atol=0)
        assert got.loglike == ref.loglike
    assert KalmanFilter(var).filter(Y).loglike == want.loglike
    y = Y[:, 1].copy()
    fit = fit_ar(y[:200], order=2)
    assert KalmanFilter(fit).filter(y).loglike == KalmanFilter(fit.model.to_statespace()).filter(y).loglike
    with pytest.raises(ArkitTypeError, match="to_statespace"):
        KalmanFilter(np.eye(2))


def test_old_module_paths_warn_and_still_work():
    import importlib

    for old, name, new in (("arkit.forecast", "Forecast", arkit.Forecast),
                           ("arkit.smoother", "SmootherResult", arkit.SmootherResult),
                           ("arkit.gaps_var", "predict_gaps_var", arkit.predict_gaps_var)):
        module = importlib.import_module(old)
        with pytest.warns(DeprecationWarning, match=f"{old}.{name} has moved"):
            assert getattr(module, name) is new
        with pytest.raises(AttributeError):
            getattr(module, "no_such_name")
