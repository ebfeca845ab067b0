"""Deprecated: :class:`SmootherResult` lives in :mod:`arkit.kalman` (``arkit.SmootherResult``)."""

from ._moved import moved

__getattr__ = moved(__name__, "arkit.kalman", ("SmootherResult",))
