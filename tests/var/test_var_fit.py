import warnings

import numpy as np
import pandas as pd
import pytest

import arkit
from arkit import VARFit, VARModel, fit_ar, fit_var
from arkit.errors import (
    ArkitError,
    CollinearChannelsError,
    ConstantSeriesError,
    IllConditionedWarning,
    InsufficientDataError,
    NonFiniteError,
    OrderError,
    UnknownOptionError,
)

METHODS = ("levinson", "lsq", "burg")


def _quiet(func, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return func(*args, **kwargs)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("order", [None, 3])
def test_one_channel_reduces_to_fit_ar(hip, method, order):
    uni = _quiet(fit_ar, hip, order=order, method=method)
    vec = _quiet(fit_var, hip, order=order, method=method)
    assert vec.order == uni.order and vec.nobs == uni.nobs and vec.k == 1
    # order-25 least squares on a 120 fps angle is conditioning-limited at about 1e-10
    np.testing.assert_allclose(vec.coef[:, 0, 0], uni.coef, rtol=1e-9, atol=1e-9 * np.abs(uni.coef).max())
    np.testing.assert_allclose(vec.sigma[0, 0], uni.sigma2, rtol=1e-9)
    np.testing.assert_allclose(vec.mean, [uni.mean], rtol=1e-14)
    np.testing.assert_allclose(vec.reflection[:, 0, 0], uni.reflection, rtol=1e-9, atol=1e-9)
    assert len(vec.criteria) == len(uni.criteria)
    for col in ("aic", "bic", "fpe"):
        np.testing.assert_allclose(vec.criteria[col], uni.criteria[col], rtol=1e-9)
    np.testing.assert_allclose(np.exp(vec.criteria["logdet"]), uni.criteria["sigma2"], rtol=1e-9)
    np.testing.assert_allclose(vec.resid.iloc[:, 0], uni.resid, rtol=1e-7, atol=1e-9)
    assert vec.resid.index.equals(uni.resid.index)


@pytest.mark.parametrize("method", METHODS)
def test_one_channel_array_input_and_default_max_order(ar4, method):
    _, y = ar4
    uni = fit_ar(y, method=method)
    vec = fit_var(y, method=method)
    assert vec.order == uni.order and len(vec.criteria) == len(uni.criteria)


@pytest.mark.parametrize("method", METHODS)
def test_recovers_a_synthetic_var2(var2, method):
    Y = var2.simulate(5000, seed=1)
    fit = fit_var(Y, method=method, criterion="bic")
    assert fit.order == 2
    np.testing.assert_allclose(fit.coef, var2.coef, atol=0.06)
    np.testing.assert_allclose(fit.sigma, var2.sigma, atol=0.1)
    np.testing.assert_allclose(fit.mean, var2.mean, atol=0.2)
    assert fit.is_stable and fit.criterion == "bic"


@pytest.mark.parametrize("alias,canonical", [("yule-walker", "levinson"), ("yw", "levinson"),
                                             ("ols", "lsq"), ("parcor", "burg"), ("BURG", "burg")])
def test_method_aliases(var2, alias, canonical):
    assert fit_var(var2.simulate(300, seed=0), order=1, method=alias).method == canonical


@pytest.mark.parametrize("alias,canonical", [("sc", "bic"), ("hqic", "hq"), ("AIC", "aic"), ("aicc", "aicc")])
def test_criterion_aliases(var2, alias, canonical):
    assert fit_var(var2.simulate(300, seed=0), criterion=alias).criterion == canonical


@pytest.mark.parametrize("method", METHODS)
def test_criteria_table_and_global_minimum(walk4, method):
    fit = _quiet(fit_var, walk4, method=method)
    table = fit.criteria
    assert list(table.columns) == ["logdet", "nparams", "aic", "bic", "hq", "fpe", "aicc"]
    assert table.index.name == "order" and table.index[0] == 0
    assert len(table) == 26                       # R's floor(10 log10 343) = 25
    assert fit.order == int(np.argmin(table["aic"].to_numpy()))
    assert np.isfinite(table[["logdet", "aic", "bic", "hq"]].to_numpy()).all()
    n, k, p = fit.nobs, 4, table.index.to_numpy()
    assert n == (343 - 25 if method == "lsq" else 343)
    np.testing.assert_allclose(table["aic"], n * table["logdet"] + 2 * k * k * p, rtol=1e-12)
    np.testing.assert_allclose(table["bic"], n * table["logdet"] + k * k * p * np.log(n), rtol=1e-12)
    # logdet is the log-determinant of the path's covariance: at the chosen order, of sigma
    if method != "lsq":
        np.testing.assert_allclose(table["logdet"].iloc[fit.order], np.linalg.slogdet(fit.sigma)[1], rtol=1e-10)


def test_real_joint_angles_burg_and_levinson_are_stable(walk4):
    for method in ("burg", "levinson"):
        fit = _quiet(fit_var, walk4, method=method)
        assert fit.is_stable and 1 <= fit.order <= 25


def test_yule_walker_warns_on_persistent_joint_angles(walk4):
    with pytest.warns(IllConditionedWarning, match="burg"):
        fit_var(walk4, method="levinson")


def test_pandas_in_pandas_out(walk4):
    fit = fit_var(walk4, order=2, method="burg")
    assert fit.channels == tuple(walk4.columns)
    assert isinstance(fit.resid, pd.DataFrame)
    assert fit.resid.index.equals(walk4.index[2:]) and list(fit.resid.columns) == list(walk4.columns)
    cf = fit.coef_frame
    assert cf.shape == (8, 4) and cf.index.names == ["lag", "equation"]
    assert cf.loc[(2, "RightLeg_Xrotation"), "RightArm_Xrotation"] == fit.coef[1, 1, 2]
    assert list(fit.sigma_frame.columns) == list(walk4.columns)
    text = fit.summary()
    assert "VAR(2) in 4 channels, fit by burg" in text and "RightForeArm_Yrotation" in text


def test_model_attributes(walk4):
    fit = fit_var(walk4, method="burg", max_order=6)
    assert isinstance(fit, VARFit) and isinstance(fit.model, VARModel)
    np.testing.assert_array_equal(fit.model.coef, fit.coef)
    np.testing.assert_array_equal(fit.model.mean, walk4.mean().to_numpy())
    np.testing.assert_allclose(fit.reflection[-1], fit.coef[-1])
    n, k, p = 343, 4, fit.order
    np.testing.assert_allclose(fit.sigma_df, fit.sigma * n / (n - k * (p + 1)), rtol=1e-12)
    ss = fit.model.to_statespace()
    assert ss.k_states == 4 * p and ss.k_obs == 4


def test_demean_false(var2):
    Y = var2.simulate(2000, seed=2) - var2.mean
    fit = fit_var(Y, order=2, demean=False, method="lsq")
    np.testing.assert_array_equal(fit.mean, np.zeros(3))


def test_exported_at_top_level():
    assert arkit.fit_var is fit_var and arkit.VARFit is VARFit and arkit.VARModel is VARModel


# --- bad input ---------------------------------------------------------------------------

def test_nan_names_the_position(walk4):
    bad = walk4.copy()
    bad.iloc[7, 2] = np.nan
    with pytest.raises(NonFiniteError, match=r"NaN at position \(7, 2\)"):
        fit_var(bad)


def test_inf_is_refused(var2):
    Y = var2.simulate(100, seed=0)
    Y[3, 0] = np.inf
    with pytest.raises(NonFiniteError, match="inf"):
        fit_var(Y)


def test_constant_column_names_the_channel(walk4):
    bad = walk4.copy()
    bad["RightLeg_Xrotation"] = 3.0
    with pytest.raises(ConstantSeriesError, match="RightLeg_Xrotation"):
        fit_var(bad)


@pytest.mark.parametrize("method", METHODS)
def test_duplicated_column_is_a_clear_error(walk4, method):
    bad = walk4.copy()
    bad["copy"] = bad["RightArm_Xrotation"]
    with pytest.raises(CollinearChannelsError, match=r"RightArm_Xrotation.*copy|copy.*RightArm"):
        fit_var(bad, method=method)


def test_exact_linear_combination_is_a_clear_error(walk4):
    bad = walk4.copy()
    bad["sum"] = bad.iloc[:, 0] - 2.0 * bad.iloc[:, 1] + 5.0
    with pytest.raises(CollinearChannelsError, match="linearly dependent"):
        fit_var(bad)
    with pytest.raises(ValueError):        # CollinearChannelsError is a ValueError
        fit_var(bad, method="lsq", shrinkage=0.1)


@pytest.mark.parametrize("method", METHODS)
def test_nearly_collinear_channels_warn_and_still_fit(walk4, method):
    X = walk4.copy()
    noise = np.random.default_rng(0).standard_normal(len(X))
    X["near"] = X.iloc[:, 0] + 1e-3 * noise * X.iloc[:, 0].std()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = fit_var(X, method=method, max_order=3)
    assert any(issubclass(w.category, IllConditionedWarning) and "nearly collinear" in str(w.message)
               and "'near'" in str(w.message) for w in caught)
    assert np.isfinite(fit.coef).all() and np.isfinite(fit.criteria["aic"]).all()


def test_too_short(var2):
    Y = var2.simulate(3, seed=0)
    with pytest.raises(InsufficientDataError, match="more samples than channels"):
        fit_var(Y)
    Y = var2.simulate(20, seed=0)
    with pytest.raises(InsufficientDataError, match=r"needs at least 27 samples.*largest order .* is 4"):
        fit_var(Y, method="lsq", max_order=6)
    with pytest.raises(InsufficientDataError, match="needs at least 22 samples"):
        fit_var(Y, method="burg", max_order=6)
    with pytest.raises(InsufficientDataError, match=r"order=7"):
        fit_var(Y, order=7)


def test_default_max_order_is_capped_for_short_seeds(walk):
    seed = walk.iloc[::4].iloc[:60]                 # 2 s at 30 fps, 12 channels
    for method in METHODS:
        fit = _quiet(fit_var, seed, method=method)
        assert len(fit.criteria) - 1 == 3
        assert np.isfinite(fit.sigma_df).all()


@pytest.mark.parametrize("kwargs,error", [
    ({"method": "kalman"}, UnknownOptionError), ({"criterion": "cv"}, UnknownOptionError),
    ({"order": 2.0}, OrderError), ({"order": -1}, OrderError), ({"max_order": True}, OrderError),
    ({"order": 5, "max_order": 3}, OrderError), ({"shrinkage": -0.1}, ArkitError),
    ({"shrinkage": 0.1, "method": "burg"}, ArkitError),
])
def test_bad_options(var2, kwargs, error):
    with pytest.raises(error):
        fit_var(var2.simulate(200, seed=0), **kwargs)


def test_non_numeric_and_bad_shapes():
    with pytest.raises(TypeError):
        fit_var(np.array([["a", "b"], ["c", "d"]]))
    with pytest.raises(TypeError):
        fit_var(np.ones((10, 2)) * (1 + 1j))
    with pytest.raises(ValueError):
        fit_var(np.ones((4, 3, 2)))


def test_statsmodels_names_and_reprs(walk4):
    from statsmodels.tsa.api import VAR

    fit = fit_var(walk4, order=2, method="lsq")
    ref = VAR(walk4 - walk4.mean()).fit(2, trend="n")
    np.testing.assert_allclose(fit.params.to_numpy(), ref.params.to_numpy(), rtol=1e-8)
    assert list(fit.params.index) == list(ref.params.index) and list(fit.params.columns) == list(walk4.columns)
    np.testing.assert_array_equal(fit.sigma2, fit.model.sigma)
    with pytest.warns(DeprecationWarning, match="sigma2"):
        np.testing.assert_array_equal(fit.sigma, fit.sigma2)
    assert fit.aic == fit.criteria["aic"].iloc[2] and fit.hqic == fit.criteria["hq"].iloc[2]
    assert len(repr(fit).splitlines()) <= 12 and "order=2" in repr(fit)
    page = fit._repr_html_()
    assert "<table" in page and f"{fit.aic:.6g}" in page and f"{fit.coef[0, 0, 0]:.6g}" in page
    assert "VAR(2) in 4 channels" in fit.summary() and fit.summary().as_text() == str(fit.summary())


def test_forecast_matches_statsmodels(walk4):
    from statsmodels.tsa.api import VAR

    fit = fit_var(walk4, order=2, method="lsq")
    fc = fit.forecast(5)
    x = walk4 - walk4.mean()
    ref = VAR(x).fit(2, trend="n")
    expected = ref.forecast(x.to_numpy()[-2:], 5) + walk4.mean().to_numpy()
    np.testing.assert_allclose(np.asarray(fc.mean), expected, rtol=1e-9)
    assert list(fc.mean.columns) == list(walk4.columns)
    _, lower, upper = ref.forecast_interval(x.to_numpy()[-2:], 5, alpha=0.05)
    # statsmodels' interval uses sigma_u (the df-corrected covariance); arkit's model uses the ML sigma
    sd_ref = (upper - lower) / (2 * 1.959963984540054) * np.sqrt(np.diag(fit.sigma) / np.diag(fit.sigma_df))
    np.testing.assert_allclose(np.sqrt(np.asarray(fc.variance)), sd_ref,
                               rtol=1e-8)
