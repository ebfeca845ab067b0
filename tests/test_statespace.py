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


def test_one_builder_for_ar_and_var():
    """AR and VAR models reach the state-space form through the same builder (eqs. 5-9)."""
    from arkit import VARModel

    A = np.array([[[0.5, 0.1], [0.0, 0.4]], [[0.2, 0.0], [0.1, 0.1]]])
    sigma = np.array([[1.0, 0.3], [0.3, 2.0]])
    ss = VARModel(A, sigma, mean=[1.0, -2.0]).to_statespace(obs_var=0.5)
    np.testing.assert_array_equal(ss.F, companion(A))
    np.testing.assert_array_equal(ss.G, np.r_[np.eye(2), np.zeros((2, 2))])
    np.testing.assert_array_equal(ss.H, ss.G.T)
    np.testing.assert_array_equal(ss.Q, sigma)
    np.testing.assert_array_equal(ss.R, 0.5 * np.eye(2))
    np.testing.assert_array_equal(ss.mean, [1.0, -2.0])
    # a univariate VAR(p) is the AR(p) of the same coefficients, matrix for matrix
    ar = ARModel([0.9, -0.5], 2.0, mean=3.0).to_statespace(obs_var=0.1)
    var1 = VARModel(np.array([0.9, -0.5])[:, None, None], [[2.0]], mean=[3.0]).to_statespace(obs_var=0.1)
    for name in ("F", "G", "H", "Q", "R", "mean"):
        np.testing.assert_array_equal(getattr(ar, name), getattr(var1, name))
    # order 0: a state of k zeros-dynamics entries
    ss0 = StateSpace.from_coefficients(np.zeros((0, 3, 3)), np.eye(3))
    assert ss0.F.shape == (3, 3) and not ss0.F.any()


def test_companion_order_detects_the_form():
    from arkit.statespace import companion_order

    assert companion_order(ARModel([0.5, 0.2, 0.1], 1.0).to_statespace()) == 3
    general = StateSpace(np.array([[0.5, 0.2], [0.3, 0.1]]), [[1.0], [0.0]], [[1.0, 0.0]], [[1.0]], [[0.0]], [0.0])
    assert companion_order(general) is None
