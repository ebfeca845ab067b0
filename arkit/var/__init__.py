"""Vector AR estimation: Whittle (multivariate Levinson), least squares and Nuttall-Strand Burg.

The multivariate counterpart of :mod:`arkit.ar`, with the same conventions: the
mean is removed and no intercept fitted, every order comes from one pass, lsq
selects on the common sample, and the AIC is R's ``n log det Sigma_p + 2 k^2 p``.
"""

from .criteria import VAR_CRITERIA, var_criteria, var_criteria_table
from .fit import VARFit, default_var_max_order, fit_var, max_var_order
from .model import VARModel

__all__ = ["VARFit", "VARModel", "VAR_CRITERIA", "default_var_max_order", "fit_var", "max_var_order",
           "var_criteria", "var_criteria_table"]
