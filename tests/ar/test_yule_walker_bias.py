"""The documented failure of Yule-Walker on persistent series, and arkit's warning about it."""

import warnings

import numpy as np
import pytest
from scipy.linalg import toeplitz

from arkit import ARModel, IllConditionedWarning, fit_ar


def persistent_ar8() -> ARModel:
    poles = []
    for theta in (0.1, 0.3, 0.7, 1.5):
        poles += [0.95 * np.exp(1j * theta), 0.95 * np.exp(-1j * theta)]
    return ARModel(-np.real(np.poly(poles))[1:], sigma2=1.0)


def test_the_model_is_badly_conditioned():
    g = persistent_ar8().acov(8)
    assert np.linalg.cond(toeplitz(g[:8])) > 1e8


@pytest.mark.parametrize("n", [2_000, 200_000])
def test_yule_walker_fails_burg_does_not_and_arkit_warns(n):
    model = persistent_ar8()
    y = model.simulate(n, seed=0)
    with pytest.warns(IllConditionedWarning, match="burg"):
        yw = fit_ar(y, order=8, method="levinson")
    bg = fit_ar(y, order=8, method="burg")
    scale = np.abs(model.coef).max()
    assert np.abs(yw.coef - model.coef).max() > 0.5 * scale   # wrong by their own magnitude
    assert np.abs(bg.coef - model.coef).max() < 0.05 * scale
    # least squares agrees with Burg
    ls = fit_ar(y, order=8, method="lsq")
    assert np.abs(ls.coef - model.coef).max() < 0.05 * scale


def test_no_warning_on_a_well_conditioned_model():
    y = ARModel([0.5, -0.2], 1.0).simulate(5000, seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit_ar(y, order=2, method="levinson")
