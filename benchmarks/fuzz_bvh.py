"""Fuzz arkit.read_bvh (and read_angles_csv) with 10,000+ generated malformed files; print the counts.

Run from the repository root:

    PYTHONPATH=. python benchmarks/fuzz_bvh.py                 # 10,000 BVH inputs under hypothesis
    PYTHONPATH=. python benchmarks/fuzz_bvh.py --n 20000 --engine seeded --seed 7
    PYTHONPATH=. python benchmarks/fuzz_bvh.py --format csv    # read_angles_csv instead

The generators are tests/reliability/_bvh_fuzz.py and _csv_fuzz.py (the default test run
checks about 1,000 of each). ``--engine hypothesis`` draws every choice through hypothesis
(``st.randoms()``), ``seeded`` through ``random.Random(seed)``. Each input must parse, or
raise BVHFormatError naming a line of the file (DataFormatError naming the file for CSV),
within a second; anything else is counted as a failure and printed. Prints one line of
totals, the slowest read and the peak memory, then the outcomes by kind; exits 1 on any
failure. ``--json FILE`` also writes the counts (benchmarks/reliability_report.py uses it).
"""

from __future__ import annotations

import argparse
import collections
import json
import random
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "reliability"))


def run(fmt: str, n: int, engine: str, seed: int) -> dict:
    import _bvh_fuzz
    import _csv_fuzz

    gen = _bvh_fuzz if fmt == "bvh" else _csv_fuzz
    path = Path(tempfile.mkdtemp()) / f"fuzz.{fmt}"
    outcomes: collections.Counter = collections.Counter()
    sources: collections.Counter = collections.Counter()
    failures: list[str] = []
    slowest = 0.0

    def one(r: random.Random) -> None:
        nonlocal slowest
        source, raw = gen.generate(r)
        sources[source] += 1
        start = time.perf_counter()
        try:
            outcomes[gen.check(raw, path, time_limit=1.0)] += 1
        except Exception as exc:  # noqa: BLE001 - every escape is what we count
            failures.append(f"{type(exc).__name__}: {str(exc)[:200]} (input {raw[:80]!r}...)")
        slowest = max(slowest, time.perf_counter() - start)

    start = time.perf_counter()
    if engine == "seeded":
        r = random.Random(seed)
        for _ in range(n):
            one(r)
    else:
        from hypothesis import HealthCheck, given, settings
        from hypothesis import strategies as st

        @settings(max_examples=n, deadline=None, database=None, derandomize=True,
                  suppress_health_check=list(HealthCheck))
        @given(r=st.randoms(use_true_random=False))
        def fuzz(r):
            one(r)

        fuzz()
    total = sum(outcomes.values()) + len(failures)
    return {"format": fmt, "engine": engine, "cases": total, "parsed": outcomes.get("parsed", 0),
            "errors": total - outcomes.get("parsed", 0) - len(failures), "failures": len(failures),
            "failure_messages": failures[:20], "seconds": time.perf_counter() - start, "slowest": slowest,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "sources": dict(sources), "outcomes": dict(outcomes.most_common())}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--format", choices=("bvh", "csv"), default="bvh")
    parser.add_argument("--n", type=int, default=10_000)
    parser.add_argument("--engine", choices=("hypothesis", "seeded"), default="hypothesis")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    res = run(args.format, args.n, args.engine, args.seed)
    reader = "read_bvh" if args.format == "bvh" else "read_angles_csv"
    print(f"{reader}: {res['cases']} inputs ({args.engine}), {res['parsed']} parsed, {res['errors']} "
          f"named errors, {res['failures']} failures; {res['seconds']:.1f} s, slowest {res['slowest'] * 1e3:.1f} ms, "
          f"peak RSS {res['peak_rss_mb']:.0f} MB")
    print("sources: " + ", ".join(f"{k} {v}" for k, v in res["sources"].items()))
    for message in res["failure_messages"]:
        print("FAILURE", message)
    for outcome, count in res["outcomes"].items():
        print(f"{count:7d}  {outcome}")
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    return 1 if res["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
