import numpy as np
import pytest
from statsmodels.tsa.api import VAR

from arkit.errors import ArkitValueError, InsufficientDataError, ShapeError
from arkit.var.direct import direct_design, fit_direct
from arkit.var.ridge import (_penalty_matrix, group_cv_scores, ridge_solve, ridge_var, rolling_one_step_errors,
                             var_design)


def _var1(n=600, seed=0):
    rng = np.random.default_rng(seed)
    A = np.array([[0.6, 0.2, 0.0], [-0.1, 0.5, 0.1], [0.0, 0.3, 0.4]])
    y = np.zeros((n, 3))
    for t in range(1, n):
        y[t] = 1.0 + A @ y[t - 1] + rng.standard_normal(3)
    return y


@pytest.mark.parametrize("order", [1, 2, 3])
def test_unshrunk_limit_is_statsmodels_var(order):
    y = _var1()
    c, A, S = ridge_var(y, order, 0.0)
    res = VAR(y).fit(order, trend="c")
    np.testing.assert_allclose(c, res.intercept, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(A, res.coefs, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(S, res.sigma_u, rtol=1e-8)


def test_ridge_is_the_augmented_least_squares_solution():
    # closed form, checked against the data-augmentation form of ridge: rows sqrt(P) (B - B0) = 0
    rng = np.random.default_rng(3)
    X = np.c_[np.ones(40), rng.standard_normal((40, 3)) * [1.0, 5.0, 0.2]]
    Y = rng.standard_normal((40, 2))
    B0 = rng.standard_normal((4, 2))
    lam = 0.3
    P = _penalty_matrix(X.T @ X, 40, lam, True)
    root = np.sqrt(P)
    aug_X = np.vstack([X, root])
    aug_Y = np.vstack([Y, root @ B0])
    expected = np.linalg.lstsq(aug_X, aug_Y, rcond=None)[0]
    np.testing.assert_allclose(ridge_solve(X, Y, lam, B0), expected, rtol=1e-10)
    assert P[0, 0] == 0.0  # the intercept is never shrunk
    np.testing.assert_allclose(np.diag(P)[1:], lam * (X[:, 1:] ** 2).sum(0))


def test_large_penalty_gives_the_prior():
    y = _var1()
    prior = np.full((1, 3, 3), 0.05)
    _, A, _ = ridge_var(y, 1, 1e9, prior)
    np.testing.assert_allclose(A, prior, atol=1e-6)


def test_rolling_errors_equal_explicit_refits():
    y = _var1(80)
    X, Y = var_design(y, 2)
    lams = [0.0, 0.1, 2.0]
    e = rolling_one_step_errors(X, Y, lams, start=20)
    for j, lam in enumerate(lams):
        for t in (20, 41, len(X) - 1):
            B = ridge_solve(X[:t], Y[:t], lam)
            np.testing.assert_allclose(e[j, t - 20], Y[t] - X[t] @ B, rtol=1e-7, atol=1e-9)


def test_group_cv_equals_explicit_leave_one_out():
    rng = np.random.default_rng(5)
    Xs = [rng.standard_normal((30 + 5 * g, 4)) for g in range(3)]
    Ys = [x @ rng.standard_normal((4, 2)) + rng.standard_normal((len(x), 2)) for x in Xs]
    lams = [1e-3, 0.5]
    got = group_cv_scores(Xs, Ys, lams)
    assert np.allclose(group_cv_scores(Xs, Ys, lams, folds=3), got)  # 3 groups, 3 folds: the same
    for j, lam in enumerate(lams):
        sse = 0.0
        for g in range(3):
            X = np.concatenate([Xs[i] for i in range(3) if i != g])
            Y = np.concatenate([Ys[i] for i in range(3) if i != g])
            B = ridge_solve(X, Y, lam, intercept=False)
            sse += np.sum((Ys[g] - Xs[g] @ B) ** 2)
        assert got[j] == pytest.approx(sse / sum(y.size for y in Ys), rel=1e-9)


def test_bad_input():
    with pytest.raises(ShapeError):
        ridge_solve(np.ones((3, 2)), np.ones((4, 1)), 0.1)
    with pytest.raises(ArkitValueError):
        ridge_solve(np.ones((3, 2)), np.ones((3, 1)), -1.0)
    with pytest.raises(InsufficientDataError):
        var_design(np.ones((2, 2)), 2)
    with pytest.raises(ShapeError):
        ridge_var(_var1(50), 1, 0.1, prior=np.zeros((2, 3, 3)))
    with pytest.raises(ArkitValueError):
        group_cv_scores([np.ones((3, 1))], [np.ones((3, 1))], [0.1])


def test_direct_coefficients_match_theory_for_ar1_velocity():
    # v_t = phi v_{t-1} + e: E[y_{t+h} - y_t | v_t] = phi (1 - phi^h) / (1 - phi) v_t exactly
    phi, H = 0.7, 6
    rng = np.random.default_rng(2)
    seqs = []
    for _ in range(4):
        v = np.zeros(6000)
        for t in range(1, v.size):
            v[t] = phi * v[t - 1] + rng.standard_normal()
        seqs.append(np.cumsum(v)[:, None])
    m = fit_direct(seqs, H, lags=(1,), penalties=(1e-6,))
    theory = phi * (1 - phi ** np.arange(1, H + 1)) / (1 - phi)
    np.testing.assert_allclose(m.coef[0], theory, rtol=0.04)  # sampling error of phi-hat: about 1%
    assert m.lags == 1 and m.penalty == 1e-6


def test_direct_chooses_more_lags_when_the_velocity_is_ar2():
    rng = np.random.default_rng(4)
    seqs = []
    for _ in range(4):
        v = np.zeros(3000)
        for t in range(2, v.size):
            v[t] = 1.2 * v[t - 1] - 0.6 * v[t - 2] + rng.standard_normal()
        seqs.append(np.cumsum(v)[:, None])
    assert fit_direct(seqs, 4, lags=(1, 2, 4)).lags >= 2


def test_direct_design_and_errors():
    X, Y = direct_design(np.arange(10.0)[:, None], 3, 2)
    assert X.shape == (5, 3) and np.all(X == 1.0) and Y.tolist()[0] == [1.0, 2.0]
    with pytest.raises(InsufficientDataError):
        direct_design(np.arange(4.0)[:, None], 3, 2)
    with pytest.raises(ArkitValueError):
        fit_direct([np.zeros((50, 1))], 2)
