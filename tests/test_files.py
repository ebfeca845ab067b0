"""arkit._files: atomic writes follow the umask, as a plain open() does (mkstemp alone gives 0600)."""

import os
import stat

import pytest

from arkit._files import atomic_write


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_atomic_write_follows_the_umask(mask, mode, tmp_path):
    old = os.umask(mask)
    try:
        atomic_write(tmp_path / "x.csv", lambda p: p.write_text("a\n1\n"))
        plain = tmp_path / "plain.txt"
        plain.write_text("x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "x.csv").stat().st_mode) == mode == stat.S_IMODE(plain.stat().st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.txt", "x.csv"]
