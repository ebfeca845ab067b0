import pickle
import warnings

import numpy as np
import pandas as pd
import pytest

from arkit import ARModel, fit_ar, predict_gaps
from arkit.errors import ArkitTypeError, ShortHistoryWarning, UnknownOptionError
from arkit.evaluate import Window, occlusion_benchmark
from arkit.evaluate.predictors import (ARKalman, VARKalman, _mirror, _stable_order, default_predictors, explosive,
                                       small_sample_factor)


def _window(frame: pd.DataFrame, hidden: list, start: int, steps: int) -> Window:
    others = [c for c in frame.columns if c not in hidden]
    return Window(frame.iloc[:start], hidden, frame[others].iloc[start:start + steps], steps)


def _sinusoid(n=130, period=23.0, amp=10.0, phase=0.3):
    return amp * np.sin(2 * np.pi * np.arange(n) / period + phase)


@pytest.mark.parametrize("on", ["angle", "velocity"])
def test_noiseless_ar2_is_predicted_exactly(on):
    # a sinusoid is y_n = 2 cos(w) y_{n-1} - y_{n-2} exactly; so are its first differences
    y = _sinusoid()
    w = _window(pd.DataFrame({"arm": y, "leg": -y}), ["arm"], 100, 30)
    mean, var = ARKalman("lsq", on=on, calibrate=False)(w)
    np.testing.assert_allclose(mean[:, 0], y[100:], atol=1e-8)
    assert np.all(var < 1e-12)


def test_roots_on_the_unit_circle_are_not_explosive():
    # rounding puts a unit-modulus root at 1 +- 1e-15 depending on the BLAS: neither is explosive
    w = 2 * np.pi / 23
    for eps in (-1e-15, 0.0, 1e-15):
        r = (1 + eps) * np.exp(1j * w)
        assert not explosive(ARModel([2 * r.real, -abs(r) ** 2], 1.0))
    assert explosive(ARModel([1.0 + 1e-6], 1.0))
    assert not explosive(ARModel([], 1.0))


def _psi_variance(coef, sigma2, steps):
    """sigma2 * sum_{j<h} psi_j^2, with psi the MA(inf) weights of the AR polynomial."""
    p = len(coef)
    psi = np.zeros(steps)
    psi[0] = 1.0
    for j in range(1, steps):
        psi[j] = sum(coef[i] * psi[j - 1 - i] for i in range(min(p, j)))
    return sigma2 * np.cumsum(psi**2)


@pytest.mark.parametrize("method", ["burg", "levinson", "lsq"])
def test_ar_variance_is_the_forecast_variance_of_the_fitted_model(method):
    y = ARModel([1.5, -0.7], 4.0, mean=20.0).simulate(160, seed=5)
    frame = pd.DataFrame({"a": y})
    w = _window(frame, ["a"], 120, 15)
    fit = fit_ar(y[:120], method=method)
    expected = _psi_variance(fit.coef, fit.sigma2, 15)
    _, raw = ARKalman(method, calibrate=False)(w)
    _, cal = ARKalman(method)(w)
    np.testing.assert_allclose(raw[:, 0], expected, rtol=1e-8)
    np.testing.assert_allclose(cal[:, 0], expected * (120 + fit.order) / (120 - fit.order), rtol=1e-8)


def test_small_sample_factor():
    assert small_sample_factor(60, 10) == pytest.approx(70 / 50)
    assert small_sample_factor(10, 0) == 1.0
    assert small_sample_factor(5, 5) == np.inf


def test_unstable_lsq_falls_back_to_a_stable_order():
    rng = np.random.default_rng(0)
    x = np.empty(80)
    x[0] = 1.0
    for t in range(1, 80):  # explosive AR(1)
        x[t] = 1.06 * x[t - 1] + rng.standard_normal()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert not fit_ar(x, method="lsq").is_stable
        p = _stable_order(x, "lsq", None, "angle")
        assert fit_ar(x, order=p, method="lsq").is_stable
    frame = pd.DataFrame({"a": np.r_[x, np.full(30, x[-1])]})
    w = _window(frame, ["a"], 80, 30)
    stable, _ = ARKalman("lsq")(w)
    explosive, _ = ARKalman("lsq", stabilise=False)(w)
    assert np.abs(stable - x[-1]).max() < np.abs(explosive - x[-1]).max()


def _twins(n=160, seed=0):
    rng = np.random.default_rng(seed)
    right = np.sin(2 * np.pi * np.arange(n) / 37) + 0.01 * rng.standard_normal(n)
    left = 2 * right + 0.01 * rng.standard_normal(n)
    return pd.DataFrame({"l_hip/Xrotation": left, "r_hip/Xrotation": right,
                         "r_elbow/Xrotation": rng.standard_normal(n)})


def test_var_with_an_informative_visible_channel_beats_the_univariate_ar():
    frame = _twins()
    w = _window(frame, ["l_hip/Xrotation"], 130, 30)
    truth = frame["l_hip/Xrotation"].to_numpy()[130:]

    def rmse(predictor):
        mean, var = predictor(w)
        assert mean.shape == var.shape == (30, 1) and np.all(var >= 0)
        return np.sqrt(np.mean((mean[:, 0] - truth) ** 2))

    updating, forecast, ar = rmse(VARKalman()), rmse(VARKalman(update=False)), rmse(ARKalman())
    assert updating < 0.03 < 0.1 < ar
    assert updating < forecast
    # the noise channel is never chosen over the twin, even when it correlates better by chance
    assert rmse(VARKalman(select="correlation")) < 0.1


def test_var_with_no_visible_channel_reduces_to_the_univariate_ar():
    y = ARModel([1.2, -0.5], 1.0, mean=3.0).simulate(140, seed=2)
    frame = pd.DataFrame({"a": y, "b": np.random.default_rng(1).standard_normal(140)})
    w = _window(frame, ["a"], 120, 20)
    mean, var = VARKalman(n_visible=0, order=3, calibrate=False)(w)
    data = np.r_[y[:120], np.full(20, np.nan)]
    gp = predict_gaps(data, method="burg", order=3)
    np.testing.assert_allclose(mean[:, 0], gp.values[120:], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(var[:, 0], gp.variance[120:], rtol=1e-7)


def test_mirror_names():
    assert _mirror("l_knee/Xrotation") == "r_knee/Xrotation"
    assert _mirror("r_shoulder/Zrotation") == "l_shoulder/Zrotation"
    assert _mirror("spine/Xrotation") is None


def test_predictors_pickle_and_predict_the_same():
    frame = _twins(120)
    w = _window(frame, ["l_hip/Xrotation"], 100, 10)
    for name, predictor in default_predictors().items():
        clone = pickle.loads(pickle.dumps(predictor))
        a, va = predictor(w)
        b, vb = clone(w)
        np.testing.assert_array_equal(a, b, err_msg=name)
        if va is not None:
            np.testing.assert_array_equal(va, vb, err_msg=name)


def test_reuse_gives_the_same_errors_as_predicting_each_gap():
    frame = _twins(150)
    groups = {"left leg": ["l_hip/Xrotation"]}
    preds = {k: v for k, v in default_predictors().items() if k in ("zero velocity", "AR burg", "VAR updating")}
    kw = dict(gaps=(5, 12), seed_frames=60, step=20, predictors=preds, n_boot=20, history="all")
    fast = occlusion_benchmark(frame, groups, reuse=True, **kw).errors.drop(columns="seconds")
    slow = occlusion_benchmark(frame, groups, reuse=False, **kw).errors.drop(columns="seconds")
    pd.testing.assert_frame_equal(fast, slow)


def test_bad_options():
    with pytest.raises(UnknownOptionError):
        ARKalman("ols2")
    with pytest.raises(UnknownOptionError):
        VARKalman(select="nearest")
    with pytest.raises(ArkitTypeError):
        VARKalman(order=2.5)
    with pytest.raises(ValueError, match="shrinkage"):
        VARKalman(method="burg", shrinkage=0.1)


def test_only_the_estimators_diagnostics_are_silenced():
    # an explosive lsq fit warns UnstableModelWarning inside fit_ar: the predictor acts on it
    # (stabilise) and says nothing; a short history is the caller's business and is reported
    rng = np.random.default_rng(0)
    x = np.empty(80)
    x[0] = 1.0
    for t in range(1, 80):
        x[t] = 1.06 * x[t - 1] + rng.standard_normal()
    w = _window(pd.DataFrame({"a": np.r_[x, np.full(30, x[-1])]}), ["a"], 80, 30)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ARKalman("lsq")(w)
    assert not caught
    y = _sinusoid(40)
    short = _window(pd.DataFrame({"arm": y, "leg": -y}), ["arm"], 10, 30)
    with pytest.warns(ShortHistoryWarning):
        ARKalman("burg")(short)
    with pytest.warns(ShortHistoryWarning):
        VARKalman()(short)


@pytest.mark.parametrize("method", ["burg", "levinson", "lsq"])
def test_ar_recursion_is_the_fitted_model_forecast_and_ar_kalman(method):
    # exact theory: mu + the AR recursion from the last p angles, variance sigma2 sum psi^2 (times
    # the small-sample factor); and the Kalman filter's prediction (another computation) to rounding
    from arkit.evaluate.predictors import ARRecursion

    y = ARModel([1.5, -0.7], 4.0, mean=20.0).simulate(160, seed=7)
    frame = pd.DataFrame({"a": y, "b": np.r_[1.0, 2.0] @ np.ones((2, 160)) + np.arange(160) % 3})
    w = _window(frame, ["a", "b"], 120, 15)
    mean, var = ARRecursion(method)(w)
    fit = fit_ar(y[:120], method=method)
    z = list(y[:120] - fit.model.mean)
    for _ in range(15):
        z.append(sum(c * z[-1 - i] for i, c in enumerate(fit.coef)))
    np.testing.assert_allclose(mean[:, 0], np.asarray(z[120:]) + fit.model.mean, rtol=1e-10)
    np.testing.assert_allclose(var[:, 0], _psi_variance(fit.coef, fit.sigma2, 15) * small_sample_factor(120, fit.order),
                               rtol=1e-10)
    kal = ARKalman(method)(w)
    np.testing.assert_allclose(mean, kal[0], rtol=1e-9)
    np.testing.assert_allclose(var, kal[1], rtol=1e-9)


def test_ar_recursion_stabilises_holds_constants_and_defers_to_the_kalman_filter():
    from arkit.evaluate.predictors import ARRecursion

    rng = np.random.default_rng(0)
    x = np.empty(80)
    x[0] = 1.0
    for t in range(1, 80):  # explosive AR(1): least squares fits it; the stable order replaces it
        x[t] = 1.06 * x[t - 1] + rng.standard_normal()
    frame = pd.DataFrame({"a": np.r_[x, np.zeros(30)], "c": 3.0, "v": rng.standard_normal(110)})
    w = _window(frame, ["a", "c"], 80, 30)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for a, b in zip(ARRecursion("lsq")(w), ARKalman("lsq")(w)):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
        mean, var = ARRecursion("lsq")(w)
        assert np.all(mean[:, 1] == 3.0) and np.all(var[:, 1] == 0.0)
        short = _window(frame, ["a"], 12, 5)                    # below MIN_HISTORY: ARKalman's hold
        for a, b in zip(ARRecursion("burg")(short), ARKalman("burg")(short)):
            np.testing.assert_allclose(a, b)
    gappy = frame.copy()
    gappy.iloc[40, 0] = np.nan                                # a NaN in the history: the Kalman filter
    w = _window(gappy, ["a"], 80, 10)
    for a, b in zip(ARRecursion("burg")(w), ARKalman("burg")(w)):
        np.testing.assert_allclose(a, b)
    assert repr(pickle.loads(pickle.dumps(ARRecursion("lsq", max_order=5)))) == "ARRecursion(method='lsq', max_order=5)"
