"""The battery's second round (issue 14): the families a second, independent battery found.

Each family is run on every public entry point it applies to, as :class:`_battery.Case` rows
(counted by kind in docs/reliability.md):

- ``pandas dtype``: nullable columns with ``pd.NA`` are numbers (a missing value where the
  entry point needs complete data: ``NonFiniteError``), text of every kind is refused with the
  ``pd.to_numeric`` hint, categoricals are refused;
- ``period index``: a PeriodIndex gets the sorted / unique / uniform checks;
- ``duplicated columns``: refused, naming the column;
- ``float max``: data near the float maximum are refused with their real magnitude;
- ``huge order``: ``ARModel`` beyond ``MAX_ORDER``;
- ``extreme alpha``: an alpha whose normal quantile is not finite;
- ``malformed size``: ``render_motion``'s and ``render_pose``'s ``size``;
- ``unknown channel``: every place a channel is named suggests close matches;
- ``existing output``: ``write_angles`` refuses to overwrite.

The crossed generator (_pandas_inputs.py) and the property (test_pandas_properties.py) cover
the same rules over every combination; these rows pin one named case each.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from _battery import WALK, Y, Y2, ZV, Case, E
from arkit import ARModel, KalmanFilter, fit_ar, fit_var, predict_gaps, predict_gaps_var, select_order
from arkit.batch import fit_many
from arkit.evaluate import occlusion_benchmark
from arkit.io import resample, resolve_channel, unwrap_angles, write_angles

_KF = KalmanFilter(ARModel([0.5], 1.0).to_statespace(obs_var=0.1))


def _frame_entry_points(tmp):
    """(name, call(frame), argument name, needs complete data) for every entry point taking a frame."""
    return [
        ("fit_ar", lambda f: fit_ar(f.iloc[:, 0]), "y", True),
        ("select_order", lambda f: select_order(f), "y", True),
        ("fit_var", lambda f: fit_var(f, order=1), "frame", True),
        ("KalmanFilter.filter", lambda f: _KF.filter(f.iloc[:, 0]), "y", False),
        ("predict_gaps", lambda f: predict_gaps(f, max_order=4), "frame", False),
        ("predict_gaps_var", lambda f: predict_gaps_var(f, order=1), "frame", False),
        ("occlusion_benchmark", lambda f: occlusion_benchmark([f], {"g": [f.columns[0]]}, gaps=(6,), predictors=ZV,
                                                              n_boot=5), "frames[0]", True),
        ("unwrap_angles", lambda f: unwrap_angles(f), "frame", False),
        ("resample", lambda f: resample(f, 50, from_fps=100), "frame", True),
        ("write_angles", lambda f: write_angles(f, tmp / "families.csv", overwrite=True), "frame", False),
    ]


def _walk(dtype=None, index=None) -> pd.DataFrame:
    frame = WALK.copy()
    if dtype in ("Int64", "int64"):
        frame = frame.round()
    if dtype is not None:
        frame = frame.astype(dtype)
    frame.index = index if index is not None else pd.timedelta_range(0, periods=len(frame), freq="10ms")
    return frame


def _with_na(dtype: str) -> pd.DataFrame:
    frame = _walk(dtype)
    frame.iloc[50, 0] = pd.NA
    return frame


def _periods(kind: str) -> pd.PeriodIndex:
    p = list(pd.period_range("2021-01-01", periods=len(WALK), freq="s"))
    if kind == "unsorted":
        p[3], p[4] = p[4], p[3]
    elif kind == "duplicated":
        p[4] = p[3]
    else:
        p[-1] = pd.Period("2022-01-01", freq="s")
    return pd.PeriodIndex(p)


def build(tmp) -> list[Case]:
    C: list[Case] = []
    for target, call, name, complete in _frame_entry_points(tmp):
        text = _walk().astype(object)
        text.iloc[7, 0] = "12.5"
        C += [
            Case(target, "pandas dtype", lambda c=call: c(_walk().astype("string")), E.ArkitTypeError,
                 ("text", "pd.to_numeric"), note="string column"),
            Case(target, "pandas dtype", lambda c=call, t=text: c(t), E.ArkitTypeError, ("text", "'12.5'"),
                 note="numeric text in an object column"),
            Case(target, "pandas dtype", lambda c=call: c(_walk().round().astype("category")), E.ArkitTypeError,
                 ("categorical",), note="categorical"),
            Case(target, "duplicated columns", lambda c=call: c(_walk().set_axis(["arm", "arm"], axis=1)),
                 E.ArkitValueError, ("duplicated", "'arm'")) if target not in ("fit_ar", "KalmanFilter.filter")
            else None,
            Case(target, "float max", lambda c=call: c(_walk() * 1e306), E.ArkitValueError,
                 ("magnitude", "e+307", "rescale")),
        ]
        for kind in ("unsorted", "duplicated", "non-uniform"):
            C.append(Case(target, "period index", lambda c=call, k=kind: c(_walk(index=_periods(k))), E.ShapeError,
                          (kind,)))
        if complete:
            for dtype in ("Float64", "Int64"):
                C.append(Case(target, "pandas dtype", lambda c=call, d=dtype: c(_with_na(d)), E.NonFiniteError,
                              ("nan", "position"), note=f"{dtype} with pd.NA (a missing value)"))
    C += [
        Case("ARModel", "huge order", lambda: ARModel(np.zeros(10**6), 1.0), E.OrderError,
             ("coef", "1000000", "MAX_ORDER", "10000")),
        Case("ARModel", "huge order", lambda: ARModel(np.full(10_001, 1e-6), 1.0), E.OrderError, ("10001",),
             note="one past the bound"),
        Case("Forecast.conf_int", "extreme alpha", lambda: _KF.filter(Y).forecast(3).conf_int(1e-320),
             E.ArkitValueError, ("alpha", "1e-300")),
        Case("Forecast.conf_int", "extreme alpha", lambda: _KF.filter(Y).forecast(3).conf_int(1.0), E.ArkitValueError,
             ("alpha", "between 0 and 1")),
        Case("GapPrediction.conf_int", "extreme alpha",
             lambda: predict_gaps(pd.Series(np.r_[Y[:150], [np.nan] * 5, Y[155:]]), max_order=4).conf_int(0.0),
             E.ArkitValueError, ("alpha", "positive")),
        Case("GapPrediction.conf_int", "extreme alpha",
             lambda: predict_gaps(pd.Series(np.r_[Y[:150], [np.nan] * 5, Y[155:]]), max_order=4).conf_int(4e-310),
             E.ArkitValueError, ("alpha", "1e-300")),
        Case("resolve_channel", "unknown channel", lambda: resolve_channel(["RightArm_Xrotation"], "RightArmm"),
             E.UnknownNameError, ("did you mean", "RightArm")),
        Case("unwrap_angles", "unknown channel", lambda: unwrap_angles(WALK, columns="arn"), E.UnknownNameError,
             ("did you mean", "arm")),
        Case("fit_many", "unknown channel", lambda: _row_error(fit_many([WALK], channels=["legg"], n_jobs=1)),
             E.UnknownNameError, ("did you mean", "leg")),
        Case("write_angles", "existing output", lambda: _twice(tmp), E.ArkitValueError, ("exists", "overwrite=True")),
        Case("write_angles", "wrong type", lambda: write_angles(Y2, tmp / "arr.csv"), E.ArkitTypeError, ("frame",)),
    ]
    C += _render_cases()
    return [c for c in C if c is not None]


def _row_error(table: pd.DataFrame):
    message = table["error"].dropna().iloc[0]
    raise E.UnknownNameError(message)  # fit_many reports it as a row; the row's text is checked


def _twice(tmp):
    path = tmp / "twice.csv"
    write_angles(WALK, path, overwrite=True)
    write_angles(WALK, path)


def _render_cases() -> list[Case]:
    from arkit.tracking import Body, Camera, render_motion
    from arkit.tracking.render import render_pose

    body = Body.human()
    cam = Camera.side_view(body, (160, 120))
    poses = pd.DataFrame([body.rest_pose()] * 2)
    out = []
    for size, expect, note in ((("a", "b"), E.OrderError, "text entries"), ("160x120", E.ShapeError, "a string"),
                               ((160,), E.ShapeError, "one entry"), ((160.5, 120), E.OrderError, "a float"),
                               ((0, 120), E.OrderError, "zero width"), (None, E.ShapeError, "None")):
        out.append(Case("render_motion", "malformed size", lambda s=size: render_motion(body, poses, cam, s), expect,
                        ("size",), note=note))
    out.append(Case("render_pose", "malformed size", lambda: render_pose(body, body.rest_pose(), cam, ("w", 1)),
                    E.OrderError, ("size",)))
    return out
