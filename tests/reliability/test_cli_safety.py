"""The command line against bad input, and its promise about files (issue 7).

Bad input gives exit code 1 (a data error) or 2 (a usage error) and a message on stderr that
names the problem; never a traceback. ``arkit batch`` never overwrites or deletes a file
unless ``--force``, and a run that fails leaves no output, whole or partial, behind; ``arkit demo``
never writes into a non-empty folder unless ``--force``, and a failed demo leaves nothing behind.
"""

import os
import shutil

import pandas as pd
import pytest

from arkit import datasets
from arkit.cli import main
from _watchdog import watchdog  # noqa: F401 (autouse)

WALK = datasets.path("cmu_02_01")

CSV = {  # name: text
    "nan.csv": "time,a\n0,1\n0.1,\n0.2,4\n0.3,3\n",
    "inf.csv": "time,a\n0,1\n0.1,inf\n0.2,3\n",
    "text.csv": "time,a\n0,1\n0.1,x\n0.2,3\n",
    "empty.csv": "",
    "onerow.csv": "time,a\n0,1\n",
    "unsorted.csv": "time,a\n0.1,1\n0,2\n0.2,3\n",
    "duplicated.csv": "time,a\n0,1\n0,2\n0.2,3\n",
    "nonuniform.csv": "time,a\n0,1\n0.1,2\n0.5,3\n",
    "constant.csv": "time,a\n0,1\n0.1,1\n0.2,1\n",
    "ragged.csv": "time,a\n0,1,5\n0.1,2\n",
    "ok.csv": "time,a\n" + "".join(f"{i / 10},{(i * 7) % 5}\n" for i in range(40)),
}

#: (kind, argv with {tmp} and {walk} placeholders, exit code, words in stderr)
CLI_CASES = [
    ("missing file", ["fit", "{tmp}/none.bvh"], 1, ["none.bvh", "no such file"]),
    ("missing file", ["fit", "{tmp}"], 1, ["folder"]),
    ("unknown option", ["fit", "{tmp}/notes.txt"], 1, ["unknown file type"]),
    ("nan", ["fit", "{tmp}/nan.csv"], 1, ["channel a", "nan"]),
    ("inf", ["fit", "{tmp}/inf.csv"], 1, ["infinite", "line 3"]),
    ("str dtype", ["fit", "{tmp}/text.csv"], 1, ["'x'", "line 3"]),
    ("empty", ["fit", "{tmp}/empty.csv"], 1, ["empty.csv"]),
    ("length-1", ["fit", "{tmp}/onerow.csv"], 1, ["two rows"]),
    ("unsorted index", ["fit", "{tmp}/unsorted.csv"], 1, ["not increasing"]),
    ("duplicated index", ["fit", "{tmp}/duplicated.csv"], 1, ["not increasing"]),
    ("non-uniform index", ["fit", "{tmp}/nonuniform.csv"], 1, ["not uniform"]),
    ("bad value", ["fit", "{tmp}/constant.csv"], 1, ["no varying"]),
    ("bad shape", ["fit", "{tmp}/ragged.csv"], 1, ["line 2", "fields"]),
    ("bad value", ["fit", "{tmp}/truncated.bvh"], 1, ["truncated.bvh, line"]),
    ("negative order", ["fit", "{tmp}/ok.csv", "--max-order", "-1"], 2, ["--max-order", ">= 0"]),
    ("integral float order", ["fit", "{tmp}/ok.csv", "--max-order", "2.0"], 2, ["--max-order", "whole number"]),
    ("order too large", ["fit", "{tmp}/ok.csv", "--max-order", "1000"], 1, ["max_order=1000"]),
    ("unknown option", ["fit", "{tmp}/ok.csv", "--method", "bogus"], 2, ["--method", "bogus"]),
    ("unknown option", ["fit", "{tmp}/ok.csv", "--criterion", "bogus"], 2, ["--criterion"]),
    ("unknown option", ["fit", "{tmp}/ok.csv", "--bogus"], 2, ["unrecognized", "--bogus"]),
    ("bad value", ["fit", "{walk}", "--channels", "Nope"], 1, ["unknown channel", "'nope'"]),
    ("missing file", ["batch", "{tmp}/nowhere", "--out", "{tmp}/o.csv"], 1, ["not a folder"]),
    ("empty", ["batch", "{tmp}/emptydir", "--out", "{tmp}/o.csv"], 1, ["no .bvh"]),
    ("bad value", ["batch", "{tmp}/in", "--out", "{tmp}/keep.csv"], 1, ["keep.csv", "exists", "--force"]),
    ("bad value", ["batch", "{tmp}/in", "--out", "{tmp}/in", "--force"], 2, ["--out", ".parquet or .csv"]),
    ("bad value", ["batch", "{tmp}/in", "--out", "{tmp}/o.csv", "--fps", "-3"], 2, ["--fps", "positive"]),
    ("str dtype", ["batch", "{tmp}/in", "--out", "{tmp}/o.csv", "--fps", "abc"], 2, ["--fps", "number"]),
    ("negative order", ["batch", "{tmp}/in", "--out", "{tmp}/o.csv", "--jobs", "0"], 2, ["--jobs", ">= 1"]),
    ("negative order", ["batch", "{tmp}/in", "--out", "{tmp}/o.csv", "--max-order", "-2"], 2, ["--max-order"]),
    ("unknown option", ["batch", "{tmp}/in", "--out", "{tmp}/o.csv", "--method", "bogus", "--jobs", "1"], 1,
     ["method", "bogus"]),
    ("bad value", ["demo", "--out", "{tmp}/keep.csv"], 1, ["keep.csv", "not a folder"]),
    ("bad value", ["demo", "--out", "{tmp}/in"], 1, ["not empty", "--force"]),
    ("unknown option", ["demo", "--channel", "Nope"], 2, ["unrecognized", "--channel"]),
    ("unknown option", ["bogus"], 2, ["invalid choice"]),
]


@pytest.fixture(scope="module")
def tmp(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    for name, text in CSV.items():
        (d / name).write_text(text)
    (d / "notes.txt").write_text("hello")
    (d / "truncated.bvh").write_text(WALK.read_text()[:3000])
    (d / "emptydir").mkdir()
    (d / "in").mkdir()
    shutil.copy(d / "ok.csv", d / "in" / "ok.csv")
    (d / "keep.csv").write_text("precious")
    return d


def _run(argv, capsys) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("kind, argv, code, words", CLI_CASES, ids=[" ".join(c[1]) for c in CLI_CASES])
def test_cli_bad_input_exits_with_a_message(kind, argv, code, words, tmp, capsys):
    argv = [a.format(tmp=tmp, walk=WALK) for a in argv]
    got, err = _run(argv, capsys)
    assert got == code, err
    assert "Traceback" not in err
    missing = [w for w in words if w.lower() not in err.lower()]
    assert not missing, f"stderr lacks {missing}: {err}"
    assert (tmp / "keep.csv").read_text() == "precious"


# ------------------------------------------------------------------------------------------
# files


def _listing(folder):
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


@pytest.fixture
def inputs(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    (src / "walk.csv").write_text(CSV["ok.csv"])
    return src


def test_batch_never_overwrites_without_force_and_replaces_with_it(inputs, tmp_path, capsys):
    out = tmp_path / "res.csv"
    out.write_text("user data")
    assert _run(["batch", str(inputs), "--out", str(out), "--jobs", "1"], capsys)[0] == 1
    assert out.read_text() == "user data"
    assert _run(["batch", str(inputs), "--out", str(out), "--jobs", "1", "--force"], capsys)[0] == 0
    assert pd.read_csv(out)["sequence"].tolist() == ["walk"]
    assert _listing(tmp_path) == ["in", "in/walk.csv", "res.csv"]  # no temporary file left


def test_batch_without_pyarrow_refuses_parquet_and_writes_nothing_else(inputs, tmp_path, capsys, monkeypatch):
    """Without pyarrow, --out x.parquet is refused with how to get it (no quiet x.csv instead)."""
    import arkit.cli.batch as cli_batch

    monkeypatch.setattr(cli_batch, "_has_pyarrow", lambda: False)
    (tmp_path / "res.csv").write_text("user data")
    code, err = _run(["batch", str(inputs), "--out", str(tmp_path / "res.parquet"), "--jobs", "1"], capsys)
    assert code == 1 and 'pip install "arkit[parquet]"' in err
    assert (tmp_path / "res.csv").read_text() == "user data" and not (tmp_path / "res.parquet").exists()


@pytest.mark.parametrize("failure", ["fit", "write", "interrupt"])
def test_a_failed_batch_leaves_no_output(failure, inputs, tmp_path, capsys, monkeypatch):
    import arkit.batch
    from arkit.errors import ArkitValueError

    out = tmp_path / "res.csv"
    if failure == "fit":
        def boom(*a, **k):
            raise ArkitValueError("simulated failure while fitting")
        monkeypatch.setattr(arkit.batch, "fit_many", boom)
    elif failure == "interrupt":
        def boom(*a, **k):
            raise KeyboardInterrupt
        monkeypatch.setattr(arkit.batch, "fit_many", boom)
    else:
        real = pd.DataFrame.to_csv

        def half(self, path, *a, **k):  # write part of the file, then fail
            real(self.iloc[:0], path, *a, **k)
            raise OSError(28, "No space left on device")
        monkeypatch.setattr(pd.DataFrame, "to_csv", half)
    before = _listing(tmp_path)
    try:
        code, err = _run(["batch", str(inputs), "--out", str(out), "--jobs", "1"], capsys)
    except OSError:
        code = None
    assert code != 0
    assert _listing(tmp_path) == before  # no res.csv, no .res.csv.*.tmp


def test_a_failed_forced_batch_keeps_the_old_output(inputs, tmp_path, capsys, monkeypatch):
    out = tmp_path / "res.csv"
    out.write_text("previous results")
    real = pd.DataFrame.to_csv

    def half(self, path, *a, **k):
        real(self.iloc[:0], path, *a, **k)
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(pd.DataFrame, "to_csv", half)
    code, err = _run(["batch", str(inputs), "--out", str(out), "--jobs", "1", "--force"], capsys)
    assert code == 1 and f"cannot write {out}: No space left on device" in err
    assert out.read_text() == "previous results"
    assert _listing(tmp_path) == ["in", "in/walk.csv", "res.csv"]


def test_a_failed_demo_leaves_no_output(tmp_path, capsys, monkeypatch):
    """The demo stages its files beside --out and moves them in at the end; a failure after
    staging (here while drawing) removes the staged files and the folder the run created."""
    import arkit.plot

    def boom(*a, **k):
        raise RuntimeError("simulated failure while drawing")
    monkeypatch.setattr(arkit.plot, "plot_criteria", boom)
    code, err = _run(["demo", "--out", str(tmp_path / "demo")], capsys)
    assert code == 1 and "simulated failure while drawing" in err and "Traceback" not in err
    assert _listing(tmp_path) == []


@pytest.mark.parametrize("argv", [["fit", "{walk}", "--channels", "RightArm", "--max-order", "5"],
                                  ["fit", "{walk}", "--channels", "RightArm", "--max-order", "5", "--json"],
                                  ["fit", "{tmp}/none.bvh"]])
def test_fit_writes_no_file(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = [a.format(tmp=tmp_path, walk=WALK) for a in argv]
    _run(argv, capsys)
    assert os.listdir(tmp_path) == []
