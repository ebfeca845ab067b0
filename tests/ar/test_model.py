import numpy as np
import pytest
from statsmodels.tsa.arima_process import ArmaProcess

from arkit import ARModel
from arkit.errors import NonFiniteError, ShapeError, UnstableModelError


def test_roots_are_companion_eigenvalues_and_inverse_of_statsmodels():
    m = ARModel([0.9, -0.5, 0.3], 1.0)
    F = np.zeros((3, 3))
    F[0] = m.coef
    F[1:, :-1] = np.eye(2)
    np.testing.assert_allclose(np.sort_complex(m.roots), np.sort_complex(np.linalg.eigvals(F)), atol=1e-12)
    sm_roots = ArmaProcess([1, -0.9, 0.5, -0.3]).arroots
    np.testing.assert_allclose(np.sort(np.abs(m.roots)), np.sort(1 / np.abs(sm_roots)), rtol=1e-10)


def test_stability():
    assert ARModel([0.5], 1).is_stable
    assert not ARModel([1.0], 1).is_stable
    assert ARModel([], 1).is_stable


def test_acov_matches_statsmodels():
    m = ARModel([1.2, -0.5, 0.1], 2.0)
    np.testing.assert_allclose(m.acov(10), 2.0 * ArmaProcess([1, -1.2, 0.5, -0.1]).acovf(11), rtol=1e-10)


def test_acov_unstable_raises():
    with pytest.raises(UnstableModelError, match="stable"):
        ARModel([1.01], 1.0).acov(3)


def test_bad_parameters():
    with pytest.raises(NonFiniteError):
        ARModel([np.nan], 1.0)
    with pytest.raises(ValueError, match="sigma2"):
        ARModel([0.5], -1.0)
    with pytest.raises(ShapeError):
        ARModel(0.5, 1.0)


def test_simulate_has_model_moments():
    m = ARModel([0.7], 1.0, mean=4.0)
    y = m.simulate(20000, seed=3)
    assert abs(y.mean() - 4.0) < 0.1
    assert abs(y.var() - m.acov(0)[0]) < 0.1
