"""Safe output: never overwrite a user's file unless asked, never leave half-written output."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from .errors import OutputExistsError

__all__ = ["OutputExistsError", "atomic_write", "follow_umask", "prepare_out_dir"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def follow_umask(path: str | os.PathLike, mask: int | None = None) -> None:
    """Give ``path`` (and, for a folder, everything in it) the modes a plain ``open`` would:
    files ``0o666`` and folders ``0o777`` less the umask (``tempfile.mkstemp`` makes 0600).

    Examples
    --------
    >>> import os, stat, tempfile
    >>> fd, name = tempfile.mkstemp()
    >>> os.close(fd)
    >>> old = os.umask(0o022)
    >>> follow_umask(name)
    >>> _ = os.umask(old)
    >>> oct(stat.S_IMODE(os.stat(name).st_mode))
    '0o644'
    >>> os.unlink(name)
    """
    path = Path(path)
    mask = _umask() if mask is None else mask
    paths = [path, *path.rglob("*")] if path.is_dir() and not path.is_symlink() else [path]
    for p in paths:
        if not p.is_symlink():
            os.chmod(p, (0o777 if p.is_dir() else 0o666) & ~mask)


def atomic_write(path: str | os.PathLike, write: Callable[[Path], None], *, force: bool = False) -> Path:
    """Write a file through ``write(tmp_path)`` into a temporary file, then rename it into place.

    A failure inside ``write`` leaves no trace; an existing ``path`` is only
    replaced with ``force=True``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> _ = atomic_write(target, lambda p: p.write_text("hello"))
    >>> target.read_text()
    'hello'
    """
    path = Path(path)
    if path.exists() and not force:
        raise OutputExistsError(f"{path} exists; pass --force (force=True) to overwrite it")
    if path.exists() and path.is_dir():
        raise OutputExistsError(f"{path} is a directory, not a file")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        write(tmp)
        follow_umask(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def prepare_out_dir(path: str | os.PathLike, *, force: bool = False) -> Path:
    """An output folder: created if missing; a non-empty one only with ``force`` (its files are kept
    unless a new file of the same name replaces them).
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputExistsError(f"{path} exists and is not a folder")
    if path.exists() and any(path.iterdir()) and not force:
        raise OutputExistsError(f"{path} is not empty; pass --force to write into it")
    path.mkdir(parents=True, exist_ok=True)
    return path


def staged_dir(final: Path) -> Path:
    """A fresh temporary folder beside ``final`` for building output that is moved in at the end."""
    final.parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=final.parent))


def commit_dir(staged: Path, final: Path) -> None:
    """Move every file of ``staged`` into ``final`` (each by an atomic rename), then remove ``staged``."""
    final.mkdir(parents=True, exist_ok=True)
    for item in staged.iterdir():
        target = final / item.name
        if target.is_dir() and item.is_dir():
            shutil.rmtree(target)
        os.replace(item, target)
    shutil.rmtree(staged, ignore_errors=True)
