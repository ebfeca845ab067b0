"""Fuzzing ``read_angles_csv`` and the command line with malformed CSV (and BVH) files (issue 7).

CSV inputs are well-formed joint-angle tables (a time column, 1 to 4 angle columns, a few
empty cells) mutated: truncated, fields replaced by junk (NaN, inf, text, quotes, NUL),
fields added or dropped, rows duplicated, dropped or swapped, header names duplicated or
lost, times made non-numeric, huge, tiny or non-uniform, other delimiters and line
endings, blank and junk lines, flipped bytes (see _csv_fuzz.py). Each must give a frame on
a uniform time index or a DataFormatError naming the file, within a second. The command
line must answer every such file (and every fuzzed BVH) with exit code 0 or 1 and a
message, never a traceback.
"""

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import _bvh_fuzz
from _csv_fuzz import check, generate, valid
from _watchdog import watchdog  # noqa: F401 (autouse)

from arkit.cli import main

FUZZ_EXAMPLES = 200
CLI_EXAMPLES = 60


@pytest.fixture(scope="module")
def fuzz_path(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzzcsv") / "fuzz.csv"


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(r=st.randoms(use_true_random=False))
def test_fuzzed_csv_reads_or_names_the_file(r, fuzz_path):
    check(generate(r)[1], fuzz_path)


def test_seeded_csv_fuzz_loop(fuzz_path):
    r = random.Random(99)
    outcomes = {check(generate(r)[1], fuzz_path) for _ in range(800)}
    assert "parsed" in outcomes and len(outcomes) > 8


def test_the_unmutated_csv_reads(fuzz_path):
    r = random.Random(3)
    assert all(check(valid(r).encode(), fuzz_path) == "parsed" for _ in range(20))


def _cli(argv, capsys) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("kind", ["csv", "bvh"])
def test_cli_fit_answers_every_fuzzed_file(kind, tmp_path, capsys):
    r = random.Random(2024 if kind == "csv" else 2025)
    path = tmp_path / f"fuzz.{kind}"
    codes = []
    for _ in range(CLI_EXAMPLES):
        raw = generate(r)[1] if kind == "csv" else _bvh_fuzz.generate(r)[1]
        path.write_bytes(raw)
        code, err = _cli(["fit", str(path), "--method", "burg", "--max-order", "3"], capsys)
        assert code in (0, 1), err
        assert "Traceback" not in err
        if code == 1:
            assert err.startswith("arkit fit: error: ") and len(err) > 25, err
        codes.append(code)
    assert 0 in codes and 1 in codes
