"""Offline filling (predict_gaps_var(causal=False)) against exact Gaussian conditioning."""

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from arkit import predict_gaps_var
from arkit.errors import GapWarning, InsufficientDataError
from arkit.gaps.flips import detect_flips, joint_triples
from arkit.gaps.offline import fit_velocity_var, levels_coef, pseudo_gaps, smooth_integrated
from arkit.statespace import companion


def _conditional(Y, a, stop, A, sigma, mu):
    """E[hidden | observed] on rows a..stop by direct Gaussian conditioning of the innovations."""
    k = Y.shape[1]
    B = levels_coef(A)
    s = B.shape[0]
    F = companion(B)
    G = np.zeros((F.shape[0], k))
    G[:k] = np.eye(k)
    t = np.arange(len(Y))[:, None]
    Z = Y - t * mu
    x = Z[a - s:a][::-1].ravel()
    T = stop - a
    c = np.empty((T, k))
    L = np.zeros((T, k, T, k))  # y_t's response to e_u
    impulse = [np.zeros((F.shape[0], k))]
    for i in range(T):
        x = F @ x
        c[i] = x[:k]
    resp = G.copy()
    for lag in range(T):  # y_{u + lag} responds to e_u by H F^lag G
        for u in range(T - lag):
            L[u + lag, :, u, :] = resp[:k]
        resp = F @ resp
    L = L.reshape(T * k, T * k)
    S = np.kron(np.eye(T), sigma)
    z = Z[a:stop].ravel()
    o = np.isfinite(z)
    cov = L[o] @ S @ L[o].T
    e = S @ L[o].T @ np.linalg.solve(cov, z[o] - c.ravel()[o])
    return (c.ravel() + L @ e).reshape(T, k) + t[a:stop] * mu


@pytest.mark.parametrize("p", [0, 1, 2])
def test_smoother_is_gaussian_conditioning(p):
    rng = np.random.default_rng(p)
    Y = np.cumsum(rng.standard_normal((120, 2)) @ np.array([[1.0, 0.6], [0.0, 0.8]]), axis=0)
    A = np.array([[[0.5, 0.1], [0.0, 0.3]], [[-0.2, 0.0], [0.05, 0.1]]])[:p]
    sigma, mu = np.array([[1.0, 0.5], [0.5, 0.8]]), np.array([0.1, -0.05])
    H = Y.copy()
    H[50:62, 0] = np.nan
    mean, var = smooth_integrated(H, A, sigma, mu)
    s = p + 1
    ref = _conditional(H, 50, 62 + s, A, sigma, mu)
    np.testing.assert_allclose(mean[50:62, 0], ref[:12, 0], rtol=1e-8, atol=1e-8)
    assert np.all(var[50:62, 0] > 0) and np.all(var[H == H] == 0)


def test_random_walk_bridge_with_a_donor_in_closed_form():
    # p = 0: increments iid N(0, Sigma); the hidden increments given the donor's and their sum
    rng = np.random.default_rng(1)
    sigma, mu = np.array([[1.0, 0.7], [0.7, 1.0]]), np.array([0.2, 0.0])
    Y = np.cumsum(rng.multivariate_normal(mu, sigma, size=80), axis=0)
    H = Y.copy()
    a, b = 30, 40
    H[a:b, 0] = np.nan
    mean, _ = smooth_integrated(H, np.zeros((0, 2, 2)), sigma, mu)
    beta = sigma[0, 1] / sigma[1, 1]
    e1 = np.diff(Y[a - 1:b + 1, 1]) - mu[1]
    total = Y[b, 0] - Y[a - 1, 0] - (b - a + 1) * mu[0]
    resid = (total - beta * e1.sum()) / (b - a + 1)
    expected = Y[a - 1, 0] + np.cumsum(mu[0] + beta * e1 + resid)[:-1]
    np.testing.assert_allclose(mean[a:b, 0], expected, atol=1e-9)


def test_linear_signal_is_filled_exactly():
    t = np.arange(150.0)
    frame = pd.DataFrame({"arm": 5 - 0.3 * t, "leg": np.sin(t / 7)})
    frame.iloc[60:90, 0] = np.nan
    gp = predict_gaps_var(frame, causal=False)
    np.testing.assert_allclose(gp.values["arm"].iloc[60:90], 5 - 0.3 * t[60:90], atol=1e-8)
    assert gp.mask["arm"].iloc[60:90].all() and not gp.mask["leg"].any()
    assert isinstance(gp.values, pd.DataFrame) and gp.values.attrs["flips"]["whole_turns"] == {}


def test_fit_recovers_a_velocity_var():
    rng = np.random.default_rng(5)
    a = 0.8
    v = np.zeros(4000)
    for i in range(1, 4000):
        v[i] = a * v[i - 1] + rng.standard_normal()
    A, sigma, mu = fit_velocity_var(np.cumsum(v)[:, None], max_order=4)
    assert A.shape[0] >= 1 and abs(A[0, 0, 0] - a) < 0.05 and abs(sigma[0, 0] - 1) < 0.1


def test_donor_helps_when_it_shares_the_motion():
    t = np.arange(300.0)
    rng = np.random.default_rng(2)
    base = np.sin(2 * np.pi * t / 40) * 20
    frame = pd.DataFrame({"arm": base + rng.normal(0, 0.1, 300), "leg": -base + rng.normal(0, 0.1, 300),
                          "noise": rng.normal(0, 5, 300).cumsum()})
    truth = frame["arm"].iloc[150:170].to_numpy().copy()
    frame.iloc[150:170, 0] = np.nan
    gp = predict_gaps_var(frame, causal=False)
    assert gp.models["arm"][0][2].donors in (["leg"], [])
    assert np.sqrt(np.mean((gp.values["arm"].iloc[150:170] - truth) ** 2)) < 1.0


def test_pseudo_gaps_stay_inside_observed_runs():
    observed = np.ones(200, bool)
    observed[90:110] = False
    gaps = pseudo_gaps(observed, 10, 5, 8)
    assert gaps and all(observed[a - 5:b + 5].all() for a, b in gaps)
    assert all(b2 - a2 == 10 for a2, b2 in gaps)


def test_a_gap_at_the_start_is_left_with_a_warning():
    frame = pd.DataFrame({"a": np.arange(50.0), "b": np.cos(np.arange(50.0))})
    frame.iloc[:5, 0] = np.nan
    with pytest.warns(GapWarning, match="not filled"):
        gp = predict_gaps_var(frame, causal=False)
    assert gp.values["a"].iloc[:5].isna().all() and not gp.mask["a"].iloc[:5].any()
    with pytest.raises(InsufficientDataError):
        predict_gaps_var(pd.DataFrame({"a": [np.nan] * 5, "b": np.arange(5.0)}), causal=False)


def test_whole_turns_are_unwrapped_and_the_fill_wrapped_back():
    t = np.arange(200.0)
    angle = 150 + 0.5 * t + 10 * np.sin(t / 9)  # crosses +180 at about frame 60
    wrapped = (angle + 180) % 360 - 180
    frame = pd.DataFrame({"j/Zrotation": wrapped, "k/Xrotation": np.sin(t / 9)})
    frame.iloc[50:70, 0] = np.nan
    with pytest.warns(GapWarning, match="whole turns"):
        gp = predict_gaps_var(frame, causal=False)
    assert gp.values.attrs["flips"]["whole_turns"] == {"j/Zrotation": 1}
    err = (gp.values["j/Zrotation"].iloc[50:70].to_numpy() - wrapped[50:70] + 180) % 360 - 180
    assert np.abs(err).max() < 1.0
    assert np.all(np.abs(gp.values["j/Zrotation"]) <= 180)


def test_branch_changes_are_filled_as_rotations():
    t = np.arange(240.0)
    # a joint whose middle (Y) angle swings through +-90: the ZYX triple changes branch there
    rot = Rotation.from_euler("ZYX", np.c_[20 * np.sin(t / 15), 30 + 70 * np.sin(t / 20), 10 * np.cos(t / 12)],
                              degrees=True)
    euler = rot.as_euler("ZYX", degrees=True)
    assert detect_flips(euler, 90.0)
    frame = pd.DataFrame(euler, columns=["elbow/Zrotation", "elbow/Yrotation", "elbow/Xrotation"])
    frame["knee/Xrotation"] = 70 * np.sin(t / 20)  # a visible channel sharing the motion
    jumps = sorted({row for row, _, _ in detect_flips(euler, 90.0)})
    a = [j for j in jumps if j > 60][0] - 12
    hidden = frame.copy()
    hidden.iloc[a:a + 24, :3] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GapWarning)
        gp = predict_gaps_var(hidden, causal=False)
    assert gp.values.attrs["flips"]["filled_as_rotation"] == ["elbow"]
    filled = gp.values.iloc[a:a + 24, :3].to_numpy()
    angle = (Rotation.from_euler("ZYX", filled, degrees=True).inv() * rot[a:a + 24]).magnitude()
    assert np.degrees(angle).max() < 8.0  # the fill is the right rotation ...
    from arkit.evaluate.baselines import akima_fill
    naive = akima_fill(euler[:a], 24, euler[a + 24:])  # interpolating the Euler angles across the flip
    naive_angle = (Rotation.from_euler("ZYX", naive, degrees=True).inv() * rot[a:a + 24]).magnitude()
    assert np.degrees(naive_angle).max() > 30.0
    # ... on the data's own branch (middle angle within +-90), equal to the truth's triples away from
    # gimbal lock (near Y = 90 the outer angles trade off, so a small rotation error moves them far)
    assert np.all(np.abs(filled[:, 1]) <= 90.0 + 1e-9)
    far = np.abs(euler[a:a + 24, 1]) < 70
    assert far.sum() >= 3
    np.testing.assert_allclose(filled[far], euler[a:a + 24][far], atol=8.0)


def test_joint_triples_needs_three_distinct_axes():
    assert joint_triples([("Hips", "Zrotation"), ("Hips", "Xrotation")]) == {}
    assert joint_triples([("Hips", "Zrotation"), ("Hips", "Xrotation"), ("Hips", "Yrotation")])["Hips"][1] == "ZXY"
