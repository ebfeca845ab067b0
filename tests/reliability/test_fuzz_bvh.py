"""Fuzzing ``read_bvh`` (issue 7): malformed files give a BVHFormatError naming the line, or parse.

The inputs are mutations of the bundled CMU 02_01 walk (cut to 4 frames) and synthetic
files (random trees, some 300 to 2000 joints deep, random channels, lying ``Frames:``
headers), truncated, with lines dropped, duplicated or swapped, tokens replaced by junk,
wrong channel counts, no MOTION, bad frame times, and flipped bytes (see _bvh_fuzz.py).
The default run checks ``FUZZ_EXAMPLES`` hypothesis examples; ``benchmarks/fuzz_bvh.py``
runs 10,000 and more and prints the counts of each outcome.
"""

import random
import tracemalloc

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _bvh_fuzz import BASE, check, generate, mutate, synthetic
from _watchdog import watchdog  # noqa: F401 (autouse)

FUZZ_EXAMPLES = 250


@pytest.fixture(scope="module")
def fuzz_path(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "fuzz.bvh"


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                 HealthCheck.data_too_large])
@given(r=st.randoms(use_true_random=False))
def test_fuzzed_bvh_parses_or_names_the_line(r, fuzz_path):
    _, raw = generate(r)
    check(raw, fuzz_path)


def test_seeded_fuzz_loop(fuzz_path):
    """A fixed seeded sample on top of hypothesis's, so that every run covers the same ground."""
    r = random.Random(20240607)
    outcomes = {check(generate(r)[1], fuzz_path) for _ in range(750)}
    assert "parsed" in outcomes and len(outcomes) > 30  # the generator reaches many error paths


def test_the_unmutated_inputs_parse(fuzz_path):
    assert check(BASE.encode(), fuzz_path) == "parsed"
    r = random.Random(1)
    assert any(check(synthetic(r).encode(), fuzz_path) == "parsed" for _ in range(20))


@pytest.mark.parametrize("count", ["10000000000000000", str(10**30), str(2**63), "99999999999999999999999999"])
def test_a_lying_frames_header_allocates_nothing(count, fuzz_path):
    text = BASE.replace("Frames: 4", f"Frames: {count}")
    tracemalloc.start()
    try:
        outcome = check(text.encode(), fuzz_path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "MOTION data has only" in outcome
    assert peak < 5_000_000, peak  # the file is 10 kB; nothing scales with the header


def test_found_by_fuzzing_zero_frames_with_a_huge_frame_time(fuzz_path):
    """Bug B54: 'Frames: 0' and 'Frame Time: 1e300' leaked OutOfBoundsTimedelta."""
    text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 0\nFrame Time: 1e300\n"
    assert "out of range" in check(text.encode(), fuzz_path)


def test_mutations_are_reproducible():
    a, b = random.Random(5), random.Random(5)
    assert mutate(a, BASE) == mutate(b, BASE)
