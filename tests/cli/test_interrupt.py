"""Ctrl-C: exit 130 and one line, from the moment the command starts, and nothing left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from _cli_helpers import env, listing


def _interrupt(args, cwd, *, after: float | None = None, on_output: str | None = None, stream="stdout",
               group: bool = False, python=()):
    """Run ``arkit ARGS``; send SIGINT after ``after`` seconds or once ``on_output`` appears in ``stream``
    (with ``group``, to the whole process group, as a terminal's Ctrl-C does). Returns the exit code
    and what the command wrote to stderr after that."""
    proc = subprocess.Popen([sys.executable, *python, "-m", "arkit", *map(str, args)], env=env(), cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=group)
    if on_output is not None:
        seen = ""
        while on_output not in seen:  # wait until the command is under way (the progress bar has no newline)
            char = getattr(proc, stream).read(1)
            if not char:
                break
            seen += char
    if after is not None:
        time.sleep(after)
    if group:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, err


def _check(code, err, command):
    err = "\n".join(line for line in err.splitlines() if not line.startswith("import time:"))
    # 130; or, only where worker processes keep the normal exit (arkit.cli.run), the process ended
    # by SIGINT itself, which a shell reports as 130 too (CPython's shutdown after a Ctrl-C that
    # landed in a C extension's import)
    assert code in (130, -signal.SIGINT), err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert err.strip().splitlines()[-1] in (f"arkit {command}: interrupted", "arkit: interrupted")
    assert len([line for line in err.splitlines() if "interrupted" in line]) == 1


@pytest.mark.parametrize("delay", [0.0, 0.2, 0.6])
def test_ctrl_c_while_the_command_starts(delay, tmp_path):
    """From the moment arkit's own code runs (``-X importtime`` reports ``arkit.cli`` imported), while
    the command still imports numpy, pandas and the library. (Before that, Python is starting up.)"""
    code, err = _interrupt(["demo", "--out", tmp_path / "demo"], tmp_path, on_output="| arkit.cli\n",
                           stream="stderr", after=delay, python=("-X", "importtime"))
    _check(code, err, "demo")
    assert listing(tmp_path) == []


@pytest.mark.parametrize("command", ["demo", "predict"])
def test_ctrl_c_while_the_command_works(command, tmp_path):
    from arkit import datasets

    if command == "demo":
        code, err = _interrupt(["demo", "--out", tmp_path / "demo"], tmp_path, on_output="[2/6")
    else:  # -v logs the steps on stderr: interrupt once the data are read
        args = ["-v", "predict", datasets.path("cmu_02_01"), "--gap", "1.5:2.0", "--channels", "RightArm",
                "--var", "--out", tmp_path / "arm.csv"]
        code, err = _interrupt(args, tmp_path, on_output="predicting", stream="stderr")
    if code == 0:
        pytest.skip("the command finished before the signal arrived")
    _check(code, err, command)
    assert listing(tmp_path) == []


def test_ctrl_c_stops_a_batch_and_its_worker_processes(tmp_path):
    """A terminal's Ctrl-C reaches the workers too: they leave it to the parent (no traceback each)."""
    import shutil

    from arkit import datasets

    folder = tmp_path / "in"
    folder.mkdir()
    for name in ("cmu_02_01", "cmu_131_01"):
        for k in range(3):
            shutil.copy(datasets.path(name), folder / f"{name}_{k}.bvh")
    code, err = _interrupt(["batch", folder, "--out", tmp_path / "res.csv", "--jobs", "2"], tmp_path,
                           on_output="fitting", stream="stderr", group=True)
    if code == 0:
        pytest.skip("the batch finished before the signal arrived")
    _check(code, err, "batch")
    assert not (tmp_path / "res.csv").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".arkit-stage-")] == []


def test_importing_the_cli_leaves_the_hosts_ctrl_c_alone():
    """In Jupyter or pytest, ``import arkit.cli`` must not replace the SIGINT handler."""
    probe = ("import signal; before = signal.getsignal(signal.SIGINT); import arkit.cli; "
             "print(signal.getsignal(signal.SIGINT) is before)")
    done = subprocess.run([sys.executable, "-c", probe], env=env(), capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "True", done.stderr
