from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from arkit import datasets
from arkit.errors import ArkitValueError, DataFormatError, ShapeError
from arkit.evaluate.cmu_mocap import (HORIZONS_MS, ARSeed, PopulationDirect, action_of, cmu_benchmark, cmu_table,
                                      euler_error, expmap_to_euler, load_cmu_sequence, protocol_windows,
                                      used_channels, zero_velocity)

# ../shared beside the repository (CI's clone), or beside the folder of worktrees (development)
_REPO = Path(__file__).resolve().parents[2]
SHARED = next((p for p in (_REPO.parent / "shared", _REPO.parent.parent / "shared") if p.is_dir()),
              _REPO.parent / "shared") / "datasets" / "mocap" / "cmu_expmap" / "train"


def test_euler_matches_scipy():
    # the protocol's angles are the negated intrinsic X-Y-Z angles of R = exp([r]x)
    r = Rotation.random(200, random_state=1).as_rotvec()
    expected = -Rotation.from_rotvec(r).as_euler("XYZ")
    # up to the protocol's float32-eps guard in r / (theta + eps), about 1e-7 relative
    np.testing.assert_allclose(expmap_to_euler(r), expected, atol=1e-5)


def test_euler_gimbal_lock_and_zero():
    np.testing.assert_allclose(expmap_to_euler(np.zeros(3)), 0.0, atol=1e-12)
    e = expmap_to_euler(np.array([0.0, np.pi / 2, 0.0]))  # R[0, 2] = 1 up to rounding
    R = Rotation.from_rotvec([0.0, np.pi / 2, 0.0]).as_matrix()
    # asin is ill-conditioned at the lock: the eps guard moves R[0, 2] by 1e-7, the angle by 4e-4
    assert abs(e[1] + np.pi / 2) < 1e-3 and np.isfinite(e).all() and abs(R[0, 2] - 1) < 1e-12
    with pytest.raises(ShapeError):
        expmap_to_euler(np.zeros(4))


def test_windows_are_the_fixed_seed_draws():
    rng = np.random.RandomState(1234567890)
    expected = [rng.randint(0, 300 - 75) for _ in range(8)]
    assert protocol_windows(300).tolist() == expected
    assert protocol_windows(300).tolist() == expected  # a fresh generator per sequence
    with pytest.raises(ArkitValueError):
        protocol_windows(75)


def test_error_ignores_the_root_and_unused_channels():
    rng = np.random.default_rng(0)
    truth = 0.3 * rng.standard_normal((3, 117))
    pred = truth.copy()
    pred[:, :6] += 5.0            # root: ignored
    pred[:, 9] += 1.0             # an unused channel: copied from the truth
    used = np.ones(117, bool)
    used[9] = False
    np.testing.assert_allclose(euler_error(pred, truth, used), 0.0, atol=1e-12)
    pred[:, 12] += 0.01
    got = euler_error(pred, truth, used)
    sh = (3, 39, 3)
    p, t = pred.copy(), truth.copy()
    p[:, :6] = t[:, :6] = 0
    p[:, 9] = t[:, 9]
    ref = -Rotation.from_rotvec(p.reshape(-1, 3)).as_euler("XYZ") + Rotation.from_rotvec(t.reshape(-1, 3)).as_euler("XYZ")
    np.testing.assert_allclose(got, np.linalg.norm(ref.reshape(sh).reshape(3, 117), axis=1), atol=1e-5)
    with pytest.raises(ShapeError):
        euler_error(pred[:, :10], truth[:, :10])


class _Recorder:
    """Records what fit() saw, and holds the last frame."""

    def __init__(self, log):
        self.log = log

    def fit(self, sequences):
        self.log.append([s.copy() for s in sequences])
        return zero_velocity


def test_leave_one_sequence_out_never_fits_on_the_predicted_sequence():
    rng = np.random.default_rng(1)
    seqs = {f"run_{i}": np.cumsum(0.01 * rng.standard_normal((100 + 10 * i, 117)), axis=0) for i in (1, 2, 3)}
    log = []
    e = cmu_benchmark(seqs, {"rec": _Recorder(log), "hold": zero_velocity})
    assert len(log) == 3
    for name, seen in zip(seqs, log):
        assert len(seen) == 2 and not any(s.shape == seqs[name].shape and np.all(s == seqs[name]) for s in seen)
    a = e[e.predictor == "rec"].error.to_numpy()
    np.testing.assert_array_equal(a, e[e.predictor == "hold"].error.to_numpy())
    assert set(e.horizon_ms) == set(HORIZONS_MS) and set(e.action) == {"run"}
    tab = cmu_table(e)
    assert ("hold", "average") in tab.index


def test_bad_predictor_output_is_an_error():
    seqs = {f"a_{i}": np.zeros((100, 117)) for i in (1, 2)}
    with pytest.raises(ArkitValueError, match="bad"):
        cmu_benchmark(seqs, {"bad": lambda s, k: np.full((k, 117), np.nan)})
    with pytest.raises(ShapeError):
        cmu_benchmark({"a_1": np.zeros((100, 3)), "a_2": np.zeros((100, 3))}, {"h": zero_velocity})


def test_load_and_action(tmp_path):
    seq = load_cmu_sequence(datasets.path("cmu_expmap_walking_1"))
    raw = np.loadtxt(datasets.path("cmu_expmap_walking_1"), delimiter=",")
    np.testing.assert_array_equal(seq, raw[::2])
    assert action_of("directing_traffic_1.txt") == "directing_traffic"
    bad = tmp_path / "x.txt"
    bad.write_text("1,2,3\n")
    with pytest.raises(DataFormatError):
        load_cmu_sequence(bad)


def test_ar_seed_iterates_the_fitted_recursion():
    t = np.arange(75)
    seq = np.zeros((75, 117))
    seq[:, 7] = np.sin(2 * np.pi * t / 23)
    out = ARSeed("lsq")(seq[:50], 25)
    np.testing.assert_allclose(out[:, 7], seq[50:, 7], atol=1e-6)
    assert np.all(out[:, 8] == 0)


@pytest.mark.skipif(not SHARED.is_dir(), reason="the CMU training files are in ../shared only")
def test_population_model_beats_zero_velocity_on_held_out_walks():
    seqs = {p.stem: load_cmu_sequence(p) for p in sorted(SHARED.glob("walking_*.txt"))}
    seqs.update({p.stem: load_cmu_sequence(p) for p in sorted(SHARED.glob("running_*.txt"))})
    e = cmu_benchmark(seqs, {"zv": zero_velocity, "pop": PopulationDirect(lags=(2,))}, held_out=["walking_2"])
    m = e.groupby(["predictor", "horizon_ms"]).error.mean().unstack()
    assert (m.loc["pop", [160, 320, 400]] < m.loc["zv", [160, 320, 400]]).all()
    assert used_channels(list(seqs.values())).sum() > 50
