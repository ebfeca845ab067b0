import pickle

import numpy as np
import pandas as pd
import pytest

from arkit.evaluate import Window
from arkit.evaluate.joint import RidgeARX, arx_design, integrated_variance
from arkit.var.ridge import loo_errors, ridge_solve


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
    mean, var = RidgeARX()(w)
    # the exact conditional mean given the true coefficients and the observed x
    hist, level, expected = list(dy[:n - 20]), frame["y"].iloc[n - 21], []
    for t in range(n - 20, n):
        v = 0.5 * hist[-1] - 0.2 * hist[-2] + 0.8 * dx[t] + 0.3 * dx[t - 1]
        hist.append(v)
        level += v
        expected.append(level)
    np.testing.assert_allclose(mean[:, 0], expected, atol=0.15)
    np.testing.assert_allclose(var[:, 0], integrated_variance(np.array([0.5, -0.2]), 0.01, 20), rtol=0.2)


def test_the_penalty_is_chosen_by_leave_one_out_and_matches_a_direct_fit():
    rng = np.random.default_rng(4)
    frame = pd.DataFrame(np.cumsum(rng.standard_normal((80, 5)), axis=0), columns=list("abcde"))
    w = _window(frame, ["a"], 60, 10)
    p = RidgeARX()
    mean, _ = p(w)
    v = frame.to_numpy()
    dy, dx = np.diff(v[:60, 0]), np.diff(v[:70, 1:], axis=0)
    X, Y = arx_design(dy, dx[:59], 2)
    j = int(np.argmin(np.mean(loo_errors(X, Y, p.penalties)[..., 0] ** 2, axis=1)))
    B = ridge_solve(X, Y, p.penalties[j], intercept=False)[:, 0]
    hist, level = list(dy), v[59, 0]
    for h in range(10):
        t = 59 + h
        step = B[0] * hist[-1] + B[1] * hist[-2] + sum(B[2 + 4 * l:6 + 4 * l] @ dx[t - l] for l in range(3))
        hist.append(step)
        level += step
        assert mean[h, 0] == pytest.approx(level, rel=1e-9, abs=1e-9)


def test_arx_design_and_pickle():
    X, Y = arx_design(np.arange(5.0), np.zeros((5, 0)), 2)
    assert X.tolist() == [[1.0, 0.0], [2.0, 1.0], [3.0, 2.0]] and Y.ravel().tolist() == [2.0, 3.0, 4.0]
    p = pickle.loads(pickle.dumps(RidgeARX(order=3)))
    assert p.order == 3 and repr(p) == "RidgeARX(order=3)"
