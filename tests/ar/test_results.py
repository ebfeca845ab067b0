"""ARFit's statsmodels/R-style results (issue 13): standard errors, intervals, forecasts,
diagnostics, summary tables and reprs, and select_order's OrderSelection.

References, never arkit itself:
* lsq: statsmodels ``AutoReg(x - mean, lags=p, trend="n")`` (params, bse, sigma2, conf_int, predict);
* Yule-Walker and Burg: R's ``asy.var.coef``, computed here from its documented definition
  ``var.pred / n.used * solve(toeplitz(acf(x, type="covariance", demean=TRUE)[1:p]))`` with
  R's own ``var.pred`` and data from the fixture (R is not installed here), the autocovariance from
  statsmodels' ``acovf`` and the inverse from numpy;
* forecasts: statsmodels ``SARIMAX(order=(p, 0, 0), trend="n")`` filtered at arkit's parameters;
* Ljung-Box: statsmodels ``acorr_ljungbox``.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.linalg import toeplitz
from statsmodels.stats.diagnostic import acorr_ljungbox
from statsmodels.tsa.ar_model import AutoReg
from statsmodels.tsa.statespace.sarimax import SARIMAX
from statsmodels.tsa.stattools import acovf as sm_acovf

from arkit import ARModel, OrderSelection, fit_ar, select_order

R = json.loads((Path(__file__).resolve().parents[1] / "fixtures" / "r_ar_univariate.json").read_text())
DATA = {name: np.asarray(values, dtype=float) for name, values in R["data"].items()}
METHOD = {"yule-walker": "levinson", "burg": "burg"}


@pytest.fixture(scope="module")
def series():
    y = ARModel([1.2, -0.5, 0.1], 1.0, mean=20.0).simulate(800, seed=5)
    return pd.Series(y, index=pd.RangeIndex(800, name="frame"), name="hip")


@pytest.mark.parametrize("p", [1, 3, 6])
def test_lsq_matches_autoreg(series, p):
    fit = fit_ar(series, order=p, method="lsq")
    x = series.to_numpy() - series.mean()
    ref = AutoReg(x, lags=p, trend="n").fit()
    np.testing.assert_allclose(fit.params.to_numpy(), ref.params, rtol=1e-10)
    np.testing.assert_allclose(fit.bse.to_numpy(), ref.bse, rtol=1e-8)
    np.testing.assert_allclose(fit.sigma2, ref.sigma2, rtol=1e-10)
    np.testing.assert_allclose(fit.conf_int().to_numpy(), ref.conf_int(), rtol=1e-8)
    np.testing.assert_allclose(fit.tvalues.to_numpy(), ref.tvalues, rtol=1e-8)
    np.testing.assert_allclose(fit.pvalues.to_numpy(), ref.pvalues, rtol=1e-6, atol=1e-300)
    assert list(fit.params.index) == [f"ar.L{i}" for i in range(1, p + 1)]
    # in-sample one-step predictions: AutoReg's, for every row with a full history
    np.testing.assert_allclose(np.asarray(fit.fittedvalues), ref.fittedvalues + series.mean(), rtol=1e-10)
    pred = fit.predict()
    np.testing.assert_allclose(np.asarray(pred.mean), ref.fittedvalues + series.mean(), rtol=1e-9)


def _r_fits():
    fits = [f for f in R["fits"] if f["method"] in METHOD and f["order"] > 0 and f["var_method"] in (None, 1)]
    return pytest.mark.parametrize("ref", fits, ids=[f"{f['dataset']}-{f['method']}-p{f['order']}" for f in fits])


@_r_fits()
def test_yule_walker_and_burg_bse_is_rs_asy_var_coef(ref):
    x = DATA[ref["dataset"]]
    p = ref["order"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_ar(x, order=p, method=METHOD[ref["method"]])
    # R: asy.var.coef <- var.pred / n.used * solve(toeplitz(drop(xacf)[seq_len(order)]))
    xacf = sm_acovf(x, nlag=p - 1, demean=True, fft=False)
    asy = ref["var_pred"] / ref["n_used"] * np.linalg.inv(toeplitz(xacf))
    np.testing.assert_allclose(fit.coef, ref["ar"], rtol=1e-8)
    np.testing.assert_allclose(fit.cov_params(), asy, rtol=1e-7)
    np.testing.assert_allclose(fit.bse, np.sqrt(np.diag(asy)), rtol=1e-7)


def test_order_zero_has_empty_inference():
    fit = fit_ar(np.random.default_rng(0).standard_normal(300), order=0)
    assert fit.bse.shape == (0,) and fit.conf_int().shape == (0, 2)
    assert "AR(0)" in fit.summary()


@pytest.mark.parametrize("method", ["burg", "levinson", "lsq"])
def test_forecast_matches_sarimax(series, method):
    fit = fit_ar(series, method=method, max_order=10)
    fc = fit.forecast(12)
    x = series.to_numpy() - fit.mean
    ref = SARIMAX(x, order=(fit.order, 0, 0), trend="n").filter(np.r_[fit.coef, fit.sigma2]).get_forecast(12)
    np.testing.assert_allclose(fc.mean.to_numpy(), ref.predicted_mean + fit.mean, rtol=1e-9)
    np.testing.assert_allclose(fc.variance.to_numpy(), ref.var_pred_mean, rtol=1e-8)
    assert list(fc.index) == list(range(800, 812))
    # predict past the end continues with the same forecast
    pred = fit.predict(795, 805)
    np.testing.assert_allclose(pred.mean.to_numpy()[5:], fc.mean.to_numpy()[:6], rtol=1e-12)
    assert list(pred.index) == list(range(795, 806))
    assert isinstance(pred, type(fc))


def test_predict_checks_its_range(series):
    from arkit.errors import ArkitValueError

    fit = fit_ar(series, order=2)
    with pytest.raises(ArkitValueError, match="before start"):
        fit.predict(10, 5)
    with pytest.raises(ArkitValueError, match="beyond the data"):
        fit.predict(900)


def test_array_input_gives_arrays():
    y = ARModel([0.5], 1.0).simulate(300, seed=1)
    fit = fit_ar(y, order=1)
    assert isinstance(fit.params, np.ndarray) and isinstance(fit.bse, np.ndarray)
    assert fit.conf_int().shape == (1, 2) and isinstance(fit.conf_int(), np.ndarray)
    assert isinstance(fit.forecast(2).mean, np.ndarray)


def test_criteria_properties(series):
    fit = fit_ar(series, method="burg")
    row = fit.criteria.loc[fit.order]
    assert (fit.aic, fit.bic, fit.aicc, fit.fpe) == (row["aic"], row["bic"], row["aicc"], row["fpe"])
    n = fit.nobs
    assert fit.hqic == pytest.approx(n * np.log(fit.sigma2) + 2 * fit.order * np.log(np.log(n)), rel=1e-12)


def test_ljung_box_matches_statsmodels(series):
    fit = fit_ar(series, method="burg")
    ours = fit.ljung_box(15)
    ref = acorr_ljungbox(np.asarray(fit.resid), lags=15)
    np.testing.assert_allclose(ours["lb_stat"].to_numpy(), ref["lb_stat"].to_numpy(), rtol=1e-10)
    np.testing.assert_allclose(ours["lb_pvalue"].to_numpy(), ref["lb_pvalue"].to_numpy(), rtol=1e-8)
    ours = fit.ljung_box(15, model_df=fit.order)
    ref = acorr_ljungbox(np.asarray(fit.resid), lags=15, model_df=fit.order)
    np.testing.assert_allclose(ours["lb_pvalue"].to_numpy(), ref["lb_pvalue"].to_numpy(), rtol=1e-8)


def test_plot_diagnostics_draws_four_panels(series):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = fit_ar(series, method="burg").plot_diagnostics(lags=12)
    assert len(fig.axes) == 4
    pvals = fig.axes[3].lines[0].get_ydata()
    np.testing.assert_allclose(pvals, fit_ar(series, method="burg").ljung_box(12)["lb_pvalue"].to_numpy())
    plt.close(fig)


def test_summary_table_and_reprs(series):
    fit = fit_ar(series, method="burg", max_order=12)
    s = fit.summary()
    assert s.as_text() == str(s) and f"AR({fit.order}) fit by burg" in s
    coef = s.tables["coefficients"]
    assert list(coef.columns[:4]) == ["coef", "std err", "z", "P>|z|"]
    np.testing.assert_allclose(coef["std err"].to_numpy(), fit.bse.to_numpy())
    page = fit._repr_html_()
    assert page == s._repr_html_() and "<table" in page
    for number in (fit.sigma2, fit.aic, fit.coef[0], fit.bse.iloc[0]):
        assert f"{number:.6g}" in page
    text = repr(fit)
    assert len(text.splitlines()) <= 12 and f"order={fit.order}" in text and f"{fit.aic:.6g}" in text


def test_repr_flags_the_search_maximum():
    y = ARModel([0.9, -0.3, 0.25, -0.2, 0.15], 1.0).simulate(3000, seed=0)
    fit = fit_ar(y, max_order=2)
    assert fit.order == 2 and "search maximum" in repr(fit) and "search maximum" in fit.summary()


def test_select_order_returns_an_order_selection():
    y = ARModel([0.9, -0.3, 0.25, -0.2, 0.15], 1.0).simulate(3000, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sel = select_order(y, max_order=3)
        wide = select_order(y, max_order=12)
    assert isinstance(sel, OrderSelection) and isinstance(sel, pd.DataFrame)
    assert sel.selected == sel.attrs["selected"] == {m: 3 for m in ("levinson", "lsq", "burg")}
    assert sel.at_max == {m: True for m in ("levinson", "lsq", "burg")}
    assert not any(wide.at_max.values()) and wide.selected["burg"] == fit_ar(y, max_order=12).order
    table = sel.table
    assert type(table) is pd.DataFrame and table.equals(pd.DataFrame(sel))
    assert type(sel["burg"]) is pd.Series and type(sel.iloc[:2]) is pd.DataFrame
    page = sel._repr_html_()
    assert "search maximum" in page and "burg=3" in page and "<table" in page
    assert "search maximum" in repr(sel)


def test_select_order_frame_keys(series):
    frame = pd.DataFrame({"a": series.to_numpy(), "b": series.to_numpy()[::-1].copy()})
    sel = select_order(frame, max_order=8, methods=("burg",))
    assert set(sel.selected) == {("a", "burg"), ("b", "burg")}
    assert sel.selected[("a", "burg")] == fit_ar(frame["a"], max_order=8).order
