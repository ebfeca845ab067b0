"""Every channel-naming form works in every command that names channels, on BVH and CSV files."""

import json

import pytest

from _cli_helpers import run
from arkit import datasets

FILES = {"bvh": datasets.path("cmu_02_01"), "csv": datasets.path("cmu_02_01_right_side")}
FORMS = {"slash": ["RightUpLeg/Xrotation"], "underscore": ["RightUpLeg_Xrotation"], "joint": ["RightUpLeg"]}




@pytest.mark.parametrize("kind", FILES)
@pytest.mark.parametrize("form", FORMS)
def test_fit_accepts_each_form(form, kind, capsys):
    code, text, err = run(["fit", FILES[kind], "--channels", *FORMS[form], "--method", "burg", "--max-order", "6",
                           "--json"], capsys)
    assert code == 0, err
    names = list(json.loads(text)["channels"])
    assert all(n.replace("_", "/").startswith("RightUpLeg/") for n in names)
    assert len(names) == (3 if form == "joint" else 1)  # a joint: its three rotation channels
    if form != "joint":
        assert names[0].replace("_", "/") == "RightUpLeg/Xrotation"


@pytest.mark.parametrize("kind", FILES)
@pytest.mark.parametrize("form", FORMS)
def test_predict_accepts_each_form_for_hidden_and_visible(form, kind, tmp_path, capsys):
    visible = "RightLeg_Xrotation" if form == "underscore" else "RightLeg/Xrotation"
    code, _, err = run(["predict", FILES[kind], "--gap", "1.5:2.0", "--channels", *FORMS[form], "--var",
                        "--visible", visible, "--max-order", "4", "--out", tmp_path / "x.csv"], capsys)
    assert code == 0, err
    header = (tmp_path / "x.csv").read_text().splitlines()[0].split(",")
    hidden = [c for c in header if c.endswith(" predicted")]
    assert len(hidden) == (3 if form == "joint" else 1) and all("RightUpLeg" in c for c in hidden)
    assert not any("RightLeg" in c for c in header)  # visible channels inform the prediction, are not written
