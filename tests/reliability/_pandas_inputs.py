"""The crossed generator: dtype x index type x missing-value pattern x public entry point.

Every public entry point that takes data meets every pandas dtype, every kind of index and
every pattern of missing values (NaN or ``pd.NA``, whichever the dtype holds), crossed. The
oracle is written from the documented rules, not from the code:

- a dtype is numeric (numpy ints, uints, floats, bools; nullable ``Int64``/``Float64``/
  ``boolean``; sparse; object arrays of numbers) or refused with an ``ArkitTypeError`` whose
  message names the kind (text, categorical, complex, dtype);
- a time index (datetime, naive or tz-aware; timedelta; period; numeric) must be complete,
  sorted, unique and uniform, else a ``ShapeError`` naming which; text labels are labels;
- a missing value is refused by the entry points that need complete data (``NonFiniteError``
  naming NaN) and predicted or carried by the others;
- when everything is valid, the call works and its output is finite (where the input was).

``cases()`` lists every combination with its expected outcome; the report counts them.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from arkit import ARModel, KalmanFilter, errors, fit_ar, fit_var, predict_gaps, predict_gaps_var, select_order
from arkit.batch import evaluate_many, fit_many
from arkit.evaluate import baselines, occlusion_benchmark
from arkit.evaluate.predictors import inertial
from arkit.io import read_angles, resample, unwrap_angles, write_angles

N = 160
_RNG = np.random.default_rng(7)
BASE = np.c_[ARModel([1.6, -0.8], 1.0).simulate(N, seed=3), ARModel([0.9], 1.0).simulate(N, seed=4)] * 5


# -- dtypes: name -> (make(values with NaN) -> Series, numeric?, words of the refusal) -----------
def _nullable(dtype):
    def make(x):
        s = pd.Series(x).astype(dtype) if dtype not in ("Int64",) else pd.Series(np.round(x)).astype(dtype)
        return s
    return make


def _bool_nullable(x):
    return pd.Series([pd.NA if np.isnan(v) else bool(v > 0) for v in x], dtype="boolean")


DTYPES: dict[str, tuple[Callable, bool, tuple]] = {
    "float64": (lambda x: pd.Series(x), True, ()),
    "float32": (lambda x: pd.Series(x.astype(np.float32)), True, ()),
    "int64": (lambda x: pd.Series(np.round(x).astype(np.int64)), True, ()),
    "uint16": (lambda x: pd.Series(np.round(x - np.nanmin(x)).astype(np.uint16)), True, ()),
    "bool": (lambda x: pd.Series(x > 0), True, ()),
    "Int64": (_nullable("Int64"), True, ()),
    "Float64": (_nullable("Float64"), True, ()),
    "boolean": (_bool_nullable, True, ()),
    "Sparse[float64]": (lambda x: pd.Series(pd.arrays.SparseArray(x)), True, ()),
    "object numbers": (lambda x: pd.Series([None if np.isnan(v) else float(v) for v in x], dtype=object), True, ()),
    "object text": (lambda x: pd.Series([None if np.isnan(v) else f"{v:.6f}" for v in x], dtype=object), False,
                    ("text", "pd.to_numeric")),
    "string": (lambda x: pd.Series([pd.NA if np.isnan(v) else f"{v:.6f}" for v in x], dtype="string"), False,
               ("text", "pd.to_numeric")),
    "category": (lambda x: pd.Series(np.round(x)).astype("category"), False, ("categorical",)),
    "complex": (lambda x: pd.Series(x + 0.5j), False, ("real",)),
    "datetime values": (lambda x: pd.Series(pd.to_datetime(np.nan_to_num(x) * 1e9)), False, ("numeric",)),
}
#: dtypes that cannot hold a missing value (pandas itself would change the dtype)
NO_MISSING = {"int64", "uint16", "bool", "complex", "datetime values", "category"}


# -- indexes: name -> (make(n) -> Index, a valid time axis or labels?, words of the refusal) -------
def _swap(index):
    values = list(index)
    values[5], values[6] = values[6], values[5]
    return pd.Index(values)


INDEXES: dict[str, tuple[Callable, bool, tuple]] = {
    "RangeIndex": (lambda n: pd.RangeIndex(n), True, ()),
    "int index": (lambda n: pd.Index(np.arange(n) * 4 + 100), True, ()),
    "Int64 index": (lambda n: pd.Index(np.arange(n), dtype="Int64"), True, ()),
    "float seconds": (lambda n: pd.Index(np.arange(n) / 100.0), True, ()),
    "TimedeltaIndex": (lambda n: pd.timedelta_range(0, periods=n, freq="10ms", name="time"), True, ()),
    "DatetimeIndex": (lambda n: pd.date_range("2021-03-28 01:59:59", periods=n, freq="10ms"), True, ()),
    "tz-aware across DST": (lambda n: pd.date_range("2021-10-31 00:59:59.5", periods=n, freq="10ms", tz="UTC")
                            .tz_convert("Europe/Berlin"), True, ()),
    "PeriodIndex": (lambda n: pd.period_range("2021-01-01", periods=n, freq="s"), True, ()),
    "text labels": (lambda n: pd.Index([f"frame{i}" for i in range(n)]), True, ()),
    "unsorted Timedelta": (lambda n: _swap(pd.timedelta_range(0, periods=n, freq="10ms")), False, ("unsorted",)),
    "duplicated Period": (lambda n: pd.PeriodIndex(list(pd.period_range("2021", periods=n - 1, freq="s"))[:1]
                                                   + list(pd.period_range("2021", periods=n - 1, freq="s"))),
                          False, ("duplicated",)),
    "non-uniform tz-aware": (lambda n: pd.DatetimeIndex(pd.date_range("2021", periods=n, freq="10ms", tz="UTC")
                                                        .delete(50).append(pd.DatetimeIndex(["2030-01-01"], tz="UTC"))),
                             False, ("non-uniform",)),
    "float index with NaN": (lambda n: pd.Index(np.r_[np.arange(n - 1) / 100.0, np.nan]), False, ("missing value",)),
    "Datetime with NaT": (lambda n: pd.DatetimeIndex(list(pd.date_range("2021", periods=n - 1, freq="10ms")) + [pd.NaT]),
                          False, ("missing value",)),
}

# -- missing-value patterns: name -> rows of channel 0 that are missing ------------------------------
MISSING: dict[str, Callable[[int], np.ndarray]] = {
    "complete": lambda n: np.zeros(n, bool),
    "one missing": lambda n: np.arange(n) == 70,
    "a gap": lambda n: (np.arange(n) >= 80) & (np.arange(n) < 96),
    "all missing": lambda n: np.ones(n, bool),
}


@functools.lru_cache(maxsize=None)
def _frame(dtype: str, index: str, missing: str) -> pd.DataFrame:
    values = BASE.copy()
    values[MISSING[missing](N), 0] = np.nan
    make = DTYPES[dtype][0]
    frame = pd.DataFrame({"a": make(values[:, 0]), "b": make(values[:, 1])})
    frame.index = INDEXES[index][0](N)
    return frame


def make_frame(dtype: str, index: str, missing: str) -> pd.DataFrame:
    """The input of one combination (made once; each call gets its own copy)."""
    return _frame(dtype, index, missing).copy()


# -- entry points -------------------------------------------------------------------------------
ZV = {"zero velocity": inertial(baselines.zero_velocity)}


def _finite(*arrays) -> bool:
    return all(np.isfinite(np.asarray(a, dtype=float)).all() for a in arrays)


def _forecast(f):
    kf = KalmanFilter(ARModel([0.5], 1.0).to_statespace(obs_var=0.1))
    fc = kf.filter(f["a"]).forecast(5)
    assert len(fc.index) == 5
    if isinstance(f.index, pd.DatetimeIndex) and f.index.tz is not None:
        assert (np.diff(fc.index.as_unit("ns").asi8) == np.diff(f.index.as_unit("ns").asi8)[0]).all()
    return fc.mean, fc.var, fc.conf_int(1e-12)


def _round_trip(f, tmp):
    path = write_angles(f, tmp / "crossed.csv", overwrite=True)
    back = read_angles(path)
    np.testing.assert_array_equal(np.isnan(back.to_numpy(dtype=float)), f.isna().to_numpy())
    return np.nan_to_num(back.to_numpy(dtype=float))


def _fit_many(f):
    table = fit_many([f], method="burg", max_order=6, channels=["a"], n_jobs=1)
    if table["error"].notna().any():
        raise _RowError(table["error"].dropna().iloc[0])
    return table["burg_sigma2"]


def _evaluate_many(f):
    res = evaluate_many([f], {"a": ["a"]}, fps=None, gaps=(6,), seed_frames=30, step=60, predictors=ZV, n_boot=10)
    return res.summary["rmse"]


class _RowError(errors.ArkitValueError):
    """fit_many reports a bad source as an error row; the crossed test reads the row as the error."""


@dataclass(frozen=True)
class EntryPoint:
    call: Callable  # (frame, tmp) -> arrays that must be finite
    missing: str  # "refuse": needs complete data; "accept": takes NaN; "carry": keeps NaN as NaN
    labels_ok: bool = True  # whether a text-label index is fine (write_angles needs a time axis)


ENTRY_POINTS: dict[str, EntryPoint] = {
    "fit_ar": EntryPoint(lambda f, t: (lambda r: (r.coef, r.sigma2))(fit_ar(f["a"], max_order=6)), "refuse"),
    "select_order": EntryPoint(lambda f, t: select_order(f, max_order=6).to_numpy(dtype=float), "refuse"),
    "fit_var": EntryPoint(lambda f, t: (lambda r: (r.coef, r.sigma))(fit_var(f, order=1)), "refuse"),
    "KalmanFilter.filter": EntryPoint(lambda f, t: _forecast(f), "accept"),
    "predict_gaps": EntryPoint(lambda f, t: predict_gaps(f, max_order=6).values, "accept"),
    "predict_gaps_var": EntryPoint(lambda f, t: predict_gaps_var(f, order=1).values, "accept"),
    "occlusion_benchmark": EntryPoint(lambda f, t: occlusion_benchmark([f], {"a": ["a"]}, gaps=(6,), seed_frames=30,
                                                                       step=60, predictors=ZV, n_boot=10).summary["rmse"],
                                      "refuse"),
    "fit_many": EntryPoint(lambda f, t: _fit_many(f), "refuse"),
    "evaluate_many": EntryPoint(lambda f, t: _evaluate_many(f), "refuse"),
    "unwrap_angles": EntryPoint(lambda f, t: np.nan_to_num(unwrap_angles(f).to_numpy()), "carry"),
    "resample": EntryPoint(lambda f, t: resample(f, 50, from_fps=100).to_numpy(), "refuse"),
    "write_angles": EntryPoint(lambda f, t: _round_trip(f, t), "carry", labels_ok=False),
}


@dataclass(frozen=True)
class Crossed:
    entry: str
    dtype: str
    index: str
    missing: str
    outcome: str  # "works", "refused" or "either" (all missing where an entry point may do both)
    problems: tuple[tuple[str, ...], ...] = ()  # a refusal names one of these (all its words)

    @property
    def id(self) -> str:
        return f"{self.entry}[{self.dtype}|{self.index}|{self.missing}]"


def expected(entry: str, dtype: str, index: str, missing: str) -> Crossed:
    """What must happen, from the rules in the module docstring. With several problems at once,
    the refusal may name any one of them (arkit checks the index before the values)."""
    ep = ENTRY_POINTS[entry]
    _, numeric, dwords = DTYPES[dtype]
    _, good_index, iwords = INDEXES[index]
    problems = []
    if not numeric:
        problems.append(dwords)
    if not good_index:
        problems.append(iwords)
    if index == "text labels" and not ep.labels_ok:
        problems.append(("time index",))
    if missing != "complete" and ep.missing == "refuse":
        problems.append(("nan",))
    if missing == "all missing" and ep.missing == "accept":
        problems.append(("no observed",))
    if missing == "all missing" and not numeric:
        problems += [("nan",), ("no observed",)]  # an all-missing text column holds no text
    if not problems:
        return Crossed(entry, dtype, index, missing, "works")
    if numeric and good_index and missing == "all missing" and ep.missing == "accept" and (
            index != "text labels" or ep.labels_ok):
        return Crossed(entry, dtype, index, missing, "either", tuple(problems))
    return Crossed(entry, dtype, index, missing, "refused", tuple(problems))


def cases(full: bool | None = None) -> list[Crossed]:
    """Every (entry point, dtype, index, missing pattern) with ``full``; otherwise every
    (entry point, dtype, index) triple with the missing pattern rotating over them, so that
    every pair of levels still meets (the suite's fast default; the report runs it all).
    ``full=None`` reads the environment variable ``ARKIT_CROSSED=full``."""
    import os

    if full is None:
        full = os.environ.get("ARKIT_CROSSED", "") == "full"
    out, patterns = [], list(MISSING)
    for e, entry in enumerate(ENTRY_POINTS):
        for d, dtype in enumerate(DTYPES):
            for i, index in enumerate(INDEXES):
                if dtype in NO_MISSING:
                    chosen = ["complete"]
                else:
                    chosen = patterns if full else [patterns[(e + d + i) % len(patterns)]]
                out += [expected(entry, dtype, index, missing) for missing in chosen]
    return out


def run(case: Crossed, tmp) -> str | None:
    """None when the outcome is what the oracle says, else what went wrong."""
    frame = make_frame(case.dtype, case.index, case.missing)
    call = ENTRY_POINTS[case.entry].call
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = call(frame, tmp)
        except errors.ArkitError as exc:
            if case.outcome == "works":
                return f"refused valid input: {type(exc).__name__}: {exc}"
            text = str(exc).lower()
            if not any(all(w.lower() in text for w in words) for words in case.problems):
                return f"message names none of {list(case.problems)}: {type(exc).__name__}: {exc}"
            if not isinstance(exc, (ValueError, TypeError)):
                return f"{type(exc).__name__} is not a ValueError or TypeError"
            return None
        except Exception as exc:  # noqa: BLE001 -- anything else escaping is the bug looked for
            return f"escaped: {type(exc).__name__}: {exc}"
    if case.outcome == "refused":
        return "accepted input that must be refused"
    if case.outcome == "works":
        arrays = result if isinstance(result, tuple) else (result,)
        if not _finite(*arrays):
            return "non-finite output"
    return None
