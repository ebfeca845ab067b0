"""Time arkit.read_bvh against bvhio.readAsBvh on the shared BVH files (same run, same files).

Run from the repository root:  PYTHONPATH=. python benchmarks/bench_bvh.py
bvhio is optional (not an arkit dependency); without it only arkit is timed.
Prints the median time per file of each reader and the ratio.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from arkit import read_bvh

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT.parent / "shared" / "datasets" / "mocap").glob("*/*.bvh")) or sorted(
    (ROOT / "datasets").glob("cmu/*.bvh"))
REPEATS = 5


def median_time(fn, path) -> float:
    times = []
    for _ in range(REPEATS):
        t = time.perf_counter()
        fn(path)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    try:
        import bvhio
    except ImportError:
        bvhio = None
    total_arkit = total_peer = 0.0
    for path in FILES:
        a = median_time(read_bvh, path)
        total_arkit += a
        line = f"{path.name:44s} arkit {a * 1e3:7.1f} ms"
        if bvhio is not None:
            b = median_time(lambda p: bvhio.readAsBvh(str(p)), path)
            total_peer += b
            line += f"   bvhio {b * 1e3:7.1f} ms   ratio {b / a:5.1f}x"
        print(line)
    summary = f"{'all ' + str(len(FILES)) + ' files':44s} arkit {total_arkit * 1e3:7.1f} ms"
    if bvhio is not None:
        summary += f"   bvhio {total_peer * 1e3:7.1f} ms   ratio {total_peer / total_arkit:5.1f}x"
    else:
        summary += "   (bvhio not installed)"
    print(summary)


if __name__ == "__main__":
    main()
