"""``import arkit`` is cheap: public names are resolved on first access (PEP 562)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import arkit

ROOT = Path(__file__).resolve().parents[1]


def _run(code: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          check=True).stdout.strip()


def test_import_arkit_loads_nothing_heavy():
    out = _run("import sys, arkit; print(' '.join(m for m in ('numpy', 'pandas', 'scipy', 'matplotlib', "
               "'cv2', 'statsmodels') if m in sys.modules))")
    assert out == ""


def test_fitting_does_not_load_plotting_video_or_signal():
    out = _run("import sys, numpy as np, arkit; y = np.random.default_rng(0).standard_normal(300); "
               "[arkit.fit_ar(y, method=m).criteria for m in ('burg', 'levinson', 'lsq')]; "
               "print(' '.join(m for m in ('matplotlib', 'cv2', 'scipy.signal', 'scipy.stats') if m in sys.modules))")
    assert out == ""


def test_every_public_name_resolves_and_is_listed():
    for name in arkit.__all__:
        assert getattr(arkit, name) is not None, name
    listing = dir(arkit)
    for name in ("fit_ar", "select_order", "KalmanFilter", "predict_gaps", "tracking", "errors", "ArkitError"):
        assert name in listing
    assert arkit.fit_ar is arkit.ar.fit_ar
    assert arkit.kalman.KalmanFilter is arkit.KalmanFilter


def test_unknown_name_is_an_attribute_error():
    import pytest

    with pytest.raises(AttributeError, match="no attribute 'fit_arr'"):
        arkit.fit_arr  # noqa: B018
