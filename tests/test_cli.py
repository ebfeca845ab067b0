import subprocess
import sys

from arkit.cli import main


def test_no_command_is_usage_error(capsys):
    assert main([]) == 2


def test_console_script_help():
    out = subprocess.run([sys.executable, "-m", "arkit", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "demo" in out.stdout


def test_fit_bvh_channel_json(capsys):
    import json

    from arkit import datasets

    assert main(["fit", str(datasets.path("cmu_02_01")), "--channels", "RightArm/Xrotation",
                 "--method", "burg", "--max-order", "15", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    fit = out["channels"]["RightArm/Xrotation"]["fits"]["burg"]
    assert out["criterion"] == "aic" and 0 <= fit["order"] <= 15 and len(fit["coef"]) == fit["order"]
    assert out["channels"]["RightArm/Xrotation"]["max_order"] == 15
    assert fit["at_max_order"] == (fit["order"] == 15)


def test_fit_unknown_channel_is_data_error(capsys):
    from arkit import datasets

    assert main(["fit", str(datasets.path("cmu_02_01")), "--channels", "Nope"]) == 1
    assert "unknown channel" in capsys.readouterr().err


def test_fit_missing_file_is_data_error(capsys, tmp_path):
    assert main(["fit", str(tmp_path / "none.bvh")]) == 1
    assert "no such file" in capsys.readouterr().err


def test_batch_writes_once_and_refuses_to_overwrite(capsys, tmp_path):
    import shutil

    import pandas as pd

    from arkit import datasets

    src = tmp_path / "in"
    src.mkdir()
    shutil.copy(datasets.path("cmu_02_01"), src / "walk.bvh")
    out = tmp_path / "res.csv"
    assert main(["batch", str(src), "--out", str(out), "--method", "burg", "--jobs", "1"]) == 0
    table = pd.read_csv(out)
    assert (table["sequence"] == "walk").all() and table["error"].isna().all()
    before = out.read_bytes()
    assert main(["batch", str(src), "--out", str(out), "--method", "burg", "--jobs", "1"]) == 1
    assert "exists" in capsys.readouterr().err and out.read_bytes() == before


def test_demo_writes_report_and_refuses_to_overwrite(capsys, tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    for word in ("levinson", "lsq", "burg", "zero velocity", "constant velocity", "VAR"):
        assert word in text
    report = (out / "report.md").read_text()
    assert "RMSE" in report and "![" in report
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["aic.png", "gaps.png"]
    stamp = (out / "report.md").stat().st_mtime_ns
    assert main(["demo", "--out", str(out)]) == 1
    assert "not empty" in capsys.readouterr().err
    assert (out / "report.md").stat().st_mtime_ns == stamp
    assert main(["demo", "--out", str(out), "--force"]) == 0


def test_predict_writes_csv_with_intervals_and_plot(capsys, tmp_path):
    import numpy as np
    import pandas as pd

    from arkit import datasets

    out = tmp_path / "arm.csv"
    args = ["predict", str(datasets.path("cmu_02_01")), "--gap", "1.5:2.0", "--channels", "RightArm/Xrotation",
            "--out", str(out)]
    assert main(args) == 0
    table = pd.read_csv(out)
    inside = (table["time"] >= 1.5) & (table["time"] < 2.0)
    assert table.loc[inside, "RightArm/Xrotation predicted"].all()
    assert not table.loc[~inside, "RightArm/Xrotation predicted"].any()
    lo, hi = table["RightArm/Xrotation lower95"], table["RightArm/Xrotation upper95"]
    assert np.all(lo[inside] < hi[inside]) and np.allclose(lo[~inside], hi[~inside])
    assert (tmp_path / "arm.png").stat().st_size > 0
    assert main(args) == 1 and "exists" in capsys.readouterr().err
    assert main(args + ["--force", "--var", "--visible", "LeftArm/Xrotation"]) == 0


def test_predict_bad_gap_is_usage_error(capsys):
    import pytest

    with pytest.raises(SystemExit) as exc:
        main(["predict", "x.bvh", "--gap", "2:1", "--channels", "a"])
    assert exc.value.code == 2
