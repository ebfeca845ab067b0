"""Univariate AR estimation: Levinson-Durbin, least squares and Burg, with order selection."""

from .criteria import criteria_table, information_criteria
from .fit import ARFit, default_max_order, fit_ar, select_order
from .model import ARModel
from .selection import OrderSelection

__all__ = ["ARFit", "ARModel", "OrderSelection", "criteria_table", "default_max_order", "fit_ar",
           "information_criteria", "select_order"]
