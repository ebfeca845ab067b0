"""The practitioners' fillers against scipy called directly, and against exact theory."""

import numpy as np
import pytest
from scipy import interpolate, signal

from arkit.errors import ArkitValueError, InsufficientDataError
from arkit.evaluate import baselines as B

RNG = np.random.default_rng(3)
Y = np.cumsum(RNG.standard_normal((60, 2)), axis=0)
BEFORE, GAP, AFTER = Y[:25], Y[25:35], Y[35:]
T_KNOWN = np.r_[np.arange(-25, 0), 10 + np.arange(25)]
KNOWN = np.vstack([BEFORE, AFTER])


@pytest.mark.parametrize("fill, reference", [
    (B.cubic_fill, lambda: interpolate.CubicSpline(T_KNOWN, KNOWN, axis=0)(np.arange(10))),
    (B.pchip_fill, lambda: interpolate.PchipInterpolator(T_KNOWN, KNOWN, axis=0)(np.arange(10))),
    (B.akima_fill, lambda: interpolate.Akima1DInterpolator(T_KNOWN, KNOWN, axis=0)(np.arange(10))),
    (B.linear_fill, lambda: np.column_stack([np.interp(np.arange(10), T_KNOWN, KNOWN[:, j]) for j in range(2)])),
])
def test_interpolators_are_scipys(fill, reference):
    np.testing.assert_allclose(fill(BEFORE, 10, AFTER), reference(), rtol=1e-12, atol=1e-12)


def test_linear_signal_is_filled_exactly_by_every_interpolator():
    line = (2.0 + 0.7 * np.arange(50))[:, None]
    for fill in (B.linear_fill, B.cubic_fill, B.pchip_fill, B.akima_fill):
        np.testing.assert_allclose(fill(line[:20], 8, line[28:]), line[20:28], atol=1e-9)


def test_butterworth_is_pose2sim_recipe():
    fps, cutoff = 30.0, 6.0
    b, a = signal.butter(2, cutoff / (fps / 2))  # filtfilt doubles the order: 2 -> 4
    spline = interpolate.CubicSpline(T_KNOWN, KNOWN, axis=0)(np.arange(10))
    whole = signal.filtfilt(b, a, np.vstack([BEFORE, spline, AFTER]), axis=0)
    np.testing.assert_allclose(B.butterworth_fill(BEFORE, 10, AFTER, fps=fps, cutoff=cutoff), whole[25:35])
    with pytest.raises(ArkitValueError, match="Nyquist"):
        B.butterworth_fill(BEFORE, 10, AFTER, fps=10, cutoff=6)


def test_pattern_fill_copies_a_scaled_donor_and_meets_both_ends():
    t = np.arange(80.0)
    donor = np.sin(t / 4) + 0.3 * np.sin(t / 1.7)
    noise = np.random.default_rng(0).standard_normal(80)
    target = -1.5 * donor + 0.2 * t  # a scaled, sign-flipped donor plus a trend
    fill = B.pattern_fill(target[:30, None], 10, target[40:, None],
                          donors_before=np.c_[donor[:30], noise[:30]], donors_gap=np.c_[donor[30:40], noise[30:40]],
                          donors_after=np.c_[donor[40:], noise[40:]])
    # the donor, scaled, gives the shape; the offset bridges the ends
    assert np.abs(fill[:, 0] - target[30:40]).max() < 0.25
    assert np.abs(fill[:, 0] - target[30:40]).max() < np.abs(B.linear_fill(target[:30, None], 10, target[40:, None])[:, 0] - target[30:40]).max()


def test_no_frame_after_holds_the_last_pose():
    for fill in (B.linear_fill, B.cubic_fill, B.pchip_fill, B.akima_fill, B.butterworth_fill):
        np.testing.assert_array_equal(fill(BEFORE, 4, None), np.repeat(BEFORE[-1:], 4, axis=0))


def test_bad_input():
    with pytest.raises(ArkitValueError, match="channel"):
        B.linear_fill(BEFORE, 3, AFTER[:, :1])
    with pytest.raises(InsufficientDataError):
        B.akima_fill(BEFORE[:1], 3, AFTER[:1])
    with pytest.raises(ArkitValueError, match="donors_gap"):
        B.pattern_fill(BEFORE, 10, AFTER, donors_before=BEFORE, donors_gap=GAP[:3], donors_after=AFTER)
