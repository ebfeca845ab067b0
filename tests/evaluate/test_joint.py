import pickle

import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitTypeError, ArkitValueError, NonFiniteError, ShapeError
from arkit.evaluate import Window
from arkit.evaluate.joint import (
    JOINT_PENALTIES,
    RidgeARX,
    arx_design,
    blocked_errors,
    integrated_variance,
)


def _window(frame, hidden, start, steps):
    others = [c for c in frame.columns if c not in hidden]
    return Window(frame.iloc[:start], hidden, frame[others].iloc[start:start + steps], steps)


def test_integrated_variance_is_the_impulse_response_sum():
    # independent reference: the angle error h steps on is sum_j c_{h,j} e_{n+j}, with c the
    # response of the integrated recursion to a unit innovation at each step
    a = np.array([0.9, -0.3])
    steps = 12
    var = np.zeros(steps)
    for j in range(steps):
        v = np.zeros(steps + 2)
        y = np.zeros(steps)
        for t in range(steps):
            v[t + 2] = a[0] * v[t + 1] + a[1] * v[t] + (1.0 if t == j else 0.0)
            y[t] = (y[t - 1] if t else 0.0) + v[t + 2]
        var += y ** 2
    np.testing.assert_allclose(integrated_variance(a, 2.0, steps), 2.0 * var, rtol=1e-12)


def test_noiseless_follower_is_predicted_exactly():
    t = np.arange(120)
    x = np.sin(2 * np.pi * t / 37) + 0.3 * np.sin(2 * np.pi * t / 11)
    frame = pd.DataFrame({"hidden": 2 * x, "seen": x})
    mean, var = RidgeARX(penalties=(1e-8,))(_window(frame, ["hidden"], 90, 30))
    np.testing.assert_allclose(mean[:, 0], 2 * x[90:], atol=1e-4)
    assert np.all(var < 1e-6)


def test_recovers_an_arx_system_and_its_forecast():
    rng = np.random.default_rng(3)
    n = 3000
    dx = rng.standard_normal(n)
    dy = np.zeros(n)
    for t in range(2, n):
        dy[t] = 0.5 * dy[t - 1] - 0.2 * dy[t - 2] + 0.8 * dx[t] + 0.3 * dx[t - 1] + 0.1 * rng.standard_normal()
    frame = pd.DataFrame({"y": np.cumsum(dy), "x": np.cumsum(dx)})
    w = _window(frame, ["y"], n - 20, 20)
    # a tiny penalty: least squares whichever prior, on 3000 rows close to the truth
    mean, var = RidgeARX(penalties=(1e-6,), level=False, visible_lags=2)(w)
    # the exact conditional mean given the true coefficients and the observed x
    hist, level, expected = list(dy[:n - 20]), frame["y"].iloc[n - 21], []
    for t in range(n - 20, n):
        v = 0.5 * hist[-1] - 0.2 * hist[-2] + 0.8 * dx[t] + 0.3 * dx[t - 1]
        hist.append(v)
        level += v
        expected.append(level)
    np.testing.assert_allclose(mean[:, 0], expected, atol=0.15)
    # the innovation variance is estimated from the 180 out-of-block one-step errors (6 blocks of
    # 30): a relative sampling sd of sqrt(2 / 180) = 0.11, so 3 sd
    np.testing.assert_allclose(var[:, 0], integrated_variance(np.array([0.5, -0.2]), 0.01, 20), rtol=0.33)


def _explicit_block_scores(X, Y, p, penalties, blocks, length, level=False):
    # independent reference: refit on the rows outside each block with an explicit solve, the
    # own-AR prior by lstsq on each channel's own lags (and own level and the intercept), the gap
    # run by plain loops (the level moved on by each predicted velocity)
    m, k = Y.shape
    known = p * k + (k if level else 0)
    D = np.diag(np.diag(X.T @ X))
    L = min(length, m // 3)
    scores = []
    for prior in ("zero", "own"):
        for lam in penalties:
            total = 0.0
            for b in range(1, blocks + 1):
                r0 = m - b * L
                if r0 < m // 3 or r0 < p:
                    break
                keep = np.r_[0:r0, r0 + L:m]
                Xo, Yo = X[keep], Y[keep]
                B0 = np.zeros((X.shape[1], k))
                if prior == "own":
                    for c in range(k):
                        own = [i * k + c for i in range(p)] + ([p * k + c, p * k + k] if level else [])
                        B0[own, c] = np.linalg.lstsq(Xo[:, own], Yo[:, c], rcond=None)[0]
                B = np.linalg.solve(Xo.T @ Xo + lam * D, Xo.T @ Yo + lam * D @ B0)
                hist = [Y[r0 - p + i].copy() for i in range(p)]
                angle = np.zeros(k)
                lev = X[r0, p * k:known].copy()
                for t in range(r0, r0 + L):
                    row = np.r_[np.concatenate(hist[::-1][:p]), lev, X[t, known:]]
                    v = row @ B
                    lev = lev + v if level else lev
                    hist.append(v)
                    angle += Y[t] - v
                    total += float(np.sum(angle ** 2))
            scores.append(total)
    return np.array(scores)


def test_blocked_scores_match_explicit_refits():
    rng = np.random.default_rng(5)
    dy, dx = rng.standard_normal((100, 2)), rng.standard_normal((100, 3))
    dy[1:] += 0.5 * dy[:-1] + 0.4 * dx[1:, :2]
    X, Y = arx_design(dy, dx, 2)
    pen = [1e-3, 0.1, 10.0]
    sse, e1 = blocked_errors(X, Y, 2, pen, blocks=3, length=25)
    np.testing.assert_allclose(sse, _explicit_block_scores(X, Y, 2, pen, 3, 25), rtol=1e-8)
    assert e1.shape == (50, 6, 2)   # 98 rows: blocks at 73 and 48; 23 < 98 // 3 stops


def test_blocked_scores_with_the_level_match_explicit_refits():
    rng = np.random.default_rng(7)
    y = np.cumsum(rng.standard_normal((101, 2)), axis=0)
    for t in range(1, 101):                     # mean-reverting angles
        y[t] = 0.9 * y[t - 1] + rng.standard_normal(2)
    dy, dx = np.diff(y, axis=0), rng.standard_normal((100, 3))
    X, Y = arx_design(dy, dx, 2, level=y[:-1] - y.mean(axis=0))
    assert X.shape == (98, 2 * 2 + 2 + 1 + 3 * 3) and np.all(X[:, 6] == 1.0)
    pen = [1e-3, 0.1, 10.0]
    sse, _ = blocked_errors(X, Y, 2, pen, blocks=3, length=25, level=True)
    np.testing.assert_allclose(sse, _explicit_block_scores(X, Y, 2, pen, 3, 25, level=True), rtol=1e-8)


def test_huge_penalty_with_the_level_is_the_univariate_ar_on_angles():
    # exact theory: the error-correction regression dy_t on dy_{t-1}, dy_{t-2}, y_t - mu, 1 spans
    # the same space as y_{t+1} on y_t, y_{t-1}, y_{t-2}, 1: the own-AR prior is least squares
    # AR(3) with intercept on the angles (statsmodels AutoReg, trend="c")
    from statsmodels.tsa.ar_model import AutoReg

    rng = np.random.default_rng(8)
    n = 400
    y = np.zeros(n)
    for t in range(3, n):
        y[t] = 5.0 + 1.5 * y[t - 1] - 0.8 * y[t - 2] + 0.2 * y[t - 3] + rng.standard_normal()
    frame = pd.DataFrame({"y": y, "x": np.cumsum(rng.standard_normal(n))})
    w = _window(frame, ["y"], n - 20, 20)
    fit = RidgeARX(penalties=(1e12,), prior="own").fit(
        np.diff(y[:n - 20])[:, None], np.diff(frame["x"].to_numpy()[:n - 20])[:, None],
        y[:n - 21, None] - y[:n - 20].mean())
    assert fit.prior == "own" and fit.penalty == 1e12 and fit.gamma.shape == (1, 1)
    mean, var = RidgeARX(penalties=(1e12,), prior="own")(w)
    ref = AutoReg(y[:n - 20], 3, trend="c").fit()
    np.testing.assert_allclose(mean[:, 0], ref.forecast(20), rtol=1e-6)
    # a stationary AR's angle variance levels off; the velocity model's would grow without bound
    assert var[-1, 0] < 1.2 * var[9, 0]


def test_level_variance_is_the_angles_impulse_response():
    # independent reference: propagate unit innovations through dy_t = g y_{t-1} + a dy_{t-1} + e_t
    a, g, steps = 0.6, -0.1, 15
    resp = np.zeros((steps, steps))                 # resp[h, j]: angle at h from the innovation at j
    for j in range(steps):
        y_prev, dy_prev = 0.0, 0.0
        for t in range(steps):
            dy = g * y_prev + a * dy_prev + (1.0 if t == j else 0.0)
            y_prev, dy_prev = y_prev + dy, dy
            resp[t, j] = y_prev
    np.testing.assert_allclose(integrated_variance(np.array([a]), 1.5, steps, gamma=g),
                               1.5 * np.sum(resp ** 2, axis=1), rtol=1e-12)
    # gamma = 0 is the integrated velocity model
    np.testing.assert_allclose(integrated_variance(np.array([a]), 1.5, steps, gamma=0.0),
                               integrated_variance(np.array([a]), 1.5, steps), rtol=1e-12)


def test_an_explosive_level_model_holds_without_drift():
    # the one candidate fit explodes (gamma > 0 on an exponential): the fallback drops the own
    # lags, the level and the intercept, so the angle is held, not drifted
    y = 1.05 ** np.arange(60.0)
    frame = pd.DataFrame({"y": y, "x": np.zeros(60) + np.arange(60.0) % 2})
    mean, _ = RidgeARX(penalties=(1e-8,), prior="own")(_window(frame, ["y"], 50, 10))
    np.testing.assert_allclose(mean[:, 0], y[49], atol=1e-6 * y[49])


def test_huge_penalty_is_the_univariate_ar_on_velocity():
    # exact theory: with the visible channel shrunk away, the own-AR prior is least squares AR(2)
    # on the velocity without intercept (statsmodels AutoReg, trend="n"), integrated
    from statsmodels.tsa.ar_model import AutoReg

    rng = np.random.default_rng(6)
    n = 400
    dy = np.zeros(n)
    for t in range(2, n):
        dy[t] = 1.2 * dy[t - 1] - 0.5 * dy[t - 2] + rng.standard_normal()
    frame = pd.DataFrame({"y": np.cumsum(dy), "x": np.cumsum(rng.standard_normal(n))})
    w = _window(frame, ["y"], n - 20, 20)
    mean, _ = RidgeARX(penalties=(1e12,), prior="own", level=False)(w)
    v = np.diff(frame["y"].to_numpy()[:n - 20])
    ref = AutoReg(v, 2, trend="n").fit()
    expected = frame["y"].iloc[n - 21] + np.cumsum(ref.forecast(20))
    np.testing.assert_allclose(mean[:, 0], expected, rtol=1e-6, atol=1e-6)


def test_joint_variance_is_the_integrated_impulse_response():
    # independent reference: the angle errors of a VAR(1) velocity by explicit propagation
    A = np.array([[[0.5, 0.2], [-0.1, 0.3]]])
    S = np.array([[1.0, 0.3], [0.3, 2.0]])
    steps = 8
    cov = np.zeros((steps, 2, 2))
    for j in range(steps):          # the innovation at step j moves the angle by C_{h-j}
        resp = np.eye(2)
        total = np.zeros((2, 2))
        for h in range(j, steps):
            total = total + resp
            cov[h] += total @ S @ total.T
            resp = A[0] @ resp
    np.testing.assert_allclose(integrated_variance(A, S, steps), np.diagonal(cov, axis1=1, axis2=2), rtol=1e-12)


def test_bad_settings_and_short_history():
    with pytest.raises(ArkitValueError):
        RidgeARX(penalties=(-1.0,))
    with pytest.raises(ArkitValueError):
        RidgeARX(penalties=())
    with pytest.raises(ValueError):
        RidgeARX(prior="ridge")
    frame = pd.DataFrame({"a": np.arange(10.0), "b": np.arange(10.0) ** 2})
    with pytest.raises(ArkitValueError, match="frames of history"):
        RidgeARX()(_window(frame, ["a"], 5, 5))


@pytest.mark.parametrize("penalties, error", [((0.0,), ArkitValueError), ((1.0, np.inf), ArkitValueError),
                                              (("x",), ArkitTypeError), ("0.1", ArkitTypeError)])
def test_penalties_must_be_positive_numbers(penalties, error):
    with pytest.raises(error, match="penalties"):
        RidgeARX(penalties=penalties)
    with pytest.raises(error, match="penalties"):
        blocked_errors(np.ones((40, 2)), np.ones((40, 1)), 1, penalties, 2, 10)


def test_collinear_visible_channels_give_a_finite_prediction():
    """Two identical visible channels make X'X singular; the smallest allowed penalty still bounds it."""
    t = np.arange(200.0)
    frame = pd.DataFrame({"a": np.sin(t / 7), "b": np.cos(t / 7), "c": np.cos(t / 7)})
    mean, var = RidgeARX(penalties=(JOINT_PENALTIES[0],))(_window(frame, ["a"], 150, 15))
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(var))
    np.testing.assert_allclose(mean[:, 0], np.sin(t[150:165] / 7), atol=0.05)  # the truth, not itself


def test_nan_in_the_window_and_bad_shapes_are_named():
    t = np.arange(200.0)
    frame = pd.DataFrame({"a": np.sin(t / 7), "b": np.cos(t / 7)})
    frame.iloc[40, 1] = np.nan
    with pytest.raises(NonFiniteError, match="'b'"):
        RidgeARX()(_window(frame, ["a"], 150, 15))
    with pytest.raises(ShapeError, match="2-D"):
        RidgeARX().fit(np.ones(50), np.ones((50, 1)))
    with pytest.raises(ShapeError, match="2-D"):
        blocked_errors(np.ones((40, 2)), np.ones(40), 1, [0.1], 2, 10)


def test_arx_design_and_pickle():
    X, Y = arx_design(np.arange(5.0), np.zeros((5, 0)), 2)
    assert X.tolist() == [[1.0, 0.0], [2.0, 1.0], [3.0, 2.0]] and Y.ravel().tolist() == [2.0, 3.0, 4.0]
    p = pickle.loads(pickle.dumps(RidgeARX(order=3)))
    assert p.order == 3 and repr(p) == "RidgeARX(order=3)"
    p = pickle.loads(pickle.dumps(RidgeARX(level=False, visible_lags=0)))
    assert not p.level and p.visible_lags == 0 and repr(p) == "RidgeARX(order=2, level=False)"
    X, _ = arx_design(np.arange(5.0), np.arange(5.0)[:, None], 2, visible_lags=0)
    assert X.shape == (3, 3)
    fit = pickle.loads(pickle.dumps(RidgeARX(order=1).fit(np.ones((30, 1)) + np.arange(30.0)[:, None] % 3,
                                                         np.arange(30.0)[:, None] % 2)))
    A, _, _ = fit
    assert A.shape == (1, 1, 1) and fit.gamma is None and fit.prior in ("zero", "own")


def test_the_blocked_score_chooses_the_visible_lags():
    # the hidden velocity follows the visible one a frame late: only the design with dx_{t-1} fits it
    rng = np.random.default_rng(9)
    dx = rng.standard_normal((300, 1))
    dy = np.r_[0.0, 0.8 * dx[:-1, 0]][:, None] + 0.01 * rng.standard_normal((300, 1))
    fit = RidgeARX(order=2, visible_lags=(0, 1)).fit(dy, dx)
    assert fit.visible_lags == 1
    np.testing.assert_allclose(fit.C[:, 0], [0.0, 0.8], atol=0.02)
    assert RidgeARX(order=2).fit(dy, dx).visible_lags == 0 and RidgeARX(order=1, visible_lags=5)._designs == (1,)
    with pytest.raises(ArkitTypeError, match="visible_lags"):
        RidgeARX(visible_lags="all")
    with pytest.raises(ValueError, match="visible_lags"):
        RidgeARX(visible_lags=(-1,))
    with pytest.raises(ShapeError, match="level"):
        RidgeARX().fit(dy, dx, np.ones(5))


def test_ridgearx_fit_names_nan_in_its_arrays_and_takes_lists():
    from arkit.errors import NonFiniteError
    from arkit.evaluate.joint import RidgeARX

    rng = np.random.default_rng(0)
    dx = rng.standard_normal((200, 1))
    dy = 0.8 * dx + 0.01 * rng.standard_normal((200, 1))
    A, C, sigma = RidgeARX(order=1).fit(dy.tolist(), dx.tolist())  # nested lists are arrays
    assert np.all(np.isfinite(sigma))
    for name, args in (("dy", (np.where(np.arange(200)[:, None] == 5, np.nan, dy), dx, None)),
                       ("level", (dy, dx, np.where(np.arange(200)[:, None] == 7, np.nan, np.cumsum(dy, 0))))):
        with pytest.raises(NonFiniteError, match=name):
            RidgeARX(order=1).fit(*args)
