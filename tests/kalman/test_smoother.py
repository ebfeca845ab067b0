"""The Rauch-Tung-Striebel smoother against statsmodels' smoother and exact theory."""

import numpy as np
import pandas as pd
import pytest
from statsmodels.tsa.statespace.sarimax import SARIMAX

from arkit import ARModel, KalmanFilter, SmootherResult

MODEL = ARModel([1.6, -0.9, 0.2], sigma2=0.4, mean=12.0)


def _gappy(pattern: str) -> np.ndarray:
    y = MODEL.simulate(240, seed=5)
    if pattern in ("start", "all"):
        y[:17] = np.nan
    if pattern in ("end", "all"):
        y[-23:] = np.nan
    if pattern in ("middle", "all"):
        y[90:130] = np.nan
        y[[60, 62, 150, 200]] = np.nan  # gaps closer together than the order
    return y


def _reference(y, obs_var):
    mod = SARIMAX(y - MODEL.mean, order=(3, 0, 0), trend="n", hamilton_representation=True,
                  measurement_error=obs_var > 0)
    mod.ssm.tolerance = 0
    params = np.r_[MODEL.coef, [obs_var] if obs_var else [], MODEL.sigma2]
    return mod.smooth(params)


@pytest.mark.parametrize("pattern", ["start", "end", "middle", "all"])
@pytest.mark.parametrize("obs_var", [0.0, 0.3])
def test_matches_statsmodels_smoother(pattern, obs_var):
    y = _gappy(pattern)
    res = KalmanFilter(MODEL.to_statespace(obs_var)).filter(y).smooth()
    ref = _reference(y, obs_var)
    scale = np.abs(ref.smoothed_state).max()
    np.testing.assert_allclose(res.smoothed_mean, ref.smoothed_state.T, rtol=1e-9, atol=1e-9 * scale)
    cov = np.moveaxis(ref.smoothed_state_cov, 2, 0)
    np.testing.assert_allclose(res.smoothed_cov, cov, rtol=1e-9, atol=1e-9 * np.abs(cov).max())
    np.testing.assert_allclose(res.smoothed_obs, ref.smoothed_state[0] + MODEL.mean, rtol=1e-9)
    np.testing.assert_allclose(res.smoothed_obs_variance, ref.smoothed_state_cov[0, 0] + obs_var, rtol=1e-9,
                               atol=1e-12)


def test_exact_observations_are_their_own_smoothed_values():
    y = _gappy("all")
    res = KalmanFilter(MODEL).filter(y)
    sm = res.smooth()
    seen = np.isfinite(y)
    np.testing.assert_allclose(sm.smoothed_obs[seen], y[seen], rtol=1e-14)
    assert np.all(sm.smoothed_obs_variance[seen] <= 1e-12)
    # the smoother knows more than the filter: never a larger variance
    assert np.all(sm.smoothed_obs_variance <= res.predicted_obs_variance + 1e-12)
    # near the end of the long gap the smoother, which sees the frames after it, is far more
    # certain than the causal prediction
    assert sm.smoothed_obs_variance[128] < 0.5 * res.predicted_obs_variance[128]


def test_smoother_result_types():
    y = pd.Series(_gappy("middle"), index=pd.RangeIndex(100, 340), name="knee")
    sm = KalmanFilter(MODEL).filter(y).smooth()
    assert isinstance(sm, SmootherResult)
    assert isinstance(sm.smoothed_obs, pd.Series) and sm.smoothed_obs.index.equals(y.index)
    assert sm.smoothed_obs.name == "knee"
    frame = sm.to_frame()
    assert list(frame.columns) == ["smoothed", "smoothed_var"] and frame.index.equals(y.index)
    assert sm.smoothed_mean.shape == (240, 3) and sm.smoothed_cov.shape == (240, 3, 3)
