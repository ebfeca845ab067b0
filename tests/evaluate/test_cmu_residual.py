import numpy as np
import pytest
from scipy.spatial.distance import cdist

from arkit.errors import ArkitTypeError, ArkitValueError, InsufficientDataError, ShapeError
from arkit.evaluate.cmu_mocap import used_channels, zero_velocity
from arkit.evaluate.cmu_residual import ResidualNeighbours


def _corpus(n_seq=3, n=140, seed=0, noise=0.01):
    """Noisy oscillations with random phases on channels 6-10, the rest constant."""
    rng = np.random.default_rng(seed)
    t = np.arange(n)
    out = []
    for _ in range(n_seq):
        s = np.zeros((n, 117))
        for c, period in zip(range(6, 11), (5.0, 7.0, 9.0, 6.0, 11.0)):
            s[:, c] = 0.5 * np.sin(t / period + rng.uniform(0, 6)) + noise * rng.standard_normal(n)
        out.append(s)
    return out


class _Shrunk:
    """A learned base: the last frame plus a fraction of the last step, the fraction the
    training sequences' mean lag-1 autocorrelation of the steps (any fit that depends on the data)."""

    def __init__(self, a=None):
        self.a = a

    def fit(self, seqs):
        d = np.concatenate([np.diff(s[:, 6:11], axis=0) for s in seqs])
        return _Shrunk(float(np.mean(d[1:] * d[:-1]) / np.mean(d * d)))

    def __call__(self, seed, steps):
        return seed[-1] + self.a * (seed[-1] - seed[-2]) * np.arange(1, steps + 1)[:, None]


def test_forecast_is_the_base_plus_the_nearest_windows_out_of_fold_error():
    seqs = _corpus()
    model = ResidualNeighbours(_Shrunk(), frames=4, neighbours=(3,), folds=3, seed_frames=20).fit(seqs)
    # the reference, written out: each sequence's windows predicted by the base fitted on the others
    ch = np.flatnonzero(used_channels(seqs))
    feats, errs = [], []
    for f, s in enumerate(seqs):
        base = _Shrunk().fit([q for k, q in enumerate(seqs) if k != f])
        x = s[1:]
        for t in range(19, len(x) - 25):
            feats.append(np.r_[np.concatenate([x[t - lag, ch] - x[t, ch] for lag in range(1, 4)]), x[t, ch]])
            errs.append((x[t + 1:t + 26] - base(x[t - 19:t + 1], 25))[:, ch])
    feats, errs = np.array(feats), np.array(errs)
    scale = feats.std(axis=0)
    seed = _corpus(n_seq=1, seed=5)[0][:50]
    q = np.r_[np.concatenate([seed[-1 - lag, ch] - seed[-1, ch] for lag in range(1, 4)]), seed[-1, ch]]
    near = np.argsort(cdist(q[None] / scale, feats / scale)[0])[:3]
    expected = _Shrunk().fit(seqs)(seed, 25)
    expected[:, ch] += errs[near].mean(axis=0)
    np.testing.assert_allclose(model(seed, 25), expected, atol=1e-10)
    np.testing.assert_allclose(model(seed, 7), expected[:7], atol=1e-10)
    assert len(model.F) == len(feats) and model.k == 3


def test_k_by_cross_validation():
    # deterministic oscillations: the one nearest window is right; pure noise: average many
    t = np.arange(300)
    circles = []
    for phase in (0.0, 0.3, 0.6):
        s = np.zeros((300, 117))
        s[:, 6], s[:, 9] = np.sin(t / 7 + phase), np.cos(t / 7 + phase)
        circles.append(s)
    assert ResidualNeighbours(zero_velocity, neighbours=(1, 40), folds=3).fit(circles).k == 1
    rng = np.random.default_rng(2)
    noise = [np.r_[np.zeros((1, 117)), np.c_[np.zeros((299, 6)), 0.1 * rng.standard_normal((299, 5)),
                                              np.zeros((299, 106))]] for _ in range(3)]
    assert ResidualNeighbours(zero_velocity, neighbours=(1, 40), folds=3).fit(noise).k == 40


def test_bank_errors_are_out_of_fold():
    seqs = _corpus(n_seq=4)
    for k, s in enumerate(seqs):
        s[:, 20] = k + 1e-3 * np.arange(len(s))        # channel 20 names the sequence
    calls = []

    class Checked:
        def __init__(self, seen=frozenset()):
            self.seen = seen

        def fit(self, train):
            seen = frozenset(int(np.floor(s[1, 20])) for s in train)
            calls.append(sorted(seen))
            return Checked(seen)

        def __call__(self, seed, steps):
            assert int(np.floor(seed[0, 20])) not in self.seen
            return zero_velocity(seed, steps)

    ResidualNeighbours(Checked(), folds=2, neighbours=(2,)).fit(seqs)
    assert calls == [[1, 3], [0, 2], [0, 1, 2, 3]]


def test_bad_input():
    seqs = _corpus()
    with pytest.raises(ArkitTypeError):
        ResidualNeighbours(base=3)
    for kw in ({"frames": 0}, {"neighbours": ()}, {"neighbours": (0,)}, {"folds": 1}, {"frames": 60}):
        with pytest.raises(ArkitValueError):
            ResidualNeighbours(zero_velocity, **kw)
    model = ResidualNeighbours(zero_velocity, folds=2, neighbours=(2,))
    with pytest.raises(ArkitValueError, match="fitted first"):
        model(seqs[0][:50], 25)
    with pytest.raises(InsufficientDataError):
        model.fit([s[:40] for s in seqs])
    with pytest.raises(ShapeError):
        model.fit([s[:, :116] for s in seqs])
    with pytest.raises(ArkitValueError, match="non-finite"):
        ResidualNeighbours(lambda s, n: np.full((n, 117), np.nan), folds=2).fit(seqs)
    fitted = model.fit(seqs)
    with pytest.raises(ShapeError):
        fitted(seqs[0][:50, :100], 25)
    with pytest.raises(ArkitValueError, match="steps"):
        fitted(seqs[0][:50], 0)
