import numpy as np
import pytest
from statsmodels.regression.linear_model import burg as sm_burg
from statsmodels.tsa.stattools import pacf_burg

from arkit import ARModel
from arkit.ar.burg import burg_path


@pytest.fixture(params=["hip", "sunspots", "synthetic"])
def series(request, hip, sunspots, ar4):
    if request.param == "hip":
        x = hip.to_numpy()
    elif request.param == "sunspots":
        x = sunspots
    else:
        x = ar4[1]
    return x - x.mean()


def test_coefficients_match_statsmodels_burg(series):
    path = burg_path(series, 10, var_method=2)
    for p in (1, 3, 10):
        rho, sigma2 = sm_burg(series, order=p, demean=False)
        np.testing.assert_allclose(path.coef[p, :p], rho, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(path.sigma2[p], sigma2, rtol=1e-9)  # statsmodels reports var.method 2


def test_reflection_matches_pacf_burg(series):
    pacf, _ = pacf_burg(series, nlags=10, demean=False)
    np.testing.assert_allclose(burg_path(series, 10).reflection, pacf[1:], rtol=1e-9, atol=1e-12)


def test_var_method_1_is_the_recursion(series):
    path = burg_path(series, 6, var_method=1)
    expected = np.mean(series**2) * np.cumprod(np.r_[1.0, 1 - path.reflection**2])
    np.testing.assert_allclose(path.sigma2, expected, rtol=1e-12)


def test_reflections_inside_unit_interval_and_models_stable(hip):
    path = burg_path(hip.to_numpy() - hip.mean(), 40)
    assert np.all(np.abs(path.reflection) < 1)
    assert ARModel(path.coef[40], 1.0).is_stable


def test_recovers_known_ar_model(ar4):
    model, y = ar4
    path = burg_path(y - y.mean(), 4)
    np.testing.assert_allclose(path.coef[4], model.coef, atol=0.05)


def test_batch_equals_single_channel():
    X = np.random.default_rng(4).standard_normal((4, 300)).cumsum(axis=1)
    X -= X.mean(axis=1, keepdims=True)
    for vm in (1, 2):
        batch = burg_path(X, 7, var_method=vm)
        for j in range(4):
            one = burg_path(X[j], 7, var_method=vm)
            np.testing.assert_allclose(batch.coef[j], one.coef, rtol=1e-10, atol=1e-13)
            np.testing.assert_allclose(batch.sigma2[j], one.sigma2, rtol=1e-10)


def test_burg_variance_choice_changes_selected_order_on_persistent_joint_angle(walk):
    # documented in docs/conventions.md: R's var.method 1 (the recursion) and 2
    # (mean squared lattice errors) select different orders on this arm channel
    from arkit import fit_ar

    y = walk["RightArm_Zrotation"]
    one = fit_ar(y, method="burg", var_method=1)
    two = fit_ar(y, method="burg", var_method=2)
    assert one.order != two.order
    assert (one.order, two.order) == (6, 25)


def test_autocovariance_form_matches_the_lattice():
    """Burg from the autocovariances (Vos 2013) gives the lattice's reflections, and is only used
    where its rounding is small: on a persistent (random-walk-like) series it defers to the lattice."""
    from arkit.ar.burg import _fast_reflections, _lattice_single

    rng = np.random.default_rng(4)
    for n, M in [(5000, 30), (300, 40), (90, 40), (64, 3)]:
        y = ARModel([0.9, -0.3, 0.25, -0.2], 1.0).simulate(n, seed=n)
        x = y - y.mean()
        fast = _fast_reflections(x, M)
        assert fast is not None
        np.testing.assert_allclose(fast, _lattice_single(x[None], M, False)[0], rtol=0, atol=1e-12)
        w = rng.standard_normal(n)
        np.testing.assert_allclose(_fast_reflections(w, M), _lattice_single(w[None], M, False)[0],
                                   rtol=0, atol=1e-13)
    walk = np.cumsum(rng.standard_normal(4000))
    assert _fast_reflections(walk - walk.mean(), 20) is None
    np.testing.assert_allclose(burg_path(walk - walk.mean(), 20).reflection,
                               _lattice_single((walk - walk.mean())[None], 20, False)[0][0], rtol=1e-15)
