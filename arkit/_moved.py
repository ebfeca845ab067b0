"""Old module paths and attribute names that keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import importlib
import warnings

__all__ = ["moved", "renamed"]


def moved(old: str, new: str, names: tuple[str, ...]):
    """A module ``__getattr__`` for the module ``old`` whose public ``names`` now live in ``new``.

    Reading one of them warns (DeprecationWarning, pointing at the caller's line) and
    returns the object from ``new``; any other name raises AttributeError.

    Examples
    --------
    >>> import warnings
    >>> getattr_ = moved("arkit.old", "arkit.errors", ("ShapeError",))
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     cls = getattr_("ShapeError")
    >>> cls.__name__, caught[0].category.__name__
    ('ShapeError', 'DeprecationWarning')
    """

    def __getattr__(name: str):
        if name in names:
            warnings.warn(f"{old}.{name} has moved to {new}.{name}; {old} will be removed in the next "
                          "release", DeprecationWarning, stacklevel=2)
            return getattr(importlib.import_module(new), name)
        raise AttributeError(f"module {old!r} has no attribute {name!r}")

    return __getattr__


class renamed:  # noqa: N801 -- used like property
    """A class attribute that reads the attribute ``new`` under its deprecated old name.

    Reading it warns (DeprecationWarning, pointing at the caller's line) and
    returns ``getattr(obj, new)``.

    Examples
    --------
    >>> import warnings
    >>> class Result:
    ...     variance = 2.0
    ...     var = renamed("variance")
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     value = Result().var
    >>> value, caught[0].category.__name__
    (2.0, 'DeprecationWarning')
    """

    def __init__(self, new: str):
        self.new = new

    def __set_name__(self, owner, name: str):
        self.old, self.owner = name, owner.__name__

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        warnings.warn(f"{self.owner}.{self.old} is deprecated and will be removed in the next release; "
                      f"use {self.owner}.{self.new}", DeprecationWarning, stacklevel=2)
        return getattr(obj, self.new)
