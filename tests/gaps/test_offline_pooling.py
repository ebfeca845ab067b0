"""Offline stacking pooled over the channels hidden together, its equal-weight prior, and the
public paths kept or deprecated (candidates=, fill_channel, models' old keys)."""

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import nnls

from arkit import ARModel, predict_gaps, predict_gaps_var
from arkit.errors import ArkitValueError, UnknownNameError
from arkit.gaps.offline import _candidates, _prepare, fill_channel, fill_channels
from arkit.gaps.smoother import fit_velocity_var, smooth_integrated
from arkit.gaps.stacking import pooled_weights


def _limb(n=900, seed=0):
    """Three channels of one limb driven by one AR(2) cycle, and a visible donor."""
    rng = np.random.default_rng(seed)
    base = ARModel([2 * 0.97 * np.cos(2 * np.pi / 30), -0.97**2], 1.0).simulate(n, seed=seed)
    Y = np.column_stack([base * g + 0.3 * rng.standard_normal(n).cumsum() * 0.1 for g in (1.0, -0.6, 0.4)]
                        + [0.8 * base + rng.standard_normal(n)])
    return Y


def test_weights_are_pooled_over_the_group_and_shrunk_toward_equal():
    Y = _limb()
    full = Y.copy()
    Y[400:430, :3] = np.nan
    out = fill_channels(Y, [0, 1, 2], [3])
    fits = [f for _, _, f in out]
    assert all(f.weights == fits[0].weights for f in fits) and fits[0].group == [0, 1, 2]
    # the reference: scipy's NNLS on every channel's pseudo-gap frames at once, normalised, then
    # (m w + u) / (m + 1) for m distinct pseudo-gaps
    chans = [_prepare(Y, j, [3], 8, 1, 8, ("velocity", "AR")) for j in range(3)]
    names = list(fits[0].weights)
    assert set(names) <= set(chans[0].trial)
    names = [n for n in chans[0].trial if all(n in c.trial for c in chans)]
    P = np.concatenate([np.column_stack([c.trial[n][0][c.hide] for n in names]) for c in chans])
    truth = np.concatenate([full[c.hide, c.target] for c in chans])
    w, _ = nnls(P, truth)
    m = len({g for c in chans for g in c.cv})
    ref = (m * w / w.sum() + 1 / len(names)) / (m + 1)
    got = np.array([fits[0].weights.get(n, 0.0) for n in names])
    np.testing.assert_allclose(got, ref, atol=1e-12)
    assert np.isclose(sum(fits[0].weights.values()), 1)
    # the filled values are the weighted candidates (where every candidate fills the frame)
    mean0 = sum(fits[0].weights[n] * c for n, c in ((n, chans[0].full[n][0]) for n in fits[0].weights))
    np.testing.assert_allclose(out[0][0][400:430], mean0[400:430], atol=1e-9)


def test_pooled_weights_without_pseudo_gaps_are_equal():
    fills = np.column_stack([np.arange(5.0), np.zeros(5)])
    assert pooled_weights(fills, np.arange(5.0), 0).tolist() == [0.5, 0.5]
    assert pooled_weights(fills, np.arange(5.0), 3, prior=0.0).tolist() == [1.0, 0.0]
    np.testing.assert_allclose(pooled_weights(fills, np.arange(5.0), 3), [7 / 8, 1 / 8])


def test_a_short_channel_without_room_for_pseudo_gaps_gets_equal_weights():
    # 60 frames with a 30-frame gap: no pseudo-gap fits (30 + 2 * 10 guard frames in a run)
    Y = _limb(60)
    Y[20:50, 0] = np.nan
    (_, _, fit), = fill_channels(Y, [0], [3])
    assert fit.pseudo_gaps == 0 and len(set(fit.weights.values())) == 1


def test_fill_offline_groups_the_channels_hidden_together():
    Y = _limb()
    frame = pd.DataFrame(Y, columns=["a", "b", "c", "donor"])
    frame.iloc[400:430, :2] = np.nan
    frame.iloc[600:610, 2] = np.nan  # hidden elsewhere: a group of its own
    gp = predict_gaps_var(frame, causal=False)
    fa, fb, fc = (gp.models[c][0][2] for c in "abc")
    assert fa.group == fb.group == ["a", "b"] and fc.group == ["c"] and fa.weights == fb.weights


def test_the_ar_candidate_is_the_univariate_ar_smoother():
    # the plain AR smoother, predict_gaps(causal=False), is one of the stacked candidates
    Y = _limb()
    Y[400:430, 0] = np.nan
    ar = _candidates(Y, 0, [], 8, 0)["AR"][0]
    ref = predict_gaps(Y[:, 0], causal=False).values
    np.testing.assert_allclose(ar[400:430], ref[400:430], rtol=1e-8, atol=1e-8)


def test_predict_gaps_var_offline_takes_candidates():
    Y = _limb()
    frame = pd.DataFrame(Y, columns=["a", "b", "c", "donor"])
    frame.iloc[400:430, 0] = np.nan
    gp = predict_gaps_var(frame, causal=False, candidates=("velocity",))
    assert set(gp.models["a"][0][2].weights) <= {"velocity", "velocity + 1 donor"}
    gp = predict_gaps_var(frame, causal=False, candidates=("AR",))
    assert set(gp.models["a"][0][2].weights) <= {"AR", "AR all runs"}
    with pytest.raises(ArkitValueError, match="causal=False"):
        predict_gaps_var(frame, candidates=("AR",))


def test_fill_channel_keeps_its_old_behaviour_with_a_deprecation_warning():
    # the first offline filler: velocity VARs only, up to 2 donors chosen by pseudo-gap score, a dict
    Y = _limb()
    Y[400:430, 0] = np.nan
    with pytest.warns(DeprecationWarning, match="fill_channels"):
        mean, var, info = fill_channel(Y, 0, [1, 2, 3])
    assert set(info) == {"donors", "order", "scores", "pseudo_gaps"}
    assert set(info["scores"]) <= {0, 1, 2} and len(info["scores"]) == 3  # max_donors=2: d = 0, 1, 2
    d = min(info["scores"], key=info["scores"].get)
    assert len(info["donors"]) == d
    cols = [0] + info["donors"]
    A, sigma, mu = fit_velocity_var(Y[:, cols], 8)
    ref_mean, ref_var = smooth_integrated(Y[:, cols], A, sigma, mu)
    np.testing.assert_allclose(mean, ref_mean[:, 0])
    np.testing.assert_allclose(var, ref_var[:, 0])
    assert info["order"] == A.shape[0]


def test_old_model_keys_on_a_channel_without_gaps_raise_a_key_error():
    frame = pd.DataFrame(_limb(300)[:, :2], columns=["arm", "leg"])
    frame.iloc[100:120, 0] = np.nan
    gp = predict_gaps_var(frame, causal=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(UnknownNameError, match="no gap"):
            gp.models["leg"]["donors"]
        with pytest.raises(KeyError):
            gp.models["leg"]["order"]


def test_a_fast_swing_across_a_gap_is_motion_not_a_branch_change():
    # the arm swings 150 deg in Z over a 30-frame gap, on one Euler branch throughout (middle
    # angle far from +-90): that is motion, and the channels are filled as angles, not rotations
    from arkit.gaps.flips import branch_changes

    t = np.arange(300.0)
    z = 75 * np.tanh((t - 150) / 6)  # the swing happens inside the gap
    euler = np.c_[z, 20 + 5 * np.sin(t / 9), 10 * np.cos(t / 11)]
    frame = pd.DataFrame(euler, columns=["r_shoulder/Zrotation", "r_shoulder/Yrotation", "r_shoulder/Xrotation"])
    frame["l_knee/Xrotation"] = 30 * np.sin(t / 13)
    hidden = frame.copy()
    hidden.iloc[135:165, :3] = np.nan
    assert branch_changes(hidden.iloc[:, :3].to_numpy()) == []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gp = predict_gaps_var(hidden, causal=False)
    assert gp.values.attrs["flips"]["filled_as_rotation"] == []
    # a step of 90 deg or more between adjacent observed frames is counted
    jumped = hidden.iloc[:, :3].to_numpy().copy()
    jumped[200:] += [180.0, 0.0, 180.0]
    assert branch_changes(jumped) == [200]


def test_the_ar_fitted_on_every_run_is_least_squares_over_the_runs():
    # reference: the explicit regression of y_t - mean on its p lags, every target whose lags lie
    # in its own observed run (the two gaps cut the series into three runs)
    from arkit.gaps.smoother import fit_stationary_var

    y = ARModel([0.6, 0.2], 1.0, 3.0).simulate(1200, seed=5)
    y[400:450] = np.nan
    y[800:830] = np.nan
    B, sigma, mu = fit_stationary_var(y[:, None], 6)
    p = B.shape[0]
    assert p >= 1 and np.isclose(mu[0], np.nanmean(y))
    z = y - np.nanmean(y)
    rows = np.array([t for t in range(p, 1200) if np.all(np.isfinite(z[t - p:t + 1]))])
    X = np.column_stack([z[rows - i] for i in range(1, p + 1)])
    coef, *_ = np.linalg.lstsq(X, z[rows], rcond=None)
    np.testing.assert_allclose(B[:, 0, 0], coef, rtol=1e-8)
    resid = z[rows] - X @ coef
    assert np.isclose(sigma[0, 0], np.mean(resid**2), rtol=1e-6)
