"""Old module paths that keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import importlib
import warnings

__all__ = ["moved"]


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
