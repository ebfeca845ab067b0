"""``ARModel``: an autoregression ``y_n - mu = sum_i a_i (y_{n-i} - mu) + v_n``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import _numeric_array, check_finite, check_order, check_positive, make_rng
from ..errors import OrderError, ShapeError, UnstableModelError

__all__ = ["ARModel", "MAX_ORDER"]

#: The largest order an ``ARModel`` accepts. Beyond it even the O(p^2) stability test and the
#: p x p companion form (8 bytes * p^2: 800 MB at 10,000) are out of reach of a workstation.
MAX_ORDER = 10_000
#: Up to this order the roots are computed at construction (eigenvalues of the dense companion,
#: O(p^3)); above it, stability comes from the Schur-Cohn test and the roots on first use.
DENSE_ROOTS_ORDER = 500


def schur_cohn_stable(a: np.ndarray) -> bool:
    """True when every root of ``z^p - a_1 z^{p-1} - ... - a_p`` lies inside the unit circle.

    The Schur-Cohn (step-down Levinson) test: the reflection coefficients ``k_m`` of the
    polynomial, found by running the Levinson-Durbin recursion backwards, all satisfy
    ``|k_m| < 1`` exactly when the model is stable. O(p^2) operations, no matrix.
    """
    c = np.asarray(a, dtype=float).copy()
    for m in range(c.size, 0, -1):
        k = c[m - 1]
        if not abs(k) < 1.0:
            return False
        if m > 1:
            c = (c[: m - 1] + k * c[m - 2 :: -1]) / (1.0 - k * k)
    return True


def yule_walker_acov(a: np.ndarray, sigma2: float) -> np.ndarray:
    """``gamma_0..gamma_p`` of a stable AR(p): the Yule-Walker equations solved as a linear system,
    ``gamma_k - sum_i a_i gamma_{|k-i|} = sigma2 [k = 0]``, k = 0..p (no stability check)."""
    a = np.asarray(a, dtype=float)
    p = a.size
    A = np.eye(p + 1)
    if p:
        k, i = np.meshgrid(np.arange(p + 1), np.arange(1, p + 1), indexing="ij")
        np.subtract.at(A, (k.ravel(), np.abs(k - i).ravel()), a[i.ravel() - 1])
    rhs = np.zeros(p + 1)
    rhs[0] = sigma2
    return np.linalg.solve(A, rhs) if p else rhs


@dataclass(frozen=True)
class ARModel:
    """An AR(p) model in the paper's sign convention.

    ``y_n = sum_{i=1}^p a_i y_{n-i} + v_n`` for the zero-mean process
    ``y - mean``, with ``v_n ~ N(0, sigma2)``.

    Parameters
    ----------
    coef : array-like, shape (p,)
        ``a_1..a_p``. An empty sequence is white noise, AR(0).
    sigma2 : float
        The innovation variance (a variance, not a standard deviation).
    mean : float
        The process mean.

    Examples
    --------
    >>> m = ARModel([1.5, -0.75], sigma2=1.0)
    >>> m.is_stable
    True
    >>> round(float(abs(m.roots[0])), 6)
    0.866025
    """

    coef: np.ndarray
    sigma2: float
    mean: float = 0.0
    _roots: np.ndarray | None = field(init=False, repr=False, compare=False)
    _stable: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        coef = _numeric_array(self.coef, "coef")
        if coef.ndim != 1:
            raise ShapeError(f"coef must be a 1-D sequence of AR coefficients a_1..a_p, got shape {coef.shape}"
                             + (" (a scalar)" if coef.ndim == 0 else ""))
        check_finite(coef, "coef")
        if coef.size > MAX_ORDER:
            raise OrderError(f"coef has {coef.size} coefficients; ARModel accepts orders up to "
                             f"MAX_ORDER = {MAX_ORDER} (the companion form of order p holds p^2 numbers)")
        sigma2 = check_positive(self.sigma2, "sigma2")
        mean = _numeric_array(self.mean, "mean")
        if mean.ndim != 0:
            raise ShapeError(f"mean must be a scalar, got shape {mean.shape}")
        check_finite(mean.reshape(1), "mean")
        mean = float(mean)
        coef = coef.copy()
        coef.flags.writeable = False
        object.__setattr__(self, "coef", coef)
        object.__setattr__(self, "sigma2", sigma2)
        object.__setattr__(self, "mean", mean)
        self._set_roots()

    def _set_roots(self) -> None:
        coef = self.coef
        if coef.size <= DENSE_ROOTS_ORDER:
            roots = np.roots(np.r_[1.0, -coef]) if coef.size and np.any(coef != 0) else np.zeros(coef.size, complex)
            object.__setattr__(self, "_roots", roots)
            object.__setattr__(self, "_stable", bool(np.all(np.abs(roots) < 1.0)))
        else:
            object.__setattr__(self, "_roots", None)
            object.__setattr__(self, "_stable", schur_cohn_stable(coef))

    @classmethod
    def _fitted(cls, coef: np.ndarray, sigma2: float, mean: float) -> "ARModel":
        """The model of a fit, whose coefficients are finite floats and variance positive by
        construction: the same object as ``ARModel(coef, sigma2, mean)``, without re-validating."""
        if not (np.isfinite(sigma2) and sigma2 > 0) or np.size(coef) > MAX_ORDER:
            return cls(coef, sigma2, mean)  # let the validator name the problem
        obj = object.__new__(cls)
        coef = np.array(coef, dtype=float)
        coef.flags.writeable = False
        for name, value in (("coef", coef), ("sigma2", float(sigma2)), ("mean", float(mean))):
            object.__setattr__(obj, name, value)
        obj._set_roots()
        return obj

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ARModel):
            return NotImplemented
        return (np.array_equal(self.coef, other.coef) and self.sigma2 == other.sigma2
                and self.mean == other.mean)

    __hash__ = None  # type: ignore[assignment]

    @property
    def order(self) -> int:
        """The order p."""
        return int(self.coef.size)

    @property
    def roots(self) -> np.ndarray:
        """The poles: roots of ``z^p - a_1 z^{p-1} - ... - a_p``, the eigenvalues of
        the companion matrix F. Stable when all lie inside the unit circle.

        statsmodels' ``AutoRegResults.roots`` are their reciprocals (roots of the
        lag polynomial, stable outside the unit circle). Above order
        ``DENSE_ROOTS_ORDER`` (500) they are computed on first use, in O(p^3).
        """
        if self._roots is None:
            object.__setattr__(self, "_roots", np.roots(np.r_[1.0, -self.coef]))
        return self._roots.copy()

    @property
    def is_stable(self) -> bool:
        """True when every root has modulus below 1 (the process is stationary)."""
        return self._stable

    def acov(self, nlags: int) -> np.ndarray:
        """The theoretical autocovariance ``gamma_0..gamma_nlags`` of the stationary process.

        Solves the Yule-Walker equations for ``gamma_0..gamma_p`` as a linear
        system, then extends by the recursion ``gamma_k = sum a_i gamma_{k-i}``.

        Raises
        ------
        UnstableModelError
            If the model is not stable.

        Examples
        --------
        >>> ARModel([0.5], 1.0).acov(2)
        array([1.33333333, 0.66666667, 0.33333333])
        """
        nlags = check_order(nlags, "nlags")
        if not self.is_stable:
            raise UnstableModelError("acov needs a stable model; this one has a root of modulus "
                                     f"{np.abs(self.roots).max():.6g} >= 1")
        a, p = self.coef, self.order
        g = np.zeros(max(nlags, p) + 1)
        g[: p + 1] = yule_walker_acov(a, self.sigma2)
        if p == 0:
            return g[: nlags + 1]
        for k in range(p + 1, nlags + 1):
            g[k] = a @ g[k - 1 : k - p - 1 : -1] if k > p + 1 else a @ g[p:0:-1]
        return g[: nlags + 1]

    def simulate(self, n: int, *, seed=None, burn: int = 500) -> np.ndarray:
        """A sample path of length n (after a burn-in), for teaching and tests.

        Examples
        --------
        >>> y = ARModel([0.9], 1.0, mean=5.0).simulate(1000, seed=0)
        >>> y.shape
        (1000,)
        """
        n = check_order(n, "n", minimum=1)
        burn = check_order(burn, "burn")
        rng = make_rng(seed)
        e = rng.standard_normal(n + burn) * np.sqrt(self.sigma2)
        if self.order == 0:
            return e[burn:] + self.mean
        from scipy.signal import lfilter

        with np.errstate(over="ignore", invalid="ignore"):
            y = lfilter([1.0], np.r_[1.0, -self.coef], e)[burn:] + self.mean
        if not np.all(np.isfinite(y)):
            raise UnstableModelError(
                f"simulate overflowed: the model is explosive (a root has modulus "
                f"{np.abs(self.roots).max():.6g} > 1), so a path of n + burn = {n + burn} steps "
                "exceeds float64; simulate fewer steps or use a stable model")
        return y

    def to_statespace(self, obs_var: float = 0.0):
        """The companion state-space form (eqs. 5-9); see :class:`arkit.StateSpace`."""
        from ..statespace import StateSpace

        return StateSpace.from_ar(self, obs_var=obs_var)
