"""The bad-input battery: every public entry point against every kind of bad input.

Each :class:`Case` is one call that must raise ``expect`` (an arkit error, so a ValueError
or TypeError too) with a message containing every word in ``words``: the argument's name
and the problem. ``kind`` says what is wrong; ``benchmarks/reliability_report.py`` counts
the cases by kind. Cases are built lazily (``call`` is a thunk), so collecting the table
is cheap.

The kinds the issue asks for: ``nan``, ``inf``, ``empty``, ``length-1``, ``2-D``,
``object dtype``, ``str dtype``, ``complex``, ``unsorted index``, ``duplicated index``,
``non-uniform index``, ``negative order``, ``float order``, ``integral float order``
(2.0), ``order too large``, ``unknown option``, ``unstable model``; and beside them
``wrong type``, ``bad value``, ``bad shape``, ``overflow``, ``missing file``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from arkit import ARModel, StateSpace, datasets, errors, fit_ar, select_order
from arkit.ar import criteria_table, default_max_order, information_criteria
from arkit.evaluate import baselines, limb_frame, limb_groups, occlusion_benchmark, pooled_summary
from arkit.io import (Joint, Skeleton, euler_matrix, read_angles, read_angles_csv, read_bvh, read_expmap,
                      resample, unwrap_angles)
from arkit.statespace import companion
from arkit.var import VARModel, default_var_max_order, fit_var, max_var_order, var_criteria, var_criteria_table

E = errors


@dataclass(frozen=True)
class Case:
    target: str
    kind: str
    call: Callable[[], object]
    expect: type = E.ArkitError
    words: tuple[str, ...] = ()
    note: str = field(default="", compare=False)

    @property
    def id(self) -> str:
        arg = self.words[0] if self.words else ""
        return f"{self.target}({arg})[{self.kind}{': ' + self.note if self.note else ''}]"


# ---------------------------------------------------------------------------------------------
# inputs
Y = ARModel([0.6, -0.2], 1.0).simulate(200, seed=0)
Y2 = VARModel(np.array([[[0.5, 0.1], [0.0, 0.4]]]), np.eye(2)).simulate(200, seed=1)
WALK = pd.DataFrame({"arm": 20 * np.sin(np.arange(200) / 5), "leg": 30 * np.cos(np.arange(200) / 7)})
GROUPS = {"arm": ["arm"]}
ZV = {"zero velocity": lambda w: (baselines.zero_velocity(w.history[w.hidden].to_numpy(), w.steps), None)}


def _with(y, i, v):
    y = np.asarray(y, dtype=float).copy()  # np.array(series) can be a view (pandas 2.2 with numpy 2)
    y.flat[i] = v
    return y


def _indexed(index, y=Y):
    return pd.Series(y[: len(index)], index=index)


BAD_SERIES = {
    # kind: (value, expected error, words)
    "nan": (lambda: _with(Y, 50, np.nan), E.NonFiniteError, ("nan", "position 50")),
    "inf": (lambda: _with(Y, 7, np.inf), E.NonFiniteError, ("inf", "position 7")),
    "empty": (lambda: np.array([]), E.InsufficientDataError, ("empty",)),
    "length-1": (lambda: np.array([1.5]), E.ArkitValueError, ()),
    "2-D": (lambda: np.c_[Y, -Y], E.ShapeError, ("1-d",)),
    "object dtype": (lambda: np.array(["a", 1.0] * 100, dtype=object), E.ArkitTypeError, ("numeric",)),
    "str dtype": (lambda: np.array(["1.0"] * 200), E.ArkitTypeError, ("numeric",)),
    "complex": (lambda: Y + 1j, E.ArkitTypeError, ("real",)),
    "unsorted index": (lambda: _indexed(np.r_[1, 0, np.arange(2, 200)]), E.ShapeError, ("unsorted",)),
    "duplicated index": (lambda: _indexed(np.r_[0, 0, np.arange(2, 200)]), E.ShapeError, ("duplicated",)),
    "non-uniform index": (lambda: _indexed(pd.to_timedelta(np.r_[np.arange(199), 500.0], unit="s")),
                          E.ShapeError, ("non-uniform",)),
    "wrong type": (lambda: None, E.ArkitTypeError, ("none",)),
}
#: the panel versions: 1-D is the k = 1 case, so a 3-D array is the wrong shape
BAD_PANEL = {
    **{k: v for k, v in BAD_SERIES.items() if k not in ("2-D", "nan", "inf")},
    "nan": (lambda: _with(Y2, 21, np.nan), E.NonFiniteError, ("nan", "(10, 1)")),
    "inf": (lambda: _with(Y2, 0, -np.inf), E.NonFiniteError, ("inf", "(0, 0)")),
    "2-D": (lambda: Y2.reshape(10, 20, 2), E.ShapeError, ("2-d", "(10, 20, 2)")),
}


def series_cases(target: str, call: Callable, name: str, table=BAD_SERIES, *, skip=(), override=None) -> list[Case]:
    """One case per kind of bad series, passed through ``call(value)``; ``name`` is the argument."""
    override = override or {}
    out = []
    for kind, (make, expect, words) in table.items():
        if kind in skip:
            continue
        expect, words = override.get(kind, (expect, words))
        out.append(Case(target, kind, (lambda make=make: call(make())), expect, (name, *words)))
    return out


def order_cases(target: str, call: Callable, name: str, too_large, *, minimum: int = 0,
                too_large_error=E.ArkitValueError, too_large_words=()) -> list[Case]:
    """Negative, float, integral float (2.0), str, bool and too large values of an order."""
    below = minimum - 1
    return [
        Case(target, "negative order", lambda: call(below), E.OrderError, (name, f">= {minimum}")),
        Case(target, "non-integer order", lambda: call(1.5), E.OrderError, (name, "integer")),
        Case(target, "integral float order", lambda: call(2.0), E.OrderError, (name, "integer", "2.0")),
        Case(target, "integral float order", lambda: call(np.float64(3.0)), E.OrderError, (name, "integer"),
             note="np.float64"),
        Case(target, "non-integer order", lambda: call("2"), E.OrderError, (name, "integer"), note="str"),
        Case(target, "non-integer order", lambda: call(True), E.OrderError, (name, "integer"), note="bool"),
        *([Case(target, "order too large", lambda: call(too_large), too_large_error, (name, *too_large_words))]
          if too_large is not None else []),
    ]


def option_cases(target: str, call: Callable, name: str, *, extra=()) -> list[Case]:
    return [
        Case(target, "unknown option", lambda: call("bogus"), E.UnknownOptionError, (name, "bogus")),
        Case(target, "unknown option", lambda: call(""), E.UnknownOptionError, (name,), note="empty"),
        Case(target, "unknown option", lambda: call(None), E.UnknownOptionError, (name,), note="None"),
        Case(target, "unknown option", lambda: call(3), E.UnknownOptionError, (name,), note="int"),
        *extra,
    ]


def _flag(target: str, call: Callable, name: str) -> Case:
    return Case(target, "wrong type", lambda: call("no"), E.ArkitTypeError, (name, "true or false"), note="flag")


def _model_fit():
    return fit_ar(Y, order=2)


def _tmp_file(tmp, name: str, text: str):
    path = tmp / name
    path.write_text(text)
    return path


# ---------------------------------------------------------------------------------------------
def build(tmp) -> list[Case]:
    """Every case; ``tmp`` is a folder for files the cases write."""
    C: list[Case] = []
    sk = read_bvh(datasets.path("cmu_02_01")).attrs["skeleton"]

    # ---- univariate AR
    C += series_cases("fit_ar", lambda y: fit_ar(y), "y",
                      override={"length-1": (E.ConstantSeriesError, ("constant",))})
    C += series_cases("select_order", lambda y: select_order(y), "y",
                      override={"length-1": (E.ConstantSeriesError, ("constant",))})
    C += order_cases("fit_ar", lambda o: fit_ar(Y, order=o), "order", 200, too_large_words=("n=200",))
    C += order_cases("fit_ar", lambda o: fit_ar(Y, max_order=o), "max_order", 500, too_large_words=("n=200",))
    C += [Case("fit_ar", "order too large", lambda: fit_ar(Y, order=100, method="lsq"), E.InsufficientDataError,
               ("order=100", "201 samples"), note="lsq"),
          Case("fit_ar", "order too large", lambda: fit_ar(Y, order=5, max_order=3), E.OrderError,
               ("order=5", "max_order=3"), note="order > max_order")]
    C += order_cases("select_order", lambda o: select_order(Y, max_order=o), "max_order", 200)
    C += option_cases("fit_ar", lambda m: fit_ar(Y, method=m), "method")
    C += option_cases("fit_ar", lambda c: fit_ar(Y, criterion=c), "criterion")
    C += option_cases("select_order", lambda m: select_order(Y, methods=[m]), "method")
    C += option_cases("select_order", lambda c: select_order(Y, criterion=c), "criterion")
    C += [Case("select_order", "unknown option", lambda: select_order(Y, methods=None), E.UnknownOptionError,
               ("methods",), note="methods=None"),
          Case("select_order", "unknown option", lambda: select_order(Y, methods=[]), E.OrderError,
               ("methods", "empty")),
          Case("fit_ar", "unknown option", lambda: fit_ar(Y, var_method=3), E.UnknownOptionError, ("var_method",)),
          Case("fit_ar", "unknown option", lambda: fit_ar(Y, var_method=1.0), E.UnknownOptionError,
               ("var_method",), note="1.0"),
          Case("fit_ar", "unknown option", lambda: fit_ar(Y, var_method=True), E.UnknownOptionError,
               ("var_method",), note="True"),
          _flag("fit_ar", lambda v: fit_ar(Y, demean=v), "demean"),
          Case("fit_ar", "overflow", lambda: fit_ar(Y * 1e300), E.ArkitValueError, ("y", "magnitude", "square")),
          Case("fit_ar", "overflow", lambda: fit_ar(np.array([0.0, 1.7e-287])), E.ArkitValueError,
               ("y", "magnitude"), note="underflow, the lead's bug"),
          Case("fit_ar", "bad value", lambda: fit_ar(np.ones(50)), E.ConstantSeriesError, ("y", "constant")),
          Case("select_order", "nan", lambda: select_order(pd.DataFrame({"a": _with(Y, 3, np.nan), "b": Y})),
               E.NonFiniteError, ("nan",), note="DataFrame"),
          Case("select_order", "bad value", lambda: select_order(pd.DataFrame({"a": Y, "b": np.ones(200)})),
               E.ConstantSeriesError, ("'b'", "constant"), note="constant channel")]
    C += [Case("default_max_order", "bad value", lambda: default_max_order(0), E.OrderError, ("n", ">= 1")),
          Case("default_max_order", "non-integer order", lambda: default_max_order(10.0), E.OrderError, ("n", "integer")),
          Case("information_criteria", "bad value", lambda: information_criteria(np.array([-1.0, 1.0]), 10),
               E.ArkitValueError, ("sigma2", "positive")),
          Case("information_criteria", "nan", lambda: information_criteria(np.array([1.0, np.nan]), 10),
               E.NonFiniteError, ("sigma2", "nan")),
          Case("information_criteria", "bad value", lambda: information_criteria(np.array([1.0]), 0),
               E.OrderError, ("nobs",)),
          Case("criteria_table", "str dtype", lambda: criteria_table("abc", 10), E.ArkitTypeError, ("sigma2",)),
          Case("criteria_table", "empty", lambda: criteria_table(np.array([]), 10), E.ShapeError, ("sigma2",))]

    # ---- ARModel
    C += [Case("ARModel", "nan", lambda: ARModel([0.5, np.nan], 1.0), E.NonFiniteError, ("coef", "nan")),
          Case("ARModel", "inf", lambda: ARModel([np.inf], 1.0), E.NonFiniteError, ("coef", "inf")),
          Case("ARModel", "2-D", lambda: ARModel([[0.5, 0.2]], 1.0), E.ShapeError, ("coef", "1-d")),
          Case("ARModel", "bad shape", lambda: ARModel(0.5, 1.0), E.ShapeError, ("coef", "scalar")),
          Case("ARModel", "str dtype", lambda: ARModel("abc", 1.0), E.ArkitTypeError, ("coef",)),
          Case("ARModel", "object dtype", lambda: ARModel([object()], 1.0), E.ArkitTypeError, ("coef", "numeric")),
          Case("ARModel", "complex", lambda: ARModel([0.5j], 1.0), E.ArkitTypeError, ("coef", "real")),
          Case("ARModel", "bad value", lambda: ARModel([0.5], -1.0), E.ArkitValueError, ("sigma2", "non-negative")),
          Case("ARModel", "nan", lambda: ARModel([0.5], np.nan), E.NonFiniteError, ("sigma2",)),
          Case("ARModel", "wrong type", lambda: ARModel([0.5], "1"), E.ArkitTypeError, ("sigma2",)),
          Case("ARModel", "complex", lambda: ARModel([0.5], 1j), E.ArkitTypeError, ("sigma2",)),
          Case("ARModel", "wrong type", lambda: ARModel([0.5], 1.0, mean="a"), E.ArkitTypeError, ("mean",)),
          Case("ARModel", "wrong type", lambda: ARModel([0.5], 1.0, mean=None), E.ArkitTypeError, ("mean", "none")),
          Case("ARModel", "bad shape", lambda: ARModel([0.5], 1.0, mean=[1, 2]), E.ShapeError, ("mean", "scalar")),
          Case("ARModel", "complex", lambda: ARModel([0.5], 1.0, mean=1j), E.ArkitTypeError, ("mean", "real")),
          Case("ARModel", "nan", lambda: ARModel([0.5], 1.0, mean=np.nan), E.NonFiniteError, ("mean", "nan"))]
    C += order_cases("ARModel.acov", lambda k: ARModel([0.5], 1.0).acov(k), "nlags", None)
    C += order_cases("ARModel.simulate", lambda n: ARModel([0.5], 1.0).simulate(n), "n", None, minimum=1)
    C += [Case("ARModel.simulate", "negative order", lambda: ARModel([0.5], 1.0).simulate(10, burn=-1),
               E.OrderError, ("burn",)),
          Case("ARModel.simulate", "wrong type", lambda: ARModel([0.5], 1.0).simulate(10, seed="x"),
               E.ArkitTypeError, ("seed",)),
          Case("ARModel.simulate", "wrong type", lambda: ARModel([0.5], 1.0).simulate(10, seed=-1),
               E.ArkitTypeError, ("seed",), note="negative seed"),
          Case("ARModel.acov", "unstable model", lambda: ARModel([1.0], 1.0).acov(3), E.UnstableModelError,
               ("stable", "modulus 1")),
          Case("ARModel.acov", "unstable model", lambda: ARModel([2.0, -1.0], 1.0).acov(3), E.UnstableModelError,
               ("stable",), note="double unit root"),
          Case("ARModel.acov", "unstable model", lambda: ARModel([1.5], 1.0).acov(3), E.UnstableModelError,
               ("modulus 1.5",), note="explosive"),
          Case("ARModel.simulate", "unstable model", lambda: ARModel([1.5], 1.0).simulate(2000),
               E.UnstableModelError, ("explosive", "1.5")),
          Case("ARModel.to_statespace", "bad value", lambda: ARModel([0.5], 1.0).to_statespace(-1.0),
               E.ArkitValueError, ("obs_var", "non-negative")),
          Case("ARModel.to_statespace", "nan", lambda: ARModel([0.5], 1.0).to_statespace(np.nan),
               E.NonFiniteError, ("obs_var",)),
          Case("ARModel.to_statespace", "wrong type", lambda: ARModel([0.5], 1.0).to_statespace("a"),
               E.ArkitTypeError, ("obs_var",))]

    # ---- vector AR
    C += series_cases("fit_var", lambda y: fit_var(y), "frame", BAD_PANEL,
                      override={"length-1": (E.InsufficientDataError, ("n=1",))})
    C += order_cases("fit_var", lambda o: fit_var(Y2, order=o), "order", 100, too_large_error=E.InsufficientDataError,
                     too_large_words=("order=100", "203 samples"))
    C += order_cases("fit_var", lambda o: fit_var(Y2, max_order=o), "max_order", 1000,
                     too_large_error=E.InsufficientDataError)
    C += option_cases("fit_var", lambda m: fit_var(Y2, method=m), "method")
    C += option_cases("fit_var", lambda c: fit_var(Y2, criterion=c), "criterion")
    C += [_flag("fit_var", lambda v: fit_var(Y2, demean=v), "demean"),
          Case("fit_var", "bad value", lambda: fit_var(Y2, method="lsq", shrinkage=-1.0), E.ArkitValueError,
               ("shrinkage", "non-negative")),
          Case("fit_var", "nan", lambda: fit_var(Y2, method="lsq", shrinkage=np.nan), E.NonFiniteError, ("shrinkage",)),
          Case("fit_var", "wrong type", lambda: fit_var(Y2, method="lsq", shrinkage="a"), E.ArkitTypeError,
               ("shrinkage",)),
          Case("fit_var", "unknown option", lambda: fit_var(Y2, method="burg", shrinkage=0.1), E.ArkitValueError,
               ("shrinkage", "lsq"), note="shrinkage without lsq"),
          Case("fit_var", "bad value", lambda: fit_var(np.c_[Y2, Y2[:, 0] + Y2[:, 1]]), E.CollinearChannelsError,
               ("linearly dependent",), note="collinear"),
          Case("fit_var", "bad value", lambda: fit_var(np.c_[Y2, np.ones(200)]), E.ConstantSeriesError,
               ("channel 2", "constant")),
          Case("fit_var", "empty", lambda: fit_var(np.zeros((200, 0))), E.InsufficientDataError, ("frame", "empty"),
               note="no channels"),
          Case("fit_var", "order too large", lambda: fit_var(np.random.default_rng(0).standard_normal((4, 5))),
               E.InsufficientDataError, ("n=4", "k=5"), note="k >= n"),
          Case("fit_var", "overflow", lambda: fit_var(Y2 * 1e300), E.ArkitValueError, ("frame", "magnitude"))]
    C += [Case("max_var_order", "bad value", lambda: max_var_order(10, 0, "lsq"), E.OrderError, ("k", ">= 1")),
          Case("max_var_order", "unknown option", lambda: max_var_order(10, 2, "bogus"), E.UnknownOptionError,
               ("method",)),
          Case("default_var_max_order", "bad value", lambda: default_var_max_order(0, 1, "burg"), E.OrderError, ("n",)),
          Case("var_criteria", "bad value", lambda: var_criteria(np.array([1.0]), 0, 1, np.array([0.0])),
               E.OrderError, ("nobs",)),
          Case("var_criteria", "bad shape", lambda: var_criteria(np.array([1.0, 0.5]), 10, 1, np.array([0.0])),
               E.ShapeError, ("logdet", "df")),
          Case("var_criteria_table", "bad shape", lambda: var_criteria_table(np.eye(2), 10, np.zeros(1)),
               E.ShapeError, ("sigma", "(m + 1, k, k)"))]
    A = 0.5 * np.eye(2)[None]
    C += [Case("VARModel", "bad shape", lambda: VARModel(np.zeros((1, 2, 3)), np.eye(2)), E.ShapeError, ("coef",)),
          Case("VARModel", "2-D", lambda: VARModel(np.zeros((2, 2)), np.eye(2)), E.ShapeError, ("coef", "(p, k, k)")),
          Case("VARModel", "nan", lambda: VARModel(np.full((1, 2, 2), np.nan), np.eye(2)), E.NonFiniteError, ("coef",)),
          Case("VARModel", "complex", lambda: VARModel(A + 1j, np.eye(2)), E.ArkitTypeError, ("coef", "real")),
          Case("VARModel", "str dtype", lambda: VARModel("a", np.eye(2)), E.ArkitTypeError, ("coef",)),
          Case("VARModel", "empty", lambda: VARModel(np.zeros((1, 0, 0)), np.eye(2)), E.ShapeError, ("coef", "channel")),
          Case("VARModel", "bad shape", lambda: VARModel(A, np.eye(3)), E.ShapeError, ("sigma", "(2, 2)")),
          Case("VARModel", "bad value", lambda: VARModel(A, -np.eye(2)), E.ArkitValueError, ("sigma", "semi-definite")),
          Case("VARModel", "bad value", lambda: VARModel(A, [[1.0, 0.5], [0.0, 1.0]]), E.ArkitValueError,
               ("sigma", "symmetric")),
          Case("VARModel", "nan", lambda: VARModel(A, np.full((2, 2), np.nan)), E.NonFiniteError, ("sigma",)),
          Case("VARModel", "wrong type", lambda: VARModel(A, np.eye(2), mean=None), E.ArkitTypeError, ("mean",)),
          Case("VARModel", "bad shape", lambda: VARModel(A, np.eye(2), mean=[1, 2, 3]), E.ShapeError, ("mean",)),
          Case("VARModel.acov", "unstable model", lambda: VARModel(1.1 * np.eye(2)[None], np.eye(2)).acov(3),
               E.UnstableModelError, ("stable", "1.1")),
          Case("VARModel.acov", "unstable model", lambda: VARModel(np.eye(2)[None], np.eye(2)).acov(3),
               E.UnstableModelError, ("stable",), note="unit root"),
          Case("VARModel.simulate", "unstable model", lambda: VARModel(1.5 * np.eye(2)[None], np.eye(2)).simulate(3000),
               E.UnstableModelError, ("explosive",)),
          Case("VARModel.simulate", "wrong type", lambda: VARModel(A, np.eye(2)).simulate(10, seed="x"),
               E.ArkitTypeError, ("seed",)),
          Case("VARModel.to_statespace", "bad value", lambda: VARModel(A, np.eye(2)).to_statespace(-1.0),
               E.ArkitValueError, ("obs_var",)),
          Case("VARModel.to_statespace", "bad shape", lambda: VARModel(A, np.eye(2)).to_statespace(np.eye(3)),
               E.ShapeError, ("r", "(2, 2)")),
          Case("VARModel.to_statespace", "bad value", lambda: VARModel(A, np.eye(2)).to_statespace(0.0, dt=-1.0),
               E.ArkitValueError, ("dt",))]
    C += order_cases("VARModel.acov", lambda k: VARModel(A, np.eye(2)).acov(k), "nlags", None)
    C += order_cases("VARModel.simulate", lambda n: VARModel(A, np.eye(2)).simulate(n), "n", None, minimum=1)

    # ---- state space
    F, I2 = 0.5 * np.eye(2), np.eye(2)
    C += [Case("StateSpace", "bad shape", lambda: StateSpace(np.zeros((2, 3)), I2, I2, I2, I2, [0, 0]), E.ShapeError,
               ("f", "square")),
          Case("StateSpace", "bad shape", lambda: StateSpace(np.zeros((2, 2, 2)), I2, I2, I2, I2, [0, 0]), E.ShapeError,
               ("f",), note="3-D"),
          Case("StateSpace", "empty", lambda: StateSpace(np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)),
                                                          np.zeros((0, 0)), np.zeros((0, 0)), []), E.ShapeError, ("f",)),
          Case("StateSpace", "nan", lambda: StateSpace(F * np.nan, I2, I2, I2, I2, [0, 0]), E.NonFiniteError, ("f", "nan")),
          Case("StateSpace", "inf", lambda: StateSpace(F, I2, I2, I2 * np.inf, I2, [0, 0]), E.NonFiniteError, ("q", "inf")),
          Case("StateSpace", "str dtype", lambda: StateSpace("a", I2, I2, I2, I2, [0, 0]), E.ArkitTypeError, ("f",)),
          Case("StateSpace", "complex", lambda: StateSpace(F + 1j, I2, I2, I2, I2, [0, 0]), E.ArkitTypeError, ("f", "real")),
          Case("StateSpace", "bad shape", lambda: StateSpace(F, np.zeros((2, 2, 2)), I2, I2, I2, [0, 0]), E.ShapeError, ("g",)),
          Case("StateSpace", "bad shape", lambda: StateSpace(F, I2, I2, I2, np.eye(3), [0, 0]), E.ShapeError, ("r", "(2, 2)")),
          Case("StateSpace", "bad value", lambda: StateSpace(F, I2, I2, -I2, I2, [0, 0]), E.ArkitValueError,
               ("q", "semi-definite")),
          Case("StateSpace", "bad value", lambda: StateSpace(F, I2, I2, [[1, 1], [0, 1]], I2, [0, 0]), E.ArkitValueError,
               ("q", "symmetric")),
          Case("StateSpace", "bad shape", lambda: StateSpace(F, I2, I2, I2, I2, [0, 0, 0]), E.ShapeError, ("mean", "(2,)")),
          Case("StateSpace", "wrong type", lambda: StateSpace(F, I2, I2, I2, I2, None), E.ArkitTypeError, ("mean",)),
          Case("StateSpace", "bad value", lambda: StateSpace(F, I2, I2, I2, I2, [0, 0], -1.0), E.ArkitValueError,
               ("dt", "positive")),
          Case("StateSpace", "wrong type", lambda: StateSpace(F, I2, I2, I2, I2, [0, 0], "a"), E.ArkitTypeError, ("dt",)),
          Case("StateSpace", "complex", lambda: StateSpace(F, I2, I2, I2, I2, [0, 0], 1j), E.ArkitTypeError, ("dt",)),
          Case("StateSpace.from_ar", "wrong type", lambda: StateSpace.from_ar("abc"), E.ArkitTypeError, ("model", "armodel")),
          Case("StateSpace.from_ar", "bad value", lambda: StateSpace.from_ar(ARModel([0.5], 1.0), obs_var=-1.0),
               E.ArkitValueError, ("obs_var",)),
          Case("StateSpace.to_control", "bad value", lambda: StateSpace(F, I2, I2, I2, I2, [0, 0]).to_control(dt=-1.0),
               E.ArkitValueError, ("dt",)),
          Case("StateSpace.to_control", "wrong type", lambda: StateSpace(F, I2, I2, I2, I2, [0, 0]).to_control(dt="a"),
               E.ArkitTypeError, ("dt",)),
          Case("companion", "str dtype", lambda: companion("a"), E.ArkitTypeError, ("blocks",)),
          Case("companion", "2-D", lambda: companion(np.zeros((2, 2))), E.ShapeError, ("blocks", "(p, k, k)")),
          Case("companion", "bad shape", lambda: companion(np.zeros((1, 2, 3))), E.ShapeError, ("blocks",)),
          Case("companion", "nan", lambda: companion([np.nan]), E.NonFiniteError, ("blocks", "nan"))]

    # ---- io: files
    bvh_ok = datasets.path("cmu_02_01")
    for target, reader in (("read_bvh", read_bvh), ("read_expmap", read_expmap), ("read_angles", read_angles),
                           ("read_angles_csv", read_angles_csv)):
        C += [Case(target, "missing file", lambda r=reader: r(tmp / "missing.bvh"), E.DataFormatError,
                   ("missing.bvh", "no such file")),
              Case(target, "missing file", lambda r=reader: r(tmp), E.DataFormatError, ("folder",), note="a folder"),
              Case(target, "wrong type", lambda r=reader: r(None), E.ArkitTypeError, ("path",)),
              Case(target, "wrong type", lambda r=reader: r(3), E.ArkitTypeError, ("path",), note="int"),
              Case(target, "wrong type", lambda r=reader: r(b"a.bvh"), E.ArkitTypeError, ("path",), note="bytes")]
    C += [_flag("read_bvh", lambda v: read_bvh(bvh_ok, drop_tpose=v), "drop_tpose"),
          _flag("read_expmap", lambda v: read_expmap(datasets.path("cmu_expmap_walking_1"), drop_tpose=v), "drop_tpose"),
          Case("read_expmap", "unknown option", lambda: read_expmap(datasets.path("cmu_expmap_walking_1"), euler="ABC"),
               E.UnknownOptionError, ("euler",)),
          Case("read_expmap", "unknown option", lambda: read_expmap(datasets.path("cmu_expmap_walking_1"), euler=3),
               E.UnknownOptionError, ("euler",), note="int"),
          Case("read_expmap", "bad value", lambda: read_expmap(datasets.path("cmu_expmap_walking_1"), frame_rate=-1),
               E.ArkitValueError, ("frame_rate", "positive")),
          Case("read_expmap", "wrong type", lambda: read_expmap(datasets.path("cmu_expmap_walking_1"), frame_rate=True),
               E.ArkitTypeError, ("frame_rate",), note="bool"),
          Case("read_expmap", "empty", lambda: read_expmap(_tmp_file(tmp, "empty.txt", "")), E.DataFormatError,
               ("empty.txt", "empty")),
          Case("read_angles", "unknown option", lambda: read_angles(_tmp_file(tmp, "x.txt", "1")), E.DataFormatError,
               ("x.txt", "unknown file type")),
          Case("read_angles_csv", "wrong type", lambda: read_angles_csv(_tmp_file(tmp, "ok.csv", "time,a\n0,1\n0.1,2\n"),
                                                                         time_column=3), E.ArkitTypeError, ("time_column",))]
    csv = [  # (kind, text, words)
        ("empty", "", ("empty.csv",)),
        ("length-1", "time,a\n0,1\n", ("two rows",)),
        ("str dtype", "time,a\n0,1\n0.1,x\n", ("'x'", "column 'a'", "line 3")),
        ("complex", "time,a\n0,1+2j\n0.1,2\n", ("'1+2j'", "line 2")),
        ("inf", "time,a\n0,1\n0.1,inf\n0.2,3\n", ("infinite", "'inf'", "line 3")),
        ("unsorted index", "time,a\n0.1,1\n0,2\n0.2,3\n", ("not increasing", "line 3")),
        ("duplicated index", "time,a\n0,1\n0,2\n0.2,3\n", ("not increasing", "line 3")),
        ("non-uniform index", "time,a\n0,1\n0.1,2\n0.2,2\n0.35,3\n0.45,1\n", ("not uniform", "line 5")),
        ("non-uniform index", "time,a\n0,1\n\n0.1,2\n0.2,2\n0.35,3\n0.45,1\n", ("not uniform", "line 6")),
        ("nan", "time,a\n0,1\nnan,2\n0.2,3\n", ("time column", "line 3")),
        ("bad shape", "time,a\n0,1,5\n0.1,2\n", ("line 2", "3 fields", "expected 2")),
        ("overflow", "time,a\n0,1\n1e-12,2\n2e-12,3\n", ("step",)),
    ]
    for k, (kind, text, words) in enumerate(csv):
        name = "empty.csv" if kind == "empty" else f"bad_{k}.csv"
        C.append(Case("read_angles_csv", kind, lambda t=text, n=name: read_angles_csv(_tmp_file(tmp, n, t)),
                      E.DataFormatError, words))
    C += [Case("read_angles_csv", "bad value", lambda: read_angles_csv(_tmp_file(tmp, "dup.csv", "time,a,a\n0,1,2\n0.1,2,3\n")),
               E.DataFormatError, ("'a'", "twice")),
          Case("read_angles_csv", "bad shape", lambda: read_angles_csv(_tmp_file(tmp, "short.csv", "time,a,b\n0,1\n0.1,2,3\n")),
               E.DataFormatError, ("line 2", "2 fields"), note="short row"),
          Case("read_angles_csv", "bad value", lambda: read_angles_csv(_tmp_file(tmp, "notime.csv", "t,a\n0,1\n1,2\n")),
               E.DataFormatError, ("'time'",)),
          Case("read_angles_csv", "overflow", lambda: read_angles_csv(_tmp_file(tmp, "huge.csv", "time,a\n0,1\n1e300,2\n2e300,3\n")),
               E.DataFormatError, ("huge.csv", "seconds"), note="times 1e300 s"),
          Case("read_angles", "inf", lambda: read_angles(_tmp_file(tmp, "inf.mot", "x\nendheader\ntime a\n0 1\n0.1 inf\n")),
               E.DataFormatError, ("inf.mot", "infinite", "line 5")),
          Case("read_angles", "bad value", lambda: read_angles(_tmp_file(tmp, "nohead.mot", "time a\n0 1\n")),
               E.DataFormatError, ("endheader",))]
    tiny = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1\n2\n"
    bvh_bad = [  # (kind, replace what, by, words)
        ("overflow", "Frame Time: 0.1", "Frame Time: 1e-300", ("line 9", "out of range")),
        ("overflow", "Frame Time: 0.1", "Frame Time: 1e300", ("line 9", "out of range")),
        ("str dtype", "Frames: 2", "Frames: 1_0", ("line 8", "whole number")),
        ("str dtype", "Frames: 2", "Frames: +2", ("line 8", "whole number")),
        ("str dtype", "Frames: 2", "Frames: \u0662", ("line 8", "whole number")),
        ("str dtype", "Frame Time: 0.1", "Frame Time: 1_0", ("line 9", "not a number")),
        ("str dtype", "OFFSET 0 0 0", "OFFSET 1_0 0 0", ("line 4", "numbers")),
        ("nan", "\n2\n", "\nnan\n", ("line 11", "finite")),
        ("inf", "\n2\n", "\n-inf\n", ("line 11", "finite")),
        ("empty", tiny, "", ("line 1", "empty file")),
        ("bad shape", "\n2\n", "\n2 3\n", ("line 11", "2 values", "expected 1")),
        ("bad value", "Frames: 2", "Frames: 10000000000000000", ("line 8", "only 2")),
        ("bad value", "MOTION\n", "", ("line 7", "expected motion")),
    ]
    for k, (kind, what, by, words) in enumerate(bvh_bad):
        C.append(Case("read_bvh", kind, lambda w=what, b=by, k=k: read_bvh(_tmp_file(tmp, f"bad{k}.bvh", tiny.replace(w, b))),
                      E.BVHFormatError, words))

    # ---- io: angles
    C += series_cases("unwrap_angles", lambda y: unwrap_angles(y), "frame", BAD_PANEL,
                      skip=("nan", "length-1", "unsorted index", "duplicated index", "non-uniform index"),
                      override={"2-D": (E.ShapeError, ("2-d",))})
    C += [Case("unwrap_angles", "unsorted index", lambda: unwrap_angles(_indexed(np.r_[1, 0, np.arange(2, 200)])),
               E.ShapeError, ("frame", "unsorted")),
          Case("unwrap_angles", "bad value", lambda: unwrap_angles(Y, period=0), E.ArkitValueError, ("period", "positive")),
          Case("unwrap_angles", "nan", lambda: unwrap_angles(Y, period=np.nan), E.NonFiniteError, ("period",)),
          Case("unwrap_angles", "bad value", lambda: unwrap_angles(WALK, columns=["zz"]), E.UnknownNameError, ("column", "'zz'")),
          Case("unwrap_angles", "bad value", lambda: unwrap_angles(Y2, columns=[5]), E.ShapeError, ("columns", "5"),
               note="array position"),
          Case("unwrap_angles", "wrong type", lambda: unwrap_angles(Y2, columns=["a"]), E.ShapeError, ("columns",),
               note="label for an array")]
    C += series_cases("resample", lambda y: resample(y, 30, from_fps=120), "frame", BAD_PANEL,
                      override={"length-1": (E.InsufficientDataError, ("2 samples",))})
    C += [Case("resample", "bad value", lambda: resample(Y, 0, from_fps=120), E.ArkitValueError, ("fps", "positive")),
          Case("resample", "wrong type", lambda: resample(Y, "a", from_fps=120), E.ArkitTypeError, ("fps",)),
          Case("resample", "bad value", lambda: resample(Y, np.pi, from_fps=120), E.ArkitValueError, ("ratio",)),
          Case("resample", "bad value", lambda: resample(Y, 1e6, from_fps=1), E.ArkitValueError, ("ratio",),
               note="up-sampling by 1e6"),
          Case("resample", "bad value", lambda: resample(Y, 30), E.ArkitValueError, ("from_fps",), note="array"),
          Case("resample", "bad value", lambda: resample(pd.Series(Y), 30), E.ShapeError, ("frame_rate",),
               note="no rate")]

    # ---- io: skeleton
    C += [Case("Skeleton.__getitem__", "bad value", lambda: sk["Nope"], E.UnknownNameError, ("'nope'", "joint")),
          Case("Skeleton.children", "bad value", lambda: sk.children("Nope"), E.UnknownNameError, ("'nope'",)),
          Case("Skeleton.forward_kinematics", "bad shape", lambda: sk.forward_kinematics(np.zeros(5)), E.ShapeError,
               ("motion", "96")),
          Case("Skeleton.forward_kinematics", "nan", lambda: sk.forward_kinematics(np.full(96, np.nan)),
               E.NonFiniteError, ("motion", "nan")),
          Case("Skeleton.forward_kinematics", "str dtype", lambda: sk.forward_kinematics("abc"), E.ArkitTypeError,
               ("motion",)),
          Case("Skeleton.forward_kinematics", "object dtype", lambda: sk.forward_kinematics(np.array(["a"] * 96, object)),
               E.ArkitTypeError, ("motion",)),
          Case("Skeleton.forward_kinematics", "complex", lambda: sk.forward_kinematics(np.zeros(96) + 1j),
               E.ArkitTypeError, ("motion", "real")),
          Case("Skeleton.forward_kinematics", "2-D", lambda: sk.forward_kinematics(np.zeros((2, 2, 96))),
               E.ShapeError, ("motion",), note="3-D"),
          Case("Skeleton.forward_kinematics", "bad value", lambda: sk.forward_kinematics(pd.DataFrame({"a": [1.0]})),
               E.UnknownNameError, ("motion", "column")),
          Case("euler_matrix", "unknown option", lambda: euler_matrix([1, 2, 3], "ABC"), E.ArkitValueError, ("order",)),
          Case("euler_matrix", "wrong type", lambda: euler_matrix([1, 2, 3], 3), E.ArkitValueError, ("order",)),
          Case("euler_matrix", "bad shape", lambda: euler_matrix([1, 2], "ZYX"), E.ShapeError, ("angles", "3 values")),
          Case("euler_matrix", "str dtype", lambda: euler_matrix("abc", "ZYX"), E.ArkitTypeError, ("angles",)),
          Case("euler_matrix", "nan", lambda: euler_matrix([np.nan, 0, 0], "ZYX"), E.NonFiniteError, ("angles", "nan")),
          Case("Joint", "bad shape", lambda: Joint("a", None, [0, 0], ()), E.ShapeError, ("offset", "3 components")),
          Case("Joint", "nan", lambda: Joint("a", None, [np.nan, 0, 0], ()), E.NonFiniteError, ("offset",)),
          Case("Joint", "str dtype", lambda: Joint("a", None, "abc", ()), E.ArkitTypeError, ("offset",)),
          Case("Joint", "wrong type", lambda: Joint("a", None, [0, 0, 0], None), E.ArkitTypeError, ("channels",)),
          Case("Joint", "wrong type", lambda: Joint("a", None, [0, 0, 0], "Xrotation"), E.ArkitTypeError, ("channels",),
               note="a string"),
          Case("Joint", "unknown option", lambda: Joint("a", None, [0, 0, 0], ("Wrotation",)), E.ArkitValueError,
               ("channel", "'wrotation'")),
          Case("Joint", "wrong type", lambda: Joint("", None, [0, 0, 0], ()), E.ArkitTypeError, ("name",)),
          Case("Skeleton", "wrong type", lambda: Skeleton(None), E.ArkitTypeError, ("joints",)),
          Case("Skeleton", "empty", lambda: Skeleton(()), E.ArkitValueError, ("at least one joint",)),
          Case("Skeleton", "wrong type", lambda: Skeleton(("abc",)), E.ArkitTypeError, ("joint",), note="not Joints"),
          Case("Skeleton", "bad value", lambda: Skeleton((Joint("a", None, [0, 0, 0], ()), Joint("b", "zz", [0, 0, 0], ()))),
               E.ArkitValueError, ("'b'", "parent"))]

    # ---- datasets
    C += [Case("datasets.load", "unknown option", lambda: datasets.load("bogus"), E.UnknownOptionError, ("'bogus'", "dataset")),
          Case("datasets.load", "unknown option", lambda: datasets.load(["a"]), E.UnknownOptionError, ("dataset",),
               note="a list"),
          Case("datasets.load", "unknown option", lambda: datasets.load("cmu_02_01", foo=1), E.UnknownOptionError,
               ("'foo'",), note="reader option"),
          Case("datasets.load", "unknown option", lambda: datasets.load("cmu_02_01_right_side", foo=1),
               E.UnknownOptionError, ("'foo'",), note="csv option"),
          Case("datasets.path", "unknown option", lambda: datasets.path(None), E.UnknownOptionError, ("dataset",))]

    # ---- evaluate
    ob = lambda **kw: occlusion_benchmark(kw.pop("frames", [WALK]), kw.pop("groups", GROUPS), **{  # noqa: E731
        "gaps": (10,), "predictors": ZV, "n_boot": 10, **kw})
    C += [Case("occlusion_benchmark", "wrong type", lambda: ob(frames=None), E.ArkitTypeError, ("frames",)),
          Case("occlusion_benchmark", "empty", lambda: ob(frames=[]), E.ArkitTypeError, ("frames",)),
          Case("occlusion_benchmark", "wrong type", lambda: ob(frames=WALK.to_numpy()), E.ArkitTypeError, ("frames",),
               note="array"),
          Case("occlusion_benchmark", "nan", lambda: ob(frames=[WALK.assign(arm=_with(WALK.arm, 3, np.nan))]),
               E.NonFiniteError, ("frames[0]", "nan")),
          Case("occlusion_benchmark", "object dtype", lambda: ob(frames=[WALK.assign(arm="x")]), E.ArkitTypeError,
               ("frames[0]", "numeric")),
          Case("occlusion_benchmark", "unsorted index", lambda: ob(frames=[WALK.iloc[::-1]]), E.ShapeError,
               ("frames[0]", "unsorted")),
          Case("occlusion_benchmark", "duplicated index", lambda: ob(frames=[WALK.set_axis([0] * 200)]), E.ShapeError,
               ("frames[0]", "duplicated")),
          Case("occlusion_benchmark", "bad value", lambda: ob(groups={"x": ["nope"]}), E.ShapeError, ("'x'", "none")),
          Case("occlusion_benchmark", "wrong type", lambda: ob(groups=None), E.ArkitTypeError, ("groups",)),
          Case("occlusion_benchmark", "empty", lambda: ob(groups={}), E.ArkitValueError, ("groups", "empty")),
          Case("occlusion_benchmark", "empty", lambda: ob(gaps=[]), E.ArkitValueError, ("gaps", "empty")),
          Case("occlusion_benchmark", "wrong type", lambda: ob(gaps="10"), E.ArkitTypeError, ("gaps",)),
          Case("occlusion_benchmark", "order too large", lambda: ob(gaps=(10**6,)), E.InsufficientDataError,
               ("no window",)),
          Case("occlusion_benchmark", "unknown option", lambda: ob(history="bogus"), E.UnknownOptionError, ("history",)),
          Case("occlusion_benchmark", "empty", lambda: ob(predictors={}), E.ArkitValueError, ("predictors",)),
          Case("occlusion_benchmark", "wrong type", lambda: ob(predictors={"x": 3}), E.ArkitTypeError,
               ("'x'", "callable")),
          Case("occlusion_benchmark", "bad shape", lambda: ob(predictors={"x": lambda w: (np.zeros(3), None)}),
               E.ShapeError, ("'x'", "(3,)", "(10, 1)")),
          Case("occlusion_benchmark", "nan", lambda: ob(predictors={"x": lambda w: (np.full((10, 1), np.nan), None)}),
               E.ArkitValueError, ("'x'", "non-finite")),
          Case("occlusion_benchmark", "bad value",
               lambda: ob(predictors={"x": lambda w: (np.zeros((10, 1)), -np.ones((10, 1)))}), E.ArkitValueError,
               ("'x'", "negative variance")),
          Case("occlusion_benchmark", "nan",
               lambda: ob(predictors={"x": lambda w: (np.zeros((10, 1)), np.full((10, 1), np.nan))}), E.ArkitValueError,
               ("'x'", "variance"), note="variance"),
          Case("occlusion_benchmark", "bad shape", lambda: ob(names=["a", "b"]), E.ShapeError, ("names",)),
          Case("occlusion_benchmark", "bad value", lambda: ob(alpha=2.0), E.ArkitValueError, ("alpha", "between 0 and 1")),
          Case("occlusion_benchmark", "nan", lambda: ob(alpha=np.nan), E.NonFiniteError, ("alpha",)),
          Case("occlusion_benchmark", "wrong type", lambda: ob(alpha="a"), E.ArkitTypeError, ("alpha",)),
          Case("occlusion_benchmark", "wrong type", lambda: ob(seed="x"), E.ArkitTypeError, ("seed",))]
    C += order_cases("occlusion_benchmark", lambda g: ob(gaps=(g,)), "gap", None, minimum=1)
    C += order_cases("occlusion_benchmark", lambda s: ob(seed_frames=s), "seed_frames", None, minimum=3)
    C += order_cases("occlusion_benchmark", lambda s: ob(step=s), "step", None, minimum=1)
    C += order_cases("occlusion_benchmark", lambda b: ob(n_boot=b), "n_boot", None, minimum=1)
    good_errors = lambda: ob().errors  # noqa: E731
    C += [Case("pooled_summary", "wrong type", lambda: pooled_summary(None), E.ArkitTypeError, ("errors",)),
          Case("pooled_summary", "bad shape", lambda: pooled_summary(pd.DataFrame({"a": [1]})), E.UnknownNameError,
               ("errors", "column")),
          Case("pooled_summary", "empty", lambda: pooled_summary(good_errors().iloc[:0]), E.InsufficientDataError,
               ("errors", "empty")),
          Case("pooled_summary", "negative order", lambda: pooled_summary(good_errors(), n_boot=0), E.OrderError,
               ("n_boot",))]
    for fn in (baselines.zero_velocity, baselines.constant_velocity, baselines.damped_velocity):
        target = f"baselines.{fn.__name__}"
        need = 1 if fn is baselines.zero_velocity else 2
        C += series_cases(target, lambda h, fn=fn: fn(h, 3), "history", BAD_PANEL,
                          skip=("unsorted index", "duplicated index", "non-uniform index", "length-1")
                          if need == 1 else ("unsorted index", "duplicated index", "non-uniform index"),
                          override={"length-1": (E.InsufficientDataError, ("at least 2",))})
        C += order_cases(target, lambda s, fn=fn: fn(np.zeros((3, 1)), s), "steps", None, minimum=1)
    C += [Case("baselines.damped_velocity", "nan", lambda: baselines.damped_velocity(np.zeros((3, 1)), 2, damping=np.nan),
               E.NonFiniteError, ("damping",)),
          Case("baselines.damped_velocity", "bad value", lambda: baselines.damped_velocity(np.zeros((3, 1)), 2, damping=1.5),
               E.ArkitValueError, ("damping", "[0, 1]"))]
    C += [Case("limb_frame", "wrong type", lambda: limb_frame(None), E.ArkitTypeError, ("frame",)),
          Case("limb_frame", "bad shape", lambda: limb_frame(WALK), E.ShapeError, ("(joint, channel)",)),
          Case("limb_frame", "bad value", lambda: limb_frame(pd.DataFrame({("Foo", "Xrotation"): [1.0]})),
               E.ShapeError, ("rig",)),
          Case("limb_groups", "wrong type", lambda: limb_groups(None), E.ArkitTypeError, ("columns",)),
          Case("limb_groups", "unknown option", lambda: limb_groups(["r_elbow/Xrotation"], limbs=("tail",)),
               E.UnknownOptionError, ("limb", "'tail'")),
          Case("limb_groups", "empty", lambda: limb_groups(["r_elbow/Xrotation"], limbs="left leg"), E.ShapeError,
               ("left leg",))]

    # ---- batch
    from arkit.batch import evaluate_many, fit_many, load_source

    fm = lambda **kw: fit_many([WALK], **{"n_jobs": 1, "channels": ["arm"], **kw})  # noqa: E731
    C += [Case("fit_many", "wrong type", lambda: fit_many(None), E.ArkitTypeError, ("sources",)),
          Case("fit_many", "empty", lambda: fit_many([]), E.ArkitTypeError, ("sources", "empty")),
          Case("fit_many", "wrong type", lambda: fit_many("a.bvh"), E.ArkitTypeError, ("sources",), note="one path"),
          Case("fit_many", "empty", lambda: fm(channels=[]), E.ArkitValueError, ("channels", "empty")),
          Case("fit_many", "bad value", lambda: fm(fps=-1.0), E.ArkitValueError, ("fps",)),
          Case("evaluate_many", "wrong type", lambda: evaluate_many(None, GROUPS), E.ArkitTypeError, ("sources",)),
          Case("evaluate_many", "bad value", lambda: evaluate_many([WALK], GROUPS, fps=-1.0, n_jobs=1), E.ArkitValueError,
               ("fps",)),
          Case("evaluate_many", "unknown option", lambda: evaluate_many([WALK], GROUPS, fps=None, n_jobs=1, bogus=1),
               E.UnknownOptionError, ("'bogus'",)),
          Case("load_source", "wrong type", lambda: load_source(3), E.ArkitTypeError, ("source",))]
    C += option_cases("fit_many", lambda m: fm(method=m), "method")
    C += option_cases("fit_many", lambda c: fm(criterion=c), "criterion")
    C += order_cases("fit_many", lambda o: fm(max_order=o), "max_order", None)
    C += order_cases("fit_many", lambda j: fm(n_jobs=j), "n_jobs", None, minimum=1)

    # ---- plot
    from arkit import plot

    C += series_cases("plot_acf", lambda y: plot.plot_acf(y), "y",
                      override={"length-1": (E.ConstantSeriesError, ("constant",))})
    C += series_cases("plot_pacf", lambda y: plot.plot_pacf(y), "y",
                      override={"length-1": (E.ConstantSeriesError, ("constant",))})
    C += order_cases("plot_acf", lambda k: plot.plot_acf(Y, nlags=k), "nlags", None, minimum=1)
    C += [Case("plot_acf", "bad value", lambda: plot.plot_acf(np.ones(10)), E.ConstantSeriesError, ("y", "constant")),
          Case("plot_acf", "overflow", lambda: plot.plot_acf(Y * 1e300), E.ArkitValueError, ("y", "magnitude")),
          Case("plot_acf", "bad value", lambda: plot.plot_acf(Y, alpha=2.0), E.ArkitValueError, ("alpha",)),
          Case("plot_pacf", "bad value", lambda: plot.plot_pacf(Y, alpha=np.nan), E.NonFiniteError, ("alpha",)),
          Case("plot_criteria", "wrong type", lambda: plot.plot_criteria(None), E.ArkitTypeError, ("table",)),
          Case("plot_criteria", "str dtype", lambda: plot.plot_criteria(pd.DataFrame({"a": ["x"]})), E.ArkitTypeError,
               ("table", "numeric")),
          Case("plot_criteria", "empty", lambda: plot.plot_criteria(pd.DataFrame()), E.ArkitTypeError, ("table",)),
          Case("plot_roots", "wrong type", lambda: plot.plot_roots(None), E.ArkitTypeError, ("model",)),
          Case("plot_roots", "wrong type", lambda: plot.plot_roots("abc"), E.ArkitTypeError, ("model",), note="str"),
          Case("plot_residuals", "wrong type", lambda: plot.plot_residuals(None), E.ArkitTypeError, ("fit", "arfit")),
          Case("plot_residuals", "wrong type", lambda: plot.plot_residuals(_model_fit().model), E.ArkitTypeError,
               ("fit",), note="a model"),
          Case("plot_residual_hist", "negative order", lambda: plot.plot_residual_hist(_model_fit(), bins=0),
               E.OrderError, ("bins",)),
          Case("plot_residual_hist", "non-integer order", lambda: plot.plot_residual_hist(_model_fit(), bins=2.0),
               E.OrderError, ("bins",)),
          Case("plot_ljungbox", "wrong type", lambda: plot.plot_ljungbox(_model_fit(), alpha="x"), E.ArkitTypeError,
               ("alpha",))]
    t = pd.Series(np.sin(np.arange(100) / 8))
    gm = pd.Series(np.arange(100) >= 60)
    C += [Case("plot_gap_forecast", "wrong type", lambda: plot.plot_gap_forecast(None, t, gm * 0.01, gm),
               E.ArkitTypeError, ("truth",)),
          Case("plot_gap_forecast", "wrong type", lambda: plot.plot_gap_forecast(t.to_numpy(), t, gm * 0.01, gm),
               E.ArkitTypeError, ("truth", "series"), note="array"),
          Case("plot_gap_forecast", "bad shape", lambda: plot.plot_gap_forecast(t, t[:50], gm * 0.01, gm),
               E.ShapeError, ("prediction", "100")),
          Case("plot_gap_forecast", "str dtype", lambda: plot.plot_gap_forecast(t, "abc", gm * 0.01, gm),
               E.ArkitTypeError, ("prediction",)),
          Case("plot_gap_forecast", "bad value", lambda: plot.plot_gap_forecast(t, t, gm * 0.01, gm, alpha=2.0),
               E.ArkitValueError, ("alpha",)),
          Case("plot_gap_forecast", "bad value", lambda: plot.plot_gap_forecast(t, t, gm * -1.0, gm),
               E.ArkitValueError, ("variance", "non-negative"))]
    C += order_cases("plot_ljungbox", lambda k: plot.plot_ljungbox(_model_fit(), lags=k), "lags", None, minimum=1)

    # ---- Kalman filter, forecasts, gaps
    from arkit import KalmanFilter, predict_gaps
    from arkit.kalman import filter_batch

    m = ARModel([0.6, -0.2], 1.0, mean=3.0)
    yg = m.simulate(200, seed=0)
    yg[50:70] = np.nan
    kf = KalmanFilter(m)
    C += [Case("KalmanFilter", "wrong type", lambda: KalmanFilter("abc"), E.ArkitTypeError, ("model", "statespace")),
          Case("KalmanFilter", "wrong type", lambda: KalmanFilter(np.eye(2)), E.ArkitTypeError,
               ("model", "to_statespace"), note="a matrix, not a model"),
          Case("KalmanFilter", "unstable model", lambda: KalmanFilter(ARModel([1.0], 1.0)), E.UnstableModelError,
               ("stationary", "modulus 1", "diffuse")),
          Case("KalmanFilter", "unstable model", lambda: KalmanFilter(ARModel([0.5, 0.6], 1.0)), E.UnstableModelError,
               ("stationary",), note="explosive"),
          Case("KalmanFilter", "bad value", lambda: KalmanFilter(m, init="known"), E.ArkitValueError, ("x0", "p0")),
          Case("KalmanFilter", "bad shape", lambda: KalmanFilter(m, init="known", x0=[1, 2, 3], P0=np.eye(2)),
               E.ShapeError, ("x0", "(2,)")),
          Case("KalmanFilter", "nan", lambda: KalmanFilter(m, init="known", x0=[np.nan, 0], P0=np.eye(2)),
               E.NonFiniteError, ("x0",)),
          Case("KalmanFilter", "str dtype", lambda: KalmanFilter(m, init="known", x0="ab", P0=np.eye(2)),
               E.ArkitTypeError, ("x0",)),
          Case("KalmanFilter", "bad value", lambda: KalmanFilter(m, init="known", x0=[0, 0], P0=-np.eye(2)),
               E.ArkitValueError, ("p0", "semi-definite")),
          Case("KalmanFilter", "bad shape", lambda: KalmanFilter(m, init="known", x0=[0, 0], P0=np.eye(3)),
               E.ShapeError, ("p0",)),
          Case("KalmanFilter", "bad value", lambda: KalmanFilter(m, x0=[0, 0]), E.ArkitValueError, ("x0", "known")),
          Case("KalmanFilter", "bad value", lambda: KalmanFilter(m, init="diffuse", diffuse_var=0), E.ArkitValueError,
               ("diffuse_var",)),
          Case("KalmanFilter", "inf", lambda: KalmanFilter(m, init="diffuse", diffuse_var=np.inf), E.NonFiniteError,
               ("diffuse_var",))]
    C += option_cases("KalmanFilter", lambda i: KalmanFilter(m, init=i), "init")
    C += series_cases("KalmanFilter.filter", lambda y: kf.filter(y), "y", BAD_PANEL,
                      skip=("length-1", "nan"), override={"2-D": (E.ShapeError, ("2-d",))})
    C += [Case("KalmanFilter.filter", "nan", lambda: kf.filter(np.full(20, np.nan)), E.InsufficientDataError,
               ("y", "no observed values"), note="NaN is missing: all of it"),
          Case("KalmanFilter.filter", "bad shape", lambda: kf.filter(np.c_[Y, Y]), E.ShapeError, ("y", "2 channel")),
          Case("KalmanFilter.filter", "overflow", lambda: kf.filter(Y * 1e200), E.ArkitValueError,
               ("magnitude", "e+200", "rescale"), note="data of size 1e200"),
          Case("KalmanFilter.filter", "unstable model",
               lambda: KalmanFilter(StateSpace.from_ar(ARModel([1.2], 1.0), obs_var=1.0), init="diffuse").filter(
                   np.r_[np.arange(50.0), np.full(5000, np.nan)]), E.ArkitValueError, ("diverged", "explosive"),
               note="explosive over a gap")]
    res = kf.filter(yg)
    C += order_cases("KalmanResult.forecast", lambda s_: res.forecast(s_), "steps", None, minimum=1)
    C += order_cases("KalmanFilter.forecast", lambda s_: kf.forecast(s_), "steps", None, minimum=1)
    C += [Case("KalmanFilter.forecast", "bad shape", lambda: kf.forecast(3, index=[1, 2]), E.ShapeError, ("index",)),
          Case("KalmanFilter.forecast", "wrong type", lambda: kf.forecast(3, index="abc"), E.ArkitTypeError, ("index",)),
          Case("Forecast.conf_int", "bad value", lambda: res.forecast(3).conf_int(alpha=2.0), E.ArkitValueError,
               ("alpha",)),
          Case("Forecast.conf_int", "wrong type", lambda: res.forecast(3).conf_int(alpha="x"), E.ArkitTypeError,
               ("alpha",))]
    two = np.c_[yg, Y]
    C += [Case("filter_batch", "wrong type", lambda: filter_batch("ab", two), E.ArkitTypeError, ("models",)),
          Case("filter_batch", "bad shape", lambda: filter_batch([m], two), E.ShapeError, ("1 models", "2 columns")),
          Case("filter_batch", "bad value", lambda: filter_batch({"a": m}, pd.DataFrame({"a": Y, "b": Y})), E.UnknownNameError,
               ("models", "'b'")),
          Case("filter_batch", "wrong type", lambda: filter_batch([m, 3], two), E.ArkitTypeError, ("models[1]",)),
          Case("filter_batch", "unknown option", lambda: filter_batch([m, m], two, init="known"), E.ArkitValueError,
               ("init",)),
          Case("filter_batch", "unknown option", lambda: filter_batch([m, m], two, init="bogus"), E.UnknownOptionError,
               ("init",), note="bogus"),
          Case("filter_batch", "unstable model", lambda: filter_batch([m, ARModel([1.0], 1.0)], two),
               E.UnstableModelError, ("column 1", "stationary")),
          Case("filter_batch", "nan", lambda: filter_batch([m, m], np.c_[Y, np.full(200, np.nan)]),
               E.InsufficientDataError, ("column 1", "no observed")),
          Case("filter_batch", "inf", lambda: filter_batch([m, m], np.c_[Y, _with(Y, 3, np.inf)]), E.NonFiniteError,
               ("data", "inf")),
          Case("filter_batch", "str dtype", lambda: filter_batch([m, m], np.array([["a", "b"]] * 10)), E.ArkitTypeError,
               ("data",)),
          Case("filter_batch", "2-D", lambda: filter_batch([m, m], np.zeros((3, 3, 2))), E.ShapeError, ("data",),
               note="3-D"),
          Case("filter_batch", "bad shape", lambda: filter_batch([VARModel(A, np.eye(2)).to_statespace()], Y[:, None]),
               E.ShapeError, ("univariate",)),
          Case("BatchResult[]", "order too large", lambda: filter_batch([m, m], two)[5], E.ArkitValueError,
               ("5", "out of range")),
          Case("BatchResult[]", "bad value", lambda: filter_batch([m, m], two)["x"], E.ArkitValueError, ("'x'",))]
    C += series_cases("predict_gaps", lambda y: predict_gaps(y), "frame", BAD_PANEL, skip=("length-1", "2-D", "nan"))
    C += [Case("predict_gaps", "nan", lambda: predict_gaps(np.full(10, np.nan)), E.InsufficientDataError,
               ("channel 0", "no observed")),
          Case("predict_gaps", "2-D", lambda: predict_gaps(Y.reshape(2, 10, 10)), E.ShapeError, ("frame", "1-d or 2-d")),
          Case("predict_gaps", "wrong type", lambda: predict_gaps(yg, causal="no"), E.ArkitTypeError, ("causal",)),
          Case("predict_gaps", "overflow", lambda: predict_gaps(yg * 1e200), E.ArkitValueError, ("magnitude",)),
          Case("GapPrediction.conf_int", "bad value", lambda: predict_gaps(yg).conf_int(alpha=2.0), E.ArkitValueError,
               ("alpha",)),
          Case("GapPrediction.conf_int", "wrong type", lambda: predict_gaps(yg).conf_int(alpha="x"), E.ArkitTypeError,
               ("alpha",))]
    from arkit.gaps import predict_gaps_var

    Yg2 = Y2.copy()
    Yg2[50:70, 0] = np.nan
    C += series_cases("predict_gaps_var", lambda y: predict_gaps_var(y), "frame", BAD_PANEL,
                      skip=("length-1", "2-D", "nan", "empty", "unsorted index", "duplicated index", "non-uniform index",
                            "inf"))
    C += [Case("predict_gaps_var", "nan", lambda: predict_gaps_var(np.c_[Yg2, np.full(200, np.nan)]),
               E.InsufficientDataError, ("channel 2", "no observed")),
          Case("predict_gaps_var", "inf", lambda: predict_gaps_var(np.where(np.isnan(Yg2), np.inf, Yg2)),
               E.NonFiniteError, ("frame", "inf")),
          Case("predict_gaps_var", "unsorted index",
               lambda: predict_gaps_var(pd.DataFrame(Yg2, index=np.r_[1, 0, np.arange(2, 200)])), E.ShapeError,
               ("frame", "unsorted")),
          Case("predict_gaps_var", "overflow", lambda: predict_gaps_var(Yg2 * 1e150), E.ArkitValueError,
               ("variances", "rescale")),
          Case("KalmanFilter", "overflow", lambda: KalmanFilter(ARModel([0.5], 1e260)), E.ArkitValueError,
               ("variances", "rescale"))]
    C += option_cases("predict_gaps_var", lambda x: predict_gaps_var(Yg2, method=x), "method")
    C += order_cases("predict_gaps_var", lambda o: predict_gaps_var(Yg2, order=o), "order", None)
    C += option_cases("predict_gaps", lambda x: predict_gaps(yg, method=x), "method")
    C += option_cases("predict_gaps", lambda x: predict_gaps(yg, on=x), "on")
    C += order_cases("predict_gaps", lambda o: predict_gaps(yg, order=o), "order", None)
    C += order_cases("predict_gaps", lambda o: predict_gaps(yg, max_order=o), "max_order", None)

    # ---- tracking
    C += _tracking_cases(tmp)
    from _families import build as second_round

    C += second_round(tmp)

    # ---- safe output
    from arkit._files import atomic_write, prepare_out_dir

    keep = _tmp_file(tmp, "keep.txt", "keep")
    C += [Case("atomic_write", "bad value", lambda: atomic_write(keep, lambda p: p.write_text("x")),
               E.ArkitValueError, ("keep.txt", "exists", "force")),
          Case("atomic_write", "bad value", lambda: atomic_write(tmp, lambda p: p.write_text("x"), force=True),
               E.ArkitValueError, ("directory",), note="a folder"),
          Case("prepare_out_dir", "bad value", lambda: prepare_out_dir(keep), E.ArkitValueError, ("not a folder",)),
          Case("prepare_out_dir", "bad value", lambda: prepare_out_dir(tmp), E.ArkitValueError, ("not empty", "force"))]
    return _numbered(C)


def _with_nan(frame: pd.DataFrame, column) -> pd.DataFrame:
    out = frame.copy()
    out.loc[out.index[0], column] = np.nan
    return out


def _tracking_cases(tmp) -> list[Case]:
    from arkit.tracking import (Body, Camera, GradientTracker, draw_overlay, read_frames, render_motion, track_video,
                                write_overlays)

    body = Body.human()
    cam = Camera.side_view(body, (160, 120))
    rest = body.rest_pose()
    knee = ("RightLeg", "Xrotation")
    frames = np.zeros((3, 120, 160), np.uint8)
    poses = pd.DataFrame([body.vector(rest)] * 3, columns=pd.MultiIndex.from_tuples(body.channels))
    (tmp / "notes.mp4").write_text("not a video")
    (tmp / "empty.mp4").write_bytes(b"")
    (tmp / "afile").write_text("x")
    tr = lambda **kw: GradientTracker(body, cam, dofs=[knee], **kw)  # noqa: E731
    C = [Case("Camera", "bad value", lambda: Camera(0, 1, 1), E.ArkitValueError, ("f", "positive")),
         Case("Camera", "wrong type", lambda: Camera("a", 1, 1), E.ArkitTypeError, ("f",)),
         Case("Camera", "nan", lambda: Camera(1, np.nan, 1), E.NonFiniteError, ("cx",)),
         Case("Camera", "str dtype", lambda: Camera(1, "a", 1), E.ArkitTypeError, ("cx",)),
         Case("Camera", "bad value", lambda: Camera(1, 1, 1, R=np.ones((3, 3))), E.ArkitValueError, ("r",)),
         Case("Camera", "bad shape", lambda: Camera(1, 1, 1, R=np.eye(2)), E.ShapeError, ("r",)),
         Case("Camera", "bad shape", lambda: Camera(1, 1, 1, t=[1, 2]), E.ShapeError, ("t", "3")),
         Case("Camera", "bad value", lambda: Camera(1, 1, 1, size=(0, 3)), E.OrderError, ("size", "width")),
         Case("Camera", "str dtype", lambda: Camera(1, 1, 1, size="ab"), E.ShapeError, ("size",)),
         Case("Camera", "non-integer order", lambda: Camera(1, 1, 1, size=(10.7, 3)), E.OrderError, ("size",)),
         Case("Camera.project", "nan", lambda: cam.project([[np.nan, 0, 0]]), E.NonFiniteError, ("x", "nan")),
         Case("Camera.project", "str dtype", lambda: cam.project("abc"), E.ArkitTypeError, ("x",)),
         Case("Camera.project", "bad shape", lambda: cam.project([1, 2]), E.ShapeError, ("x", "(n, 3)")),
         Case("Camera.side_view", "wrong type", lambda: Camera.side_view("x"), E.ArkitTypeError, ("body",)),
         Case("Camera.side_view", "unknown option", lambda: Camera.side_view(body, side="top"), E.UnknownOptionError,
              ("side",)),
         Case("Camera.scaled", "bad value", lambda: cam.scaled(0), E.ArkitValueError, ("factor",)),
         Case("Body.from_bvh", "missing file", lambda: Body.from_bvh(tmp / "no.bvh"), E.DataFormatError, ("no such file",)),
         Case("Body.from_bvh", "wrong type", lambda: Body.from_bvh(3), E.ArkitTypeError, ("source",)),
         Case("Body.human", "bad value", lambda: Body.human(dofs=[("Nope", "Xrotation")]), E.ArkitValueError, ("nope",)),
         Case("Body.vector", "nan", lambda: body.vector(rest * np.nan), E.NonFiniteError, ("pose", "nan")),
         Case("Body.vector", "bad shape", lambda: body.vector(np.zeros(3)), E.ShapeError, ("pose",)),
         Case("Body.vector", "str dtype", lambda: body.vector("abc"), E.ArkitTypeError, ("pose",)),
         Case("Body.points", "nan", lambda: body.points(np.full(body.n_channels, np.nan)), E.NonFiniteError, ("pose",)),
         Case("Body.transforms", "nan", lambda: body.transforms(np.full(body.n_channels, np.nan)), E.NonFiniteError,
              ("pose",)),
         Case("Body.dof_segments", "bad value", lambda: body.dof_segments(("Nope", "X")), E.UnknownNameError, ("dof",)),
         Case("GradientTracker", "wrong type", lambda: GradientTracker("x", cam), E.ArkitTypeError, ("body",)),
         Case("GradientTracker", "wrong type", lambda: GradientTracker(body, "x"), E.ArkitTypeError, ("camera",)),
         Case("GradientTracker", "empty", lambda: GradientTracker(body, []), E.ArkitTypeError, ("camera",)),
         Case("GradientTracker", "wrong type", lambda: tr(predictor=3), E.ArkitTypeError, ("predictor",)),
         Case("GradientTracker", "wrong type", lambda: tr(iterations="ab"), E.ArkitTypeError, ("iterations",)),
         Case("GradientTracker", "bad shape", lambda: tr(iterations=(1, 2, 3)), E.ArkitValueError, ("iterations",)),
         Case("GradientTracker", "nan", lambda: tr(lose_support=np.nan), E.NonFiniteError, ("lose_support",)),
         Case("GradientTracker", "bad value", lambda: tr(lose_support=5), E.ArkitValueError, ("lose_support", "fraction")),
         _flag("GradientTracker", lambda v: tr(shading=v), "shading"),
         Case("GradientTracker", "bad value", lambda: GradientTracker(body, cam, dofs=[("Nope", "X")]), E.ArkitValueError,
              ("nope",), note="dofs"),
         Case("GradientTracker", "bad value", lambda: tr(limits={knee: (1, 0)}), E.ArkitValueError, ("limits",)),
         Case("GradientTracker.track", "bad shape", lambda: tr().track(np.zeros((3, 10, 10), np.uint8), rest),
              E.ShapeError, ("10",)),
         Case("GradientTracker.track", "2-D", lambda: tr().track(np.zeros((120, 160), np.uint8), rest), E.ShapeError,
              ("frames",)),
         Case("GradientTracker.track", "empty", lambda: tr().track(np.zeros((0, 120, 160), np.uint8), rest),
              E.ShapeError, ("frames",)),
         Case("GradientTracker.track", "nan", lambda: tr().track(np.full((3, 120, 160), np.nan), rest),
              E.NonFiniteError, ("frames", "nan")),
         Case("GradientTracker.track", "str dtype", lambda: tr().track(np.full((3, 120, 160), "a"), rest),
              E.ArkitTypeError, ("frames",)),
         Case("GradientTracker.track", "missing file", lambda: tr().track(tmp / "no.mp4", rest), E.DataFormatError,
              ("no.mp4", "does not exist")),
         Case("GradientTracker.track", "bad value", lambda: tr().track(tmp / "notes.mp4", rest), E.DataFormatError,
              ("notes.mp4", "could not be opened"), note="not a video"),
         Case("GradientTracker.track", "wrong type", lambda: tr().track(frames, "abc"), E.ArkitTypeError, ("initial",)),
         Case("GradientTracker.track", "bad value", lambda: tr().track(frames, pd.Series({knee: 0.0})),
              E.ArkitValueError, ("initial", "lacks")),
         Case("GradientTracker.track", "bad value", lambda: tr().track(frames, rest, known=pd.DataFrame({("Nope", "X"): [1.0] * 3})),
              E.UnknownNameError, ("known", "not channels")),
         Case("GradientTracker.track", "bad shape", lambda: tr().track(frames, rest, known=pd.DataFrame({("Hips", "Xposition"): [1.0]})),
              E.ShapeError, ("known", "1 rows")),
         Case("GradientTracker.track", "nan", lambda: tr().track(frames, rest, known=pd.DataFrame({("Hips", "Xposition"): [np.nan] * 3})),
              E.ArkitValueError, ("known", "nan")),
         Case("GradientTracker.track", "bad value", lambda: tr().track(frames, rest, frame_rate=0), E.ArkitValueError,
              ("frame_rate", "positive")),
         Case("GradientTracker.track", "wrong type", lambda: tr().track(frames, rest, frame_rate="a"), E.ArkitTypeError,
              ("frame_rate",)),
         Case("render_motion", "wrong type", lambda: render_motion(body, "abc", cam, (160, 120)), E.ArkitTypeError, ("angles",)),
         Case("render_motion", "nan", lambda: render_motion(body, poses.assign(**{}).pipe(_with_nan, knee), cam, (160, 120)),
              E.ArkitValueError, ("nan",)),
         Case("render_motion", "wrong type", lambda: render_motion(body, pd.DataFrame({knee: [0.0, 1.0]}), "cam"),
              E.ArkitTypeError, ("camera",)),
         Case("draw_overlay", "str dtype", lambda: draw_overlay("x", body, rest, cam), E.ArkitTypeError, ("image",)),
         Case("draw_overlay", "bad shape", lambda: draw_overlay(np.zeros(10), body, rest, cam), E.ShapeError, ("image",)),
         Case("write_overlays", "bad value", lambda: write_overlays(frames, body, poses, cam, tmp / "afile"),
              E.ArkitValueError, ("afile", "cannot write")),
         Case("write_overlays", "negative order", lambda: write_overlays(frames, body, poses, cam, tmp / "ov", every=0),
              E.OrderError, ("every",)),
         Case("track_video", "wrong type", lambda: track_video(tmp / "no.mp4", body, "cam", rest), E.ArkitTypeError,
              ("camera",)),
         Case("track_video", "missing file", lambda: track_video(tmp / "no.mp4", body, cam, rest), E.DataFormatError,
              ("does not exist",)),
         Case("read_frames", "wrong type", lambda: read_frames(None), E.ArkitTypeError, ("source",)),
         Case("read_frames", "wrong type", lambda: read_frames(b"x.mp4"), E.ArkitTypeError, ("source",), note="bytes"),
         Case("read_frames", "missing file", lambda: read_frames(tmp), E.DataFormatError, ("folder",)),
         Case("read_frames", "empty", lambda: read_frames(tmp / "empty.mp4"), E.DataFormatError, ("empty.mp4",)),
         Case("read_frames", "bad value", lambda: read_frames(tmp / "notes.mp4"), E.DataFormatError, ("notes.mp4",)),
         Case("read_frames", "bad shape", lambda: read_frames(tmp / "notes.mp4", size=(0, 10)), E.OrderError, ("size",)),
         Case("read_frames", "str dtype", lambda: read_frames(tmp / "notes.mp4", size="ab"), E.ShapeError, ("size",)),
         Case("read_frames", "non-integer order", lambda: read_frames(tmp / "notes.mp4", size=(32.5, 24)), E.OrderError,
              ("size",)),
         Case("read_frames", "negative order", lambda: read_frames(tmp / "notes.mp4", start=-1), E.OrderError, ("start",)),
         Case("read_frames", "bad value", lambda: read_frames(tmp / "notes.mp4", start=5, stop=5), E.ShapeError,
              ("stop", "start"))]
    return C


def _numbered(cases: list[Case]) -> list[Case]:
    """Give repeated ids a ``#2``, ``#3``... so that every case has its own test id."""
    import dataclasses

    seen: dict[str, int] = {}
    out = []
    for c in cases:
        seen[c.id] = seen.get(c.id, 0) + 1
        if seen[c.id] > 1:
            c = dataclasses.replace(c, note=f"{c.note} #{seen[c.id]}".strip())
        out.append(c)
    return out
