"""fit_var against R's multivariate ar() (tests/fixtures/r_var.json; see tests/fixtures/README.md)."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from arkit import fit_var
from arkit.var.whittle import acov_matrices

FIXTURE = json.loads((Path(__file__).parents[1] / "fixtures" / "r_var.json").read_text())
DATA = {name: np.asarray(d["values"], dtype=float) for name, d in FIXTURE["data"].items()}


def _fits(method, aic=None):
    return [f for f in FIXTURE["fits"] if f["method"] == method and (aic is None or f["aic"] == aic)]


def _id(f):
    return f"{f['dataset']}-{'aic' if f['aic'] else 'fixed'}-M{f['order_max']}-vm{f['var_method']}"


def _fit(f, method):
    X = DATA[f["dataset"]]
    M = f["order_max"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # Yule-Walker's conditioning warning on the stock indices
        if f["aic"]:
            return fit_var(X, method=method, max_order=M)
        return fit_var(X, method=method, order=M, max_order=M)


@pytest.mark.parametrize("name", sorted(DATA))
def test_autocovariances_match_r_acf(name):
    X = DATA[name] - DATA[name].mean(axis=0)
    ref = np.asarray(FIXTURE["data"][name]["acf_cov"], dtype=float)
    np.testing.assert_allclose(acov_matrices(X, ref.shape[0] - 1), ref, rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("f", _fits("yule-walker"), ids=_id)
def test_levinson_matches_r_ar_yw(f):
    fit = _fit(f, "levinson")
    n, k = DATA[f["dataset"]].shape
    p = f["order"]
    assert fit.order == p
    np.testing.assert_allclose(fit.mean, f["x_mean"], rtol=1e-12)
    if p:
        np.testing.assert_allclose(fit.coef, np.asarray(f["ar"], dtype=float), rtol=1e-8, atol=1e-10)
    var_pred = np.asarray(f["var_pred"], dtype=float)
    np.testing.assert_allclose(fit.sigma_df, var_pred, rtol=1e-8)             # R's factor
    np.testing.assert_allclose(fit.sigma, var_pred * (n - k * (p + 1)) / n, rtol=1e-8)
    if f["aic"]:
        aic = fit.criteria["aic"].to_numpy()
        np.testing.assert_allclose(aic - aic.min(), f["aic_vec"], atol=1e-8 * np.abs(aic).max())
        full = _fit({**f, "aic": False}, "levinson")
        np.testing.assert_allclose(full.reflection, np.asarray(f["partialacf"], dtype=float),
                                   rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("f", [f for f in _fits("ols") if not f["aic"]], ids=_id)
def test_lsq_fixed_order_matches_r_ar_ols(f):
    fit = _fit(f, "lsq")
    assert fit.order == f["order"]
    np.testing.assert_allclose(fit.coef, np.asarray(f["ar"], dtype=float), rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(fit.sigma, np.asarray(f["var_pred"], dtype=float), rtol=1e-8)  # E E' / (n - p)


@pytest.mark.parametrize("f", _fits("ols", aic=True), ids=_id)
def test_r_ols_aic_rebuilt_from_fixed_order_lsq_fits(f):
    # R fits each order on its own rows (not arkit's common sample): rebuild its AIC vector
    X = DATA[f["dataset"]]
    n, k = X.shape
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        aic = np.array([n * np.linalg.slogdet(fit_var(X, order=m, method="lsq").sigma)[1] + 2 * k * k * m
                        for m in range(f["order_max"] + 1)])
    np.testing.assert_allclose(aic - aic.min(), f["aic_vec"], atol=1e-8 * np.abs(aic).max())
    assert int(np.argmin(aic)) == f["order"]


@pytest.mark.parametrize("f", _fits("burg"), ids=_id)
def test_nuttall_strand_is_close_to_r_ar_burg(f):
    # R's multi_burg is Plummer's own lattice (neither Nuttall-Strand nor Vieira-Morf): the same
    # orders are selected, and the coefficients differ by up to about 10% of their largest
    # magnitude at the high orders of these short series (pinned here).
    fit = _fit(f, "burg")
    assert fit.order == f["order"]
    ar = np.asarray(f["ar"], dtype=float)
    assert np.abs(fit.coef - ar).max() < 0.15 * np.abs(ar).max()
    assert fit.is_stable
