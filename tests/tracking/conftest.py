import pytest

import arkit
from arkit.datasets import data_dir
from arkit.tracking import Body, Camera

WALK_LOOP = data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh"

#: sagittal DOFs seen from the right side: near arm, both legs
SIDE_DOFS = [("RightArm", "Yrotation"), ("RightForeArm", "Yrotation"),
             ("RightUpLeg", "Xrotation"), ("RightLeg", "Xrotation"),
             ("LeftUpLeg", "Xrotation"), ("LeftLeg", "Xrotation")]


@pytest.fixture(scope="session")
def walk_angles():
    """CMU 02_01, first two gait cycles looped, 30 fps (real motion capture)."""
    return arkit.read_bvh(WALK_LOOP)


@pytest.fixture(scope="session")
def walk_body(walk_angles):
    return Body.from_bvh(walk_angles.attrs["skeleton"])


@pytest.fixture(scope="session")
def side_camera(walk_body, walk_angles):
    return Camera.side_view(walk_body, (320, 240), pose=walk_angles)


@pytest.fixture(scope="session")
def side_dofs():
    return list(SIDE_DOFS)
