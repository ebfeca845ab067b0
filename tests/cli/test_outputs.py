"""Every command that writes (demo, predict, track, batch) against each output-path failure family.

Each family gives exit 1 (2 for a usage error) and one line on stderr naming the path, and leaves
nothing behind: no output, no staging folder, no half-written file. Outputs follow the umask.
"""

from __future__ import annotations

import errno
import os
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from _cli_helpers import env, listing, make_clip, run, unprivileged_prefix
from arkit import datasets

WALK = datasets.path("cmu_02_01")
MOTION_CSV = "time,a\n" + "".join(f"{i / 30:.6f},{(i * 7) % 5 + 0.1 * i}\n" for i in range(60))
COMMANDS = ("demo", "predict", "track", "batch")


@pytest.fixture(scope="module")
def inputs():
    """Input files every command reads, in a folder any user may read (tmp_path is root-only)."""
    folder = Path(tempfile.mkdtemp(prefix="arkit-cli-in-"))
    os.chmod(folder, 0o755)
    (folder / "motion").mkdir()
    (folder / "motion" / "walk.csv").write_text(MOTION_CSV)
    video, init = make_clip(folder)
    for p in folder.rglob("*"):
        os.chmod(p, 0o755 if p.is_dir() else 0o644)
    yield folder
    import shutil

    shutil.rmtree(folder, ignore_errors=True)


def argv(command: str, where: Path, inputs: Path, name: str | None = None) -> list[str]:
    """The command writing into the folder ``where`` (``name``: its --out file or folder name)."""
    if command == "demo":
        return ["demo", "--out", where / (name or "demo")]
    if command == "predict":
        return ["predict", WALK, "--gap", "1.5:2.0", "--channels", "RightArm/Xrotation", "--max-order", "6",
                "--out", where / (name or "arm.csv")]
    if command == "track":
        return ["track", inputs / "walk.avi", "--init", inputs / "init.json", "--out", where / (name or "trk"),
                "--overlay", "png", "--every", "5"]
    return ["batch", inputs / "motion", "--out", where / (name or "res.csv"), "--method", "burg", "--jobs", "1",
            "--max-order", "4"]


#: what each command writes into ``where`` on success
WRITES = {"demo": ["demo", "demo/aic.png", "demo/aic_table.csv", "demo/errors.csv", "demo/gaps.png",
                   "demo/report.md"],
          "predict": ["arm.csv", "arm.png"],
          "track": ["trk", "trk/angles.csv", "trk/overlay", "trk/overlay/frame_0000.png",
                    "trk/overlay/frame_0005.png", "trk/status.csv", "trk/variance.csv"],
          "batch": ["res.csv"]}


def one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith(("fitting [", "\rfitting"))]
    assert "Traceback" not in err and len(lines) == 1, err
    return lines[0]


@pytest.fixture
def out(tmp_path):
    where = tmp_path / "out"
    where.mkdir()
    return where


# ------------------------------------------------------------------------------------------
# families that the plan refuses before any work


@pytest.mark.parametrize("command", COMMANDS)
def test_a_path_component_that_is_a_file(command, inputs, out, capsys):
    (out / "afile").write_text("mine")
    code, _, err = run(argv(command, out / "afile" / "sub", inputs), capsys)
    assert code == 1
    assert f"{out / 'afile'} is a file, not a folder" in one_line(err)
    assert listing(out) == ["afile"] and (out / "afile").read_text() == "mine"


@pytest.mark.parametrize("command", COMMANDS)
def test_a_missing_parent(command, inputs, out, capsys):
    code, _, err = run(argv(command, out / "nope" / "deeper", inputs), capsys)
    assert code == 1
    assert f"the folder {out / 'nope' / 'deeper'} does not exist" in one_line(err)
    assert listing(out) == []


CLASHES = [  # (command, --out name, exit code, words in the message)
    ("predict", "arm.png", 2, ["--out", ".csv", "plot"]),
    ("predict", "arm", 2, ["--out", ".csv"]),
    ("batch", "res.txt", 2, ["--out", ".parquet or .csv"]),
    ("demo", "afile.csv", 1, ["afile.csv", "not a folder"]),
    ("track", "afile.csv", 1, ["afile.csv", "not a folder"]),
]


@pytest.mark.parametrize("command, name, code, words", CLASHES, ids=[f"{c[0]} {c[1]}" for c in CLASHES])
def test_an_out_that_clashes(command, name, code, words, inputs, out, capsys):
    (out / "afile.csv").write_text("mine")
    got, _, err = run(argv(command, out, inputs, name) + ["--force"], capsys)
    assert got == code
    line = err.strip().splitlines()[-1]
    assert "Traceback" not in err and all(w in line for w in words), err
    assert listing(out) == ["afile.csv"] and (out / "afile.csv").read_text() == "mine"


@pytest.mark.parametrize("command", ["predict", "track", "batch"])
def test_an_out_that_is_an_input(command, inputs, tmp_path, capsys):
    """--force never turns an input into an output: the plan refuses an --out that is read."""
    import shutil

    copy = tmp_path / "in"
    shutil.copytree(inputs, copy)
    if command == "predict":
        motion = copy / "motion" / "walk.csv"
        args = ["predict", motion, "--gap", "1.0:1.5", "--channels", "a", "--out", motion]
    elif command == "track":
        args = argv("track", copy, copy, "walk.avi")
    else:
        args = argv("batch", copy, copy, "motion/walk.csv")
    before = {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()}
    code, _, err = run(args + ["--force"], capsys)
    assert code == 1
    line = one_line(err)
    assert ("is an input of this command" in line or "not a folder" in line), line
    assert {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()} == before


def test_two_outputs_of_one_plan_that_resolve_to_one_path(tmp_path):
    from arkit.cli._output import OutputError, OutputPlan

    plan = OutputPlan()
    plan.add_file(tmp_path / "x.csv", "--out")
    plan.add_file(tmp_path / "sub" / ".." / "x.csv", "the plot")
    with pytest.raises(OutputError, match="is also the path of --out"):
        plan.check()
    assert listing(tmp_path) == []


@pytest.mark.parametrize("command", COMMANDS)
def test_an_unwritable_folder(command, inputs):
    """As a user without write access (root ignores folder permissions: setpriv drops that)."""
    prefix, why = unprivileged_prefix()
    if prefix is None:
        pytest.skip(why)
    where = Path(tempfile.mkdtemp(prefix="arkit-cli-ro-"))
    try:
        os.chmod(where, 0o555)
        done = subprocess.run(prefix + [sys.executable, "-m", "arkit", *map(str, argv(command, where, inputs))],
                              env=env(MPLCONFIGDIR=tempfile.gettempdir()), capture_output=True, text=True,
                              timeout=300, cwd=tempfile.gettempdir())
        assert done.returncode == 1, done.stderr
        line = one_line(done.stderr)
        assert f"cannot write to the folder {where}: Permission denied" in line
        assert listing(where) == []
    finally:
        os.chmod(where, 0o755)
        os.rmdir(where)


def test_an_existing_output_is_kept_without_force(inputs, out, capsys):
    (out / "arm.csv").write_text("mine")
    code, _, err = run(argv("predict", out, inputs), capsys)
    assert code == 1 and "exists; pass --force" in one_line(err)
    assert listing(out) == ["arm.csv"] and (out / "arm.csv").read_text() == "mine"


# ------------------------------------------------------------------------------------------
# failures while writing: a full disk


def _fail_after_partial_write(monkeypatch, command):
    """Make the command's writer write a few bytes and then raise ENOSPC, as a full disk does."""
    import matplotlib.figure
    import pandas as pd

    def full(self, path, *a, **k):
        Path(path).write_bytes(b"partial")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    if command in ("demo", "predict"):
        monkeypatch.setattr(matplotlib.figure.Figure, "savefig", full)
    else:
        monkeypatch.setattr(pd.DataFrame, "to_csv", full)


@pytest.mark.parametrize("command", COMMANDS)
def test_a_full_disk(command, inputs, out, capsys, monkeypatch):
    _fail_after_partial_write(monkeypatch, command)
    code, _, err = run(argv(command, out, inputs), capsys)
    assert code == 1
    line = one_line(err)
    assert "No space left on device" in line and str(out) in line and ".arkit-stage-" not in line
    assert listing(out) == []


def test_a_full_disk_with_force_keeps_the_previous_outputs(inputs, out, capsys, monkeypatch):
    (out / "arm.csv").write_text("previous")
    (out / "arm.png").write_bytes(b"previous")
    _fail_after_partial_write(monkeypatch, "predict")
    code, _, err = run(argv("predict", out, inputs) + ["--force"], capsys)
    assert code == 1 and f"cannot write {out / 'arm.png'}: No space left on device" in one_line(err)
    assert listing(out) == ["arm.csv", "arm.png"]
    assert (out / "arm.csv").read_text() == "previous" and (out / "arm.png").read_bytes() == b"previous"


# ------------------------------------------------------------------------------------------
# success: exactly the planned files, with the umask's modes


@pytest.fixture
def umask():
    old = os.umask(0o022)
    yield
    os.umask(old)


@pytest.mark.parametrize("command", COMMANDS)
def test_outputs_follow_the_umask(command, inputs, out, capsys, umask):
    code, _, err = run(argv(command, out, inputs), capsys)
    assert code == 0, err
    assert listing(out) == WRITES[command]
    for p in out.rglob("*"):
        mode = stat.S_IMODE(p.stat().st_mode)
        assert mode == (0o755 if p.is_dir() else 0o644), f"{p}: {oct(mode)}"


def test_another_umask_is_followed_too(inputs, out, capsys):
    old = os.umask(0o027)
    try:
        assert run(argv("predict", out, inputs), capsys)[0] == 0
    finally:
        os.umask(old)
    assert {p.name: oct(stat.S_IMODE(p.stat().st_mode)) for p in out.iterdir()} == {"arm.csv": "0o640",
                                                                                     "arm.png": "0o640"}
