"""The stationary-AR smoother and the stacking of offline candidates, against exact theory."""

import itertools
import warnings

import numpy as np
import pandas as pd
import pytest
from statsmodels.tsa.arima_process import arma_acovf

from arkit import ARModel, predict_gaps_var
from arkit.gaps.offline import OfflineFit, fill_channels, interval_scale, stack_weights
from arkit.gaps.smoother import fit_stationary_ar, smooth_exact


@pytest.mark.parametrize("coef", [[0.6], [1.5, -0.8], [0.4, 0.3, -0.2]])
def test_stationary_smoother_is_gaussian_conditioning(coef):
    # the exact autocovariance of the AR process (statsmodels) conditions the gap on 40 frames
    # either side; the smoother uses only its p neighbours, which the Markov property makes equal
    mean_level, sigma2, n = 5.0, 2.0, 120
    y = ARModel(coef, sigma2, mean_level).simulate(n, seed=3)
    h = y.copy()
    a, b = 60, 75
    h[a:b] = np.nan
    m, v = smooth_exact(h[:, None], np.array(coef)[:, None, None], np.array([[sigma2]]), mean_level)
    acov = arma_acovf(np.r_[1.0, -np.array(coef)], np.array([1.0]), nobs=n, sigma2=sigma2)
    C = acov[np.abs(np.subtract.outer(np.arange(n), np.arange(n)))]
    obs = np.r_[a - 40:a, b:b + 40]
    hid = np.arange(a, b)
    K = C[np.ix_(hid, obs)] @ np.linalg.inv(C[np.ix_(obs, obs)])
    ref_mean = mean_level + K @ (h[obs] - mean_level)
    ref_var = np.diag(C[np.ix_(hid, hid)] - K @ C[np.ix_(obs, hid)])
    np.testing.assert_allclose(m[a:b, 0], ref_mean, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(v[a:b, 0], ref_var, rtol=1e-6, atol=1e-9)
    assert np.all(v[np.isfinite(h), 0] == 0)


def test_white_noise_fills_with_its_mean_and_variance():
    y = np.array([[1.0], [np.nan], [3.0]])
    m, v = smooth_exact(y, np.zeros((0, 1, 1)), np.array([[4.0]]), 2.0)
    assert m[1, 0] == 2.0 and v[1, 0] == 4.0 and v[0, 0] == 0.0


def test_stationary_fit_is_burg_on_the_longest_run():
    y = ARModel([0.7], 1.0, 3.0).simulate(400, seed=1)
    y[100:110] = np.nan  # the longest run is 110:400
    B, sigma2, mean = fit_stationary_ar(y)
    assert abs(B[0, 0, 0] - 0.7) < 0.1 and abs(sigma2 - 1) < 0.2 and abs(mean - np.mean(y[110:])) < 1e-9


def test_stack_weights_are_the_best_convex_combination():
    rng = np.random.default_rng(0)
    fills = rng.standard_normal((60, 3))
    truth = fills @ np.array([0.2, 0.5, 0.3]) + 0.3 * rng.standard_normal(60)
    w = stack_weights(fills, truth)
    assert np.isclose(w.sum(), 1) and np.all(w >= 0)
    # brute force over a grid of the simplex: nothing there does clearly better than the weights
    grid = [np.array([i, j, 100 - i - j]) / 100 for i, j in itertools.product(range(101), repeat=2) if i + j <= 100]
    best = min(np.mean((fills @ g - truth) ** 2) for g in grid)
    assert np.mean((fills @ w - truth) ** 2) <= best * 1.02
    assert stack_weights(np.column_stack([truth, -truth]), truth).tolist() == [1.0, 0.0]


def test_interval_scale_matches_the_error_spread_and_never_narrows():
    rng = np.random.default_rng(4)
    assert abs(interval_scale(rng.normal(0, 3, 20000), np.ones(20000)) - 3) < 0.1
    assert interval_scale(rng.normal(0, 0.5, 2000), np.ones(2000)) == 1.0


def test_a_cubic_is_filled_by_the_spline_candidate():
    t = np.arange(200.0)
    y = 1e-4 * (t - 90) ** 3 + 0.01 * t
    other = np.sin(t / 5)
    Y = np.column_stack([y, other])
    Y[90:105, 0] = np.nan
    mean, var, fit = fill_channels(Y, [0], [1], candidates=("velocity", "AR", "spline"))[0]
    # the spline is exact on every pseudo-gap, so it has all of the data's weight, and the
    # equal-weight prior of one pseudo-gap its share: (m + 1/3) / (m + 1) for m pseudo-gaps
    m = fit.pseudo_gaps
    assert isinstance(fit, OfflineFit) and m > 0 and np.isclose(fit.weights["spline"], (m + 1 / 3) / (m + 1))
    np.testing.assert_allclose(mean[90:105], y[90:105], atol=0.1)
    assert np.all(var[90:105] > 0) and np.all(var[:90] == 0)


def test_a_stationary_oscillation_leans_on_the_ar_candidate():
    # a quasi-periodic AR(2) (period about 25 frames) hidden for 30 frames: the stationary model
    # returns to the cycle, so the stack gives it weight and beats the straight line
    y = ARModel([2 * 0.98 * np.cos(2 * np.pi / 25), -0.98**2], 1.0).simulate(1500, seed=2)
    Y = np.column_stack([y, np.random.default_rng(1).standard_normal(1500).cumsum()])
    truth = y[700:730].copy()
    Y[700:730, 0] = np.nan
    mean, _, fit = fill_channels(Y, [0], [1])[0]
    assert fit.weights.get("AR", 0) > 0.5
    line = np.linspace(y[699], y[730], 32)[1:-1]
    assert np.sqrt(np.mean((mean[700:730] - truth) ** 2)) < 0.8 * np.sqrt(np.mean((line - truth) ** 2))


def test_models_are_listed_per_gap_like_the_causal_path():
    t = np.arange(300.0)
    frame = pd.DataFrame({"arm": np.sin(t / 8) * 20, "leg": np.cos(t / 8) * 10})
    frame.iloc[100:120, 0] = np.nan
    frame.iloc[200:210, 0] = np.nan
    gp = predict_gaps_var(frame, causal=False)
    assert [(a, b) for a, b, _ in gp.models["arm"]] == [(100, 120), (200, 210)] and gp.models["leg"] == []
    fit = gp.models["arm"][0][2]
    assert isinstance(fit, OfflineFit) and np.isclose(sum(fit.weights.values()), 1)
    assert set(fit.donors) <= {"leg"} and fit.scale >= 1
    with pytest.warns(DeprecationWarning, match="models\\[channel\\]"):
        assert gp.models["arm"]["donors"] == fit.donors
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        predict_gaps_var(frame, causal=False, flips="off")


def test_intervals_cover_on_a_correctly_specified_process():
    # AR(2) series hidden in 12 gaps of 15 frames: over four series the stacked 95% intervals
    # cover 90-98% (the issue's target); one series' 8 pseudo-gaps make a noisy scale, so average
    covers = []
    for seed in range(4):
        y = ARModel([1.2, -0.5], 1.0).simulate(3000, seed=seed)
        Y = np.column_stack([y, ARModel([0.5], 1.0).simulate(3000, seed=seed + 100)])
        hidden = np.zeros(3000, bool)
        for a in range(200, 2800, 220):
            hidden[a:a + 15] = True
        Y[hidden, 0] = np.nan
        mean, var, fit = fill_channels(Y, [0], [1])[0]
        assert fit.scale >= 1
        covers.append(np.mean(np.abs(mean[hidden] - y[hidden]) <= 1.96 * np.sqrt(var[hidden])))
    assert 0.90 <= np.mean(covers) <= 0.98, covers


def test_candidates_are_checked():
    frame = pd.DataFrame({"a": [0.0, np.nan, 2.0, 3.0], "b": [1.0, 2.0, 3.0, 4.0]})
    from arkit.errors import UnknownOptionError
    from arkit.gaps.offline import fill_offline

    with pytest.raises(UnknownOptionError, match="candidates"):
        fill_offline(frame, candidates=("kriging",))


@pytest.mark.parametrize("bad", [(), ("spline",)])
def test_candidates_without_a_model_are_refused_up_front(bad):
    from arkit.errors import ArkitValueError
    from arkit.evaluate.fillers import VARSmoother
    from arkit.gaps.offline import fill_offline

    frame = pd.DataFrame({"a": np.sin(np.arange(120) / 7.0), "b": np.cos(np.arange(120) / 7.0)})
    frame.iloc[50:60, 0] = np.nan
    with pytest.raises(ArkitValueError, match="candidates"):
        fill_offline(frame, candidates=bad)
    with pytest.raises(ArkitValueError, match="candidates"):
        VARSmoother(candidates=bad)


def test_the_variance_is_weighted_frame_by_frame_as_the_mean():
    """Two model candidates weighted 0.6 / 0.4; where the first cannot fill a frame the mean is the
    second's alone, and so must the variance be (not 0.4 times it)."""
    from arkit.gaps.offline import _combine

    n = 6
    a_mean = np.array([np.nan, np.nan, 1.0, 1.0, 1.0, 1.0])
    found = {"velocity": (a_mean, np.full(n, 4.0), {}), "AR": (np.full(n, 3.0), np.full(n, 9.0), {}),
             "spline": (np.full(n, 2.0), None, {})}
    mean, var = _combine(found, {"velocity": 0.6, "AR": 0.4})
    np.testing.assert_allclose(mean, [3.0, 3.0, 1.8, 1.8, 1.8, 1.8])
    np.testing.assert_allclose(var, [9.0, 9.0, 6.0, 6.0, 6.0, 6.0])
    # the spline with weight: the models' variances under their own (renormalised) weights
    mean, var = _combine(found, {"spline": 0.5, "AR": 0.5})
    np.testing.assert_allclose(mean, 2.5)
    np.testing.assert_allclose(var, 9.0)
    # the spline alone: the models it beat count equally (frame by frame)
    mean, var = _combine(found, {"spline": 1.0})
    np.testing.assert_allclose(var, [9.0, 9.0, 6.5, 6.5, 6.5, 6.5])
