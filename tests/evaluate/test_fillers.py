"""The offline mode of occlusion_benchmark and the filler predictors."""

import pickle

import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitValueError, UnknownOptionError
from arkit.evaluate import Window, baselines, occlusion_benchmark
from arkit.evaluate.fillers import ARSmoother, Interpolation, VARSmoother, offline_fillers


def _walk(n=200):
    t = np.arange(n) / 30
    return pd.DataFrame({"arm": 20 * np.sin(2 * np.pi * t) + 5 * t, "leg": 30 * np.cos(2 * np.pi * t),
                         "hip": 10 * np.sin(2 * np.pi * t + 0.3)})


def test_offline_windows_see_the_frames_after_the_gap():
    seen = []

    def spy(w):
        seen.append((len(w.history), w.steps, None if w.after is None else len(w.after)))
        return baselines.zero_velocity(w.history[w.hidden].to_numpy(), w.steps), None

    kw = dict(gaps=(5, 10), seed_frames=40, step=50, predictors={"spy": spy}, n_boot=10)
    causal = occlusion_benchmark(_walk(), {"a": ["arm"]}, **kw)
    assert {a for *_, a in seen} == {None}
    seen.clear()
    offline = occlusion_benchmark(_walk(), {"a": ["arm"]}, history="seed", mode="offline", **kw)
    # the same windows; each gap length predicted separately; as many frames after as the seed
    cols = ["gap", "sequence", "group", "window", "start"]
    pd.testing.assert_frame_equal(causal.errors[cols], offline.errors[cols])
    assert sorted(seen) == sorted((40, g, min(40, 200 - s - g)) for s in (40, 90, 140, 190) for g in (5, 10))
    assert (causal.errors["after"] == 0).all()
    last = offline.errors.set_index(["start", "gap"])["after"]
    assert last[(190, 10)] == 0 and last[(190, 5)] == 5 and last[(40, 5)] == 40
    seen.clear()
    occlusion_benchmark(_walk(), {"a": ["arm"]}, history="all", mode="offline", **kw)
    assert (90, 5, 105) in seen  # everything before and after
    with pytest.raises(UnknownOptionError):
        occlusion_benchmark(_walk(), {"a": ["arm"]}, mode="smooth", predictors={"spy": spy})


def test_fillers_need_the_frames_after():
    f = _walk()
    w = Window(f.iloc[:50], ["arm"], f[["leg", "hip"]].iloc[50:60], 10)
    for filler in offline_fillers().values():
        with pytest.raises(ArkitValueError, match="after the gap"):
            filler(w)


def test_fillers_agree_with_the_functions_they_wrap_and_pickle():
    f = _walk()
    w = Window(f.iloc[:50], ["arm"], f[["leg", "hip"]].iloc[50:60], 10, f.iloc[60:])
    before, after = f[["arm"]].iloc[:50].to_numpy(), f[["arm"]].iloc[60:].to_numpy()
    np.testing.assert_array_equal(Interpolation("Akima")(w)[0], baselines.akima_fill(before, 10, after))
    np.testing.assert_array_equal(Interpolation("Butterworth spline", fps=30)(w)[0],
                                  baselines.butterworth_fill(before, 10, after, fps=30))
    pattern = baselines.pattern_fill(before, 10, after, donors_before=f[["leg", "hip"]].iloc[:50].to_numpy(),
                                     donors_gap=f[["leg", "hip"]].iloc[50:60].to_numpy(),
                                     donors_after=f[["leg", "hip"]].iloc[60:].to_numpy())
    np.testing.assert_array_equal(Interpolation("pattern fill")(w)[0], pattern)
    for filler in offline_fillers().values():
        mean, var = pickle.loads(pickle.dumps(filler))(w)
        assert mean.shape == (10, 1) and np.isfinite(mean).all()


def test_smoothers_fill_a_smooth_walk_better_than_a_straight_line():
    f = _walk(300)
    res = occlusion_benchmark(f, {"a": ["arm"]}, gaps=(15,), seed_frames=60, step=40, history="all",
                              mode="offline", n_boot=10,
                              predictors={"linear": Interpolation("linear"), "AR": ARSmoother(), "VAR": VARSmoother()})
    rmse = res.summary.set_index("predictor")["rmse"]
    assert rmse["VAR"] < 0.5 * rmse["linear"] and rmse["AR"] < rmse["linear"]
