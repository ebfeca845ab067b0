from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from arkit.errors import ArkitTypeError, ShapeError, UnknownOptionError
from arkit.evaluate import PROTOCOL_V2, limb_frame, load_protocol, occlusion_benchmark
from arkit.evaluate.protocol import SequenceSpec

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "datasets" / "mocap"


def test_v2_is_fixed_and_complete():
    p = PROTOCOL_V2
    assert p.version == "2" and p.fps == 30 and p.seed_frames == 60 and p.gaps == (6, 15, 30)
    assert p.limbs == ("right arm", "left leg")
    paths = [s.path for s in p.sequences]
    assert len(paths) == len(set(paths))
    # walking_1 is CMU 02_01 itself: excluded, and said so
    assert "cmu_expmap/train/walking_1.txt" not in paths
    assert any(path == "cmu_expmap/train/walking_1.txt" for path, _ in p.excluded)
    assert {"walk", "run", "jump", "hop", "punch", "wave", "basketball", "soccer", "exercise"} <= set(p.activities)
    assert {s.reader for s in p.sequences} == {"bvh", "bvh_tpose", "expmap", "amc", "mot"}
    with pytest.raises(Exception):
        p.step = 1  # frozen


def test_missing_folder_is_a_note_not_an_error(tmp_path):
    data = load_protocol(root=tmp_path / "nothing")
    assert data.frames == [] and "not found" in data.notes[0]
    data = load_protocol(root=tmp_path)  # folder there, files not
    assert data.frames == [] and len(data.notes) == len(PROTOCOL_V2.sequences)
    assert all(n.startswith("skipped (not found)") for n in data.notes)
    with pytest.raises(ArkitTypeError):
        load_protocol("v2")
    with pytest.raises(UnknownOptionError):
        SequenceSpec("x.bvh", "walk", "c3d", "here")


def test_opensim_limbs_and_a_group_a_sequence_lacks():
    t = np.arange(120) / 30
    mot = pd.DataFrame({"pelvis_tx": t, "hip_flexion_l": 30 * np.sin(2 * np.pi * t),
                        "knee_angle_l": 40 * np.sin(2 * np.pi * t + 1), "hip_flexion_r": 30 * np.cos(2 * np.pi * t)})
    limbs = limb_frame(mot)
    assert list(limbs.columns) == ["r_hip/hip_flexion_r", "l_hip/hip_flexion_l", "l_knee/knee_angle_l"]
    assert limbs.attrs["rig"] == "opensim"
    groups = {"right arm": ["r_shoulder/arm_flex_r"], "left leg": ["l_hip/hip_flexion_l", "l_knee/knee_angle_l"]}
    res = occlusion_benchmark(limbs, groups, gaps=(6,), seed_frames=60, step=30, n_boot=10,
                              predictors={"hold": lambda w: (np.repeat(w.history[w.hidden].to_numpy()[-1:], w.steps, 0), None)})
    assert set(res.errors["group"]) == {"left leg"}  # no arm in a gait model: that group is skipped
    with pytest.raises(ShapeError):
        limb_frame(pd.DataFrame({"a": [1.0, 2.0]}))


@pytest.mark.skipif(not SHARED.is_dir(), reason="shared datasets not present")
def test_v2_loads_every_sequence_or_says_why():
    data = load_protocol()
    said = " ".join(data.notes)
    for spec in PROTOCOL_V2.sequences:
        assert spec.name in data.names or spec.path in said
    for name, frame in zip(data.names, data.frames):
        assert frame.attrs["frame_rate"] == 30 and len(frame) >= 66
        assert np.isfinite(frame.to_numpy()).all()
    # the short CMU running files give no window, and the notes say so
    assert "no window: cmu_expmap/train/running_1.txt" in said
