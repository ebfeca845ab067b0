import numpy as np
import pytest
from statsmodels.tsa.stattools import acovf as sm_acovf
from statsmodels.tsa.stattools import levinson_durbin as sm_levinson
from statsmodels.regression.linear_model import yule_walker

from arkit import ARModel
from arkit.ar.levinson import acovf, levinson_durbin, levinson_path


@pytest.mark.parametrize("n,lag", [(50, 5), (5000, 60)])  # direct sums and the FFT branch
def test_acovf_matches_statsmodels_biased(n, lag):
    x = np.random.default_rng(0).standard_normal(n)
    x -= x.mean()
    np.testing.assert_allclose(acovf(x, lag), sm_acovf(x, nlag=lag, demean=False, fft=False),
                               rtol=1e-10, atol=1e-14)


def test_coefficients_match_statsmodels_levinson_durbin(hip):
    x = hip.to_numpy() - hip.mean()
    path = levinson_path(x, 12)
    for p in (1, 4, 12):
        sigma_v, arcoefs, pacf, _, _ = sm_levinson(sm_acovf(x, nlag=p, fft=False), p, isacov=True)
        np.testing.assert_allclose(path.coef[p, :p], arcoefs, rtol=1e-9)
        np.testing.assert_allclose(path.sigma2[p], sigma_v, rtol=1e-9)
    np.testing.assert_allclose(path.reflection, sm_levinson(sm_acovf(x, nlag=12, fft=False), 12,
                                                             isacov=True)[2][1:], rtol=1e-9)


def test_matches_yule_walker_mle_on_sunspots(sunspots):
    x = sunspots - sunspots.mean()
    path = levinson_path(x, 9)
    rho, sigma = yule_walker(sunspots, order=9, method="mle", demean=True)
    np.testing.assert_allclose(path.coef[9, :9], rho, rtol=1e-9)
    np.testing.assert_allclose(path.sigma2[9], sigma**2, rtol=1e-9)


@pytest.mark.parametrize("coef", [[0.5], [1.5, -0.75], [0.9, -0.5, 0.3, -0.2], [2.6, -3.0, 1.8, -0.5]])
def test_exact_autocovariance_returns_the_model(coef):
    model = ARModel(coef, sigma2=1.7)
    p = model.order
    path = levinson_durbin(model.acov(p + 3), p + 3, nobs=1000)
    np.testing.assert_allclose(path.coef[p, :p], coef, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(path.sigma2[p:], 1.7, rtol=1e-8)
    np.testing.assert_allclose(path.coef[p + 3, p:], 0.0, atol=1e-8)  # higher orders add nothing


def test_batch_equals_single_channel():
    X = np.random.default_rng(3).standard_normal((3, 400)).cumsum(axis=1)
    X -= X.mean(axis=1, keepdims=True)
    batch = levinson_path(X, 8)
    for j in range(3):
        one = levinson_path(X[j], 8)
        np.testing.assert_allclose(batch.coef[j], one.coef, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(batch.sigma2[j], one.sigma2, rtol=1e-12)


def test_direct_and_fft_autocovariance_agree():
    from arkit.ar.levinson import use_fft

    rng = np.random.default_rng(0)
    x = rng.standard_normal(3000)
    x -= x.mean()
    ref = sm_acovf(x, nlag=700, fft=True, demean=False)
    assert not use_fft(x.size, 20) and use_fft(x.size, 700)
    np.testing.assert_allclose(acovf(x, 20), ref[:21], rtol=0, atol=1e-13)
    np.testing.assert_allclose(acovf(x, 700), ref, rtol=0, atol=1e-13)
    np.testing.assert_allclose(acovf(np.vstack([x, 2 * x]), 20)[1], 4 * ref[:21], rtol=0, atol=1e-12)
    np.testing.assert_allclose(acovf(x[:5], 8), np.r_[sm_acovf(x[:5], nlag=4, demean=False), 0, 0, 0, 0],
                               rtol=0, atol=1e-15)
