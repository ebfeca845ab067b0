"""arkit's AR estimators against R's ``ar()`` (fixture ``tests/fixtures/r_ar_univariate.json``).

The fixture was made by ``tests/fixtures/make_r_fixtures.R`` with R 4.2.2 (see
``tests/fixtures/README.md``) and embeds its data (``lh``, ``sunspot.year``,
``log10(lynx)``), so R is not needed here. Conventions mapped in these tests:

* ``ar.yw``'s ``var.pred`` is ``v_p * n / (n - (p + 1))``; arkit's ``sigma2`` is ``v_p``.
* ``ar.burg``'s ``var.pred`` is ``v_p`` itself (no factor), for both ``var.method``.
* ``ar()$aic`` is ``n log v_k + 2k (+ 2 demean)`` less its minimum.
* ``ar.ols`` (``intercept=FALSE``) fits order ``m`` on the rows after ``m`` with
  ``var.pred = RSS / (n - m)`` (arkit's fixed-order lsq fit), but its AIC is
  ``n log(RSS_m / (n - m)) + 2m`` with each order on its own rows, not arkit's
  common sample, so the two may select different orders.
"""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from arkit import fit_ar, select_order

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "r_ar_univariate.json"
R = json.loads(FIXTURE.read_text())
DATA = {name: np.asarray(values, dtype=float) for name, values in R["data"].items()}
METHOD = {"yule-walker": "levinson", "burg": "burg", "ols": "lsq"}
RTOL = 1e-8


def _fits(*methods):
    fits = [f for f in R["fits"] if f["method"] in methods]
    ids = [f"{f['dataset']}-{f['method']}{f['var_method'] or ''}-"
           f"{'aic' if f['aic'] else 'p'}{f['order']}-max{f['order_max']}" for f in fits]
    return pytest.mark.parametrize("ref", fits, ids=ids)


def _arkit_fit(ref, order=None, max_order=None):
    kw = {"method": METHOD[ref["method"]]}
    if ref["method"] == "burg":
        kw["var_method"] = ref["var_method"]
    with warnings.catch_warnings():
        # R's fits include long Yule-Walker orders on persistent series: arkit warns, by design
        warnings.simplefilter("ignore")
        return fit_ar(DATA[ref["dataset"]], order, max_order=max_order, **kw)


def _r_uncorrected_var(ref) -> float:
    """Undo R's small-sample factor (ar.yw only; see the README for R's source)."""
    v = ref["var_pred"]
    if ref["method"] == "yule-walker":
        n, p = ref["n_obs"], ref["order"]
        return v * (n - (p + 1)) / n
    return v


def _assert_close(actual, desired, rtol=RTOL):
    actual, desired = np.asarray(actual, dtype=float), np.asarray(desired, dtype=float)
    assert actual.shape == desired.shape
    scale = max(np.max(np.abs(desired), initial=0.0), 1e-300)
    np.testing.assert_allclose(actual, desired, rtol=rtol, atol=rtol * scale)


def test_fixture_embeds_the_classic_series():
    assert R["r_version"].startswith("R version")
    assert DATA["lh"].size == 48 and DATA["lh"][:3].tolist() == [2.4, 2.4, 2.4]
    assert DATA["sunspot.year"].size == 289 and DATA["sunspot.year"][0] == 5.0
    assert DATA["log10_lynx"].size == 114
    assert len(R["fits"]) == 60


@_fits("yule-walker", "burg")
def test_yw_and_burg_match_r(ref):
    """Order, coefficients, variance, mean and the AIC differences."""
    M = ref["order_max"]
    fit = _arkit_fit(ref, None if ref["aic"] else ref["order"], max_order=M)
    assert fit.order == ref["order"]
    _assert_close(fit.coef, ref["ar"])
    _assert_close(fit.sigma2, _r_uncorrected_var(ref))
    _assert_close(fit.mean, ref["x_mean"], rtol=1e-12)
    assert ref["aic_orders"] == list(range(M + 1))
    aic = fit.criteria["aic"].to_numpy()
    # R's aic vector is a difference of terms of size |n log v_k|: compare on that scale
    np.testing.assert_allclose(aic - aic.min(), ref["aic_vec"], rtol=0, atol=RTOL * np.abs(aic).max())
    assert int(np.argmin(ref["aic_vec"])) == int(np.argmin(aic))


@_fits("yule-walker", "burg")
def test_reflection_is_r_partialacf(ref):
    """arkit's reflection k_1..k_M (of the order-M fit) is R's partialacf, same sign."""
    M = ref["order_max"]
    fit = _arkit_fit(ref, M, max_order=M)
    assert len(ref["partialacf"]) == M
    _assert_close(fit.reflection, ref["partialacf"])


@pytest.mark.parametrize("dataset", sorted(DATA))
def test_r_var_pred_factors(dataset):
    """R's yw factor is n/(n-p-1) and Burg has none: pinned on the raw numbers."""
    y = DATA[dataset]
    n = y.size
    for ref in (f for f in R["fits"] if f["dataset"] == dataset and f["method"] != "ols"):
        ratio = ref["var_pred"] / _arkit_fit(ref, ref["order"], max_order=ref["order_max"]).sigma2
        expected = n / (n - ref["order"] - 1) if ref["method"] == "yule-walker" else 1.0
        assert abs(ratio / expected - 1) < RTOL


@_fits("ols")
def test_lsq_fixed_order_matches_r_ols(ref):
    """ar.ols(demean=TRUE, intercept=FALSE) at R's order equals arkit's fixed-order lsq fit."""
    p = ref["order"]
    fit = _arkit_fit(ref, p, max_order=p)
    _assert_close(fit.coef, ref["ar"])
    _assert_close(fit.sigma2, ref["var_pred"])
    _assert_close(fit.mean, ref["x_mean"], rtol=1e-12)
    assert ref["intercept"] is False


@_fits("ols")
def test_r_ols_aic_from_arkit_fixed_order_fits(ref):
    """R's ar.ols AIC: each order m on its own rows t >= m, n = n.used, v_m = RSS_m / (n - m)."""
    if not ref["aic"]:
        assert ref["aic_vec"] == [0.0] and ref["aic_orders"] == [ref["order_max"]]
        return
    M, n = ref["order_max"], ref["n_used"]
    aic = np.array([n * np.log(_arkit_fit(ref, m, max_order=m).sigma2) + 2 * m for m in range(M + 1)])
    np.testing.assert_allclose(aic - aic.min(), ref["aic_vec"], rtol=0, atol=RTOL * np.abs(aic).max())
    assert int(np.argmin(aic)) == ref["order"]


@pytest.mark.parametrize("dataset", sorted(DATA))
def test_select_order_table_matches_r(dataset):
    """select_order's levinson and burg columns are R's AIC up to a constant (burg: var.method 1)."""
    refs = {f["method"]: f for f in R["fits"]
            if f["dataset"] == dataset and f["aic"] and f["method"] != "ols" and f["var_method"] in (None, 1)}
    M = refs["burg"]["order_max"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = select_order(DATA[dataset], max_order=M, methods=("levinson", "burg"))
    for r_name, ours in (("yule-walker", "levinson"), ("burg", "burg")):
        col = table[ours].to_numpy()
        np.testing.assert_allclose(col - col.min(), refs[r_name]["aic_vec"], rtol=0,
                                   atol=RTOL * np.abs(col).max())
        assert table.attrs["selected"][ours] == refs[r_name]["order"]
