import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitTypeError, InsufficientDataError, ShapeError
from arkit.evaluate import baselines, occlusion_benchmark


def _ramp(n=120, slope=0.5):
    t = np.arange(n, dtype=float)
    return pd.DataFrame({"a": slope * t, "b": -slope * t + 3, "c": np.sin(t / 5)})


PREDICTORS = {
    "zero velocity": lambda w: (baselines.zero_velocity(w.history[w.hidden].to_numpy(), w.steps), None),
    "constant velocity": lambda w: (baselines.constant_velocity(w.history[w.hidden].to_numpy(), w.steps), None),
}


def test_errors_on_a_ramp_match_theory():
    res = occlusion_benchmark([_ramp()], {"ab": ["a", "b"]}, gaps=(10,), seed_frames=20, step=10,
                              predictors=PREDICTORS, n_boot=50)
    err = res.errors.set_index("predictor")
    assert np.allclose(err.loc["constant velocity", "rmse"], 0.0, atol=1e-12)
    i = np.arange(1, 11)
    expected = 0.5 * np.sqrt(np.mean(i**2))  # zero velocity lags by slope * i
    np.testing.assert_allclose(err.loc["zero velocity", "rmse"], expected, rtol=1e-12)
    np.testing.assert_allclose(err.loc["zero velocity", "end_error"], 0.5 * 10, rtol=1e-12)
    # windows start at 20, 30, ..., 110: the last one ends at frame 119
    assert sorted(err.loc["zero velocity", "start"]) == list(range(20, 111, 10))


def test_summary_pools_mse_and_brackets_it():
    t = np.arange(300) / 30
    rng = np.random.default_rng(0)
    frame = pd.DataFrame({"a": 20 * np.sin(2 * np.pi * t) + rng.standard_normal(300), "b": np.cos(t)})
    res = occlusion_benchmark([frame, frame.iloc[::-1].reset_index(drop=True)], [["a"]], gaps=(6, 15),
                              predictors=PREDICTORS, n_boot=200)
    s = res.summary.set_index(["predictor", "gap"])
    for (pname, gap), row in s.iterrows():
        part = res.errors[(res.errors.predictor == pname) & (res.errors.gap == gap)]
        assert row["rmse"] == pytest.approx(np.sqrt(part["mse"].mean()))
        assert row["rmse_lo"] <= row["rmse"] <= row["rmse_hi"]
        assert row["windows"] == len(part)
    assert set(res.errors["sequence"]) == {"seq0", "seq1"}


def test_history_all_gives_predictors_every_frame_before_the_gap():
    seen = []

    def spy(w):
        seen.append(len(w.history))
        assert list(w.visible.columns) == ["b", "c"] and len(w.visible) == w.steps
        return baselines.zero_velocity(w.history[w.hidden].to_numpy(), w.steps), None

    occlusion_benchmark(_ramp(), {"a": ["a"]}, gaps=(5,), seed_frames=20, step=30, history="all",
                        predictors={"spy": spy}, n_boot=10)
    assert seen == [20, 50, 80, 110]


def test_bad_input():
    with pytest.raises(ShapeError, match="has none of its channels"):
        occlusion_benchmark(_ramp(), {"x": ["nope"]}, predictors=PREDICTORS)
    with pytest.raises(ArkitTypeError):
        occlusion_benchmark([np.zeros((10, 2))], {"a": ["a"]}, predictors=PREDICTORS)
    with pytest.raises(InsufficientDataError, match="no window"):
        occlusion_benchmark(_ramp(30), {"a": ["a"]}, gaps=(15,), seed_frames=20, predictors=PREDICTORS)


def test_default_predictors_run():
    res = occlusion_benchmark(_ramp(), {"a": ["a"]}, gaps=(5,), seed_frames=20, step=40, n_boot=10)
    assert {"zero velocity", "constant velocity", "damped velocity"} <= set(res.summary["predictor"])
