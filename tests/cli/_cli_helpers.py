"""Shared pieces of the CLI tests: running a command in-process or as a subprocess, a small video."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def run(argv, capsys) -> tuple[int, str, str]:
    """``arkit ARGV`` in this process: (exit code, stdout, stderr); argparse's usage errors included."""
    from arkit.cli import main

    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def env(**extra) -> dict:
    """The environment of an ``arkit`` subprocess that imports this checkout."""
    out = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg", **extra)
    out.pop("PYTHONWARNINGS", None)
    return out


def listing(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def _can_write(prefix: list[str], folder: Path) -> bool | None:
    """Whether python under ``prefix`` can create a file in ``folder`` (None: it cannot run arkit at all,
    e.g. the user nobody cannot read a virtual environment in a private folder)."""
    code = f"open({str(folder / 'probe')!r}, 'w')"
    try:
        done = subprocess.run(prefix + [sys.executable, "-c", "import arkit.cli, numpy, pandas, cv2; " + code], env=env(),
                              capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if "PermissionError" in done.stderr and "probe" in done.stderr:
        return False
    return True if done.returncode == 0 else None


def unprivileged_prefix() -> tuple[list[str] | None, str]:
    """A command prefix under which folder permissions hold (root ignores them), and why not if None.

    Tries, in turn: no prefix for a non-root user; ``setpriv`` to the user nobody; ``setpriv``
    dropping the capabilities that let root write anywhere (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH).
    """
    candidates = [[]] if os.geteuid() != 0 else []
    if shutil.which("setpriv"):
        candidates += [["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"],
                       ["setpriv", "--bounding-set=-dac_override,-dac_read_search", "--"]]
    if not candidates:
        return None, "running as root without setpriv: folder permissions cannot be tested"
    with tempfile.TemporaryDirectory() as tmp:
        locked = Path(tmp) / "locked"
        locked.mkdir()
        os.chmod(tmp, 0o755)
        os.chmod(locked, 0o555)
        try:
            for prefix in candidates:
                if _can_write(prefix, locked) is False:
                    return prefix, ""
        finally:
            os.chmod(locked, 0o755)
    return None, "no way to run python without write access to a read-only folder (root, no setpriv)"


def make_clip(folder: Path, n: int = 10) -> tuple[Path, Path]:
    """``n`` frames of the bundled CMU walk loop rendered at 160x120 (FFV1 .avi) and its init file."""
    import cv2

    import arkit
    from arkit.datasets import data_dir
    from arkit.tracking import Body, Camera, render_motion

    walk = data_dir() / "cmu" / "02_01_walk_loop_30fps.bvh"
    angles = arkit.read_bvh(walk).iloc[:n]
    body = Body.from_bvh(angles.attrs["skeleton"])
    cam = Camera.side_view(body, (160, 120), pose=angles)
    video = render_motion(body, angles, cam, (160, 120))
    path = folder / "walk.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 30.0, (160, 120), isColor=False)
    for frame in video.frames:
        writer.write(frame)
    writer.release()
    dofs = [("RightUpLeg", "Xrotation"), ("RightLeg", "Xrotation")]
    truth = video.angles
    name = "{0[0]}/{0[1]}".format
    init = {
        "size": [160, 120], "body": str(walk),
        "camera": {"f": cam.f, "cx": cam.cx, "cy": cam.cy, "R": cam.R.tolist(), "t": cam.t.tolist()},
        "initial": {name(c): float(v) for c, v in truth.iloc[0].items()},
        "dofs": [name(d) for d in dofs],
        "known": {name(c): truth[c].round(6).tolist() for c in truth.columns if tuple(c) not in dofs},
    }
    init_path = folder / "init.json"
    init_path.write_text(json.dumps(init))
    return path, init_path
