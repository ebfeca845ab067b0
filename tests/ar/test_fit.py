import warnings

import numpy as np
import pandas as pd
import pytest

import arkit
from arkit import ARModel, fit_ar, select_order
from arkit.errors import (
    ArkitError,
    ConstantSeriesError,
    InsufficientDataError,
    NonFiniteError,
    OrderError,
    ShapeError,
    UnknownOptionError,
)

METHODS = ("levinson", "lsq", "burg")


@pytest.mark.parametrize("method", METHODS)
def test_recovers_synthetic_ar4(method, ar4):
    model, y = ar4
    fit = fit_ar(y, method=method, criterion="bic")
    assert fit.order == 4
    np.testing.assert_allclose(fit.coef, model.coef, atol=0.06)
    assert abs(fit.sigma2 / model.sigma2 - 1) < 0.1
    assert abs(fit.mean - model.mean) < 0.3


@pytest.mark.parametrize("alias,canonical", [("yule-walker", "levinson"), ("yw", "levinson"),
                                             ("ols", "lsq"), ("parcor", "burg"), ("BURG", "burg")])
def test_aliases(alias, canonical, ar4):
    assert fit_ar(ar4[1], order=2, method=alias).method == canonical


@pytest.mark.parametrize("method", METHODS)
def test_criteria_table_and_global_minimum(method, hip):
    fit = fit_ar(hip, method=method)
    table = fit.criteria
    assert list(table.columns) == ["sigma2", "aic", "bic", "fpe", "aicc"]
    assert table.index.name == "order" and table.index[0] == 0
    assert len(table) == (min(342, 25) + 1 if method != "lsq" else 26)
    assert fit.order == int(np.argmin(table["aic"].to_numpy()))
    assert np.isfinite(table.to_numpy()).all()
    n = fit.nobs
    k = table.index.to_numpy()
    np.testing.assert_allclose(table["aic"], n * np.log(table["sigma2"]) + 2 * k, rtol=1e-12)
    np.testing.assert_allclose(table["bic"], n * np.log(table["sigma2"]) + k * np.log(n), rtol=1e-12)


def test_order_is_global_not_first_local_minimum():
    # AR(5) with small middle lags: AIC dips at 1, rises, then falls to its minimum at 5
    model = ARModel([0.5, 0.0, 0.0, 0.0, 0.35], 1.0)
    y = model.simulate(3000, seed=11)
    aic = fit_ar(y, method="burg", max_order=10).criteria["aic"].to_numpy()
    assert np.argmin(aic) == 5 and fit_ar(y, method="burg", max_order=10).order == 5


def test_default_max_order_is_r_default(ar4):
    fit = fit_ar(ar4[1], method="burg")
    assert len(fit.criteria) - 1 == min(3999, int(np.floor(10 * np.log10(4000))))


def test_pandas_in_pandas_out(hip):
    fit = fit_ar(hip, order=3)
    assert isinstance(fit.resid, pd.Series)
    assert fit.resid.name == hip.name
    assert fit.resid.index.equals(hip.index[3:])


def test_model_and_summary(hip):
    fit = fit_ar(hip, method="burg")
    assert isinstance(fit.model, ARModel) and fit.model.mean == fit.mean
    np.testing.assert_array_equal(fit.model.coef, fit.coef)
    assert len(fit.reflection) == fit.order
    np.testing.assert_allclose(fit.reflection[-1], fit.coef[-1])
    text = fit.summary()
    assert f"AR({fit.order}) fit by burg" in text and "aic" in text


def test_reflection_is_last_coefficient_of_each_order(hip):
    for method in METHODS:
        fit = fit_ar(hip, order=6, method=method)
        assert fit.reflection.shape == (6,)


def test_demean_false_fits_raw_series(ar4):
    fit = fit_ar(ar4[1], order=2, demean=False)
    assert fit.mean == 0.0


def test_scaling_invariance(hip):
    a = fit_ar(hip, method="burg")
    b = fit_ar(hip * 10.0, method="burg")
    assert a.order == b.order
    np.testing.assert_allclose(b.coef, a.coef, rtol=1e-9)
    np.testing.assert_allclose(b.sigma2, 100 * a.sigma2, rtol=1e-9)


def test_yule_walker_bias_warning_on_persistent_series(hip):
    with pytest.warns(arkit.IllConditionedWarning, match="burg"):
        yw = fit_ar(hip, method="levinson")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bg = fit_ar(hip, method="burg")
    # the documented failure: Yule-Walker's innovation variance is far above Burg's
    assert yw.sigma2 > 5 * bg.sigma2


def test_no_warning_on_white_noise():
    y = np.random.default_rng(0).standard_normal(500)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit_ar(y, method="levinson")


def test_unstable_lsq_fit_is_kept_with_warning():
    e = np.random.default_rng(5).standard_normal(300)
    y = np.zeros(300)
    for t in range(1, 300):
        y[t] = 1.02 * y[t - 1] + e[t]  # an explosive AR(1): least squares keeps the explosive root
    with pytest.warns(arkit.UnstableModelWarning):
        fit = fit_ar(y, order=1, method="lsq", demean=False)
    assert not fit.is_stable


class TestBadInput:
    def test_nan_names_position(self):
        y = np.arange(50.0)
        y[17] = np.nan
        with pytest.raises(NonFiniteError, match="position 17"):
            fit_ar(y)

    def test_inf(self):
        y = np.random.default_rng(0).standard_normal(50)
        y[3] = np.inf
        with pytest.raises(NonFiniteError, match="inf at position 3"):
            fit_ar(y)

    def test_too_short_for_order(self):
        with pytest.raises(OrderError, match="max_order"):
            fit_ar(np.random.default_rng(0).standard_normal(5), order=5)

    def test_max_order_at_least_n(self):
        with pytest.raises(OrderError, match="less than the series length"):
            fit_ar(np.random.default_rng(0).standard_normal(10), max_order=10)

    def test_lsq_needs_rows(self):
        with pytest.raises(InsufficientDataError, match="lsq"):
            fit_ar(np.random.default_rng(0).standard_normal(10), max_order=6, method="lsq")

    def test_constant(self):
        with pytest.raises(ConstantSeriesError, match="constant"):
            fit_ar(np.full(40, 2.5))

    def test_two_d(self):
        with pytest.raises(ShapeError, match="1-D"):
            fit_ar(np.ones((10, 3)))

    @pytest.mark.parametrize("bad", [["a", "b", "c"], np.array([1 + 1j, 2, 3]), "abc"])
    def test_non_numeric_or_complex(self, bad):
        with pytest.raises(TypeError):
            fit_ar(bad)

    def test_unknown_method_and_criterion(self):
        y = np.random.default_rng(0).standard_normal(50)
        with pytest.raises(UnknownOptionError, match="method"):
            fit_ar(y, method="magic")
        with pytest.raises(UnknownOptionError, match="criterion"):
            fit_ar(y, criterion="hqc")

    @pytest.mark.parametrize("order", [-1, 2.0, 1.5, True])
    def test_bad_orders(self, order):
        with pytest.raises(OrderError, match="order"):
            fit_ar(np.random.default_rng(0).standard_normal(50), order=order)

    def test_all_are_value_or_type_errors(self):
        for exc in (NonFiniteError, OrderError, ShapeError, UnknownOptionError, ConstantSeriesError):
            assert issubclass(exc, (ValueError, TypeError)) and issubclass(exc, ArkitError)

    def test_order_zero_is_valid(self):
        fit = fit_ar(np.random.default_rng(0).standard_normal(50), order=0)
        assert fit.order == 0 and fit.coef.size == 0 and fit.sigma2 > 0


class TestSelectOrder:
    def test_table_for_one_series(self, hip):
        table = select_order(hip, max_order=20)
        assert list(table.columns) == list(METHODS)
        assert list(table.index) == list(range(21))
        for m in METHODS:
            assert table.attrs["selected"][m] == fit_ar(hip, method=m, max_order=20).order

    def test_table_for_frame(self, walk):
        frame = walk.iloc[:, :3]
        table = select_order(frame, max_order=10, methods=("burg", "lsq"))
        assert table.columns.nlevels == 2
        assert set(table.attrs["selected"]) == {(c, m) for c in frame.columns for m in ("burg", "lsq")}
        for c in frame.columns:
            for m in ("burg", "lsq"):
                one = select_order(frame[c], max_order=10, methods=(m,))
                np.testing.assert_allclose(table[(c, m)].to_numpy(), one[m].to_numpy(), rtol=1e-9)
                assert table.attrs["selected"][(c, m)] == one.attrs["selected"][m]

    def test_constant_channel_in_frame_is_named(self, walk):
        frame = walk.iloc[:, :2].copy()
        frame["flat"] = 1.0
        with pytest.raises(ConstantSeriesError, match="flat"):
            select_order(frame)

    def test_bad_method(self, hip):
        with pytest.raises(UnknownOptionError):
            select_order(hip, methods=("burg", "nope"))


@pytest.mark.parametrize("method", ["levinson", "lsq", "burg"])
def test_criteria_of_tiny_data_are_the_scaled_datas_shifted(method):
    """AIC is n log v_p + 2p, so data scaled by s have the same order and the AIC moved by
    2 n log s -- also when v_p * s^2 underflows (s = 1e-150; found by hypothesis:
    an exact-looking fit of five values near 7e-150 made fit.criteria raise)."""
    y = np.sin(np.arange(120) / 5.0) + 0.1 * np.random.default_rng(0).standard_normal(120)
    big, tiny = fit_ar(y, method=method), fit_ar(1e-150 * y, method=method)
    assert tiny.order == big.order
    shift = 2.0 * tiny.nobs * np.log(1e-150)
    for col in ("aic", "bic", "aicc"):
        np.testing.assert_allclose(tiny.criteria[col] - shift, big.criteria[col], rtol=1e-9, atol=1e-6)
    assert tiny.hqic - shift == pytest.approx(big.hqic, rel=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        odd = fit_ar(np.array([0.0, 1e-150, 1e-150, 1e-150, 1e-150]), method=method)
    assert np.isfinite(odd.criteria[["aic", "bic", "fpe"]].to_numpy()).all()
