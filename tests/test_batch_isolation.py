"""A batch isolates every failure: one bad source, first, middle or last, or one raising predictor,
fails alone, serially, in local processes and on a Dask LocalCluster."""

import numpy as np
import pandas as pd
import pytest

from arkit import datasets
from arkit.batch import evaluate_many, fit_many
from arkit.evaluate.predictors import inertial
from arkit.evaluate import baselines

CHANNELS = ["RightUpLeg_Xrotation", "RightLeg_Xrotation"]
GROUPS = {"knee": ["RightLeg_Xrotation"]}


def _walk(name: str, scale: float = 1.0) -> pd.DataFrame:
    frame = datasets.load("cmu_02_01_right_side")[CHANNELS] * scale
    frame.attrs.update(source=name, frame_rate=120.0)
    return frame


def _text_cell() -> pd.DataFrame:
    frame = _walk("text").astype(object)
    frame.iloc[40, 1] = "n/a?"
    frame.attrs.update(source="text", frame_rate=120.0)
    return frame


@pytest.fixture(scope="module")
def unreadable(tmp_path_factory):
    path = tmp_path_factory.mktemp("bad") / "unreadable.bvh"
    path.write_bytes(b"HIERARCHY\nROOT Hips\n{\n\x00\x01 garbage")
    return path


def _positions(bad):
    good = [_walk("good_a"), _walk("good_b", 0.5)]
    return {"first": [bad, *good], "middle": [good[0], bad, good[1]], "last": [*good, bad]}


def _check_fit(table: pd.DataFrame, bad_name: str, reference: pd.DataFrame) -> None:
    bad = table[table["sequence"] == bad_name]
    assert len(bad) >= 1 and bad["error"].notna().any(), table
    good = table[table["sequence"] != bad_name].reset_index(drop=True)
    assert good["error"].isna().all()
    pd.testing.assert_frame_equal(good, reference)


@pytest.fixture(scope="module")
def reference():
    return fit_many([_walk("good_a"), _walk("good_b", 0.5)], method="burg", max_order=8, n_jobs=1)


@pytest.mark.parametrize("position", ["first", "middle", "last"])
@pytest.mark.parametrize("kind", ["text cell", "unreadable file"])
def test_fit_many_serial_isolates_one_bad_source(position, kind, unreadable, reference):
    bad = _text_cell() if kind == "text cell" else unreadable
    table = fit_many(_positions(bad)[position], method="burg", max_order=8, n_jobs=1)
    name = "text" if kind == "text cell" else "unreadable"
    _check_fit(table, name, reference)
    message = " ".join(table.loc[table["sequence"] == name, "error"].dropna())
    assert ("n/a?" in message and "RightLeg_Xrotation" in table.loc[table["sequence"] == name, "channel"].tolist()
            if kind == "text cell" else "BVHFormatError" in message and "unreadable.bvh" in message)
    if kind == "text cell":  # the frame's good channel is still fitted
        ok = table[(table["sequence"] == "text") & table["error"].isna()]
        assert ok["channel"].tolist() == ["RightUpLeg_Xrotation"]


def test_fit_many_processes_isolate_one_bad_source(unreadable, reference):
    table = fit_many(_positions(_text_cell())["middle"] + [unreadable], method="burg", max_order=8, n_jobs=2)
    assert table.loc[table["sequence"] == "unreadable", "error"].str.contains("BVHFormatError").all()
    _check_fit(table[table["sequence"] != "unreadable"].reset_index(drop=True), "text", reference)


def raising_predictor(window):
    """A user predictor with a bug."""
    raise ZeroDivisionError("the user's predictor divided by zero")


PREDICTORS = {"zero velocity": inertial(baselines.zero_velocity), "broken": raising_predictor}
EVAL = dict(gaps=(6,), seed_frames=30, step=10, n_boot=50)


@pytest.fixture(scope="module")
def eval_reference():
    return evaluate_many([_walk("good_a"), _walk("good_b", 0.5)], GROUPS, n_jobs=1,
                         predictors={"zero velocity": PREDICTORS["zero velocity"]}, **EVAL)


def _check_eval(result, reference, bad_name="text") -> None:
    failed = result.errors.attrs["failed"]
    assert "broken" in failed["good_a"] and "ZeroDivisionError" in failed["good_a"]
    assert "n/a?" in failed[bad_name] or "BVHFormatError" in failed[bad_name]
    pd.testing.assert_frame_equal(result.summary, reference.summary)


@pytest.mark.parametrize("position", ["first", "middle", "last"])
def test_evaluate_many_serial_isolates_a_bad_source_and_a_raising_predictor(position, eval_reference):
    result = evaluate_many(_positions(_text_cell())[position], GROUPS, n_jobs=1, predictors=PREDICTORS, **EVAL)
    _check_eval(result, eval_reference)


def test_evaluate_many_processes_isolate(eval_reference):
    result = evaluate_many(_positions(_text_cell())["middle"], GROUPS, n_jobs=2, predictors=PREDICTORS, **EVAL)
    _check_eval(result, eval_reference)


def test_unpicklable_predictors_are_refused_before_any_task():
    from arkit.errors import ArkitTypeError

    with pytest.raises(ArkitTypeError, match="n_jobs=1"):
        evaluate_many([_walk("a"), _walk("b")], GROUPS, n_jobs=2, predictors={"lambda": lambda w: 1 / 0}, **EVAL)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.parametrize("position", ["first", "middle", "last"])
def test_dask_isolates_one_bad_source_and_a_raising_predictor(position, client, unreadable, reference,
                                                              eval_reference):
    table = fit_many(_positions(unreadable)[position], method="burg", max_order=8, client=client)
    _check_fit(table, "unreadable", reference)
    result = evaluate_many(_positions(_text_cell())[position], GROUPS, client=client, predictors=PREDICTORS, **EVAL)
    _check_eval(result, eval_reference)
    assert np.isfinite(result.summary["rmse"]).all()
