import warnings

import numpy as np
import pandas as pd
import pytest

from arkit import predict_gaps, predict_gaps_var
from arkit.errors import ArkitValueError, GapWarning, ShortHistoryWarning
from arkit.gaps.guard import MIN_HISTORY, hold_and_widen, step_variance


def _short(n_hist=5, gap=10, seed=0):
    rng = np.random.default_rng(seed)
    y = np.r_[np.cumsum(rng.standard_normal(n_hist)), np.full(gap, np.nan)]
    return y


def test_five_frames_are_held_and_widened_with_a_warning():
    y = _short()
    with pytest.warns(ShortHistoryWarning, match=r"only 5 frames .* min_history=20"):
        gp = predict_gaps(y)
    d = np.diff(y[:5])
    np.testing.assert_allclose(gp.values[5:], y[4])
    np.testing.assert_allclose(gp.variance[5:], np.mean(d ** 2) * np.arange(1, 11))
    assert gp.mask[5:].all() and gp.models == {0: []}


def test_enough_history_fits_as_before_without_a_warning():
    rng = np.random.default_rng(1)
    y = np.r_[np.cumsum(rng.standard_normal(MIN_HISTORY)), np.full(5, np.nan)]
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShortHistoryWarning)
        gp = predict_gaps(y, order=1)
    assert len(gp.models[0]) == 1
    with pytest.warns(ShortHistoryWarning):
        predict_gaps(y, order=1, min_history=MIN_HISTORY + 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShortHistoryWarning)
        predict_gaps(_short(), min_history=5, order=1)  # the caller's own floor


def test_velocity_offline_and_frames():
    y = _short(8)
    frame = pd.DataFrame({"a": y, "b": y * 2})
    with pytest.warns(ShortHistoryWarning):
        gp = predict_gaps(frame, on="velocity")
    assert isinstance(gp.values, pd.DataFrame)
    np.testing.assert_allclose(gp.values["b"].iloc[8:], 2 * y[7])
    z = y.copy()
    z[10:] = 1.0  # frames after the gap: offline, the longest run is still short
    with pytest.warns(ShortHistoryWarning):
        gp = predict_gaps(z, causal=False)
    np.testing.assert_allclose(gp.values[8:10], y[7])


def test_one_frame_is_still_a_gap_warning():
    with pytest.warns(GapWarning):
        gp = predict_gaps(np.r_[1.0, np.nan, np.nan])
    assert np.isnan(gp.values[1:]).all()


def test_var_guard_falls_back_to_univariate_ar_then_to_hold():
    rng = np.random.default_rng(2)
    x = np.cumsum(rng.standard_normal((25, 3)), axis=0)
    x[20:, 0] = np.nan  # 20 complete frames: fewer than 10 k = 30, enough for an AR
    with pytest.warns(ShortHistoryWarning, match="min_history=30.*its own AR"):
        gp = predict_gaps_var(x)
    ref = predict_gaps(x[:, 0], method="burg")
    np.testing.assert_allclose(gp.values[20:, 0], ref.values[20:])
    np.testing.assert_allclose(gp.variance[20:, 0], ref.variance[20:])
    assert gp.mask[20:, 0].all() and not gp.mask[:, 1:].any() and len(gp.models[0]) == 1
    x = x[5:]  # 15 complete frames: below the univariate floor too
    with pytest.warns(ShortHistoryWarning, match="min_history=30.*hold and widen"):
        gp = predict_gaps_var(x)
    np.testing.assert_allclose(gp.values[15:, 0], x[14, 0])
    np.testing.assert_allclose(gp.variance[15:, 0], step_variance(x[:15, 0]) * np.arange(1, 6))
    np.testing.assert_array_equal(gp.values[15:, 1:], x[15:, 1:])
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShortHistoryWarning)
        predict_gaps_var(x, min_history=15, order=1)


def test_helpers_and_bad_input():
    m, v = hold_and_widen(2.0, 0.25, 4)
    assert m.tolist() == [2.0] * 4 and v.tolist() == [0.25, 0.5, 0.75, 1.0]
    assert np.isnan(step_variance([1.0]))
    with pytest.raises(ArkitValueError):
        predict_gaps(_short(), min_history=0)
