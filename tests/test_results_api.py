"""One result API (issue 12): conf_int, the variance's name, GapPrediction.models, equality, flags, names."""

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy.stats import norm

import arkit
from arkit import ARModel, KalmanFilter, StateSpace, predict_gaps, predict_gaps_var
from arkit.errors import ArkitTypeError, UnknownNameError, UnstableModelWarning
from arkit.kalman import filter_batch

Z90 = norm.ppf(0.95)


def _gapped(n=300, seed=0):
    y = ARModel([1.6, -0.8], 1.0, mean=5.0).simulate(n, seed=seed)
    y[200:220] = np.nan
    return y


def _check_interval(ci, values, variance, kind):
    v, s = np.asarray(values, float), np.sqrt(np.asarray(variance, float))
    lo, hi = v - Z90 * s, v + Z90 * s
    if kind == "series":
        assert isinstance(ci, pd.DataFrame) and list(ci.columns) == ["lower", "upper"]
        assert ci.index.equals(values.index)
        np.testing.assert_allclose(ci["lower"], lo)
        np.testing.assert_allclose(ci["upper"], hi)
    elif kind == "frame":
        assert isinstance(ci, pd.DataFrame)
        assert list(ci.columns) == [(c, b) for c in values.columns for b in ("lower", "upper")]
        for j, c in enumerate(values.columns):
            np.testing.assert_allclose(ci[(c, "lower")], lo[:, j])
            np.testing.assert_allclose(ci[(c, "upper")], hi[:, j])
    else:
        assert isinstance(ci, np.ndarray) and ci.shape == v.shape + (2,)
        np.testing.assert_allclose(ci[..., 0], lo)
        np.testing.assert_allclose(ci[..., 1], hi)


@pytest.mark.parametrize("kind", ["series", "frame", "array1", "array2"])
def test_conf_int_has_one_form_on_every_result(kind):
    y = _gapped()
    y2 = np.column_stack([y, _gapped(seed=1)])
    data = {"series": pd.Series(y, name="knee"), "frame": pd.DataFrame(y2, columns=["knee", "hip"]),
            "array1": y, "array2": y2}[kind]
    gp = predict_gaps(data, order=2)
    _check_interval(gp.conf_int(0.1), gp.values, gp.variance, "array" if kind.startswith("array") else kind)
    if kind in ("series", "array1"):
        res = KalmanFilter(ARModel([1.6, -0.8], 1.0, mean=5.0)).filter(data)
        fc = res.forecast(4)
        _check_interval(fc.conf_int(0.1), fc.mean, fc.variance, "series" if kind == "series" else "array")
        sm = res.smooth()
        _check_interval(sm.conf_int(0.1), sm.smoothed_obs, sm.smoothed_obs_variance,
                        "series" if kind == "series" else "array")
        _check_interval(res.conf_int(0.1), res.predicted_obs, res.predicted_obs_variance,
                        "series" if kind == "series" else "array")
    else:
        fc = filter_batch([ARModel([1.6, -0.8], 1.0, mean=5.0)] * 2, data).forecast(4)
        _check_interval(fc.conf_int(0.1), fc.mean, fc.variance, "frame" if kind == "frame" else "array")


def test_forecast_var_is_a_deprecated_alias_of_variance():
    fc = KalmanFilter(ARModel([0.5], 1.0)).filter(np.ones(10)).forecast(3)
    with pytest.warns(DeprecationWarning, match="Forecast.variance"):
        old = fc.var
    assert old is fc.variance


def test_old_variance_names_of_the_filter_results_warn_and_agree():
    y = ARModel([0.6], 1.0).simulate(60, seed=1)
    y[20:25] = np.nan
    res = KalmanFilter(ARModel([0.6], 1.0)).filter(y)
    sm = res.smooth()
    batch = filter_batch([ARModel([0.6], 1.0)] * 2, np.column_stack([y, y]))
    for obj, old, new in [(res, "innovation_var", "innovation_variance"),
                          (res, "predicted_obs_var", "predicted_obs_variance"),
                          (sm, "smoothed_obs_var", "smoothed_obs_variance"),
                          (batch, "predicted_obs_var", "predicted_obs_variance")]:
        with pytest.warns(DeprecationWarning, match=new):
            value = getattr(obj, old)
        np.testing.assert_array_equal(value, getattr(obj, new))
    # the one-step variance of an AR(1) in a gap grows as sigma2 (1 + a^2 + ... ): exact theory
    np.testing.assert_allclose(res.predicted_obs_variance[20:26], [(1 - 0.36 ** (j + 1)) / (1 - 0.36) for j in range(6)],
                               rtol=1e-12)


def test_gap_prediction_models_are_keyed_by_channel_for_both_predictors():
    t = np.arange(400)
    rng = np.random.default_rng(0)
    base = np.sin(2 * np.pi * t / 50)
    frame = pd.DataFrame({"arm": base + 0.01 * rng.standard_normal(400),
                          "leg": -base + 0.01 * rng.standard_normal(400)})
    frame.iloc[300:320, 0] = np.nan
    frame.iloc[350:360, :] = np.nan
    for gp in (predict_gaps(frame, order=2), predict_gaps_var(frame, max_order=3)):
        assert set(gp.models) == {"arm", "leg"}
        assert [(s, e) for s, e, _ in gp.models["arm"]] == [(300, 320), (350, 360)]
        assert [(s, e) for s, e, _ in gp.models["leg"]] == [(350, 360)]
    var = predict_gaps_var(frame, max_order=3)
    assert isinstance(var.models["arm"][0][2], arkit.VARModel)
    assert var.models["arm"][1][2] is var.models["leg"][0][2]  # one model per episode


def test_predict_gaps_var_lets_the_fit_warnings_through():
    # an explosive channel: the VAR fitted on it is not stable, and the caller is told
    explosive = arkit.VARModel(np.array([[[1.02, 0.0], [0.0, 0.5]]]), np.eye(2))
    walk = explosive.simulate(260, seed=0, burn=0)
    walk[250:260, 0] = np.nan
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        before = warnings.filters[:]
        predict_gaps_var(walk, order=1, method="lsq")
        after = warnings.filters[:]
    fit_warnings = [w for w in caught if issubclass(w.category, arkit.errors.ArkitWarning)]
    with warnings.catch_warnings(record=True) as direct:
        warnings.simplefilter("always")
        arkit.fit_var(walk[:250], order=1, method="lsq")
    for w in direct:  # whatever fit_var says on its own, predict_gaps_var passes on, naming the episode
        assert any(w.category is v.category and str(w.message) in str(v.message) and "frames 250:260" in
                   str(v.message) for v in fit_warnings), str(w.message)
    assert direct and after == before  # fit_var does warn here; the caller's filters are untouched


def test_unstable_model_warning_is_not_hidden_by_predict_gaps_var():
    explosive = arkit.VARModel(np.array([[[1.02, 0.0], [0.0, 0.5]]]), np.eye(2))
    Y = explosive.simulate(120, seed=0, burn=0)
    Y[100:105, 1] = np.nan
    with pytest.warns(UnstableModelWarning):
        arkit.fit_var(Y[:100], order=1, method="lsq")
    with pytest.warns(UnstableModelWarning, match="frames 100:105"):
        predict_gaps_var(Y, order=1, method="lsq")


def test_statespace_equality_and_hash():
    a = ARModel([0.5, -0.2], 1.0, mean=2.0).to_statespace()
    b = StateSpace(a.F.copy(), a.G, a.H, a.Q, a.R, a.mean)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != ARModel([0.5, -0.2], 1.0, mean=2.5).to_statespace()
    assert a != ARModel([0.5, -0.2], 1.0, mean=2.0).to_statespace(obs_var=0.1)
    zero = StateSpace(np.array([[-0.0]]), [[1.0]], [[1.0]], [[1.0]], [[0.0]], [0.0])
    same = StateSpace(np.array([[0.0]]), [[1.0]], [[1.0]], [[1.0]], [[0.0]], [0.0])
    assert zero == same and hash(zero) == hash(same)
    res = KalmanFilter(a).filter(np.ones(5))
    assert res == res and res != KalmanFilter(a).filter(np.ones(5))  # results: identity
    assert isinstance(hash(res), int) and isinstance(hash(res.forecast(2)), int)


@pytest.mark.parametrize("flag", ["no", 1, None, "True"])
def test_flags_take_booleans_only(flag):
    from arkit.evaluate import ARKalman, VARKalman

    with pytest.raises(ArkitTypeError, match="causal"):
        predict_gaps(_gapped(), causal=flag)
    with pytest.raises(ArkitTypeError, match="calibrate"):
        ARKalman(calibrate=flag)
    with pytest.raises(ArkitTypeError, match="stabilise"):
        ARKalman(stabilise=flag)
    with pytest.raises(ArkitTypeError, match="update"):
        VARKalman(update=flag)
    assert ARKalman(calibrate=np.bool_(False)).calibrate is False


def test_unknown_names_raise_unknown_name_error():
    m = ARModel([0.5], 1.0)
    frame = pd.DataFrame({"a": np.ones(10), "b": np.ones(10)})
    with pytest.raises(UnknownNameError, match="'b'"):
        filter_batch({"a": m}, frame)
    batch = filter_batch({"a": m, "b": m}, frame)
    with pytest.raises(UnknownNameError, match="'c'"):
        batch["c"]
    with pytest.raises(KeyError):  # UnknownNameError is a KeyError too
        batch["c"]


def test_output_exists_error_lives_in_errors_and_keeps_its_old_import():
    from arkit._files import OutputExistsError as old
    from arkit.errors import OutputExistsError

    assert old is OutputExistsError and issubclass(OutputExistsError, ValueError)
