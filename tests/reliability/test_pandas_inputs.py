"""The crossed battery: dtype x index type x missing pattern x public entry point (_pandas_inputs.py).

Every combination must do what the documented rules say: work with finite output, or raise
an arkit error (a ValueError or TypeError) whose message names one of the input's problems.
Nothing else may escape. The suite runs every (entry point, dtype, index) triple with the
missing patterns rotating; ``ARKIT_CROSSED=full`` (the reliability report) runs the full cross.
"""

from collections import defaultdict

import pytest
from _pandas_inputs import DTYPES, ENTRY_POINTS, cases, run
from _watchdog import watchdog  # noqa: F401 (autouse)

BY_GROUP = defaultdict(list)
for _case in cases():
    BY_GROUP[(_case.entry, _case.dtype)].append(_case)


@pytest.mark.parametrize("entry,dtype", sorted(BY_GROUP))
def test_crossed_inputs(entry, dtype, tmp_path):
    failures = [f"{case.id}: {problem}" for case in BY_GROUP[(entry, dtype)]
                if (problem := run(case, tmp_path)) is not None]
    assert not failures, "\n".join(failures[:10])


def test_the_cross_covers_every_entry_point_dtype_index_and_pattern():
    from _pandas_inputs import INDEXES, MISSING

    seen = cases()
    assert {c.entry for c in seen} == set(ENTRY_POINTS) and {c.dtype for c in seen} == set(DTYPES)
    assert {c.index for c in seen} == set(INDEXES) and {c.missing for c in seen} == set(MISSING)
    assert {c.outcome for c in seen} == {"works", "refused", "either"}
    for entry in ENTRY_POINTS:  # every entry point meets every missing pattern on valid input
        assert {c.missing for c in seen if c.entry == entry and c.outcome != "refused" or
                c.entry == entry and c.problems == (("nan",),)} == set(MISSING)
