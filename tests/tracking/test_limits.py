from pathlib import Path

import numpy as np
import pytest

import arkit
from arkit.datasets import data_dir
from arkit.errors import ArkitValueError
from arkit.tracking import Body, Camera, GradientTracker
from arkit.tracking.handoff import Forecaster, extrapolate
from arkit.tracking.limits import anatomical_limits, flexion_channel, limb_joints

SHARED = next((d / "shared" / "datasets" / "mocap" for d in Path(__file__).resolve().parents
               if (d / "shared" / "datasets").is_dir()), None)
RIGS = [data_dir() / "cmu" / "02_01.bvh", data_dir() / "cmu" / "131_01.bvh"]
OTHER = ["bandai_namco/dataset-2_run_normal_001.bvh", "bandai_namco/dataset-1_punch_normal_001.bvh",
         "cmu_bvh_iclone_retarget/002_03.bvh", "cmu_bvh/01_01.bvh"]


def _paths():
    out = [pytest.param(p, id=p.name) for p in RIGS]
    for name in OTHER:
        path = None if SHARED is None else SHARED / name
        out.append(pytest.param(path, id=Path(name).name,
                                marks=pytest.mark.skipif(path is None or not path.exists(), reason="needs ../shared")))
    return out


@pytest.mark.parametrize("path", _paths())
def test_captured_motion_stays_inside_the_default_limits(path):
    """The defaults are read from geometry, so they must hold the real motion of every rig."""
    angles = arkit.unwrap_angles(arkit.read_bvh(path)).iloc[1:]  # some CMU files start with a T-pose frame
    body = Body.from_bvh(angles.attrs["skeleton"])
    limits = anatomical_limits(body, angles.iloc[0])
    knees = [d for d in limits if limb_joints(body)[("right", "knee")] == d[0] or
             limb_joints(body)[("left", "knee")] == d[0]]
    assert len(knees) == 2
    for dof in knees:
        lo, hi = limits[dof]
        values = angles[dof].to_numpy()
        assert lo <= values.min() and values.max() <= hi, (dof, values.min(), values.max())


def test_flexion_sign_of_the_human():
    body = Body.human()
    # negative Xrotation swings the thigh forward in Body.human (and CMU): hip flexion is -X
    assert flexion_channel(body, "RightUpLeg", "hip") == ("Xrotation", -1.0)
    assert flexion_channel(body, "RightLeg", "knee") == ("Xrotation", 1.0)


def test_unknown_rig_is_named():
    body = Body([("root", None, (0, 0, 0), ("Xrotation",)), ("a", "root", (0, 1, 0), ("Xrotation",))])
    with pytest.raises(ArkitValueError, match="known rigs"):
        limb_joints(body)
    assert GradientTracker(body, Camera.side_view(body, (64, 48))).joint_limits() == {}


def test_limits_can_be_replaced_and_turned_off():
    body = Body.human()
    cam = Camera.side_view(body, (160, 120))
    knee = ("RightLeg", "Xrotation")
    assert GradientTracker(body, cam, dofs=[knee], limits={knee: (0, 90)}).joint_limits() == {knee: (0, 90)}
    assert GradientTracker(body, cam, dofs=[knee], limits=False).joint_limits() == {}
    with pytest.raises(ArkitValueError, match="below"):
        GradientTracker(body, cam, dofs=[knee], limits={knee: (90, 0)})


def test_short_history_extrapolation_is_bounded():
    past = np.array([0.0, 31.0, 62.0, 93.0])  # a knee at 31 degrees a frame
    values, _ = extrapolate(past, 300)
    assert values.max() <= 93.0 + 1.5 * 31.0 + 1e-9
    assert np.all(np.diff(values) >= 0)


def test_forecast_is_clipped_to_the_limits():
    names = [("RightLeg", "Xrotation")]
    fc = Forecaster(lambda h, n: (np.full((n, 1), 500.0), np.ones((n, 1))), names, 30.0, min_history=5,
                    limits=(np.array([-15.0]), np.array([170.0])))
    track = np.linspace(0, 100, 40)[:, None]
    assert fc.value(0, 40, track)[0] == 170.0
    short = Forecaster(None, names, 30.0, min_history=50, limits=(np.array([-15.0]), np.array([100.0])))
    assert short.value(0, 40, track)[0] <= 100.0
