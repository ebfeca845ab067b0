"""Deprecated: :class:`Forecast` lives in :mod:`arkit.kalman` (``arkit.Forecast``)."""

from ._moved import moved

__getattr__ = moved(__name__, "arkit.kalman", ("Forecast", "continue_index"))
