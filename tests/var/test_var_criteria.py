import warnings

import numpy as np
from statsmodels.tsa.api import VAR

from arkit import fit_var
from arkit.var.criteria import logdet_path, var_criteria


def test_matches_statsmodels_info_criteria_of_one_fit(walk4):
    X = walk4.to_numpy() - walk4.to_numpy().mean(axis=0)
    ref = VAR(X).fit(3, trend="n")
    T = ref.nobs
    ld = np.linalg.slogdet(ref.sigma_u_mle)[1]
    c = var_criteria(np.array([ld]), T, 4, np.array([12.0]))
    ic = ref.info_criteria
    np.testing.assert_allclose(c["aic"] / T, ic["aic"], rtol=1e-12)
    np.testing.assert_allclose(c["bic"] / T, ic["bic"], rtol=1e-12)
    np.testing.assert_allclose(c["hq"] / T, ic["hqic"], rtol=1e-12)
    np.testing.assert_allclose(c["fpe"], ic["fpe"], rtol=1e-12)


def test_aicc_is_hurvich_tsai():
    n, k, m = 100, 3, 6.0
    c = var_criteria(np.array([0.5]), n, k, np.array([m]))
    np.testing.assert_allclose(c["aicc"], n * 0.5 + n * k * (n + m) / (n - m - k - 1))
    assert np.isinf(var_criteria(np.array([0.5]), 10, 3, np.array([6.0]))["aicc"]).all()


def test_logdet_floor_keeps_criteria_finite():
    S = np.array([np.eye(2), np.diag([1.0, 0.0])])
    ld = logdet_path(S)
    assert np.isfinite(ld).all() and ld[1] < -60


def test_aicc_resists_the_largest_order_on_a_short_seed(walk):
    # the observation: on a 2 s seed of 12 channels AIC picks the largest order allowed
    seed = walk.iloc[::4].iloc[:60]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method in ("burg", "lsq", "levinson"):
            aic = fit_var(seed, method=method, criterion="aic")
            aicc = fit_var(seed, method=method, criterion="aicc")
            assert aic.order == len(aic.criteria) - 1
            assert aicc.order < aic.order
