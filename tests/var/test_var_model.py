import numpy as np
import pytest
from statsmodels.tsa.vector_ar.var_model import VARProcess

from arkit import StateSpace, VARModel
from arkit.errors import ArkitError, NonFiniteError, ShapeError, UnstableModelError


def _sm(model):
    return VARProcess(np.asarray(model.coef), np.zeros(model.k), np.asarray(model.sigma))


def test_roots_are_reciprocals_of_statsmodels(var2):
    from statsmodels.tsa.api import VAR

    res = VAR(var2.simulate(500, seed=0)).fit(2, trend="n")
    model = VARModel(res.coefs, res.sigma_u)
    np.testing.assert_allclose(np.sort_complex(model.roots), np.sort_complex(1.0 / res.roots), rtol=1e-10)
    assert var2.is_stable == _sm(var2).is_stable()
    assert np.all(np.diff(np.abs(var2.roots)) <= 1e-12)   # largest modulus first


def test_acov_matches_statsmodels(var2):
    np.testing.assert_allclose(var2.acov(8), _sm(var2).acf(8), rtol=1e-9, atol=1e-12)


def test_acov_of_a_var1_solves_the_lyapunov_equation_by_kronecker():
    A = np.array([[0.7, 0.2], [-0.1, 0.5]])
    S = np.array([[1.0, 0.4], [0.4, 2.0]])
    vec = np.linalg.solve(np.eye(4) - np.kron(A, A), S.reshape(-1))
    G0 = vec.reshape(2, 2)
    G = VARModel(A[None], S).acov(3)
    np.testing.assert_allclose(G[0], G0, rtol=1e-12)
    np.testing.assert_allclose(G[3], np.linalg.matrix_power(A, 3) @ G0, rtol=1e-12)


def test_acov_refuses_unstable_model():
    with pytest.raises(UnstableModelError):
        VARModel(1.01 * np.eye(2)[None], np.eye(2)).acov(3)


def test_white_noise_model():
    m = VARModel(np.zeros((0, 2, 2)), np.diag([1.0, 4.0]), mean=[1.0, 2.0])
    assert m.order == 0 and m.is_stable and m.roots.size == 0
    np.testing.assert_array_equal(m.acov(2)[0], np.diag([1.0, 4.0]))
    np.testing.assert_array_equal(m.acov(2)[1], 0.0)
    Y = m.simulate(20000, seed=0)
    np.testing.assert_allclose(Y.mean(axis=0), [1.0, 2.0], atol=0.05)
    np.testing.assert_allclose(Y.var(axis=0), [1.0, 4.0], rtol=0.05)
    ss = m.to_statespace()
    assert ss.k_states == 2 and np.all(ss.F == 0)


def test_simulate_has_the_model_moments(var2):
    Y = var2.simulate(200_000, seed=1)
    assert Y.shape == (200_000, 3)
    np.testing.assert_allclose(Y.mean(axis=0), var2.mean, atol=0.05)
    X = Y - Y.mean(axis=0)
    G = var2.acov(1)
    np.testing.assert_allclose(X.T @ X / len(X), G[0], rtol=0.05, atol=0.03)
    np.testing.assert_allclose(X[1:].T @ X[:-1] / len(X), G[1], rtol=0.05, atol=0.03)
    np.testing.assert_array_equal(var2.simulate(50, seed=3), var2.simulate(50, seed=3))


def test_simulate_with_singular_noise():
    S = np.array([[1.0, 1.0], [1.0, 1.0]])      # one common shock
    Y = VARModel(0.5 * np.eye(2)[None], S).simulate(100, seed=0)
    np.testing.assert_allclose(Y[:, 0], Y[:, 1], atol=1e-12)


def test_to_statespace_block_companion(var2):
    ss = var2.to_statespace(obs_var=0.25)
    assert isinstance(ss, StateSpace)
    k, p = 3, 2
    assert ss.F.shape == (k * p, k * p)
    np.testing.assert_array_equal(ss.F[:k, :k], var2.coef[0])
    np.testing.assert_array_equal(ss.F[:k, k:], var2.coef[1])
    np.testing.assert_array_equal(ss.F[k:, :k], np.eye(k))
    np.testing.assert_array_equal(ss.G, np.vstack([np.eye(k), np.zeros((k, k))]))
    np.testing.assert_array_equal(ss.H, np.hstack([np.eye(k), np.zeros((k, k))]))
    np.testing.assert_array_equal(ss.Q, var2.sigma)
    np.testing.assert_array_equal(ss.R, 0.25 * np.eye(k))
    np.testing.assert_array_equal(ss.mean, var2.mean)
    np.testing.assert_allclose(np.sort_complex(ss.poles), np.sort_complex(var2.roots), rtol=1e-10)
    R = np.diag([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(var2.to_statespace(obs_var=R).R, R)
    # the stationary state covariance of the companion form holds the model's autocovariances
    import scipy.linalg as sla

    P = sla.solve_discrete_lyapunov(ss.F, ss.G @ ss.Q @ ss.G.T)
    np.testing.assert_allclose(P[:k, k:], var2.acov(1)[1], rtol=1e-9)


def test_one_channel_statespace_equals_the_ar_companion():
    from arkit import ARModel

    ar = ARModel([0.5, 0.2], 1.5, mean=3.0).to_statespace(obs_var=0.1)
    var = VARModel(np.array([[[0.5]], [[0.2]]]), [[1.5]], mean=3.0).to_statespace(obs_var=0.1)
    for name in ("F", "G", "H", "Q", "R", "mean"):
        np.testing.assert_array_equal(getattr(var, name), getattr(ar, name))


@pytest.mark.parametrize("kwargs,error", [
    ({"coef": np.zeros((2, 2, 3)), "sigma": np.eye(2)}, ShapeError),
    ({"coef": np.zeros((2, 2)), "sigma": np.eye(2)}, ShapeError),
    ({"coef": np.zeros((1, 2, 2)), "sigma": np.eye(3)}, ShapeError),
    ({"coef": np.zeros((1, 2, 2)), "sigma": [[1.0, 0.5], [0.0, 1.0]]}, ArkitError),
    ({"coef": np.zeros((1, 2, 2)), "sigma": -np.eye(2)}, ArkitError),
    ({"coef": np.full((1, 2, 2), np.nan), "sigma": np.eye(2)}, NonFiniteError),
    ({"coef": np.zeros((1, 2, 2)), "sigma": np.eye(2), "mean": [1.0, 2.0, 3.0]}, ShapeError),
])
def test_bad_construction(kwargs, error):
    with pytest.raises(error):
        VARModel(**kwargs)


def test_bad_obs_var(var2):
    with pytest.raises(ArkitError):
        var2.to_statespace(obs_var=-1.0)
    with pytest.raises(ShapeError):
        var2.to_statespace(obs_var=np.eye(2))


def test_equality_and_immutability(var2):
    same = VARModel(np.asarray(var2.coef), np.asarray(var2.sigma), np.asarray(var2.mean))
    assert same == var2
    with pytest.raises(ValueError):
        var2.coef[0, 0, 0] = 1.0
