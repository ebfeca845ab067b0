import numpy as np
import pytest
from statsmodels.tsa.ar_model import AutoReg, ar_select_order

from arkit import fit_ar
from arkit.ar.lsq import lagged_design, lagged_gram, lsq_fit, lsq_path


def test_structured_gram_equals_explicit():
    x = np.random.default_rng(0).standard_normal(700)
    Z = lagged_design(x, 12)
    np.testing.assert_allclose(lagged_gram(x, 12), Z.T @ Z, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("name", ["hip", "sunspots"])
def test_common_sample_path_matches_autoreg(name, hip, sunspots):
    x = hip.to_numpy() if name == "hip" else sunspots
    x = x - x.mean()
    M = 12
    path = lsq_path(x, M)
    assert path.nobs == len(x) - M
    for k in (1, 2, 7, 12):
        res = AutoReg(x[M - k:], lags=k, trend="n").fit()
        np.testing.assert_allclose(path.coef[k, :k], res.params, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(path.sigma2[k], res.sigma2, rtol=1e-9)


def test_fixed_order_fit_matches_autoreg_on_rows_after_order(hip):
    fit = fit_ar(hip, order=6, method="lsq")
    res = AutoReg(hip.to_numpy() - hip.mean(), lags=6, trend="n").fit()
    np.testing.assert_allclose(fit.coef, res.params, rtol=1e-9)
    np.testing.assert_allclose(fit.sigma2, res.sigma2, rtol=1e-9)
    np.testing.assert_allclose(fit.resid.to_numpy(), res.resid, rtol=1e-7, atol=1e-9)


def test_ill_conditioned_design_falls_back_to_qr():
    t = np.arange(600)
    x = np.sin(0.05 * t) + 1e-7 * np.random.default_rng(1).standard_normal(600)
    x -= x.mean()
    path = lsq_path(x, 8)
    res = AutoReg(x[6:], lags=2, trend="n").fit()
    np.testing.assert_allclose(path.coef[2, :2], res.params, rtol=1e-6)
    assert np.all(np.isfinite(path.sigma2)) and np.all(path.sigma2 > 0)


@pytest.mark.parametrize("seed", [0, 1])
def test_aic_selection_agrees_with_ar_select_order(seed):
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(1500)
    y = np.zeros_like(e)
    for t in range(3, len(e)):
        y[t] = 0.6 * y[t - 1] - 0.3 * y[t - 2] + 0.2 * y[t - 3] + e[t]
    y -= y.mean()
    M = 15
    sel = ar_select_order(y, maxlag=M, ic="aic", trend="n")
    fit = fit_ar(y, method="lsq", max_order=M)
    assert fit.order == max(sel.ar_lags)
    # the AIC vectors differ by a constant only (statsmodels keeps the likelihood's constants)
    sm_aic = np.array([float(np.squeeze(sel.aic[tuple(range(1, k + 1))] if k else sel.aic[0]))
                       for k in range(M + 1)])
    diff = sm_aic - fit.criteria["aic"].to_numpy()
    np.testing.assert_allclose(diff, diff[0], rtol=0, atol=1e-7)


def test_lsq_fit_order_zero():
    x = np.random.default_rng(2).standard_normal(50)
    coef, s2, resid = lsq_fit(x, 0)
    assert coef.size == 0 and np.isclose(s2, np.mean(x**2)) and resid.size == 50
