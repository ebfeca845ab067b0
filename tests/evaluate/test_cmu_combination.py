from math import comb

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from arkit.errors import ArkitTypeError, ArkitValueError, InsufficientDataError, ShapeError
from arkit.evaluate.cmu_combination import HorizonWeighted, simplex_grid
from arkit.evaluate.cmu_mocap import protocol_windows, used_channels, zero_velocity


def _walks(n_seq=3, n=130, seed=0):
    """Random walks with a drift on a few joints (channels 6-14), the rest constant."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_seq):
        s = np.zeros((n, 117))
        s[:, 6:15] = np.cumsum(0.01 + 0.02 * rng.standard_normal((n, 9)), axis=0)
        out.append(s)
    return out


def _velocity(seed, steps):
    return seed[-1] + (seed[-1] - seed[-2]) * np.arange(1, steps + 1)[:, None]


class _Mean:
    """A learned member: the last frame plus the mean step of the training sequences."""

    def __init__(self, drift=None):
        self.drift = drift

    def fit(self, seqs):
        return _Mean(np.mean(np.concatenate([np.diff(s, axis=0) for s in seqs]), axis=0))

    def __call__(self, seed, steps):
        return seed[-1] + self.drift * np.arange(1, steps + 1)[:, None]


def _scipy_error(pred, truth, unused):
    """The protocol's error at one frame, written independently with scipy's Euler angles."""
    pred = pred.copy()
    pred[unused] = truth[unused]
    pred[:6] = 0.0
    truth = truth.copy()
    truth[:6] = 0.0
    e = [-Rotation.from_rotvec(x.reshape(39, 3)).as_euler("XYZ") for x in (pred, truth)]
    return np.linalg.norm(e[0] - e[1])


def test_simplex_grid():
    g = simplex_grid(3, 0.25)
    assert len(g) == comb(4 + 2, 2) and np.allclose(g.sum(axis=1), 1.0) and g.min() >= 0
    assert len({tuple(r) for r in g}) == len(g)
    for bad in (0.3, 0.0, -0.5, 2.0):
        with pytest.raises(ArkitValueError):
            simplex_grid(2, bad)


def test_weights_are_the_argmin_of_the_protocol_loss_on_out_of_fold_forecasts():
    seqs = _walks()
    members = {"hold": zero_velocity, "velocity": _velocity, "mean": _Mean()}
    model = HorizonWeighted(members, step=0.25, folds=3).fit(seqs)
    # the reference: every fold's members refitted by hand, the grid scored with scipy's Euler angles
    grid = [(a, b, 1 - a - b) for a in np.arange(0, 1.01, 0.25) for b in np.arange(0, 1.01, 0.25) if a + b <= 1]
    loss = np.zeros((25, len(grid)))
    for f in range(3):
        train = [s for k, s in enumerate(seqs) if k != f]
        fitted = [zero_velocity, _velocity, _Mean().fit(train)]
        unused = ~used_channels(train)
        s = seqs[f]
        for i in protocol_windows(len(s)):
            preds = [m(s[i:i + 50], 25) for m in fitted]
            for h in range(25):
                for g, w in enumerate(grid):
                    p = sum(c * q[h] for c, q in zip(w, preds))
                    loss[h, g] += _scipy_error(p, s[i + 50 + h], unused)
    expected = np.array([grid[g] for g in loss.argmin(axis=1)])
    np.testing.assert_allclose(model.weights, expected, atol=1e-12)
    # the forecast is that combination of the members fitted on all sequences
    seed = seqs[1][30:80]
    full = [zero_velocity(seed, 25), _velocity(seed, 25), _Mean().fit(seqs)(seed, 25)]
    ref = sum(model.weights[:, [m]] * q for m, q in enumerate(full))
    np.testing.assert_allclose(model(seed, 25), ref, atol=1e-12)
    np.testing.assert_allclose(model(seed, 5), ref[:5], atol=1e-12)


def test_no_member_predicts_a_sequence_it_was_fitted_on():
    seqs = _walks(n_seq=4)
    for k, s in enumerate(seqs):
        s[:, 20] = k + 1e-3 * np.arange(len(s))        # channel 20 names the sequence
    calls, predicted = [], []

    class Checked:
        def __init__(self, seen=frozenset()):
            self.seen = seen

        def fit(self, train):
            seen = frozenset(int(np.floor(s[0, 20])) for s in train)
            calls.append(sorted(seen))
            return Checked(seen)

        def __call__(self, seed, steps):
            k = int(np.floor(seed[0, 20]))
            assert k not in self.seen
            predicted.append(k)
            return zero_velocity(seed, steps)

    HorizonWeighted({"a": Checked(), "b": zero_velocity}, step=0.5, folds=2).fit(seqs)
    assert calls == [[1, 3], [0, 2], [0, 1, 2, 3]]      # two inner folds, then all four
    assert sorted(set(predicted)) == [0, 1, 2, 3] and len(predicted) == 4 * 8


def test_bad_input():
    seqs = _walks()
    with pytest.raises(ArkitTypeError):
        HorizonWeighted({})
    with pytest.raises(ArkitTypeError):
        HorizonWeighted({"a": 3})
    with pytest.raises(ArkitValueError):
        HorizonWeighted({"a": zero_velocity}, step=0.3)
    with pytest.raises(ArkitValueError):
        HorizonWeighted({"a": zero_velocity}, folds=1)
    model = HorizonWeighted({"a": zero_velocity, "b": _velocity}, step=0.5, folds=2)
    with pytest.raises(ArkitValueError, match="fitted first"):
        model(seqs[0][:50], 25)
    with pytest.raises(InsufficientDataError):
        model.fit(seqs[:1])
    with pytest.raises(ShapeError):
        model.fit([s[:, :100] for s in seqs])
    with pytest.raises(ArkitValueError, match="non-finite"):
        HorizonWeighted({"a": zero_velocity, "nan": lambda s, n: np.full((n, 117), np.nan)}, folds=2).fit(seqs)
    fitted = model.fit(seqs)
    with pytest.raises(ArkitValueError, match="steps"):
        fitted(seqs[0][:50], 26)
