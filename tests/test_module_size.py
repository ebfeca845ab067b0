"""No module over about 500 lines (issue 12): one concept per module, split by concept when it grows."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 550  # "about 500"

#: modules already over the limit when the check was written, each with the helper splitting it;
#: no other module may join them
OVER_LIMIT: dict[str, str] = {}


def test_no_new_module_over_the_limit():
    sizes = {p.relative_to(ROOT).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
             for p in (ROOT / "arkit").rglob("*.py")}
    over = {name: n for name, n in sizes.items() if n > LIMIT and name not in OVER_LIMIT}
    assert not over, f"modules over {LIMIT} lines; split them by concept: {over}"
