"""arkit's exception and warning types.

Every error arkit raises on bad input subclasses :class:`ArkitError` and one of
the built-in :class:`ValueError` or :class:`TypeError`, so callers may catch
either the arkit type or the built-in one.
"""

from __future__ import annotations

__all__ = [
    "ArkitError",
    "ArkitValueError",
    "ArkitTypeError",
    "NonFiniteError",
    "InsufficientDataError",
    "ConstantSeriesError",
    "OrderError",
    "UnknownOptionError",
    "UnknownNameError",
    "ShapeError",
    "CollinearChannelsError",
    "UnstableModelError",
    "BVHFormatError",
    "DataFormatError",
    "OutputExistsError",
    "BatchFailedError",
    "ArkitWarning",
    "IllConditionedWarning",
    "UnstableModelWarning",
    "GapWarning",
    "ShortHistoryWarning",
]


class ArkitError(Exception):
    """Base class of every exception arkit raises on bad input."""


class ArkitValueError(ArkitError, ValueError):
    """An argument has the right type but an unusable value."""


class ArkitTypeError(ArkitError, TypeError):
    """An argument has the wrong type (for example a string or complex array)."""


class NonFiniteError(ArkitValueError):
    """The data contain NaN or infinity where finite values are required."""


class InsufficientDataError(ArkitValueError):
    """Too few samples for the requested model order."""


class ConstantSeriesError(ArkitValueError):
    """A series has zero variance, so no AR model can be identified."""


class OrderError(ArkitValueError):
    """A model order is negative, not an integer, or too large for the data."""


class UnknownOptionError(ArkitValueError):
    """A string option (method, criterion, ...) is not one of the accepted values."""


class UnknownNameError(ArkitValueError, KeyError):
    """A name (a joint of a skeleton, say) is not there. Also a KeyError, as a mapping lookup."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ShapeError(ArkitValueError):
    """Arrays have shapes that do not fit together."""


class CollinearChannelsError(ArkitValueError):
    """Channels of a multivariate series are linearly dependent (duplicated, or one a combination
    of others), so a vector AR model's noise covariance cannot be identified."""


class UnstableModelError(ArkitValueError):
    """A stationary quantity was requested from a model with a root on or outside the unit circle."""


class DataFormatError(ArkitValueError):
    """A data file (CSV, JSON, video) could not be read; the message names the file and the problem."""


class BVHFormatError(DataFormatError):
    """A BVH file is malformed; the message names the line."""


class OutputExistsError(ArkitValueError):
    """The output path exists and ``force`` (``overwrite``) was not given."""


class BatchFailedError(ArkitValueError):
    """Every item of a batch failed, so there is nothing to pool; the message lists each failure."""


class ArkitWarning(UserWarning):
    """Base class of arkit's warnings."""


class IllConditionedWarning(ArkitWarning):
    """A numerical problem is so badly conditioned that the estimate is unreliable."""


class UnstableModelWarning(ArkitWarning):
    """A fitted model has a root on or outside the unit circle."""


class GapWarning(ArkitWarning):
    """A gap could not be predicted (for example, nothing was observed before it); it stays NaN."""


class ShortHistoryWarning(ArkitWarning):
    """Too little history before a gap to fit the model asked for: a simpler one was used (the message says which)."""
