import numpy as np
import pandas as pd
import pytest

from arkit import ARModel, datasets


@pytest.fixture(scope="session")
def walk() -> pd.DataFrame:
    """The bundled CMU 02_01 right-side joint angles (120 fps)."""
    return datasets.load("cmu_02_01_right_side")


@pytest.fixture(scope="session")
def hip(walk) -> pd.Series:
    return walk["RightUpLeg_Xrotation"]


@pytest.fixture(scope="session")
def sunspots() -> np.ndarray:
    import statsmodels.api as sm

    return sm.datasets.sunspots.load_pandas().data["SUNACTIVITY"].to_numpy()


@pytest.fixture(scope="session")
def ar4() -> tuple[ARModel, np.ndarray]:
    model = ARModel([0.9, -0.5, 0.3, -0.2], sigma2=2.0, mean=3.0)
    return model, model.simulate(4000, seed=7)
