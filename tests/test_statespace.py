import control
import numpy as np
import pytest

from arkit import ARModel, StateSpace
from arkit.errors import ArkitValueError, NonFiniteError, ShapeError
from arkit.statespace import companion


def test_companion_form_eqs_5_to_9():
    model = ARModel([0.9, -0.5, 0.3], sigma2=2.0, mean=5.0)
    ss = model.to_statespace(obs_var=0.25)
    np.testing.assert_array_equal(ss.F, [[0.9, -0.5, 0.3], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(ss.G, [[1], [0], [0]])
    np.testing.assert_array_equal(ss.H, [[1, 0, 0]])
    assert ss.Q[0, 0] == 2.0 and ss.R[0, 0] == 0.25 and ss.mean[0] == 5.0


def test_block_companion():
    A = np.array([[[0.5, 0.1], [0.0, 0.4]], [[0.2, 0.0], [0.1, 0.1]]])
    F = companion(A)
    np.testing.assert_array_equal(F[:2, :2], A[0])
    np.testing.assert_array_equal(F[:2, 2:], A[1])
    np.testing.assert_array_equal(F[2:, :2], np.eye(2))


def test_control_poles_are_ar_roots_and_dc_gain():
    model = ARModel([0.9, -0.5, 0.3], 1.0)
    sys = model.to_statespace().to_control(dt=1 / 120)
    assert sys.dt == pytest.approx(1 / 120)
    np.testing.assert_allclose(np.sort_complex(control.poles(sys)), np.sort_complex(model.roots), atol=1e-10)
    # transfer function 1 / (1 - sum a_i z^-i): the DC gain is 1 / (1 - sum a)
    assert control.dcgain(sys) == pytest.approx(1 / (1 - model.coef.sum()))


def test_bad_matrices():
    with pytest.raises(ShapeError):
        StateSpace(np.eye(2), np.ones((3, 1)), np.ones((1, 2)), [[1.0]], [[0.0]], [0.0])
    with pytest.raises(ArkitValueError, match="negative"):
        StateSpace(np.eye(1), [[1.0]], [[1.0]], [[-1.0]], [[0.0]], [0.0])
    with pytest.raises(NonFiniteError):
        StateSpace([[np.nan]], [[1.0]], [[1.0]], [[1.0]], [[0.0]], [0.0])
