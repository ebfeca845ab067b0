"""No public entry point writes into the caller's data.

Under pandas 2.2 with numpy 2, ``np.array(series)`` can return a view of the Series (pandas ignores
numpy's ``copy=True``), so a routine that converts and then edits in place would damage the user's
frame. ``.ci/run`` runs the suite under pandas 2.2 as well, where this test has teeth.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import arkit
from arkit import datasets

WALK = datasets.load("cmu_02_01_right_side").iloc[:240, :3]


def _gappy():
    frame = WALK.copy()
    frame.iloc[120:150, 0] = np.nan
    return frame


CALLS = {
    "fit_ar": (lambda x: arkit.fit_ar(x.iloc[:, 0], method="burg", max_order=10), WALK.copy),
    "select_order": (lambda x: arkit.select_order(x, max_order=10), WALK.copy),
    "fit_var": (lambda x: arkit.fit_var(x, max_order=4), WALK.copy),
    "KalmanFilter.filter": (lambda x: arkit.KalmanFilter(arkit.fit_ar(WALK.iloc[:, 0], max_order=10).model)
                            .filter(x.iloc[:, 0]), _gappy),
    "predict_gaps": (lambda x: arkit.predict_gaps(x, max_order=10), _gappy),
    "predict_gaps offline": (lambda x: arkit.predict_gaps(x, causal=False, max_order=10), _gappy),
    "predict_gaps velocity": (lambda x: arkit.predict_gaps(x, on="velocity", max_order=10), _gappy),
    "predict_gaps_var": (lambda x: arkit.predict_gaps_var(x), _gappy),
    "predict_gaps_var offline": (lambda x: arkit.predict_gaps_var(x, causal=False), _gappy),
    "unwrap_angles": (lambda x: arkit.unwrap_angles(x), _gappy),
    "resample": (lambda x: arkit.resample(x, 30), WALK.copy),
}


@pytest.mark.parametrize("name", list(CALLS))
def test_the_callers_frame_is_left_as_it_was(name):
    call, make = CALLS[name]
    frame = make()
    before = frame.copy(deep=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # this test is about the input, not the warnings
        call(frame)
    assert frame.equals(before) and frame.index.equals(before.index)
