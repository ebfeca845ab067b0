import warnings

import numpy as np
import pytest
from statsmodels.tsa.api import VAR

from arkit import fit_var
from arkit.var.lsq import var_design, var_lsq_path


def _demeaned(frame):
    X = np.asarray(frame, dtype=float)
    return X - X.mean(axis=0)


@pytest.mark.parametrize("p", [1, 2, 5, 9])
def test_fixed_order_matches_statsmodels_var(walk4, p):
    X = _demeaned(walk4)
    ref = VAR(X).fit(p, trend="n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a near-unit-root lsq fit may warn that it is unstable
        fit = fit_var(walk4, order=p, method="lsq")
    np.testing.assert_allclose(fit.coef, ref.coefs, rtol=1e-8, atol=1e-9 * np.abs(ref.coefs).max())
    np.testing.assert_allclose(fit.sigma, ref.sigma_u_mle, rtol=1e-9)   # RSS / T
    np.testing.assert_allclose(fit.sigma_df, ref.sigma_u, rtol=1e-9)    # RSS / (T - k p)
    np.testing.assert_allclose(np.asarray(fit.resid), ref.resid, atol=1e-7)


def test_order_selection_matches_statsmodels_select_order(walk4):
    M = 12
    X = _demeaned(walk4)
    sel = VAR(X).select_order(M, trend="n")            # orders 1..M on the common sample
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fits = {c: fit_var(walk4, method="lsq", max_order=M, criterion=c) for c in ("aic", "bic", "hq", "fpe")}
    table = fits["aic"].criteria
    T = len(X) - M
    assert fits["aic"].nobs == T
    for ours, theirs in (("aic", "aic"), ("bic", "bic"), ("hq", "hqic")):
        np.testing.assert_allclose(table[ours].to_numpy()[1:] / T, sel.ics[theirs], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(table["fpe"].to_numpy()[1:], sel.ics["fpe"], rtol=1e-8)
    for ours, theirs in (("aic", "aic"), ("bic", "bic"), ("hq", "hqic"), ("fpe", "fpe")):
        assert table[ours].to_numpy()[0] > table[ours].to_numpy()[1:].min()  # order 0 not chosen here
        assert fits[ours].order == sel.selected_orders[theirs]


def test_common_sample_path_equals_separate_statsmodels_fits(var2):
    X = var2.simulate(600, seed=4)
    X = X - X.mean(axis=0)
    M = 6
    path = var_lsq_path(X, M)
    for p in range(1, M + 1):
        ref = VAR(X[M - p :]).fit(p, trend="n")       # the same T = n - M rows
        np.testing.assert_allclose(path.coef[p, :p], ref.coefs, atol=1e-10)
        np.testing.assert_allclose(path.sigma[p], ref.sigma_u_mle, rtol=1e-9)
    np.testing.assert_allclose(path.sigma[0], X[M:].T @ X[M:] / (len(X) - M), rtol=1e-12)


def test_ill_conditioned_design_uses_qr_and_still_matches(walk):
    # 12 persistent joint angles at 120 fps: the lagged Gram matrix is far beyond 1e10
    X = _demeaned(walk)
    path = var_lsq_path(X, 4)
    ref = VAR(X).fit(4, trend="n")
    ref_path = var_lsq_path(X, 4)
    np.testing.assert_allclose(path.coef[4, :4], ref.coefs, rtol=1e-6, atol=1e-7 * np.abs(ref.coefs).max())
    np.testing.assert_allclose(ref_path.sigma[4], ref.sigma_u_mle, rtol=1e-7)


def test_design_layout():
    X = np.arange(12.0).reshape(6, 2)
    Z = var_design(X, 2)
    np.testing.assert_array_equal(Z[0], [2, 3, 0, 1, 4, 5])   # lag 1, lag 2, target


def _ridge_reference(X, p, s):
    """Direct ridge normal equations on the rows after p, penalty s T var_j per coefficient."""
    Z = var_design(X, p)
    Xl, Y = Z[:, : X.shape[1] * p], Z[:, X.shape[1] * p :]
    T = len(Y)
    D = np.diag(np.tile(X.var(axis=0), p)) * s * T
    B = np.linalg.solve(Xl.T @ Xl + D, Xl.T @ Y)
    E = Y - Xl @ B
    H = Xl @ np.linalg.solve(Xl.T @ Xl + D, Xl.T)
    return B, E.T @ E / T, np.trace(H)


@pytest.mark.parametrize("s", [0.001, 0.05, 1.0])
def test_ridge_matches_the_normal_equations(walk4, s):
    X = _demeaned(walk4)
    M = 5
    path = var_lsq_path(X, M, shrinkage=s)
    scale = X.var(axis=0)
    for p in (1, 3, 5):
        Z = var_design(X, p, start=M)
        Xl, Y = Z[:, : 4 * p], Z[:, 4 * p :]
        T = len(Y)
        D = np.diag(np.tile(scale, p)) * s * T
        B = np.linalg.solve(Xl.T @ Xl + D, Xl.T @ Y)
        E = Y - Xl @ B
        np.testing.assert_allclose(path.coef[p, :p], B.reshape(p, 4, 4).transpose(0, 2, 1), rtol=1e-7,
                                   atol=1e-9)
        np.testing.assert_allclose(path.sigma[p], E.T @ E / T, rtol=1e-7)
        df = np.trace(Xl @ np.linalg.solve(Xl.T @ Xl + D, Xl.T))
        np.testing.assert_allclose(path.df[p], df, rtol=1e-7)
        assert path.df[p] < 4 * p


def test_ridge_fit_var_final_refit_and_criteria(walk4):
    X = _demeaned(walk4)
    fit = fit_var(walk4, order=3, method="lsq", shrinkage=0.05)
    B, S, df = _ridge_reference(X, 3, 0.05)
    np.testing.assert_allclose(fit.coef, B.reshape(3, 4, 4).transpose(0, 2, 1), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(fit.sigma, S, rtol=1e-7)
    T = len(X) - 3
    np.testing.assert_allclose(fit.sigma_df, S * T / (T - df), rtol=1e-7)
    table = fit.criteria
    np.testing.assert_allclose(table["nparams"].iloc[3], 4 * df, rtol=1e-7)
    np.testing.assert_allclose(table["aic"], T * table["logdet"] + 2 * table["nparams"], rtol=1e-12)


def test_shrinkage_shrinks_and_stabilises_a_short_seed(walk):
    seed = walk.iloc[::4].iloc[:60]   # 2 s at 30 fps, 12 channels
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = fit_var(seed, method="lsq", order=3)
        ridge = fit_var(seed, method="lsq", order=3, shrinkage=0.1)
    assert np.abs(ridge.coef).sum() < 0.5 * np.abs(plain.coef).sum()
    assert not plain.is_stable and ridge.is_stable
    assert (ridge.criteria["nparams"].iloc[1:] < plain.criteria["nparams"].iloc[1:]).all()
