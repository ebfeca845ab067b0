"""Deprecated: :func:`predict_gaps_var` lives in :mod:`arkit.gaps` (``arkit.predict_gaps_var``)."""

from ._moved import moved

__getattr__ = moved(__name__, "arkit.gaps", ("predict_gaps_var",))
