"""Safe output: never overwrite a user's file unless asked, never leave half-written output."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from .errors import ArkitValueError

__all__ = ["OutputExistsError", "atomic_write", "prepare_out_dir"]


class OutputExistsError(ArkitValueError):
    """The output path exists and ``force`` was not given."""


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
