import numpy as np
import pytest

from arkit import VARModel

#: A stable VAR(2) in 3 channels with cross-coupling and correlated noise.
A1 = np.array([[0.6, 0.2, 0.0], [-0.2, 0.5, 0.1], [0.1, 0.0, 0.4]])
A2 = np.array([[-0.2, 0.0, 0.1], [0.0, -0.1, 0.0], [0.05, 0.1, -0.2]])
SIGMA = np.array([[1.0, 0.3, 0.1], [0.3, 2.0, -0.2], [0.1, -0.2, 0.5]])


@pytest.fixture(scope="session")
def var2() -> VARModel:
    return VARModel(np.array([A1, A2]), SIGMA, mean=[1.0, -2.0, 10.0])


@pytest.fixture(scope="session")
def var2_long(var2) -> np.ndarray:
    return var2.simulate(40_000, seed=5)


@pytest.fixture(scope="session")
def walk4(walk):
    """Four channels of the bundled CMU walk: hip, knee, shoulder and elbow flexion."""
    return walk[["RightUpLeg_Xrotation", "RightLeg_Xrotation", "RightArm_Xrotation",
                 "RightForeArm_Yrotation"]]
