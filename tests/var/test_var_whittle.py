import numpy as np
from statsmodels.tsa.stattools import acovf as sm_acovf
from statsmodels.tsa.stattools import levinson_durbin as sm_levinson
from statsmodels.tsa.vector_ar.var_model import VARProcess

from arkit.var.whittle import acov_matrices, whittle, whittle_path


def test_acov_matrices_match_statsmodels_ccovf(walk4):
    from statsmodels.tsa.stattools import ccovf

    X = walk4.to_numpy() - walk4.to_numpy().mean(axis=0)
    G = acov_matrices(X, 5)
    for i in range(4):
        for j in range(4):
            # ccovf(x, y)[h] = (1/n) sum x_{t+h} y_t: Gamma(h)[i, j]
            ref = ccovf(X[:, i], X[:, j], adjusted=False, demean=False, fft=False)[:6]
            np.testing.assert_allclose(G[:, i, j], ref, rtol=1e-10, atol=1e-12)


def test_exact_autocovariance_returns_the_var2(var2):
    # the exact autocovariance from statsmodels' VARProcess (an independent Lyapunov solve)
    proc = VARProcess(np.asarray(var2.coef), np.zeros(3), np.asarray(var2.sigma))
    G = proc.acf(6)
    path = whittle(G, 6, nobs=1000)
    np.testing.assert_allclose(path.coef[2, :2], var2.coef, atol=1e-10)
    np.testing.assert_allclose(path.sigma[2], var2.sigma, atol=1e-10)
    for p in range(3, 7):  # the higher orders add nothing
        np.testing.assert_allclose(path.coef[p, :2], var2.coef, atol=1e-10)
        np.testing.assert_allclose(path.coef[p, 2:p], 0.0, atol=1e-10)
        np.testing.assert_allclose(path.sigma[p], var2.sigma, atol=1e-10)
    np.testing.assert_allclose(path.sigma[0], G[0], rtol=1e-12)
    # the sigma path is decreasing (in the positive semi-definite order)
    for p in range(1, 3):
        assert np.linalg.eigvalsh(path.sigma[p - 1] - path.sigma[p]).min() > -1e-10


def test_one_channel_is_durbins_recursion(hip):
    x = hip.to_numpy() - hip.mean()
    path = whittle_path(x[:, None], 12)
    sigma_v, arcoefs, pacf, _, _ = sm_levinson(sm_acovf(x, nlag=12, fft=False), 12, isacov=True)
    np.testing.assert_allclose(path.coef[12, :, 0, 0], arcoefs, rtol=1e-9)
    np.testing.assert_allclose(path.sigma[12, 0, 0], sigma_v, rtol=1e-9)
    np.testing.assert_allclose(path.reflection[:, 0, 0], pacf[1:], rtol=1e-9)


def test_fitted_models_are_stable(walk):
    X = walk.to_numpy() - walk.to_numpy().mean(axis=0)
    path = whittle_path(X, 8)
    from arkit import VARModel

    for p in range(1, 9):
        assert VARModel(path.coef[p, :p], path.sigma[p]).is_stable


def test_long_series_recovers_the_model(var2, var2_long):
    X = var2_long - var2_long.mean(axis=0)
    path = whittle_path(X, 4)
    np.testing.assert_allclose(path.coef[2, :2], var2.coef, atol=0.03)
    np.testing.assert_allclose(path.sigma[2], var2.sigma, atol=0.05)
