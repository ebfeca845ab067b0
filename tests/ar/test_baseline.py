"""fit_ar gives the orders, criteria and coefficients that the code had before the speed work.

``tests/fixtures/ar_baseline_6e40194.json`` was written by the code at commit 6e40194 (before
issue 12 part 5: direct autocovariance by ``np.correlate``, a scalar Levinson loop, Burg from the
autocovariances where that is accurate, lazy tables). Faster arithmetic sums in another order, so
values agree to rounding: sigma2 to 1e-12 relative, each criterion vector to 1e-12 of its largest
magnitude, and the selected orders exactly.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from arkit import ARModel, fit_ar

ROOT = Path(__file__).resolve().parents[2]
BASE = json.loads((ROOT / "tests" / "fixtures" / "ar_baseline_6e40194.json").read_text())
AR8 = ARModel([0.9, -0.3, 0.25, -0.2, 0.15, -0.1, 0.08, -0.05], sigma2=1.0)


def _series(name: str) -> np.ndarray:
    if name.startswith("ar8"):
        return AR8.simulate(int(name.split("_n")[1].split("_")[0]), seed=1)
    frame = pd.read_csv(ROOT / "datasets" / "cmu_02_01_right_side.csv")
    return frame[name.split("/")[1]].to_numpy()


@pytest.mark.parametrize("case", BASE["cases"], ids=lambda c: f"{c['series']}-{c['method']}-{c['criterion']}")
def test_same_as_before(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_ar(_series(case["series"]), method=case["method"], max_order=case["max_order"],
                     criterion=case["criterion"])
    assert fit.order == case["order"]
    np.testing.assert_allclose(fit.sigma2, case["sigma2"], rtol=1e-12)
    np.testing.assert_allclose(fit.coef, case["coef"], rtol=0, atol=1e-10)
    for name, old in case["criteria"].items():
        old = np.asarray(old, dtype=float)
        new = fit.criteria[name].to_numpy()
        finite = np.isfinite(old)
        assert np.array_equal(finite, np.isfinite(new))
        if name == "sigma2" or name == "fpe":
            np.testing.assert_allclose(new[finite], old[finite], rtol=1e-12)
        else:
            np.testing.assert_allclose(new[finite], old[finite], rtol=0, atol=1e-12 * np.abs(old[finite]).max())
