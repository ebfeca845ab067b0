from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.distance import cdist

from arkit.errors import ArkitValueError, InsufficientDataError, ShapeError
from arkit.evaluate.cmu_learned import PerJointDirect, joint_design
from arkit.evaluate.cmu_mocap import (cmu_benchmark, load_cmu_sequence, protocol_windows, used_channels,
                                      zero_velocity)
from arkit.evaluate.cmu_neighbours import NearestNeighbours

_REPO = Path(__file__).resolve().parents[2]
SHARED = next((p for p in (_REPO.parent / "shared", _REPO.parent.parent / "shared") if p.is_dir()),
              _REPO.parent / "shared") / "datasets" / "mocap" / "cmu_expmap" / "train"


def _corpus(n_seq=4, n=160, seed=0):
    """Noisy oscillations (the same periods in every sequence, random phases) on two joints
    (channels 6-8 and 9-10), the rest constant."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_seq):
        s = np.zeros((n, 117))
        t = np.arange(n)
        for c, period in zip((6, 7, 8, 9, 10), (5.0, 7.0, 9.0, 6.0, 11.0)):
            s[:, c] = 0.5 * np.sin(t / period + rng.uniform(0, 6)) + 0.01 * rng.standard_normal(n)
        s[0, 6:11] = 0.3                     # a T-pose-like first row
        out.append(s)
    return out


def test_design_rows_are_the_windows():
    x = np.random.default_rng(0).standard_normal((30, 2))
    X, Y = joint_design(x, frames=4, horizon=3)
    t = 10                                   # row t - (frames - 1)
    row = X[t - 3]
    np.testing.assert_allclose(row, np.r_[1.0, x[t - 1] - x[t], x[t - 2] - x[t], x[t - 3] - x[t], x[t]])
    np.testing.assert_allclose(Y[t - 3], np.r_[x[t + 1] - x[t], x[t + 2] - x[t], x[t + 3] - x[t]])
    assert len(X) == 30 - 3 - 3
    with pytest.raises(InsufficientDataError):
        joint_design(x[:5], frames=4, horizon=3)


def test_coefficients_are_the_closed_form_ridge_solution():
    seqs = _corpus()
    model = PerJointDirect(frames=(5,), folds=2).fit(seqs)
    ch, L, lam, coef = model.joints[0]
    assert ch.tolist() == [6, 7, 8] and L == 5
    X = np.concatenate([joint_design(s[1:, ch], L, 25)[0] for s in seqs])
    Y = np.concatenate([joint_design(s[1:, ch], L, 25)[1] for s in seqs])
    # min ||Y - X B||^2 + lam n sum_j d_j ||B_j||^2 (d_j the mean square of column j; intercept free),
    # solved as one augmented least-squares problem
    n = len(X)
    d = (X ** 2).mean(axis=0)
    d[0] = 0.0
    Xa = np.vstack([X, np.diag(np.sqrt(lam * n * d))])
    Ya = np.vstack([Y, np.zeros((X.shape[1], Y.shape[1]))])
    ref = np.linalg.lstsq(Xa, Ya, rcond=None)[0]
    np.testing.assert_allclose(coef, ref, rtol=1e-6, atol=1e-9)
    # and the prediction is that regression applied to the seed's last window
    seed = seqs[0][40:90]
    xs = seed[:, ch]
    f = np.r_[1.0, *(xs[-1 - lag] - xs[-1] for lag in range(1, L)), xs[-1]]
    np.testing.assert_allclose(model(seed, 25)[:, ch], xs[-1] + (f @ ref).reshape(25, 3), atol=1e-9)


def test_first_row_is_ignored_and_unused_channels_are_held():
    seqs = _corpus()
    other = [s.copy() for s in seqs]
    for s in other:
        s[0, 6:11] = 5.0                     # a different T-pose row
    a, b = PerJointDirect(frames=(6,), folds=2).fit(seqs), PerJointDirect(frames=(6,), folds=2).fit(other)
    for (ca, _, la, ka), (cb, _, lb, kb) in zip(a.joints, b.joints):
        assert ca.tolist() == cb.tolist() and la == lb
        np.testing.assert_allclose(ka, kb)
    seed = seqs[1][10:60].copy()
    seed[:, 20] = np.linspace(0, 1, 50)      # a channel that is constant in training
    out = a(seed, 25)
    assert np.all(out[:, 20] == seed[-1, 20]) and np.all(out[:, :6] == seed[-1, :6])


def test_chooses_the_window_length_by_grouped_cv():
    # an AR(2)-like oscillation needs more than one lag: frames=1 (pose only) must lose
    model = PerJointDirect(frames=(1, 6), folds=2).fit(_corpus())
    assert all(L == 6 for _, L, _, _ in model.joints)


def test_bad_input():
    with pytest.raises(ArkitValueError):
        PerJointDirect(frames=(0,))
    with pytest.raises(ArkitValueError, match="fitted"):
        PerJointDirect()(np.zeros((50, 117)), 25)
    with pytest.raises(InsufficientDataError):
        PerJointDirect(frames=(5,)).fit(_corpus(n_seq=1))
    with pytest.raises(ShapeError):
        PerJointDirect(frames=(5,)).fit([np.zeros((100, 3))] * 2)
    m = PerJointDirect(frames=(5,), folds=2).fit(_corpus())
    with pytest.raises(ShapeError):
        m(np.zeros((3, 117)), 25)
    with pytest.raises(ArkitValueError):
        m(np.zeros((50, 117)), 26)


class _LastSeedFrame:
    """Records the seed's last frame: the protocol's 'last observed frame'."""

    def __init__(self):
        self.seen = []

    def __call__(self, seed, steps):
        self.seen.append(seed[-1].copy())
        return zero_velocity(seed, steps)


def test_last_seed_frame_is_the_frame_before_the_target():
    # LTD reads frames idx + 50 - input_n .. idx + 50 + output_n - 1 and predicts from frame
    # idx + 49, with idx drawn by a fresh RandomState(1234567890) per file
    rng = np.random.default_rng(3)
    seqs = {"walk_1": rng.standard_normal((140, 117)), "walk_2": rng.standard_normal((120, 117))}
    rec = _LastSeedFrame()
    cmu_benchmark(seqs, {"rec": rec})
    expected = []
    for s in seqs.values():
        draws = np.random.RandomState(1234567890)
        expected += [s[draws.randint(0, len(s) - 75) + 49] for _ in range(8)]
    np.testing.assert_array_equal(np.array(rec.seen), np.array(expected))
    assert protocol_windows(140).max() < 140 - 75


@pytest.mark.skipif(not SHARED.is_dir(), reason="the CMU training files are in ../shared only")
def test_on_the_training_files():
    files = sorted(SHARED.glob("*.txt"))
    seqs = {p.stem: load_cmu_sequence(p) for p in files}
    # LTD's graph network has node_n=64 for CMU: the used channels of the training set less the root
    assert len(files) == 26 and used_channels(list(seqs.values())).sum() == 64
    # three files of three actions, each predicted by a model fitted on the other 25
    e = cmu_benchmark(seqs, {"zv": zero_velocity, "pjd": PerJointDirect(frames=(10,))},
                      held_out=["walking_2", "soccer_3", "jumping_1"])
    m = e.groupby(["predictor", "horizon_ms"]).error.mean().unstack()
    assert (m.loc["pjd", [80, 160, 320, 400]] < 0.9 * m.loc["zv", [80, 160, 320, 400]]).all()


def test_neighbours_are_the_brute_force_nearest_windows():
    seqs = _corpus(n_seq=3)
    model = NearestNeighbours(frames=4, neighbours=(3, 7), folds=3).fit(seqs)
    ch = np.flatnonzero(used_channels(seqs))
    assert ch.tolist() == [6, 7, 8, 9, 10] and model.k in (3, 7)
    # every training window (stride 1, T-pose row dropped), scaled, by scipy's distances
    rows, futures = [], []
    for s in seqs:
        x = s[1:, ch]
        for t in range(3, len(x) - 25):
            rows.append(np.r_[x[t - 1] - x[t], x[t - 2] - x[t], x[t - 3] - x[t], x[t]])
            futures.append(x[t + 1:t + 26] - x[t])
    rows, futures = np.array(rows), np.array(futures)
    scale = rows.std(axis=0)
    seed = _corpus(n_seq=1, seed=9)[0][20:70]
    xs = seed[:, ch]
    q = np.r_[xs[-2] - xs[-1], xs[-3] - xs[-1], xs[-4] - xs[-1], xs[-1]]
    d = cdist(q[None] / scale, rows / scale)[0]
    nearest = np.argsort(d)[:model.k]
    out = model(seed, 25)
    np.testing.assert_allclose(out[:, ch], xs[-1] + futures[nearest].mean(axis=0), atol=1e-12)
    assert np.all(out[:, 11:] == seed[-1, 11:])


def test_neighbour_count_by_grouped_cv():
    # noise-free copies of one periodic motion: the single nearest window is exact, many blur it
    t = np.arange(200)
    seqs = []
    for phase in (0.0, 0.7, 1.4, 2.1):
        s = np.zeros((200, 117))
        s[:, 6], s[:, 7] = np.sin(t / 6 + phase), np.cos(t / 6 + phase)
        seqs.append(s)
    assert NearestNeighbours(neighbours=(1, 60), folds=4).fit(seqs).k == 1
    # more neighbours than windows are never chosen
    assert NearestNeighbours(neighbours=(1, 10 ** 6), folds=2).fit(seqs).k == 1


def test_neighbours_bad_input():
    with pytest.raises(ArkitValueError):
        NearestNeighbours(neighbours=(0,))
    with pytest.raises(ArkitValueError, match="fitted"):
        NearestNeighbours()(np.zeros((50, 117)), 25)
    with pytest.raises(InsufficientDataError):
        NearestNeighbours().fit([np.zeros((30, 117))] * 3)
    with pytest.raises(ShapeError):
        NearestNeighbours().fit([np.zeros((100, 5))] * 2)
    m = NearestNeighbours(frames=4, neighbours=(3,), folds=2).fit(_corpus())
    with pytest.raises(ShapeError):
        m(np.zeros((2, 117)), 25)
    with pytest.raises(ArkitValueError):
        m(np.zeros((50, 117)), 0)


def test_neighbour_count_minimises_the_grouped_cv_mean_norm():
    # brute force: sequences dealt round-robin into 2 folds, each predicted from the other's
    # windows (scaled by every training window's standard deviation), scored by the mean over
    # windows and steps of the Euclidean norm of the error
    seqs = _corpus(n_seq=4, seed=5)
    ks = (1, 3, 9)
    model = NearestNeighbours(frames=3, neighbours=ks, folds=2).fit(seqs)
    ch = np.flatnonzero(used_channels(seqs))
    rows, futs, group = [], [], []
    for g, s in enumerate(seqs):
        x = s[1:, ch]
        for t in range(2, len(x) - 25):
            rows.append(np.r_[x[t - 1] - x[t], x[t - 2] - x[t], x[t]])
            futs.append(x[t + 1:t + 26] - x[t])
            group.append(g % 2)
    rows, futs, group = np.array(rows) / np.array(rows).std(axis=0), np.array(futs), np.array(group)
    score = []
    for k in ks:
        total = 0.0
        for f in (0, 1):
            tr, va = group != f, group == f
            near = np.argsort(cdist(rows[va], rows[tr]), axis=1, kind="stable")[:, :k]
            total += np.linalg.norm(futs[tr][near].mean(axis=1) - futs[va], axis=2).sum()
        score.append(total)
    assert len(set(np.round(score, 9))) == 3 and model.k == ks[int(np.argmin(score))]


def test_forecast_windows_equals_one_call_per_window():
    seqs = _corpus()
    model = PerJointDirect(frames=(3, 6), folds=2).fit(seqs)
    s = seqs[2]
    last = np.array([5, 17, 90, 134])
    many = model.forecast_windows(s, last, 25)
    for row, t in zip(many, last):
        np.testing.assert_allclose(row, model(s[t - 5:t + 1], 25), atol=1e-12)
    np.testing.assert_allclose(model.forecast_windows(s, last, 4), many[:, :4])
    with pytest.raises(ArkitValueError):
        model.forecast_windows(s, np.array([4]), 25)      # a 6-frame window needs t >= 5
    with pytest.raises(ShapeError):
        model.forecast_windows(s[:, :100], last, 25)
    with pytest.raises(ArkitValueError, match="fitted first"):
        PerJointDirect().forecast_windows(s, last, 25)
