"""The output plan of a command: every path it writes, checked before the first byte.

A command declares its outputs (files, or folders it fills) in an :class:`OutputPlan`
before doing any work. :meth:`OutputPlan.check` then refuses, with one message
naming the path,

* two outputs that resolve to the same path (``--out x.png`` beside the plot ``x.png``),
  or an output that is one of the command's inputs;
* a parent that does not exist, or a path component that is a regular file;
* a folder the user cannot write to (probed by creating and removing a file there, since
  ``os.access`` says yes to root on a read-only mount);
* an existing output, unless ``force`` is given.

Inside ``with plan:`` the command writes each output to :meth:`OutputPlan.path`, a
staging folder beside the final path; on success every output is renamed into place,
on any failure (including Ctrl-C) the staging folder is removed, so no half-written
output remains. OS errors while writing (permissions, a full disk, ...) become an
:class:`OutputError` naming the final path. Written files and folders get the modes the
user's umask gives (0644 and 0755 under umask 022).
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .._files import OutputExistsError, _umask, follow_umask
from ..errors import ArkitValueError

__all__ = ["OutputError", "OutputExistsError", "OutputPlan", "os_error_message"]

#: prefix of staging folders and write probes; a leftover one is always safe to delete
STAGE_PREFIX = ".arkit-stage-"


class OutputError(ArkitValueError):
    """An output path that cannot be written (the message names the path and why)."""


def os_error_message(exc: OSError, path: str | os.PathLike | None = None) -> str:
    """One line for an OS error on ``path``: 'PATH: No space left on device'.

    Examples
    --------
    >>> os_error_message(PermissionError(13, "Permission denied"), "/x/y.csv")
    'cannot write /x/y.csv: Permission denied'
    """
    reason = exc.strerror or (os.strerror(exc.errno) if exc.errno else str(exc)) or type(exc).__name__
    if exc.errno == errno.ENOSPC:
        reason = "No space left on device"
    where = path if path is not None else exc.filename
    return f"cannot write {where}: {reason}" if where is not None else f"cannot write: {reason}"


@dataclass
class _Target:
    final: Path          # absolute path of the output
    what: str            # how the command's help calls it, for messages
    folder: bool         # a folder the command fills, or one file
    stage: Path | None = None
    existed: bool = False


@dataclass
class OutputPlan:
    """The outputs of one command run, checked together and written atomically.

    Parameters
    ----------
    force : bool
        Replace existing output files (and write into a non-empty output folder).
    inputs : sequence of path-like
        The command's input files: no output may be one of them.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> where = pathlib.Path(tempfile.mkdtemp())
    >>> plan = OutputPlan()
    >>> table = plan.add_file(where / "x.csv", "--out")
    >>> plot = plan.add_file(where / "x.png", "the plot")
    >>> with plan:
    ...     _ = plan.path(table).write_text("time,a\\n0,1\\n")
    ...     _ = plan.path(plot).write_bytes(b"png")
    >>> sorted(p.name for p in where.iterdir())
    ['x.csv', 'x.png']
    >>> plan = OutputPlan()
    >>> _ = plan.add_file(where / "x.csv", "--out")
    >>> plan.check()  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    arkit.errors.OutputExistsError: ... exists; pass --force to overwrite it
    """

    force: bool = False
    inputs: tuple = ()
    _targets: list[_Target] = field(default_factory=list)
    _stages: dict[Path, Path] = field(default_factory=dict)
    _checked: bool = False

    # -- declaring ------------------------------------------------------------------------------
    def add_file(self, path: str | os.PathLike, what: str = "output") -> Path:
        """Declare one output file; returns its absolute final path (the key of :meth:`path`)."""
        return self._add(path, what, folder=False)

    def add_folder(self, path: str | os.PathLike, what: str = "output folder") -> Path:
        """Declare an output folder the command fills (created if missing)."""
        return self._add(path, what, folder=True)

    def _add(self, path, what: str, folder: bool) -> Path:
        final = Path(os.path.abspath(os.fspath(path)))
        if final.name in ("", ".", ".."):
            raise OutputError(f"{what} {os.fspath(path)!r} does not name a file or folder")
        self._targets.append(_Target(final, what, folder))
        self._checked = False
        return final

    # -- checking -------------------------------------------------------------------------------
    def check(self) -> None:
        """Refuse the whole plan, before anything is written, if any output cannot be written."""
        seen: dict[Path, _Target] = {}
        inputs = {Path(os.path.realpath(os.fspath(p))) for p in self.inputs}
        for t in self._targets:
            key = Path(os.path.realpath(t.final))
            if key in seen:
                raise OutputError(f"{t.what} {t.final} is also the path of {seen[key].what}; "
                                  "choose another name")
            seen[key] = t
            if key in inputs:
                raise OutputError(f"{t.what} {t.final} is an input of this command; choose another name")
        for t in self._targets:
            if t.folder:
                inside = [o for o in self._targets if o is not t and t.final in o.final.parents]
                if inside:
                    raise OutputError(f"{inside[0].what} {inside[0].final} lies inside {t.what} {t.final}")
        probed: set[Path] = set()
        for t in self._targets:
            self._check_parent(t)
            self._check_target(t)
            for folder in [t.final.parent] + ([t.final] if t.folder and t.final.is_dir() else []):
                if folder not in probed:
                    _probe(folder)
                    probed.add(folder)
        self._checked = True

    @staticmethod
    def _check_parent(t: _Target) -> None:
        parent = t.final.parent
        if parent.is_dir():
            return
        for up in [parent, *parent.parents]:
            if up.exists() or up.is_symlink():
                if not up.is_dir():
                    raise OutputError(f"cannot write {t.final}: {up} is a file, not a folder")
                break
        raise OutputError(f"cannot write {t.final}: the folder {parent} does not exist")

    def _check_target(self, t: _Target) -> None:
        final = t.final
        if not (final.exists() or final.is_symlink()):
            return
        t.existed = True
        if t.folder:
            if not final.is_dir():
                raise OutputError(f"{t.what} {final} exists and is not a folder")
            if not self.force and any(final.iterdir()):
                raise OutputExistsError(f"{final} is not empty; pass --force to write into it")
        else:
            if final.is_dir():
                raise OutputError(f"{t.what} {final} is a folder, not a file")
            if not self.force:
                raise OutputExistsError(f"{final} exists; pass --force to overwrite it")

    # -- writing --------------------------------------------------------------------------------
    def __enter__(self) -> OutputPlan:
        if not self._checked:
            self.check()
        self._mask = _umask()
        return self

    def path(self, final: Path) -> Path:
        """Where to write the output declared as ``final``: its place in the staging folder."""
        t = self._target(final)
        if t.stage is None:
            parent = t.final.parent
            if parent not in self._stages:
                try:
                    self._stages[parent] = Path(tempfile.mkdtemp(prefix=STAGE_PREFIX, dir=parent))
                except OSError as exc:
                    raise OutputError(os_error_message(exc, t.final)) from None
            t.stage = self._stages[parent] / t.final.name
            if t.folder:
                t.stage.mkdir()
        return t.stage

    def __exit__(self, kind, exc, tb) -> bool:
        try:
            if kind is None:
                self._commit()
            elif isinstance(exc, OSError):  # a writer failed: name the output, not the staging path
                raise OutputError(os_error_message(exc, self._blame(exc))) from None
        finally:
            for stage in self._stages.values():
                shutil.rmtree(stage, ignore_errors=True)
            self._stages.clear()
        return False

    def _commit(self) -> None:
        staged = [t for t in self._targets if t.stage is not None]
        for t in staged:
            follow_umask(t.stage, self._mask)
        for t in staged:
            try:
                if t.folder and t.final.is_dir():
                    for item in t.stage.iterdir():
                        target = t.final / item.name
                        if target.is_dir() and not target.is_symlink():
                            shutil.rmtree(target)
                        os.replace(item, target)
                else:
                    os.replace(t.stage, t.final)
            except OSError as exc:
                raise OutputError(os_error_message(exc, t.final)) from None

    def _target(self, final) -> _Target:
        final = Path(os.path.abspath(os.fspath(final)))
        for t in self._targets:
            if t.final == final:
                return t
        raise KeyError(f"{final} is not an output of this plan")

    def _blame(self, exc: OSError) -> Path | None:
        """The final output an OS error belongs to (by its filename), else the one last staged."""
        name = Path(os.path.abspath(exc.filename)) if isinstance(exc.filename, str) else None
        last = None
        for t in self._targets:
            if t.stage is None:
                continue
            last = t
            if name is not None and (name == t.stage or t.stage in name.parents):
                return t.final / name.relative_to(t.stage) if t.folder else t.final
        return last.final if last is not None else None


def _probe(folder: Path) -> None:
    """Create and remove a file in ``folder``: the only reliable test that it is writable."""
    try:
        fd, name = tempfile.mkstemp(prefix=STAGE_PREFIX, dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write to the folder {folder}: "
                          f"{exc.strerror or type(exc).__name__}") from None
    os.close(fd)
    os.unlink(name)
