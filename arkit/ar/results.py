"""``ARFit``: the result of :func:`arkit.fit_ar`.

The fit itself (order, coefficients, variance, model) is computed by ``fit_ar``;
everything derived from it -- the per-order criteria table, residuals, standard
errors, tables -- is built on first access and then kept (``cached_property``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pandas as pd

from .criteria import criteria_table
from .model import ARModel

__all__ = ["ARFit"]


@dataclass(frozen=True, eq=False)
class ARFit:
    """The result of :func:`fit_ar`.

    Attributes
    ----------
    order : int
        The selected (or given) order p.
    coef : ndarray
        ``a_1..a_p``, paper's sign: ``y_n = sum a_i y_{n-i} + v_n``.
    sigma2 : float
        The innovation variance at order p (levinson: ``v_p``; burg: ``v_p`` of the
        chosen ``var_method``; lsq: ``RSS / (n - p)`` of the final refit).
    mean : float
        The mean subtracted before fitting (0 with ``demean=False``).
    method : str
        ``"levinson"``, ``"lsq"`` or ``"burg"``.
    reflection : ndarray
        ``k_1..k_p``, the PARCOR coefficients (for lsq: the last coefficient of
        each nested fit on the common sample).
    criterion : str
        The criterion the order was selected by (``None`` when the order was given).
    nobs : int
        The ``n`` that enters the criteria.
    model : ARModel
        The fitted model, with its mean.
    criteria : DataFrame
        Indexed by order 0..max_order: ``sigma2, aic, bic, fpe, aicc`` (built on
        first access).
    resid : ndarray or Series
        One-step residuals ``y_t - mean - sum a_i (y_{t-i} - mean)``, ``t >= p``
        (built on first access).
    """

    order: int
    coef: np.ndarray
    sigma2: float
    mean: float
    method: str
    reflection: np.ndarray
    criterion: str | None
    nobs: int
    model: ARModel
    _path_sigma2: np.ndarray = field(repr=False)
    _scaled: np.ndarray = field(repr=False)    # (y - mean) / _scale, read-only
    _scale: float = field(default=1.0, repr=False)
    _index: pd.Index | None = field(default=None, repr=False)
    _name: object = field(default=None, repr=False)

    @property
    def is_stable(self) -> bool:
        """Whether the fitted model is stationary (all roots inside the unit circle)."""
        return self.model.is_stable

    @cached_property
    def criteria(self) -> pd.DataFrame:
        """Every order's ``sigma2, aic, bic, fpe, aicc`` (index ``order``, 0..max_order)."""
        return criteria_table(self._path_sigma2, self.nobs)

    @cached_property
    def resid(self) -> np.ndarray | pd.Series:
        """One-step residuals for ``t >= p``: an FIR filter of the demeaned data."""
        x = self._scaled
        r = (np.convolve(x, np.r_[1.0, -self.coef], mode="valid") if self.order else x.copy()) * self._scale
        if self._index is not None:
            return pd.Series(r, index=self._index[self.order:], name=self._name)
        return r

    def summary(self) -> str:
        """A readable text table of the fit.

        Examples
        --------
        >>> import numpy as np
        >>> from arkit import fit_ar
        >>> fit = fit_ar(ARModel([0.6], 1.0).simulate(500, seed=1), order=1)
        >>> print(fit.summary().splitlines()[0])
        AR(1) fit by burg
        """
        lines = [f"AR({self.order}) fit by {self.method}",
                 f"  nobs = {self.nobs}, mean = {self.mean:.6g}, sigma2 = {self.sigma2:.6g}, "
                 f"stable = {self.is_stable}"]
        if self.criterion:
            lines.append(f"  order chosen by {self.criterion.upper()} over 0..{len(self.criteria) - 1}")
        lines.append(f"  {'lag':>4}  {'coef':>12}  {'reflection':>12}")
        for i, a in enumerate(self.coef, 1):
            lines.append(f"  {i:>4}  {a:>12.6f}  {self.reflection[i - 1]:>12.6f}")
        lines.append("")
        lines.append(self.criteria.to_string(float_format=lambda v: f"{v:.6g}"))
        return "\n".join(lines)
