"""benchmarks/bench_occlusion.py's worker task silences arkit's own warnings only."""

import importlib.util
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from arkit.errors import GapWarning
from arkit.evaluate.fillers import Interpolation

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_occlusion.py"


class _Noisy:
    """The linear fill, with one arkit warning and one warning from elsewhere."""

    def __call__(self, window):
        warnings.warn("an arkit note on the fill", GapWarning)
        warnings.warn("a numerical problem outside arkit", RuntimeWarning)
        return Interpolation("linear")(window)


def test_task_shows_warnings_that_are_not_arkits(monkeypatch):
    spec = importlib.util.spec_from_file_location("bench_occlusion_under_test", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    monkeypatch.setattr(bench, "offline_predictors", lambda only=None: {"noisy": _Noisy()})
    t = np.arange(130.0)
    frame = pd.DataFrame({"a": np.sin(t / 7), "b": np.cos(t / 5)})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        errors = bench._task(("seq", frame, {"arm": ["a"]}, "offline", "all", False, None))
    assert len(errors) and set(errors["predictor"]) == {"noisy"}
    kinds = {w.category for w in caught}
    assert RuntimeWarning in kinds and GapWarning not in kinds
