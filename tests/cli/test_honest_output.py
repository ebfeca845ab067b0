"""What the commands print and write says what the library knows (issue 13, part 4)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import warnings

import numpy as np
import pandas as pd
import pytest

from _cli_helpers import env, make_clip, run
from arkit import datasets, read_bvh
from arkit.errors import IllConditionedWarning

WALK = datasets.path("cmu_02_01")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """One demo run, in which every univariate prediction also raises a library warning."""
    import arkit.gaps

    real = arkit.gaps.predict_gaps

    def warning(*a, **k):
        warnings.warn("simulated: this estimate is shaky", IllConditionedWarning)
        return real(*a, **k)
    out = tmp_path_factory.mktemp("demo") / "demo"
    mp = pytest.MonkeyPatch()
    mp.setattr(arkit.gaps, "predict_gaps", warning)
    import contextlib
    import io

    from arkit.cli import main

    stdout, stderr = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            code = main(["demo", "--out", str(out)])
    finally:
        mp.undo()
    assert code == 0, stderr.getvalue()
    return out, stdout.getvalue()


def test_demo_reports_the_library_warnings_grouped(demo):
    out, text = demo
    assert "library warning: IllConditionedWarning x3, e.g.: simulated: this estimate is shaky" in text
    assert text.count("IllConditionedWarning") == 1  # one line for the three
    assert "the library warned 3 time(s) with `IllConditionedWarning`" in (out / "report.md").read_text()


def test_demo_flags_orders_at_the_search_maximum(demo):
    out, text = demo
    table = pd.read_csv(out / "aic_table.csv")
    top = table["order"].max()
    at_max = [(c, m) for (c, m), part in table.groupby(["channel", "method"])
              if part.loc[part["aic"].idxmin(), "order"] == top]
    assert at_max, "the bundled walk has a channel chosen at the search maximum (Burg, 19 of 19)"
    assert f"{top}*" in text and f"chosen at the search maximum p = {top}" in text
    for c, m in at_max:
        assert f"{c} ({m})" in text


def test_demo_does_not_compare_minimum_aics_across_estimators(demo):
    out, text = demo
    report = (out / "report.md").read_text()
    assert "Minimum AIC" not in report and "not compared" in report and "conventions" in report
    assert "minimum aic" not in text.lower()


def test_demo_shows_n_a_coverage_for_baselines_and_warns_on_poor_coverage(demo):
    out, text = demo
    errors = pd.read_csv(out / "errors.csv", index_col=0)
    for name in ("zero velocity", "constant velocity"):
        line = next(line for line in text.splitlines() if line.startswith(name))
        assert line.split()[-1] == "n/a" and "NaN" not in line
    poor = errors.index[errors["95% coverage"] < 0.8]
    assert len(poor) > 0  # on this walk some intervals are too narrow, and the demo says so
    for name in poor:
        assert f"the 95% intervals of {name} cover only" in text
    assert "fewer than 10 per coefficient" in text  # 96 frames of history for orders up to 19


def test_demo_plots_every_hidden_channel(demo):
    import matplotlib.image as mpimg

    out, _ = demo
    report = (out / "report.md").read_text()
    assert "![prediction through the gaps, all 6 hidden channels](gaps.png)" in report
    height, width = mpimg.imread(out / "gaps.png").shape[:2]
    assert height > 800 and width >= 1200  # 3 rows of 2 panels


def _predict(tmp_path, capsys, *extra):
    out = tmp_path / "arm.csv"
    code, text, err = run(["predict", WALK, "--gap", "1.5:2.0", "--channels", "RightArm/Xrotation", "--out", out,
                           *extra], capsys)
    return code, text, err, out


def test_predict_prints_rmse_with_units_beside_the_baselines(tmp_path, capsys):
    code, text, err, out = _predict(tmp_path, capsys)
    assert code == 0, err
    assert "RMSE against the hidden truth, degrees:" in text
    scores = {line[:30].strip(): float(line.split()[-1]) for line in text.splitlines() if line.startswith("  ")}
    # independently: the truth from the BVH, the prediction from the CSV, the baselines by hand
    truth = read_bvh(WALK)[("RightArm", "Xrotation")].to_numpy()
    table = pd.read_csv(out)
    inside = table["RightArm/Xrotation predicted"].to_numpy()
    s = int(np.flatnonzero(inside)[0])
    k = np.arange(1, inside.sum() + 1)
    want = {"AR burg (Kalman)": table["RightArm/Xrotation"].to_numpy()[inside],
            "zero velocity": np.full(inside.sum(), truth[s - 1]),
            "constant velocity": truth[s - 1] + k * (truth[s - 1] - truth[s - 2])}
    for name, pred in want.items():
        assert scores[name] == pytest.approx(np.sqrt(np.mean((pred - truth[inside]) ** 2)), abs=2e-3)


def test_predict_visible_without_var_is_a_usage_error(tmp_path, capsys):
    code, _, err, out = _predict(tmp_path, capsys, "--visible", "LeftArm/Xrotation")
    assert code == 2 and "--visible needs --var" in err and not out.exists()


@pytest.mark.parametrize("gap", ["10:12", "2.5:4"])
def test_a_gap_outside_the_data_is_a_data_error_naming_the_duration(gap, tmp_path, capsys):
    out = tmp_path / "arm.csv"
    code, _, err = run(["predict", WALK, "--gap", gap, "--channels", "RightArm", "--out", out], capsys)
    assert code == 1 and "lies outside" in err and "2.850 s" in err and not out.exists()


@pytest.mark.parametrize("command", ["fit", "predict"])
def test_an_unknown_channel_suggests_close_matches(command, tmp_path, capsys):
    args = [command, WALK, "--channels", "RightArn"]
    if command == "predict":
        args += ["--gap", "1:2", "--out", tmp_path / "x.csv"]
    code, _, err = run(args, capsys)
    assert code == 1 and "unknown channel 'RightArn'; did you mean" in err and "'RightArm'" in err


def test_predict_help_prints_a_single_percent(capsys):
    code, text, _ = run(["predict", "--help"], capsys)
    assert code == 0 and "95% intervals" in text and "%%" not in text


def test_help_imports_no_command_module():
    probe = ("import sys; from arkit.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
             "print(sorted(m for m in sys.modules if m.startswith('arkit.cli.') and m != 'arkit.cli._output'))")
    done = subprocess.run([sys.executable, "-c", probe], env=env(), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip().splitlines()[-1] == "[]", done.stderr


def test_batch_skips_the_files_arkit_wrote_and_says_so(tmp_path, capsys):
    folder = tmp_path / "mocap"
    folder.mkdir()
    shutil.copy(WALK, folder / "walk.bvh")
    assert run(["predict", WALK, "--gap", "1.5:2.0", "--channels", "RightArm", "--out", folder / "arm.csv"],
               capsys)[0] == 0
    video, init = make_clip(tmp_path)
    assert run(["track", video, "--init", init, "--out", folder / "trk", "--overlay", "none"], capsys)[0] == 0
    pd.DataFrame({"predictor": ["AR burg"], "all gaps": [1.0]}).to_csv(folder / "errors.csv", index=False)
    pd.DataFrame({"channel": ["a"], "method": ["burg"], "order": [0], "aic": [1.0]}).to_csv(
        folder / "aic_table.csv", index=False)
    args = ["batch", folder, "--out", folder / "res.csv", "--method", "burg", "--jobs", "1", "--max-order", "4"]
    code, _, err = run(args, capsys)
    assert code == 0, err
    assert "skipping 5 file(s) that arkit wrote" in err
    for name in ("arm.csv (arkit predict output)", "errors.csv (arkit demo errors table)",
                 "aic_table.csv (arkit demo AIC table)", "trk/status.csv (arkit track status table)",
                 "trk/variance.csv (arkit track variance table)"):
        assert name in err
    table = pd.read_csv(folder / "res.csv")
    assert set(table["sequence"]) == {"walk", "angles"} and table["error"].isna().all()
    assert not any(c.endswith(("lower95", "upper95", "predicted")) for c in table["channel"])
    code, _, err = run(args + ["--force"], capsys)  # its own table is skipped too, and replaced
    assert code == 0 and "skipping 6 file(s)" in err and "res.csv (arkit batch table)" in err


def test_batch_writes_parquet_when_asked(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    folder = tmp_path / "mocap"
    folder.mkdir()
    shutil.copy(WALK, folder / "walk.bvh")
    out = tmp_path / "res.parquet"
    code, text, err = run(["batch", folder, "--out", out, "--method", "burg", "--jobs", "1"], capsys)
    assert code == 0, err
    assert "(Parquet)" in text and pd.read_parquet(out)["sequence"].tolist()[0] == "walk"
    assert not (tmp_path / "res.csv").exists()


def test_fit_flags_orders_at_the_search_maximum_and_shows_each_curve_against_its_own_minimum(capsys):
    from arkit import select_order

    walk = datasets.load("cmu_02_01_right_side")
    table = select_order(walk["RightUpLeg_Xrotation"])
    top = len(table) - 1
    at_max = sorted(m for m, p in table.attrs["selected"].items() if p == top)
    assert at_max  # the README's example: least squares and Burg pick 25 of 25
    code, text, err = run(["fit", datasets.path("cmu_02_01_right_side"), "--channels", "RightUpLeg_Xrotation"],
                          capsys)
    assert code == 0, err
    assert "AIC - min AIC, per method" in text
    for m in at_max:
        assert f"{m:<9} order {top:>3}*" in text
    assert f"chosen at the search maximum (max order {top})" in text and "raise --max-order" in text
    assert "warning: IllConditionedWarning x1" in text  # the library's Yule-Walker warning, not silenced


@pytest.mark.parametrize("args, words", [
    (["track", "v.mp4", "--init", "i.json", "--out", "o", "--overlay", "none", "--every", "5"],
     "--every applies to --overlay png only"),
    (["batch", ".", "--out", "r.csv", "--scheduler", "tcp://nowhere:1", "--jobs", "2"],
     "--jobs sets local processes"),
])
def test_options_that_would_be_ignored_are_usage_errors(args, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(args, capsys)
    assert code == 2 and words in err
    assert list(tmp_path.iterdir()) == []


def test_predict_reports_a_short_history_and_the_library_warnings(tmp_path, capsys, monkeypatch):
    import arkit.gaps

    real = arkit.gaps.predict_gaps

    def warning(*a, **k):
        warnings.warn("simulated: shaky", IllConditionedWarning)
        return real(*a, **k)
    monkeypatch.setattr(arkit.gaps, "predict_gaps", warning)
    code, text, err = run(["predict", WALK, "--gap", "0.05:1.0", "--channels", "RightArm/Xrotation", "--out",
                           tmp_path / "x.csv"], capsys)
    assert code == 0, err
    assert "note: short history: the AR model" in text and "fitted on the 6 frame(s)" in text
    assert "warning: IllConditionedWarning x1, e.g.: simulated: shaky" in text
    code, text, _ = run(["predict", WALK, "--gap", "2.5:2.8", "--channels", "RightArm/Xrotation", "--max-order",
                         "5", "--out", tmp_path / "y.csv"], capsys)
    assert code == 0 and "short history" not in text  # 300 frames for order <= 5
