"""Near-singular inputs have defined behaviour (issue 7), as docs/reliability.md describes.

* a unit root: the estimators still fit; Levinson and Burg stay stable (|k| < 1), least
  squares may cross the unit circle and then warns; stationary quantities of a unit-root
  model raise UnstableModelError;
* an order close to n: Burg and Levinson fit up to n - 1, least squares up to (n - 1) // 2;
  every result is finite, and AICc is inf where n - k - 1 <= 0;
* a nearly constant series: a range at most 1e-13 of the magnitude is constant
  (ConstantSeriesError); above that the variation is fitted, as if the offset were not there;
* collinear VAR channels: an exact dependence is CollinearChannelsError naming the channels,
  a near one (smallest correlation eigenvalue below 1e-6) an IllConditionedWarning, and ridge
  (lsq with shrinkage) fits it.
"""

import warnings

import numpy as np
import pytest

from _watchdog import watchdog  # noqa: F401 (autouse)

from arkit import ARModel, fit_ar, fit_var, select_order
from arkit.errors import (CollinearChannelsError, ConstantSeriesError, IllConditionedWarning, InsufficientDataError,
                          OrderError, UnstableModelError, UnstableModelWarning)
from arkit.var import VARModel

METHODS = ("burg", "levinson", "lsq")


def random_walk(n=300, seed=0):
    return np.cumsum(np.random.default_rng(seed).standard_normal(n))


# ---- unit root -----------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_a_random_walk_fits_with_a_root_near_one(method):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        fit = fit_ar(random_walk(), method=method, order=1)
    assert 0.95 < abs(fit.model.roots[0]) < 1.0 and fit.is_stable


@pytest.mark.parametrize("method", ["burg", "levinson"])
def test_burg_and_levinson_stay_stable_on_random_walks(method):
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnstableModelWarning)
        warnings.simplefilter("ignore", IllConditionedWarning)
        for seed in range(30):
            assert fit_ar(random_walk(seed=seed), method=method, order=2).is_stable


def test_least_squares_may_cross_the_unit_circle_and_then_warns():
    with pytest.warns(UnstableModelWarning, match="not stable"):
        fit = fit_ar(random_walk(seed=4), method="lsq", order=2)  # seed 4: one of 6 in 200 that cross
    assert not fit.is_stable and np.isfinite(fit.coef).all()


@pytest.mark.parametrize("coef", [[1.0], [2.0, -1.0], [0.5, 0.5]])
def test_stationary_quantities_of_a_unit_root_model_raise(coef):
    model = ARModel(coef, 1.0)
    assert not model.is_stable
    with pytest.raises(UnstableModelError, match="stable"):
        model.acov(5)
    assert np.isfinite(model.simulate(500, seed=0)).all()  # a random walk is still a path
    assert model.to_statespace().F.shape == (len(coef), len(coef))


def test_a_vector_unit_root_raises_for_acov():
    model = VARModel(np.array([[[1.0, 0.0], [0.2, 0.5]]]), np.eye(2))
    with pytest.raises(UnstableModelError):
        model.acov(3)


# ---- order close to n ----------------------------------------------------------------------

@pytest.mark.parametrize("n", [2, 3, 5, 12])
@pytest.mark.parametrize("method", METHODS)
def test_the_largest_order_the_data_allow_is_finite(n, method):
    y = ARModel([0.5], 1.0).simulate(n, seed=n)
    top = n - 1 if method != "lsq" else (n - 1) // 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_ar(y, method=method, order=top)
    assert fit.order == top and np.isfinite(fit.coef).all() and fit.sigma2 > 0
    table = fit.criteria
    assert np.isfinite(table[["sigma2", "aic", "bic", "fpe"]].to_numpy()).all()
    k = table.index.to_numpy()
    aicc_inf = np.isinf(table["aicc"].to_numpy())
    assert (aicc_inf == (fit.nobs - k - 1 <= 0)).all()
    too_far = OrderError if method != "lsq" else InsufficientDataError
    with pytest.raises(too_far):
        fit_ar(y, method=method, order=top + 1)


def test_select_order_on_a_tiny_series_compares_what_all_methods_allow():
    table = select_order(np.array([0.0, 1.0, 3.0, 2.0, 5.0]))
    assert table.index.max() == 2 and np.isfinite(table.to_numpy()).all()


@pytest.mark.parametrize("method", METHODS)
def test_a_var_at_its_largest_order_is_finite(method):
    from arkit.var import max_var_order

    Y = VARModel(0.5 * np.eye(2)[None], np.eye(2)).simulate(20, seed=1)
    top = max_var_order(20, 2, method)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_var(Y, method=method, order=top)
    assert np.isfinite(fit.coef).all() and np.isfinite(fit.sigma).all()
    with pytest.raises(InsufficientDataError, match="largest order these data support is"):
        fit_var(Y, method=method, order=top + 1)


# ---- nearly constant -----------------------------------------------------------------------

@pytest.mark.parametrize("offset", [1.0, -3e4, 1e6])
def test_a_range_below_1e_13_of_the_magnitude_is_constant(offset):
    noise = np.random.default_rng(0).uniform(-0.5, 0.5, 300)
    noise /= np.ptp(noise)  # range exactly 1
    with pytest.raises(ConstantSeriesError, match="constant"):
        fit_ar(offset + 0.5e-13 * abs(offset) * noise)
    fit = fit_ar(offset + 1e-11 * abs(offset) * noise)  # 100 times the threshold: about 45 distinct values
    assert np.isfinite(fit.coef).all() and fit.sigma2 > 0


def test_all_zeros_and_all_equal_are_constant():
    for y in (np.zeros(50), np.full(50, 7.25)):
        with pytest.raises(ConstantSeriesError):
            fit_ar(y)
        with pytest.raises(ConstantSeriesError):
            fit_var(np.c_[y, np.arange(50.0)])


@pytest.mark.parametrize("method", METHODS)
def test_a_small_variation_on_a_large_offset_fits_like_the_variation(method):
    """The offset is removed before fitting; what is left has log2(1e-4 / 2.2e-16) ~ 38 bits."""
    noise = ARModel([0.6, -0.2], 1.0).simulate(400, seed=3)
    clean = fit_ar(noise, method=method, order=2)
    shifted = fit_ar(1e6 + 1e-4 * noise, method=method, order=2)
    np.testing.assert_allclose(shifted.coef, clean.coef, atol=1e-4)
    np.testing.assert_allclose(shifted.sigma2 / 1e-8, clean.sigma2, rtol=1e-4)


def test_an_exactly_predictable_series_has_a_floored_variance():
    """A demeaned sinusoid is an exact AR(3) (the removed mean adds a root at 1): least
    squares drives the variance to rounding level, floored at 1e-30 times v_0 so that the
    criteria stay finite; Burg gets close; Yule-Walker's tapered autocovariance stays above."""
    y = np.sin(0.3 * np.arange(200))
    bound = {"lsq": 1e-25, "burg": 1e-6, "levinson": 1e-2}
    for method in METHODS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IllConditionedWarning)
            fit = fit_ar(y, method=method, order=4)
        assert 0 < fit.sigma2 < bound[method] * y.var()
        assert np.isfinite(fit.criteria.to_numpy()).all()


# ---- collinear VAR channels ----------------------------------------------------------------

@pytest.fixture(scope="module")
def two_channels():
    return VARModel(np.array([[[0.5, 0.1], [0.0, 0.4]]]), np.eye(2)).simulate(300, seed=2)


def test_an_exact_combination_of_channels_is_an_error_naming_them(two_channels):
    Y = np.c_[two_channels, two_channels @ [1.0, -2.0]]
    with pytest.raises(CollinearChannelsError, match=r"\[0, 1, 2\].*linearly dependent"):
        fit_var(Y)


@pytest.mark.parametrize("eps, outcome", [(1e-7, "error"), (1e-4, "warning"), (1e-1, "clean")])
def test_near_collinearity_thresholds(two_channels, eps, outcome):
    rng = np.random.default_rng(5)
    Y = np.c_[two_channels, two_channels[:, 0] + eps * rng.standard_normal(300) * two_channels[:, 0].std()]
    if outcome == "error":
        with pytest.raises(CollinearChannelsError):
            fit_var(Y)
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = fit_var(Y, method="lsq")
    warned = any(issubclass(w.category, IllConditionedWarning) for w in caught)
    assert warned == (outcome == "warning")
    assert np.isfinite(fit.coef).all() and np.isfinite(fit.sigma).all()
    if outcome == "warning":
        with pytest.warns(IllConditionedWarning):
            ridge = fit_var(Y, method="lsq", shrinkage=0.05, max_order=4)
        assert np.isfinite(ridge.coef).all() and ridge.is_stable


# ---- the Kalman filter near a unit root ----------------------------------------------------

def test_a_unit_root_needs_a_diffuse_or_known_start():
    from arkit import KalmanFilter

    walk = ARModel([1.0], 1.0)
    with pytest.raises(UnstableModelError, match="init='diffuse'"):
        KalmanFilter(walk)
    y = random_walk(200)
    y[100:150] = np.nan
    res = KalmanFilter(walk, init="diffuse").filter(y)
    assert np.isfinite(res.loglike)
    v = np.asarray(res.predicted_obs_variance)[100:150]
    np.testing.assert_allclose(np.diff(v), 1.0, rtol=1e-12)  # a random walk: +sigma2 per hidden step


@pytest.mark.parametrize("distance", [1e-6, 1e-10, 1e-13])
def test_a_nearly_unit_root_has_a_large_but_accurate_stationary_variance(distance):
    """The stationary variance 1 / (1 - a^2) keeps a relative accuracy of about eps / distance."""
    from arkit import KalmanFilter

    a = 1.0 - distance
    P0 = KalmanFilter(ARModel([a], 1.0)).P0[0, 0]
    exact = 1.0 / (distance * (2.0 - distance))
    np.testing.assert_allclose(P0, exact, rtol=max(1e-12, 50 * np.finfo(float).eps / distance))
