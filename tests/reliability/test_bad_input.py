"""The bad-input battery (issue 7): every public function and CLI subcommand, table-driven.

Each case must raise an arkit error (an ``ArkitError`` that is also a ``ValueError`` or
``TypeError``) of the expected type, whose message names the argument and the problem. No
internal error (IndexError, LinAlgError, ZeroDivisionError, KeyError, AttributeError...)
may leak, and nothing may hang (the watchdog in conftest.py). The table is in _battery.py.
"""

import warnings

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

from _battery import build  # noqa: E402
from _watchdog import watchdog  # noqa: E402, F401 (autouse)

from arkit import ARModel, datasets, fit_ar, fit_var, select_order  # noqa: E402
from arkit.errors import ArkitError  # noqa: E402


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    return {c.id: c for c in build(tmp_path_factory.mktemp("battery"))}


def _ids():
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        ids = [c.id for c in build(Path(tmp))]
    assert len(ids) == len(set(ids)), "battery case ids must be unique"
    return ids


CASE_IDS = _ids()


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_bad_input_raises_a_named_arkit_error(case_id, cases):
    case = cases[case_id]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a warning before the error is not what is tested here
        with pytest.raises(ArkitError) as info:
            case.call()
    err = info.value
    assert isinstance(err, case.expect), f"{type(err).__name__}: {err}"
    assert isinstance(err, (ValueError, TypeError))
    message = str(err).lower()
    missing = [w for w in case.words if w.lower() not in message]
    assert not missing, f"message lacks {missing}: {err}"


def test_the_battery_covers_every_kind_the_issue_names():
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        kinds = {c.kind for c in build(Path(tmp))}
    wanted = {"nan", "inf", "empty", "length-1", "2-D", "object dtype", "str dtype", "complex", "unsorted index",
              "duplicated index", "non-uniform index", "negative order", "non-integer order", "integral float order",
              "order too large", "unknown option", "unstable model"}
    assert wanted <= kinds, sorted(wanted - kinds)


# ------------------------------------------------------------------------------------------
# the valid edges next to the bad inputs: they must work, and give no NaN


def _no_nan(value, where="result"):
    """Walk a result (dataclasses, frames, arrays, floats) and fail on any NaN."""
    import dataclasses

    if dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            if not f.name.startswith("_"):
                _no_nan(getattr(value, f.name), f"{where}.{f.name}")
    elif isinstance(value, (pd.DataFrame, pd.Series)):
        arr = value.select_dtypes("number").to_numpy() if isinstance(value, pd.DataFrame) else value.to_numpy()
        if arr.dtype.kind in "fc":
            assert not np.isnan(arr).any(), f"{where} has NaN"
    elif isinstance(value, np.ndarray) and value.dtype.kind in "fc":
        assert not np.isnan(value).any(), f"{where} has NaN"
    elif isinstance(value, float):
        assert not np.isnan(value), f"{where} is NaN"


Y = ARModel([0.6, -0.2], 1.0).simulate(200, seed=0)
VALID_EDGES = {
    "fit_ar order 0": lambda: fit_ar(Y, order=0),
    "fit_ar max_order 0": lambda: fit_ar(Y, max_order=0),
    "fit_ar on 2 samples": lambda: fit_ar([0.0, 1.0]),
    "fit_ar on 3 samples, lsq order 1": lambda: fit_ar([0.0, 1.0, 3.0], order=1, method="lsq"),
    "fit_ar order n - 1 (burg)": lambda: fit_ar(Y, order=199),
    "fit_ar order n - 1 (levinson)": lambda: fit_ar(Y, order=199, method="levinson"),
    "fit_ar lsq order (n - 1) / 2": lambda: fit_ar(Y, order=99, method="lsq"),
    "fit_ar on a numpy int order": lambda: fit_ar(Y, order=np.int64(2)),
    "fit_ar on a list": lambda: fit_ar(list(Y)),
    "fit_ar on a one-column DataFrame": lambda: fit_ar(pd.DataFrame({"a": Y})),
    "fit_ar on a string-indexed Series": lambda: fit_ar(pd.Series(Y, index=[f"t{i}" for i in range(200)])),
    "fit_ar on 1e-150 * y": lambda: fit_ar(Y * 1e-150),
    "fit_ar on 1e150 * y": lambda: fit_ar(Y * 1e150),
    "select_order on 3 samples": lambda: select_order([0.0, 1.0, 3.0]),
    "fit_var order 0": lambda: fit_var(np.c_[Y, Y[::-1]], order=0),
    "fit_var one channel": lambda: fit_var(Y),
    "fit_var on 1e-150 and 1e150 channels": lambda: fit_var(np.c_[Y * 1e-150, Y[::-1] * 1e150]),
    "ARModel AR(0)": lambda: ARModel([], 2.0).acov(3),
    "ARModel AR(0) simulate": lambda: ARModel([], 2.0).simulate(5, seed=0),
    "ARModel near unit root acov": lambda: ARModel([0.9999], 1.0).acov(5),
    "ARModel random walk simulate": lambda: ARModel([1.0], 1.0).simulate(1000, seed=0),
    "datasets.load with reader options": lambda: datasets.load("cmu_expmap_running_1", drop_tpose=True),
    "KalmanFilter on one sample": lambda: _kalman().filter([1.0]).forecast(3),
    "KalmanFilter on a series starting with NaN": lambda: _kalman().filter([np.nan, np.nan, 1.0, 2.0]).smooth(),
    "KalmanFilter, R > 0, on a constant series": lambda: _kalman(0.5).filter(np.ones(50)).forecast(5),
    "KalmanFilter on 1e-200 * y": lambda: _kalman().filter(Y * 1e-200).forecast(2),
    "predict_gaps without gaps": lambda: _gaps(Y),
    "predict_gaps with a leading gap, smoothed": lambda: _gaps(np.r_[np.full(5, np.nan), Y], causal=False),
    "predict_gaps on velocities": lambda: _gaps(np.r_[Y[:100], np.full(10, np.nan), Y[100:]], on="velocity"),
}


def _kalman(obs_var=0.0):
    from arkit import KalmanFilter

    return KalmanFilter(ARModel([0.6, -0.2], 1.0, mean=3.0).to_statespace(obs_var))


def _gaps(y, **kw):
    from arkit import predict_gaps

    out = predict_gaps(y, **kw)
    return out.values[np.asarray(out.mask)] if np.asarray(out.mask).any() else out.variance


@pytest.mark.parametrize("name", sorted(VALID_EDGES))
def test_valid_edges_work_and_give_no_nan(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = VALID_EDGES[name]()
    _no_nan(result)
