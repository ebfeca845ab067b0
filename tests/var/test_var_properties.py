"""Property-based checks of the VAR estimators (hypothesis), the vector counterparts of
tests/ar/test_properties.py."""

import warnings

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from arkit.errors import ArkitError
from arkit.var import VARModel, fit_var

METHODS = ("levinson", "lsq", "burg")
SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def panels(draw, k_max=3):
    """A VAR(1) path in 2 or 3 channels plus small drawn perturbations."""
    k = draw(st.integers(2, k_max))
    n = draw(st.integers(40, 160))
    seed = draw(st.integers(0, 2**31))
    a = draw(st.floats(-0.8, 0.8))
    A = a * np.eye(k) + 0.1 * np.tri(k, k, -1)
    noise = draw(arrays(np.float64, (n, k), elements=st.floats(-1.0, 1.0)))
    return VARModel(A[None], np.eye(k)).simulate(n, seed=seed) + 1e-3 * noise


def _quiet(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit_var(*args, **kwargs)


def _clear_minimum(fit) -> bool:
    values = np.sort(fit.criteria["aic"].to_numpy())
    return values[1] - values[0] > 1e-6


@SETTINGS
@given(Y=panels(), logc=st.lists(st.floats(-120, 120), min_size=3, max_size=3), method=st.sampled_from(METHODS))
def test_scaling_channels_transforms_coefficients_and_keeps_the_order(Y, logc, method):
    """y -> D y gives A -> D A D^-1, Sigma -> D Sigma D, the same order; even for channels of
    size 1e-120 and 1e120 (bug B7: fit_var used to overflow or underflow there)."""
    c = 10.0 ** np.asarray(logc[: Y.shape[1]])
    a = _quiet(Y, method=method, max_order=4)
    b = _quiet(Y * c, method=method, max_order=4)
    assume(_clear_minimum(a))
    assert a.order == b.order
    ratio = c[:, None] / c[None, :]
    np.testing.assert_allclose(b.coef, a.coef * ratio, rtol=1e-6, atol=1e-9 * np.abs(a.coef * ratio).max(initial=1))
    np.testing.assert_allclose(b.sigma / np.outer(c, c), a.sigma, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(b.criteria["aic"] - b.criteria["aic"].min(),
                               a.criteria["aic"] - a.criteria["aic"].min(), rtol=1e-6, atol=1e-6)


@SETTINGS
@given(Y=panels(), shift=st.lists(st.floats(-1e4, 1e4), min_size=3, max_size=3), method=st.sampled_from(METHODS))
def test_adding_constants_changes_only_the_mean(Y, shift, method):
    s = np.asarray(shift[: Y.shape[1]])
    a = _quiet(Y, order=2, method=method)
    b = _quiet(Y + s, order=2, method=method)
    np.testing.assert_allclose(b.mean, a.mean + s, rtol=1e-9, atol=1e-9 * (1 + np.abs(s).max()))
    tol = 1e-7 * (1 + np.abs(s).max() / Y.std())
    np.testing.assert_allclose(b.coef, a.coef, rtol=1e-5, atol=tol)


@SETTINGS
@given(Y=panels(), method=st.sampled_from(("levinson", "burg")))
def test_levinson_and_burg_are_stable(Y, method):
    fit = _quiet(Y, method=method)
    assert fit.is_stable


@SETTINGS
@given(Y=arrays(np.float64, st.tuples(st.integers(2, 40), st.integers(1, 3)),
                elements=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)),
       method=st.sampled_from(METHODS), order=st.one_of(st.none(), st.integers(0, 4)))
def test_results_finite_for_any_finite_input_that_validates(Y, method, order):
    try:
        fit = _quiet(Y, method=method, order=order)
    except ArkitError:
        return
    assert np.isfinite(fit.coef).all() and np.isfinite(fit.sigma).all()
    assert np.isfinite(fit.criteria[["logdet", "aic", "bic", "hq"]].to_numpy()).all()
    assert np.isfinite(fit.model.mean).all()
