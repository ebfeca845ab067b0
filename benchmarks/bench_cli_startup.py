"""Start-up of the command line: ``arkit --help`` against a peer CLI's ``--help``, in one run.

    python benchmarks/bench_cli_startup.py [--repeat K]

Each command runs as a fresh subprocess (as a user types it), ``--repeat`` times (default 7);
the median wall time is reported. The peer is ``python -m pip --help``, a pure-Python CLI of
similar size that ships with every Python; ``python -c pass`` is the interpreter's own floor.
Also times ``arkit demo`` refusing a non-empty folder, which must not wait for the numerics
to load, and ``import arkit``. The target of issue 13 is ``arkit --help`` <= 0.5 s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = 0.5  # seconds


def wall(argv: list[str], repeat: int, ok=(0,)) -> float:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        done = subprocess.run(argv, env=env, capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if done.returncode not in ok:
            raise SystemExit(f"{' '.join(argv)} exited {done.returncode}: {done.stderr[-500:]}")
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    repeat = parser.parse_args().repeat
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "mine.txt").write_text("keep")
        rows = [
            ("python -c pass (interpreter floor)", wall([py, "-c", "pass"], repeat)),
            ("python -m pip --help (peer)", wall([py, "-m", "pip", "--help"], repeat)),
            ("arkit --help", wall([py, "-m", "arkit", "--help"], repeat)),
            ("arkit predict --help", wall([py, "-m", "arkit", "predict", "--help"], repeat)),
            ("arkit demo, refusing a non-empty --out", wall([py, "-m", "arkit", "demo", "--out", tmp], repeat,
                                                            ok=(1,))),
            ("import arkit", wall([py, "-c", "import arkit"], repeat)),
        ]
    width = max(len(r[0]) for r in rows)
    for label, t in rows:
        print(f"{label:<{width}}  {t:6.3f} s")
    arkit_help, peer = rows[2][1], rows[1][1]
    print(f"arkit --help / pip --help: {arkit_help / peer:.2f}x; "
          f"arkit --help {'meets' if arkit_help <= TARGET else 'misses'} the {TARGET} s target "
          f"({repeat} runs each, median)")


if __name__ == "__main__":
    main()
