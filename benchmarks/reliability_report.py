"""Regenerate docs/reliability.md: what the reliability tests tried and what it gave, as counts.

Run from the repository root:

    PYTHONPATH=. python benchmarks/reliability_report.py              # 10,000 fuzz cases per format
    PYTHONPATH=. python benchmarks/reliability_report.py --fuzz 2000  # quicker

It runs the reliability tests and the property tests with pytest (``--junitxml`` for the
outcomes, ``--hypothesis-show-statistics`` for the examples each property ran), counts the
bad-input battery by kind from its table (tests/reliability/_battery.py and the CLI table
in test_cli_safety.py), runs the BVH and CSV fuzzers (benchmarks/fuzz_bvh.py) and writes
the page, with the hand-maintained list of bugs (benchmarks/reliability_bugs.md). Prints
one summary line per part. Exits 1 if any test failed or any fuzz input escaped.
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "reliability"))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT))

#: the tests whose counts the page reports: the reliability folder and every property module
TEST_PATHS = ["tests/reliability", "tests/ar/test_properties.py", "tests/var/test_var_properties.py",
              "tests/kalman/test_kalman_properties.py", "tests/test_batch_isolation.py", "tests/test_index.py"]
OPTIONAL_TEST_PATHS = ["tests/tracking/test_tracking_properties.py"]


def run_pytest() -> dict:
    paths = TEST_PATHS + [p for p in OPTIONAL_TEST_PATHS if (ROOT / p).exists()]
    with tempfile.TemporaryDirectory() as tmp:
        xml = Path(tmp) / "junit.xml"
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--hypothesis-show-statistics",
             f"--junitxml={xml}", *paths], cwd=ROOT, capture_output=True, text=True,
            env={**os.environ, "PYTHONPATH": str(ROOT)})
        tree = ET.parse(xml)
    cases = tree.getroot().iter("testcase")
    by_file: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    seconds: collections.Counter = collections.Counter()
    failed = []
    for case in cases:
        module = case.get("classname", "").split(".")[-1] or case.get("file", "")
        outcome = "failed" if case.find("failure") is not None or case.find("error") is not None else (
            "skipped" if case.find("skipped") is not None else "passed")
        by_file[module][outcome] += 1
        seconds[module] += float(case.get("time", 0))
        if outcome == "failed":
            failed.append(f"{module}::{case.get('name')}")
    return {"by_file": by_file, "seconds": seconds, "failed": failed, "returncode": proc.returncode,
            "stats": _hypothesis_stats(proc.stdout), "tail": proc.stdout.strip().splitlines()[-1:]}


def _hypothesis_stats(text: str) -> dict[str, int]:
    """test id -> passing examples, from pytest's --hypothesis-show-statistics output."""
    stats: dict[str, int] = {}
    current = None
    for line in text.splitlines():
        head = re.match(r"^(\S+::\S+):$", line.strip())
        if head:
            current = head.group(1)
            stats.setdefault(current, 0)
            continue
        count = re.search(r"(\d+) passing(?: examples|,)", line)
        if count and current:
            stats[current] += int(count.group(1))
    return stats


def battery_counts() -> dict:
    import _battery
    from test_cli_safety import CLI_CASES

    with tempfile.TemporaryDirectory() as tmp:
        cases = _battery.build(Path(tmp))
    kinds = collections.Counter(c.kind for c in cases)
    targets = collections.Counter(c.target for c in cases)
    kind_targets: dict[str, set] = collections.defaultdict(set)
    for c in cases:
        kind_targets[c.kind].add(c.target)
    from test_fuzz_video import VIDEO_EXAMPLES

    cli_kinds = collections.Counter(k for k, *_ in CLI_CASES)
    cli_commands = collections.Counter(argv[0] for _, argv, *_ in CLI_CASES)
    return {"cases": len(cases), "kinds": kinds, "targets": targets, "kind_targets": kind_targets,
            "cli": len(CLI_CASES), "cli_kinds": cli_kinds, "cli_commands": cli_commands, "videos": VIDEO_EXAMPLES}


def crossed_counts() -> dict:
    """Run the full cross (dtype x index x missing pattern x entry point) and count it."""
    import _pandas_inputs as P

    cases = P.cases(full=True)
    outcomes, entries, failures = collections.Counter(), collections.Counter(), []
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            problem = P.run(case, Path(tmp))
            outcomes[case.outcome] += 1
            entries[case.entry] += 1
            if problem is not None:
                failures.append(f"{case.id}: {problem}")
    return {"cases": len(cases), "outcomes": outcomes, "entries": entries, "failures": failures,
            "dtypes": list(P.DTYPES), "indexes": list(P.INDEXES), "missing": list(P.MISSING)}


def fuzz_counts(n: int, engine: str) -> dict:
    import fuzz_bvh

    return {fmt: fuzz_bvh.run(fmt, n, engine, seed=0) for fmt in ("bvh", "csv")}


# ---------------------------------------------------------------------------------------------
def render(tests: dict, battery: dict, fuzz: dict, engine: str, crossed: dict) -> str:
    stats = tests["stats"]
    total = {k: sum(c[k] for c in tests["by_file"].values()) for k in ("passed", "failed", "skipped")}
    props = {k: v for k, v in stats.items() if v and "test_fuzz_" not in k}
    fuzz_hyp = {k: v for k, v in stats.items() if v and "test_fuzz_" in k}
    L = []
    add = L.append
    add("# Reliability")
    add("")
    add("What arkit was tried against, and what it gave (issues 7 and 14). Every public function and CLI")
    add("subcommand was run against bad input; the estimators and the Kalman filter against")
    add("properties that must hold for every input; the file readers and the CLI against")
    add("generated malformed files. Every bad input must raise an arkit error (an `ArkitError`, also a")
    add("`ValueError` or `TypeError`) whose message names the argument and the problem (for files: the")
    add("file and the line); nothing may leak an internal error (IndexError, LinAlgError,")
    add("ZeroDivisionError, KeyError...), hang, or return NaN silently.")
    add("")
    add("This page is generated: `PYTHONPATH=. python benchmarks/reliability_report.py`. The tests")
    add("are in `tests/reliability/` (the battery's table is `_battery.py`), the property tests in")
    add("`tests/ar/test_properties.py`, `tests/var/test_var_properties.py` and")
    add("`tests/kalman/test_kalman_properties.py`; the fuzzers' generators in `tests/reliability/_bvh_fuzz.py`")
    add("and `_csv_fuzz.py`, run at scale by `benchmarks/fuzz_bvh.py`.")
    add("")
    add("## Summary")
    add("")
    add("| what | count |")
    add("|---|---|")
    add(f"| tests run for this page | {sum(total.values())} ({total['passed']} passed, {total['failed']} failed, "
        f"{total['skipped']} skipped) |")
    add(f"| properties checked (hypothesis) | {len(props)} |")
    add(f"| property examples run | {sum(props.values())} |")
    add(f"| bad-input cases, library | {battery['cases']} over {len(battery['targets'])} entry points |")
    commands = ", ".join(f"{k if k in ('fit', 'batch', 'demo') else 'no such command'} {v}"
                         for k, v in battery["cli_commands"].items())
    add(f"| bad-input cases, CLI | {battery['cli']} ({commands}) |")
    add(f"| crossed pandas inputs (dtype x index x missing x entry point) | {crossed['cases']}: "
        + ", ".join(f"{v} {k}" for k, v in sorted(crossed["outcomes"].items()))
        + f"; {len(crossed['failures'])} failed |")
    for fmt, res in fuzz.items():
        reader = "read_bvh" if fmt == "bvh" else "read_angles_csv"
        add(f"| fuzz cases, `{reader}` ({res['engine']}) | {res['cases']}: {res['parsed']} parsed, {res['errors']} "
            f"named errors, {res['failures']} escaped; slowest {res['slowest'] * 1e3:.0f} ms |")
    add(f"| corrupt videos, `read_frames` (the tracker's reader) | {battery['videos']} per test run "
        "(truncated, bytes flipped, ranges zeroed, foreign headers) |")
    add(f"| bugs found and fixed | {_bug_count()} |")
    add("")
    add("The default test run (`python -m pytest`) runs all of the above except the fuzz cases at this")
    add("scale: it checks 1,000 generated BVH files and 1,000 CSV files (hypothesis, "
        + " and ".join(f"{n} examples in `{Path(t.split('::')[0]).name}`" for t, n in sorted(fuzz_hyp.items()))
        + ", plus a fixed seeded sample), and 120 fuzzed files through `arkit fit`.")
    add("")
    add("## Bad inputs by kind")
    add("")
    add("| kind | cases | entry points |")
    add("|---|---|---|")
    for kind, count in sorted(battery["kinds"].items(), key=lambda kv: (-kv[1], kv[0])):
        add(f"| {kind} | {count} | {len(battery['kind_targets'][kind])} |")
    add("")
    add("Command line, by kind: " + ", ".join(f"{k} {v}" for k, v in sorted(battery["cli_kinds"].items())) + ".")
    add("")
    add("Entry points and their cases: " + ", ".join(f"`{t}` {n}" for t, n in sorted(battery["targets"].items()))
        + ".")
    add("")
    add(CROSSED.format(n=crossed["cases"], dtypes=", ".join(f"`{d}`" for d in crossed["dtypes"]),
                       indexes=", ".join(crossed["indexes"]), missing=", ".join(crossed["missing"]),
                       entries=", ".join(f"`{e}` {n}" for e, n in crossed["entries"].items()),
                       outcomes=", ".join(f"{k} {v}" for k, v in sorted(crossed["outcomes"].items())),
                       failed=len(crossed["failures"])))
    add("## Properties")
    add("")
    add("| property | examples |")
    add("|---|---|")
    for test, n in sorted(props.items()):
        module, name = test.split("::", 1)
        add(f"| `{module.removeprefix('tests/')}::{name}` | {n} |")
    add("")
    add("Beside them, fixed checks of the same properties at their limits: covariances through a gap of")
    add("1e5 steps (`test_kalman_properties.py`), the near-singular cases below.")
    add("")
    add("## Malformed files")
    add("")
    add("BVH inputs are mutations of the bundled CMU 02_01 walk (its hierarchy and 4 frames) and synthetic")
    add("files (random trees, some 300 to 2000 joints deep, random channels, lying `Frames:` headers):")
    add("truncated at a character or a line, lines dropped, duplicated or swapped, tokens replaced by junk")
    add("(NaN, inf, `1_0`, `0x1f`, braces, keywords, NUL, non-ASCII digits...), `CHANNELS` counts off by")
    add("one or two, no `MOTION`, braces removed, bad frame times, a value more or fewer on a data line,")
    add("flipped bytes (invalid UTF-8 included). CSV inputs are joint-angle tables mutated the same way")
    add("(junk fields, a field more or fewer, rows duplicated or swapped, header names duplicated or lost,")
    add("times made non-numeric, huge, tiny or non-uniform, other delimiters and line endings, blank and")
    add("junk lines, flipped bytes). Each must parse (a frame of the right shape, finite values, a uniform")
    add("time index) or raise `BVHFormatError` naming a line of the file (`DataFormatError` naming the file")
    add("for CSV), within a second. A lying `Frames:` header allocates nothing (checked with tracemalloc).")
    add("")
    for fmt, res in fuzz.items():
        reader = "read_bvh" if fmt == "bvh" else "read_angles_csv"
        add(f"`{reader}`, {res['cases']} inputs ({res['engine']}: "
            + ", ".join(f"{k} {v}" for k, v in res["sources"].items())
            + f"), {res['seconds']:.0f} s, peak RSS {res['peak_rss_mb']:.0f} MB. The most common outcomes:")
        add("")
        add("| outcome | inputs |")
        add("|---|---|")
        for outcome, count in list(res["outcomes"].items())[:15]:
            add(f"| {outcome.replace('|', '/')} | {count} |")
        add("")
    add(NEAR_SINGULAR)
    add(NOT_COVERED)
    add("## Bugs found and fixed")
    add("")
    add("Each bug is pinned by a test: a battery case with the same input (`tests/reliability/_battery.py`,")
    add("`test_cli_safety.py`), a property, or a named test in `tests/reliability/test_regressions.py`,")
    add("`test_fuzz_bvh.py` or `test_near_singular.py`.")
    add("")
    add(_bugs_table())
    return "\n".join(L) + "\n"


CROSSED = """## pandas inputs, crossed (issue 14)

One input normalisation (`arkit._validate.as_numeric`, `check_index`, `check_columns`) serves
every public entry point. Its rules: numbers in any dtype are accepted (numpy ints, uints, floats
and bools; nullable `Int64`/`Float64`/`boolean`; sparse; object arrays of numbers), `pd.NA`, `None`
and NaN are all a missing value; text is never parsed, whatever holds it (a `string` column, an
object column, a numpy string array: `ArkitTypeError` with the `pd.to_numeric` hint);
categoricals, complex numbers and datetimes as values are refused. Every time axis (datetime,
naive or tz-aware, in absolute time; timedelta; period; numeric, `RangeIndex` and nullable
included) must be complete, sorted, unique and uniform; text labels are labels. Duplicated column
names are refused, naming them (pandas allows them, but arkit keys results by column); MultiIndex
columns are kept. Data above `sqrt(float max)` are refused with their real magnitude.

The crossed generator (`tests/reliability/_pandas_inputs.py`) runs every combination of
{dtypes} (dtypes), {indexes} (indexes) and {missing} (missing patterns, where the dtype can hold
one) through every entry point, {n} cases: {entries}. Outcomes by the oracle: {outcomes}; {failed}
did something else. The default test run covers every (entry point, dtype, index) triple with the
missing patterns rotating; this page runs the full cross. The hypothesis property
`test_pandas_properties.py` draws arbitrary valid frames (every numeric dtype, nullable or not,
every index kind, tz-aware or not, starts near daylight-saving changes, steps from 1 ms to 1 h)
and checks that every entry point returns finite output or raises an arkit error.

Batches isolate every failure (`tests/test_batch_isolation.py`): one bad source (a DataFrame
with a text cell, an unreadable file) first, middle or last, and a raising user predictor, serially,
in local processes and on a Dask LocalCluster; the good sequences' results equal a batch without
the bad one. What is caught: docs/batch.md.
"""

NEAR_SINGULAR = """## Near-singular inputs: the defined behaviour

Tested in `tests/reliability/test_near_singular.py`.

* **A unit root.** The estimators fit a random walk; Levinson-Durbin and Burg stay stable by
  construction (every reflection coefficient has |k| < 1, so the root lands just inside the unit
  circle), least squares may cross it and then warns (`UnstableModelWarning`, the model is kept).
  Stationary quantities of a model with a root on or outside the circle raise
  `UnstableModelError`: `ARModel.acov`, `VARModel.acov`, and `KalmanFilter(init="stationary")`
  (use `init="diffuse"` or `"known"`: through a gap the random walk's variance then grows by
  `sigma2` per step). `simulate` of an explosive model raises when the path overflows float64.
  Near the unit circle the stationary variance `1 / (1 - a^2)` is large but keeps a relative
  accuracy of about `eps / (1 - |root|)`; the Kalman filter refuses a stationary start when the
  Lyapunov solution is not a covariance.
* **An order close to n.** Burg and Levinson fit every order up to `n - 1`, least squares up to
  `(n - 1) // 2` (it fits on the `n - p` rows after the largest lag); one more is an `OrderError`
  (`InsufficientDataError` for lsq) saying what the data support. Every result is finite; AICc is
  `inf` exactly where `n - k - 1 <= 0` (its formula's pole), FPE is finite. A VAR fits up to
  `max_var_order(n, k, method)` and the error past it names that order.
* **A nearly constant series.** A range of at most `1e-13` times the series' magnitude is
  constant (`ConstantSeriesError`, as is an exactly constant series or channel). Above that the
  variation is fitted: the offset is removed and the estimators run on the series divided by its
  largest magnitude, so a variation of `1e-4` on an offset of `1e6` (about 38 bits of it left)
  gives the coefficients of the variation alone to 1e-4. A series whose squares cannot be
  represented (magnitude beyond about 1e154, or below 1e-154) is an `ArkitValueError` asking to
  rescale. An exactly predictable series (a sinusoid) has its innovation variance floored at
  `1e-30 v_0`, so the criteria stay finite.
* **Collinear VAR channels.** The channels are divided by their magnitudes first (so 1e-120 and
  1e120 channels fit like unit ones), then their correlation matrix is checked: a smallest
  eigenvalue below `1e-10` (a duplicated channel, an exact combination) is a
  `CollinearChannelsError` naming the channels involved; below `1e-6` an `IllConditionedWarning`,
  and the fit goes on (finite), with ridge (`method="lsq", shrinkage > 0`) as the remedy offered.
"""

NOT_COVERED = """## Not covered

* The numerical kernels below the public functions (`levinson_durbin`, `burg_path`, `lsq_path`,
  `whittle_path`, `nuttall_strand_path`, `acovf`, `lagged_design`, the Kalman engines) take
  validated arrays by design; they are exercised through the public functions, not fed bad input.
* Unknown *keyword* arguments to a Python function raise Python's own `TypeError` (naming the
  keyword); only option *values* and the CLI's flags are checked by arkit (`UnknownOptionError`,
  exit code 2). `evaluate_many(**kwargs)` and `datasets.load(**options)`, which pass keywords on,
  check them.
* Memory: a request that is legitimately huge (`forecast(10**9)`, `ARModel.simulate(10**10)`)
  raises numpy's `MemoryError`; only the allocations that a file's header could trigger
  (`Frames:`) are guarded.
* A Dask scheduler address that cannot be reached (`arkit batch --scheduler`) is not tested (it
  would wait on the network).
* Hypothesis shrinks inputs to small values, so the fuzzers' hypothesis runs reach fewer deep
  hierarchies than the seeded ones; both are reported above.
* Plots are checked for their errors, not for what they draw on bad-but-valid data.
* Tracking: bad arguments and unreadable or corrupt video files are covered; the gradient solve on
  valid but adversarial frames (noise, saturated images, a body out of view) is checked only by the
  tracker's own tests, for not crashing, not for a sensible track.
* After a failed `arkit demo`, the `--out` folder it created is removed again, but not parent
  folders `prepare_out_dir` created on the way.
* The Kalman filter refuses noise variances above 1e250 rather than rescaling (the estimators
  rescale, so data up to about 1e124 fit and filter as at unit scale).
"""


def _bugs_table() -> str:
    text = (ROOT / "benchmarks" / "reliability_bugs.md").read_text()
    return "\n".join(line for line in text.splitlines() if line.startswith("|"))


def _bug_count() -> int:
    return sum(1 for line in _bugs_table().splitlines() if re.match(r"^\| B\d+ \|", line))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fuzz", type=int, default=10_000, help="fuzz inputs per format (default 10,000)")
    parser.add_argument("--engine", choices=("seeded", "hypothesis"), default="seeded")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "reliability.md")
    args = parser.parse_args(argv)
    tests = run_pytest()
    print(f"pytest: {tests['tail'][0] if tests['tail'] else '?'}; {sum(v for v in tests['stats'].values())} "
          f"hypothesis examples in {sum(1 for v in tests['stats'].values() if v)} properties")
    battery = battery_counts()
    print(f"battery: {battery['cases']} library cases over {len(battery['targets'])} entry points, "
          f"{battery['cli']} CLI cases, {len(battery['kinds'])} kinds")
    crossed = crossed_counts()
    print(f"crossed: {crossed['cases']} cases, " + ", ".join(f"{v} {k}" for k, v in sorted(crossed["outcomes"].items()))
          + f", {len(crossed['failures'])} failed")
    for line in crossed["failures"][:10]:
        print("  " + line)
    fuzz = fuzz_counts(args.fuzz, args.engine)
    for fmt, res in fuzz.items():
        print(f"fuzz {fmt}: {res['cases']} inputs, {res['parsed']} parsed, {res['errors']} named errors, "
              f"{res['failures']} escaped, slowest {res['slowest'] * 1e3:.1f} ms")
    args.out.write_text(render(tests, battery, fuzz, args.engine, crossed))
    print(f"wrote {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}: {_bug_count()} bugs listed")
    escaped = sum(res["failures"] for res in fuzz.values())
    return 1 if tests["failed"] or tests["returncode"] not in (0,) or escaped or crossed["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
