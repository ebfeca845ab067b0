import numpy as np

from arkit.ar.criteria import information_criteria


def test_formulas():
    v = np.array([2.0, 1.0, 0.9])
    c = information_criteria(v, 50)
    k = np.arange(3)
    np.testing.assert_allclose(c["aic"], 50 * np.log(v) + 2 * k)
    np.testing.assert_allclose(c["bic"], 50 * np.log(v) + k * np.log(50))
    np.testing.assert_allclose(c["fpe"], v * (50 + k) / (50 - k))
    np.testing.assert_allclose(c["aicc"], c["aic"] + 2 * k * (k + 1) / (50 - k - 1))


def test_aicc_infinite_when_no_degrees_of_freedom_left():
    c = information_criteria(np.array([1.0, 0.5, 0.4]), 3)
    assert np.isinf(c["aicc"][2]) and np.isfinite(c["aic"]).all()
