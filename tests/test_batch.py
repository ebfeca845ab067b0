"""Batch fitting and evaluation: serial, local processes and a real Dask LocalCluster agree exactly."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from arkit import datasets
from arkit.batch import evaluate_many, fit_many
from arkit.errors import ArkitTypeError

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "datasets" / "mocap"


def bvh_sources() -> list[Path]:
    shared = sorted(SHARED.rglob("*.bvh")) if SHARED.is_dir() else []
    return shared or [datasets.path("cmu_02_01"), datasets.path("cmu_131_01")]


@pytest.fixture(scope="module")
def sources(tmp_path_factory) -> list:
    bad = tmp_path_factory.mktemp("bad") / "broken.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n"
                   "}\nMOTION\nFrames: 5\nFrame Time: 0.01\n1 2 3\n4 5\n")
    return [*bvh_sources(), bad]


def test_malformed_file_is_an_error_row_and_the_rest_complete(sources):
    table = fit_many(sources, method="burg", n_jobs=1)
    broken = table[table["sequence"] == "broken"]
    assert len(broken) == 1 and broken["channel"].isna().all()
    assert "BVHFormatError" in broken["error"].iloc[0] and "line 11" in broken["error"].iloc[0]
    good = table[table["sequence"] != "broken"]
    assert good["error"].isna().all()
    assert set(good["sequence"]) == {Path(s).stem for s in sources[:-1]}
    assert (good["burg_order"] >= 0).all() and np.isfinite(good["burg_sigma2"]).all()


def test_results_match_a_direct_fit():
    from arkit import fit_ar, read_bvh, unwrap_angles

    path = datasets.path("cmu_02_01")
    table = fit_many([path], method=("burg", "lsq"), channels=["RightArm/Xrotation"], n_jobs=1)
    direct = fit_ar(unwrap_angles(read_bvh(path))[("RightArm", "Xrotation")], method="burg")
    row = table.iloc[0]
    assert row["burg_order"] == direct.order
    np.testing.assert_allclose(row["burg_coef"], direct.coef, rtol=1e-12)


def test_local_processes_equal_serial(sources):
    serial = fit_many(sources[:3], method=("levinson", "burg"), n_jobs=1)
    procs = fit_many(sources[:3], method=("levinson", "burg"), n_jobs=2)
    pd.testing.assert_frame_equal(serial, procs)


def test_bad_sources():
    with pytest.raises(ArkitTypeError):
        fit_many("not-a-list.bvh")
    with pytest.raises(ArkitTypeError):
        fit_many([])


GROUPS = {"right arm": ["RightArm/Xrotation", "RightArm/Yrotation", "RightArm/Zrotation"]}


def _cmu_sources():
    return [s for s in bvh_sources() if s.name in ("02_01.bvh", "01_01.bvh")] or [datasets.path("cmu_02_01")]


def test_evaluate_many_serial_equals_processes():
    from arkit.evaluate.predictors import default_predictors

    kwargs = dict(gaps=(6, 15), seed_frames=30, step=10, predictors=default_predictors())
    a = evaluate_many(_cmu_sources(), GROUPS, n_jobs=1, **kwargs)
    b = evaluate_many(_cmu_sources(), GROUPS, n_jobs=2, **kwargs)
    pd.testing.assert_frame_equal(a.summary, b.summary, rtol=1e-12)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.filterwarnings("ignore::ResourceWarning")
def test_dask_local_cluster_equals_serial(sources):
    distributed = pytest.importorskip("distributed")
    from arkit.evaluate.predictors import default_predictors

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        on_dask = fit_many(sources, method=("lsq", "burg"), client=client)
        kwargs = dict(gaps=(6,), seed_frames=30, step=20, predictors=default_predictors())
        eval_dask = evaluate_many(_cmu_sources(), GROUPS, client=client, **kwargs)
    serial = fit_many(sources, method=("lsq", "burg"), n_jobs=1)
    pd.testing.assert_frame_equal(on_dask, serial)
    eval_serial = evaluate_many(_cmu_sources(), GROUPS, n_jobs=1, **kwargs)
    pd.testing.assert_frame_equal(eval_dask.summary, eval_serial.summary, rtol=1e-12)


def test_every_sequence_failing_raises_a_value_error(tmp_path):
    from arkit.batch import evaluate_many
    from arkit.errors import BatchFailedError

    bad = tmp_path / "broken.bvh"
    bad.write_text("HIERARCHY\nnot a bvh\n")
    with pytest.raises(BatchFailedError, match="every sequence failed") as info:
        evaluate_many([bad], {"arm": ["x"]}, n_jobs=1)
    assert isinstance(info.value, ValueError) and "broken" in str(info.value)


def test_arkit_warnings_go_into_the_row_and_others_are_not_hidden(recwarn):
    from arkit.errors import ArkitWarning

    e = np.random.default_rng(5).standard_normal(300)
    y = np.zeros(300)
    for t in range(1, 300):
        y[t] = 1.02 * y[t - 1] + e[t]  # explosive: least squares keeps a root outside the unit circle
    table = fit_many([pd.DataFrame({"RightArm/Xrotation": y})], method="lsq", max_order=3, n_jobs=1)
    text = table.loc[0, "warnings"]
    assert not table.loc[0, "lsq_stable"]
    assert isinstance(text, str) and text.startswith("UnstableModelWarning") and "not stable" in text
    assert not [w for w in recwarn if issubclass(w.category, ArkitWarning)]
    quiet = fit_many([datasets.path("cmu_02_01")], method="burg", channels=["RightArm/Xrotation"], n_jobs=1)
    assert quiet["warnings"].dtype == object


def test_a_warning_that_is_not_arkits_reaches_the_caller_once(monkeypatch):
    import warnings

    import arkit.ar.fit as ar_fit

    real = ar_fit.fit_ar

    def noisy(*args, **kwargs):
        warnings.warn("something numpy-ish", RuntimeWarning, stacklevel=2)
        return real(*args, **kwargs)

    monkeypatch.setattr(ar_fit, "fit_ar", noisy)
    with pytest.warns(RuntimeWarning, match="numpy-ish") as record:
        table = fit_many([datasets.path("cmu_02_01")], method="burg", channels=["RightArm/Xrotation"], n_jobs=1)
    assert len([w for w in record if w.category is RuntimeWarning]) == 1
    assert "_raise" not in table.columns and table.loc[0, "warnings"] is None
