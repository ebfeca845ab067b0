"""predict_gaps against statsmodels (SARIMAX forecasts and smoothers) and exact theory."""

import warnings

import numpy as np
import pandas as pd
import pytest
from statsmodels.tsa.statespace.sarimax import SARIMAX

import arkit
from arkit import ARModel, GapPrediction, predict_gaps
from arkit.errors import ArkitTypeError, GapWarning, InsufficientDataError, ShortHistoryWarning, UnknownOptionError

RTOL = 1e-9


def _sm(y, model, d=0, smooth=False):
    """SARIMAX with the model's parameters: AR(p) on y - mean, or ARIMA(p, 1, 0) with drift."""
    y = np.asarray(y, dtype=float)
    if d == 0:
        mod = SARIMAX(y - model.mean, order=(model.order, 0, 0), trend="n")
        params = np.r_[model.coef, model.sigma2]
    else:
        mod = SARIMAX(y, order=(model.order, 1, 0), trend="c")
        params = np.r_[model.mean * (1 - model.coef.sum()), model.coef, model.sigma2]
    mod.ssm.tolerance = 0
    return mod.smooth(params) if smooth else mod.filter(params)


@pytest.fixture(scope="module")
def occluded(hip):
    y = hip.copy()
    y.iloc[150:240] = np.nan  # 0.75 s
    return y


@pytest.mark.parametrize("on,d", [("angle", 0), ("velocity", 1)])
def test_causal_gap_is_the_forecast_from_the_history(occluded, on, d):
    gp = predict_gaps(occluded, order=4, on=on)
    (start, stop, model), = gp.models[occluded.name]
    assert (start, stop) == (150, 240)
    # the model is fitted on the observed run before the gap (of velocities for on="velocity")
    history = occluded.iloc[:150].to_numpy()
    fit = arkit.fit_ar(np.diff(history) if d else history, order=4, method="burg")
    np.testing.assert_allclose(model.coef, fit.coef, rtol=1e-12)
    ref = _sm(history, model, d=d).get_forecast(90)
    base = 0.0 if d else model.mean
    np.testing.assert_allclose(gp.values.iloc[150:240], ref.predicted_mean + base, rtol=RTOL)
    np.testing.assert_allclose(gp.variance.iloc[150:240], ref.var_pred_mean, rtol=RTOL)


@pytest.mark.parametrize("on,d", [("angle", 0), ("velocity", 1)])
def test_smoothed_gap_matches_the_statsmodels_smoother(occluded, on, d):
    gp = predict_gaps(occluded, order=3, causal=False, on=on)
    (start, stop, model), = gp.models[occluded.name]
    ref = _sm(occluded, model, d=d, smooth=True)
    Z = ref.model.ssm["design"][0]
    mean = Z @ ref.smoothed_state + (0.0 if d else model.mean)
    var = np.einsum("i,ijt,j->t", Z, ref.smoothed_state_cov, Z)
    np.testing.assert_allclose(gp.values.iloc[150:240], mean[150:240], rtol=RTOL)
    # V = P - P N P cancels near the gap's end: compare at the scale of the largest variance
    np.testing.assert_allclose(gp.variance.iloc[150:240], var[150:240], rtol=RTOL, atol=RTOL * var.max())


def test_output_semantics(walk):
    frame = walk.iloc[:, :3].copy()
    frame.iloc[100:130, 0] = np.nan
    frame.iloc[[40, 41, 200], 1] = np.nan
    gp = predict_gaps(frame, max_order=10)
    assert isinstance(gp, GapPrediction)
    for out in (gp.values, gp.variance, gp.mask):
        assert isinstance(out, pd.DataFrame)
        assert out.index.equals(frame.index) and out.columns.equals(frame.columns)
    hidden = frame.isna()
    assert gp.mask.equals(hidden)
    v, h = gp.variance.to_numpy(), hidden.to_numpy()
    assert np.all(v[~h] == 0) and np.all(v[h] > 0)
    np.testing.assert_array_equal(gp.values.to_numpy()[~h], frame.to_numpy()[~h])
    assert np.isfinite(gp.values.to_numpy()).all()
    assert len(gp.models[frame.columns[1]]) == 2 and gp.models[frame.columns[2]] == []
    ci = gp.conf_int()
    lo, hi = ci.xs("lower", axis=1, level=1), ci.xs("upper", axis=1, level=1)
    assert (lo <= gp.values).all().all() and (hi >= gp.values).all().all()
    # numpy in, numpy out
    arr = predict_gaps(frame.iloc[:, 0].to_numpy(), max_order=10)
    assert isinstance(arr.values, np.ndarray) and arr.values.shape == (343,)
    np.testing.assert_allclose(arr.values, gp.values.iloc[:, 0].to_numpy())


def test_variance_grows_through_a_long_gap_to_the_process_variance():
    model = ARModel([1.2, -0.5], sigma2=1.0, mean=30.0)
    y = model.simulate(3000, seed=4)
    y[2000:2600] = np.nan
    gp = predict_gaps(y, order=2)
    (_, _, fitted), = gp.models[0]
    v = gp.variance[2000:2600]
    assert v[0] == pytest.approx(fitted.sigma2, rel=1e-12)
    assert np.all(np.diff(v) > -1e-12)
    assert v[-1] == pytest.approx(fitted.acov(0)[0], rel=1e-9)
    assert gp.values[2599] == pytest.approx(fitted.mean, abs=1e-6)


def test_leading_gap_causal_warns_and_smoother_fills_it(hip):
    y = hip.copy()
    y.iloc[:20] = np.nan
    with pytest.warns(GapWarning, match="no observation before it"):
        gp = predict_gaps(y, order=3)
    assert gp.values.iloc[:20].isna().all() and not gp.mask.iloc[:20].any()
    assert gp.variance.iloc[:20].isna().all()
    filled = predict_gaps(y, order=3, causal=False)
    assert filled.mask.iloc[:20].all() and np.isfinite(filled.values.iloc[:20]).all()


def test_run_too_short_for_the_order_warns(hip):
    # below min_history (issue 15): held at the last angle and widened, with a warning, not left NaN
    y = hip.copy()
    y.iloc[5:10] = np.nan
    y.iloc[[3]] = np.nan
    with pytest.warns(ShortHistoryWarning, match="hold and widen"):
        gp = predict_gaps(y, order=8)
    assert gp.mask.iloc[3] and gp.mask.iloc[5:10].all()
    assert gp.values.iloc[3] == y.iloc[2] and gp.values.iloc[5] == y.iloc[4]
    with pytest.warns(GapWarning, match="cannot be fitted"):
        gp = predict_gaps(y, order=8, min_history=2)
    assert not gp.mask.iloc[3] and not gp.mask.iloc[5:10].any()


def test_bad_input():
    y = np.r_[np.arange(50.0), np.nan]
    with pytest.raises(InsufficientDataError, match="every entry is NaN"):
        predict_gaps(pd.DataFrame({"a": y, "b": np.nan}))
    with pytest.raises(UnknownOptionError, match="on"):
        predict_gaps(y, on="acceleration")
    with pytest.raises(UnknownOptionError, match="method"):
        predict_gaps(y, method="kalman")
    with pytest.raises(ArkitTypeError, match="causal"):
        predict_gaps(y, causal="yes")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert np.isfinite(predict_gaps(y, order=1).values).all()
