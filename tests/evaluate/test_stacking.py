import pickle

import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitTypeError, ArkitValueError, InsufficientDataError
from arkit.evaluate import Window
from arkit.evaluate.calibration import HistoryCalibrated, pseudo_windows
from arkit.evaluate.stacking import Stacked


class Offset:
    """Continues the straight line of the hidden channel exactly, plus ``offset``; variance ``var``."""

    def __init__(self, offset, var=1.0):
        self.offset, self.var = offset, var

    def __call__(self, w):
        y = w.history[w.hidden].to_numpy()
        slope = y[-1] - y[-2]
        steps = np.arange(1, w.steps + 1)[:, None]
        mean = y[-1] + slope * steps + self.offset
        return mean, None if self.var is None else np.full_like(mean, self.var)


class Fails:
    def __call__(self, w):
        raise InsufficientDataError("never fits")


def _line_window(n=60, steps=30):
    t = np.arange(n + steps, dtype=float)
    frame = pd.DataFrame({"a": 2.0 * t, "b": -t})
    return Window(frame.iloc[:n], ["a"], frame[["b"]].iloc[n:], steps), 2.0 * t[n:]


def test_pseudo_windows_never_see_their_truth():
    w, _ = _line_window(90, 30)
    cuts = pseudo_windows(w, 3)
    assert [(len(p.history), p.steps) for p, _ in cuts] == [(60, 30)]  # 90 // 3 = 30; 30 < 45 stops
    w, _ = _line_window(120, 10)
    cuts = pseudo_windows(w, 3, length=10)
    assert [len(p.history) for p, _ in cuts] == [110, 100, 90]
    assert [p.steps for p, _ in pseudo_windows(w, 3)] == [30, 30]  # the length is not the gap's
    for p, truth in cuts:
        o = len(p.history)
        np.testing.assert_array_equal(truth[:, 0], w.history["a"].to_numpy()[o:o + p.steps])
        assert p.visible.index[0] == w.history.index[o]


def test_history_factor_is_the_mean_squared_standardised_error():
    w, truth = _line_window()
    mean, var = HistoryCalibrated(Offset(2.0, var=0.5))(w)
    np.testing.assert_allclose(mean[:, 0], truth + 2.0)
    np.testing.assert_allclose(var, 0.5 * (2.0 ** 2 / 0.5))   # z^2 = 4 / 0.5 = 8 on the pseudo-gap
    assert HistoryCalibrated(Offset(0.0, var=None))(w)[1] is None
    assert HistoryCalibrated(Fails()).factor(w) == 1.0  # a pseudo-gap that cannot be fitted is skipped
    with pytest.raises(InsufficientDataError):
        HistoryCalibrated(Fails())(w)
    with pytest.raises(ArkitTypeError):
        HistoryCalibrated(3)


def test_stack_weights_and_variance_are_exact_on_known_errors():
    w, truth = _line_window()
    s = Stacked({"one": Offset(1.0), "two": Offset(2.0), "none": Offset(3.0, var=None)})
    # pseudo-gap MSEs 1, 4, 9: inverse-MSE weights 36/49, 9/49, 4/49
    wt = s.weights(w)
    np.testing.assert_allclose([wt["one"], wt["two"], wt["none"]], np.array([36, 9, 4]) / 49)
    mean, var = s(w)
    np.testing.assert_allclose(mean[:, 0], truth + (36 * 1 + 9 * 2 + 4 * 3) / 49)
    # each variance rescaled by its own pseudo z^2 (1, 4; the variance-less one: its MSE, 9)
    np.testing.assert_allclose(var, (36 * 1 + 9 * 4 + 4 * 9) / 49)
    assert pickle.loads(pickle.dumps(s)).weights(w) == wt


def test_stack_skips_failing_pseudo_gaps_and_validates():
    w, truth = _line_window()
    s = Stacked({"one": Offset(1.0), "fails": Fails()})
    assert s.weights(w) == {"one": 0.5, "fails": 0.5}  # no pseudo-gap scored: equal weights
    with pytest.raises(ArkitValueError):
        Stacked({})
    with pytest.raises(ArkitTypeError):
        Stacked({"x": 1})
