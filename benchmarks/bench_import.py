"""Import cost of arkit against statsmodels, each in a fresh interpreter.

    python benchmarks/bench_import.py [--repeat 5]

Times, as the median over fresh subprocesses (so nothing is cached in the
process; the OS file cache is warm after the first run, as on a user's machine):

* ``import arkit`` (target <= 0.5 s: the top level imports only the exception
  types and resolves every other public name on first access, PEP 562);
* ``import arkit; arkit.fit_ar`` (numpy, pandas and the estimators);
* ``import statsmodels.api``, the peer an analyst would otherwise import;

and prints the ratios to the peer.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "import arkit": "import arkit",
    "import arkit; arkit.fit_ar": "import arkit; arkit.fit_ar",
    "import statsmodels.api": "import statsmodels.api",
}


def fresh_time(code: str) -> float:
    """Seconds for ``code`` in a new interpreter, measured inside it (start-up of python excluded)."""
    probe = f"import time; t0 = time.perf_counter(); {code}; print(time.perf_counter() - t0)"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(repeat: int) -> None:
    times = {name: statistics.median(fresh_time(code) for _ in range(repeat)) for name, code in CASES.items()}
    peer = times["import statsmodels.api"]
    print(f"fresh-interpreter import times, median of {repeat}:")
    for name, t in times.items():
        print(f"  {name:<28} {t * 1e3:8.1f} ms   / statsmodels.api = {t / peer:5.2f}")
    t = times["import arkit"]
    print(f"import arkit {t:.3f} s (target <= 0.5 s): {'met' if t <= 0.5 else 'NOT MET'}")
    heavy = subprocess.run([sys.executable, "-c", "import sys, arkit; print(sorted(m for m in "
                            "('numpy', 'pandas', 'scipy', 'matplotlib', 'cv2') if m in sys.modules))"],
                           capture_output=True, text=True, check=True,
                           env=dict(os.environ, PYTHONPATH=str(ROOT))).stdout.strip()
    print(f"heavy modules loaded by 'import arkit': {heavy}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[args.index("--repeat") + 1]) if "--repeat" in args else 5)
