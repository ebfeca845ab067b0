"""Property-based checks of the estimators (hypothesis)."""

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from arkit import ARModel, fit_ar
from arkit.ar.burg import burg_path
from arkit.ar.levinson import levinson_durbin
from arkit.errors import ArkitError

METHODS = ("levinson", "lsq", "burg")
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def series(draw, min_size=30, max_size=300):
    """Finite series with structure: an AR(2) path plus drawn perturbations."""
    n = draw(st.integers(min_size, max_size))
    seed = draw(st.integers(0, 2**31))
    a1 = draw(st.floats(-0.9, 0.9))
    noise = arrays(np.float64, n, elements=st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False))
    y = ARModel([a1, -0.2], 1.0).simulate(n, seed=seed) + 1e-3 * draw(noise)
    assume(np.ptp(y) > 1e-6)
    return y


@st.composite
def stable_ar(draw, max_order=6):
    p = draw(st.integers(1, max_order))
    radii = draw(st.lists(st.floats(0.05, 0.95), min_size=p, max_size=p))
    angles = draw(st.lists(st.floats(0.0, np.pi), min_size=p, max_size=p))
    poles = []
    while len(poles) < p:
        r, t = radii[len(poles)], angles[len(poles)]
        if len(poles) + 2 <= p and t > 0.05:
            poles += [r * np.exp(1j * t), r * np.exp(-1j * t)]
        else:
            poles.append(r * np.sign(np.cos(t)) if np.cos(t) != 0 else r)
    return ARModel(-np.real(np.poly(poles))[1:], sigma2=draw(st.floats(0.1, 10)))


def _quiet_fit(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit_ar(*args, **kwargs)


@SETTINGS
@given(y=series(), c=st.floats(1e-4, 1e4), method=st.sampled_from(METHODS))
def test_scaling_scales_sigma2_keeps_coefficients_and_order(y, c, method):
    a = _quiet_fit(y, method=method, max_order=8)
    b = _quiet_fit(c * y, method=method, max_order=8)
    gaps = np.sort(np.diff(np.sort(a.criteria["aic"].to_numpy())))
    assume(gaps[0] > 1e-6)  # a numerical tie between two orders may break either way
    assert a.order == b.order
    np.testing.assert_allclose(b.coef, a.coef, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(b.sigma2, c**2 * a.sigma2, rtol=1e-6)


@SETTINGS
@given(y=series(), shift=st.floats(-1e4, 1e4), method=st.sampled_from(METHODS))
def test_adding_a_constant_changes_only_the_mean(y, shift, method):
    a = _quiet_fit(y, order=3, method=method)
    b = _quiet_fit(y + shift, order=3, method=method)
    np.testing.assert_allclose(b.mean, a.mean + shift, rtol=1e-9, atol=1e-9 * (1 + abs(shift)))
    np.testing.assert_allclose(b.coef, a.coef, rtol=1e-5, atol=1e-7 * (1 + abs(shift) / np.std(y)))


@SETTINGS
@given(y=series(min_size=20))
def test_burg_reflections_inside_unit_interval(y):
    path = burg_path(y - y.mean(), min(15, len(y) - 1))
    assert np.all(np.abs(path.reflection) < 1.0)


@SETTINGS
@given(model=stable_ar())
def test_levinson_on_exact_autocovariance_recovers_stable_model(model):
    p = model.order
    path = levinson_durbin(model.acov(p + 2), p + 2, nobs=500)
    np.testing.assert_allclose(path.coef[p, :p], model.coef, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(path.sigma2[p], model.sigma2, rtol=1e-6)


@SETTINGS
@given(y=series(), method=st.sampled_from(METHODS), criterion=st.sampled_from(["aic", "bic", "fpe", "aicc"]))
def test_selected_order_is_a_global_minimum(y, method, criterion):
    fit = _quiet_fit(y, method=method, criterion=criterion)
    values = fit.criteria[criterion].to_numpy()
    assert values[fit.order] == values.min()


@SETTINGS
@given(y=arrays(np.float64, st.integers(2, 80),
                elements=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)),
       method=st.sampled_from(METHODS), order=st.one_of(st.none(), st.integers(0, 10)))
def test_results_finite_for_any_finite_input_that_validates(y, method, order):
    try:
        fit = _quiet_fit(y, method=method, order=order)
    except ArkitError:
        return
    assert np.isfinite(fit.coef).all() and np.isfinite(fit.sigma2) and fit.sigma2 >= 0
    table = fit.criteria[["sigma2", "aic", "bic", "fpe"]].to_numpy()
    assert np.isfinite(table).all()
