import numpy as np
import pytest
from statsmodels.tsa.stattools import pacf_burg

from arkit import VARModel
from arkit.var.burg import nuttall_strand_path
from arkit.var.lsq import var_lsq_path
from arkit.var.whittle import whittle_path


def test_one_channel_is_burgs_method(hip):
    x = hip.to_numpy() - hip.mean()
    path = nuttall_strand_path(x[:, None], 20)
    pacf, sigma2 = pacf_burg(x, nlags=20, demean=False)
    np.testing.assert_allclose(path.reflection[:, 0, 0], pacf[1:], rtol=1e-8, atol=1e-12)
    # the recursion's variance (R's var.method = 1) from the reflection coefficients
    v = np.sum(x * x) / x.size * np.cumprod(1 - pacf[1:] ** 2)
    np.testing.assert_allclose(path.sigma[1:, 0, 0], v, rtol=1e-8)


@pytest.mark.parametrize("columns", [slice(0, 4), slice(0, 12)])
def test_stable_at_every_order_on_real_data(walk, columns):
    X = walk.iloc[:, columns].to_numpy()
    X = X - X.mean(axis=0)
    path = nuttall_strand_path(X, 10)
    for p in range(1, 11):
        model = VARModel(path.coef[p, :p], path.sigma[p])
        assert model.is_stable, p
        assert np.linalg.eigvalsh(path.sigma[p]).min() > 0


def test_stable_on_a_near_unit_root_series():
    # an almost integrated, coupled pair: least squares may leave the unit circle, Burg may not
    A1 = np.array([[0.999, 0.01], [0.0, 0.995]])
    Y = VARModel(A1[None], np.eye(2)).simulate(300, seed=3)
    path = nuttall_strand_path(Y - Y.mean(axis=0), 6)
    assert all(VARModel(path.coef[p, :p], path.sigma[p]).is_stable for p in range(1, 7))


def test_agrees_with_whittle_and_lsq_on_a_long_series(var2, var2_long):
    X = var2_long - var2_long.mean(axis=0)
    burg = nuttall_strand_path(X, 4)
    yw = whittle_path(X, 4)
    ls = var_lsq_path(X, 4)
    np.testing.assert_allclose(burg.coef[2, :2], var2.coef, atol=0.03)
    for other in (yw, ls):
        np.testing.assert_allclose(burg.coef[2, :2], other.coef[2, :2], atol=3e-3)
        np.testing.assert_allclose(burg.sigma[2], other.sigma[2], rtol=3e-3, atol=3e-3)


def test_reflection_minimises_the_weighted_error_power(var2):
    # Nuttall-Strand's D minimises tr(V^-1 sum f f') + tr(U^-1 sum b b') after the update
    X = var2.simulate(400, seed=9)
    X = X - X.mean(axis=0)
    n = X.shape[0]
    V = X.T @ X / n
    f, b = X[1:].T, X[:-1].T
    Vi = np.linalg.inv(V)

    def cost(D):
        Kf, Kb = D @ Vi, D.T @ Vi
        ef, eb = f - Kf @ b, b - Kb @ f
        return np.trace(Vi @ ef @ ef.T) + np.trace(Vi @ eb @ eb.T)

    path = nuttall_strand_path(X, 1)
    D = path.reflection[0] @ V           # K_f = D U^-1 with U = V at order 0
    best = cost(D)
    rng = np.random.default_rng(0)
    for _ in range(20):
        assert cost(D + 1e-3 * rng.standard_normal((3, 3))) > best
