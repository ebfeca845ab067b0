"""Bad input to the offline filler's public pieces: arkit errors naming the problem, never a raw
numpy error or a silent inf/NaN fill (fill_channels, pooled_weights, check_candidates, the
fill_channel shim's two call forms, and positions kept apart from angles when stacking)."""

import warnings

import numpy as np
import pandas as pd
import pytest

from arkit import predict_gaps_var
from arkit.errors import ArkitTypeError, ArkitValueError, NonFiniteError, ShapeError, UnknownOptionError
from arkit.gaps.offline import OfflineFit, fill_channel, fill_channels
from arkit.gaps.stacking import pooled_weights


@pytest.fixture
def Y():
    Y = np.random.default_rng(0).standard_normal((300, 3)).cumsum(axis=0)
    Y[150:165, :2] = np.nan
    return Y


@pytest.mark.parametrize("options, error, words", [
    (dict(prior=-4), ArkitValueError, "prior"),
    (dict(prior=np.nan), NonFiniteError, "prior"),
    (dict(alpha=2), ArkitValueError, "alpha"),
    (dict(candidates=5), ArkitTypeError, "candidates"),
    (dict(candidates=("bogus",)), UnknownOptionError, "bogus"),
    (dict(max_order=-1), ArkitValueError, "max_order"),
])
def test_bad_options_are_named(Y, options, error, words):
    with pytest.raises(error, match=words):
        fill_channels(Y, [0, 1], [2], **options)


@pytest.mark.parametrize("targets, donors, error, words", [
    ([0, 5], [2], ArkitValueError, "out of range"),
    ([0, 0], [2], ArkitValueError, "repeats"),
    ([0], [0], ArkitValueError, "both targets and donors"),
    (0, [2], ArkitTypeError, "targets"),
    ([], [2], ArkitValueError, "empty"),
])
def test_bad_columns_are_named(Y, targets, donors, error, words):
    with pytest.raises(error, match=words):
        fill_channels(Y, targets, donors)


def test_data_must_be_a_2d_numeric_array(Y):
    with pytest.raises(ShapeError, match="2-D"):
        fill_channels(Y[:, 0], [0], [])
    with pytest.raises(ArkitTypeError, match="numbers"):
        fill_channels([["a", "b"]], [0], [])
    mean, var, fit = fill_channels(Y.tolist(), [0], [2])[0]  # a nested list is an array
    assert np.isfinite(mean[150:165]).all() and (var[150:165] > 0).all()


def test_a_negative_prior_never_gives_weights_outside_the_simplex():
    truth = np.linspace(0, 1, 10)
    fills = np.column_stack([truth, truth + 1.0])
    with pytest.raises(ArkitValueError, match="prior"):
        pooled_weights(fills, truth, 2, -1.0)


def test_predict_gaps_var_names_a_non_sequence_of_candidates(Y):
    with pytest.raises(ArkitTypeError, match="candidates"):
        predict_gaps_var(pd.DataFrame(Y, columns=list("abc")), causal=False, candidates=5)


def test_fill_channel_keeps_both_earlier_call_forms(Y):
    with pytest.warns(DeprecationWarning, match="fill_channels"):
        mean, var, fit = fill_channel(Y, 0, [2], candidates=("velocity", "AR"))
    assert isinstance(fit, OfflineFit)  # the form of the release before: the stacked fill
    ref_mean, ref_var, ref_fit = fill_channels(Y, [0], [2], candidates=("velocity", "AR"))[0]
    np.testing.assert_array_equal(mean, ref_mean)
    assert fit.weights == ref_fit.weights
    with pytest.warns(DeprecationWarning):
        mean, var, info = fill_channel(Y, 0, [2])
    assert isinstance(info, dict) and set(info) == {"donors", "order", "scores", "pseudo_gaps"}


def test_positions_are_stacked_apart_from_angles_hidden_with_them():
    t = np.arange(400.0)
    frame = pd.DataFrame({"Hips/Xposition": 1000 * np.sin(t / 15) + t,
                          "RightArm/Xrotation": 20 * np.sin(t / 9),
                          "RightForeArm/Xrotation": 10 * np.cos(t / 9),
                          "LeftUpLeg/Xrotation": 15 * np.sin(t / 9 + 1)})
    frame.iloc[200:230, :3] = np.nan  # the whole body but one leg lost together
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gp = predict_gaps_var(frame, causal=False)
    assert gp.models["RightArm/Xrotation"][0][2].group == ["RightArm/Xrotation", "RightForeArm/Xrotation"]
    assert gp.models["Hips/Xposition"][0][2].group == ["Hips/Xposition"]
