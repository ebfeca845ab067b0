"""Bad input to the CMU-Mocap predictors: arkit errors naming the problem, never a raw numpy
error or a silent NaN forecast (ResidualNeighbours, HorizonWeighted)."""

import numpy as np
import pytest

from arkit.errors import ArkitValueError, NonFiniteError, ShapeError
from arkit.evaluate.cmu_combination import HorizonWeighted
from arkit.evaluate.cmu_mocap import zero_velocity
from arkit.evaluate.cmu_residual import ResidualNeighbours


def _seq(phase):
    t = np.arange(300)
    s = np.zeros((300, 117))
    s[:, 6], s[:, 9] = np.sin(t / 7 + phase), np.cos(t / 7 + phase)
    return s


@pytest.fixture(scope="module")
def residual():
    return ResidualNeighbours(zero_velocity, neighbours=(1, 30), folds=3).fit([_seq(0.0), _seq(0.3), _seq(0.6)])


@pytest.fixture(scope="module")
def weighted():
    t = np.arange(120.0)[:, None]
    return HorizonWeighted({"hold": zero_velocity}, folds=3).fit([np.tile(0.004 * k * t, 117) for k in (1, 2, 3)])


def test_a_seed_with_nan_is_refused_not_forecast_as_nan(residual, weighted):
    seed = _seq(0.9)[:50].copy()
    seed[10, 6] = np.nan
    for model in (residual, weighted):
        with pytest.raises(NonFiniteError, match="NaN"):
            model(seed, 25)


@pytest.mark.parametrize("steps, error", [(2.5, ArkitValueError), (0, ArkitValueError), (26, ArkitValueError)])
def test_bad_steps_are_named(residual, weighted, steps, error):
    for model in (residual, weighted):
        with pytest.raises(error, match="steps"):
            model(_seq(0.9)[:50], steps)


def test_a_one_dimensional_seed_is_a_shape_error(weighted):
    with pytest.raises(ShapeError, match="2-D"):
        weighted(np.zeros(50), 5)


def test_a_horizon_beyond_the_protocol_is_refused_before_fitting():
    with pytest.raises(ArkitValueError, match="horizon"):
        HorizonWeighted({"hold": zero_velocity}, horizon=40)
