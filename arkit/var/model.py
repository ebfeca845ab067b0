"""``VARModel``: a vector autoregression ``y_n - mu = sum_i A_i (y_{n-i} - mu) + v_n``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .._validate import _numeric_array, check_finite, check_order, make_rng
from ..errors import ArkitValueError, ShapeError, UnstableModelError

__all__ = ["VARModel"]


def _sqrt_psd(S: np.ndarray) -> np.ndarray:
    """A matrix ``L`` with ``L L' = S`` for a positive semi-definite ``S``."""
    w, U = np.linalg.eigh(S)
    return U * np.sqrt(np.maximum(w, 0.0))


@dataclass(frozen=True)
class VARModel:
    """A VAR(p) model in k channels, in the paper's sign convention.

    ``y_n = sum_{i=1}^p A_i y_{n-i} + v_n`` for the zero-mean process ``y - mean``,
    with ``v_n ~ N(0, sigma)``; row ``r`` of ``A_i`` is the equation of channel ``r``.

    Parameters
    ----------
    coef : array-like, shape (p, k, k)
        ``A_1..A_p``. A (0, k, k) array is white noise, VAR(0).
    sigma : array-like, shape (k, k)
        The innovation covariance (symmetric, positive semi-definite).
    mean : array-like, shape (k,) or scalar
        The process mean (default 0).

    Examples
    --------
    >>> import numpy as np
    >>> m = VARModel([[[0.5, 0.1], [0.0, 0.4]]], sigma=np.eye(2), mean=[1.0, 2.0])
    >>> m.order, m.k, m.is_stable
    (1, 2, True)
    >>> np.round(np.sort(np.abs(m.roots)), 6)
    array([0.4, 0.5])
    """

    coef: np.ndarray
    sigma: np.ndarray
    mean: np.ndarray | float = 0.0
    _roots: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        coef = _numeric_array(self.coef, "coef")
        if coef.ndim != 3 or coef.shape[1] != coef.shape[2]:
            raise ShapeError(f"coef must have shape (p, k, k), got {coef.shape}")
        check_finite(coef, "coef")
        k = coef.shape[1]
        if k == 0:
            raise ShapeError("coef must have at least one channel (k >= 1)")
        sigma = _numeric_array(self.sigma, "sigma")
        if sigma.ndim == 0 and k == 1:
            sigma = sigma.reshape(1, 1)
        if sigma.shape != (k, k):
            raise ShapeError(f"sigma must have shape ({k}, {k}) to match coef, got {sigma.shape}")
        check_finite(sigma, "sigma")
        scale = max(1.0, float(np.abs(sigma).max()))
        if not np.allclose(sigma, sigma.T, rtol=1e-10, atol=1e-12 * scale):
            raise ArkitValueError("sigma must be symmetric")
        sigma = 0.5 * (sigma + sigma.T)
        if np.linalg.eigvalsh(sigma).min() < -1e-10 * scale:
            raise ArkitValueError("sigma must be a covariance matrix (positive semi-definite); it has "
                                  "a negative eigenvalue")
        mean = _numeric_array(self.mean, "mean")
        mean = np.broadcast_to(mean, (k,)).copy() if mean.ndim == 0 else mean.copy()
        if mean.shape != (k,):
            raise ShapeError(f"mean must have shape ({k},), got {mean.shape}")
        check_finite(mean, "mean")
        coef = coef.copy()
        for name, val in (("coef", coef), ("sigma", sigma), ("mean", mean)):
            val.flags.writeable = False
            object.__setattr__(self, name, val)
        if coef.shape[0]:
            from ..statespace import companion

            roots = np.linalg.eigvals(companion(coef))
            roots = roots[np.argsort(-np.abs(roots), kind="stable")]
        else:
            roots = np.zeros(0, complex)
        object.__setattr__(self, "_roots", roots)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, VARModel):
            return NotImplemented
        return (np.array_equal(self.coef, other.coef) and np.array_equal(self.sigma, other.sigma)
                and np.array_equal(self.mean, other.mean))

    __hash__ = None  # type: ignore[assignment]

    @property
    def order(self) -> int:
        """The order p."""
        return int(self.coef.shape[0])

    @property
    def k(self) -> int:
        """The number of channels."""
        return int(self.coef.shape[1])

    @property
    def roots(self) -> np.ndarray:
        """The poles: eigenvalues of the block-companion matrix F (eq. 7), largest modulus first.

        Stable when all lie inside the unit circle. statsmodels' ``VARResults.roots``
        are their reciprocals (stable outside the unit circle).
        """
        return self._roots.copy()

    @property
    def is_stable(self) -> bool:
        """True when every root has modulus below 1 (the process is stationary)."""
        return bool(np.all(np.abs(self._roots) < 1.0))

    def acov(self, nlags: int) -> np.ndarray:
        """Theoretical autocovariances ``Gamma(0)..Gamma(nlags)``, shape (nlags + 1, k, k).

        ``Gamma(h) = E[(y_{t+h} - mu)(y_t - mu)']``, the convention of R's ``acf`` and
        statsmodels' ``VARProcess.acf``. The state covariance ``P`` of the
        block-companion form solves the discrete Lyapunov equation
        ``P = F P F' + G sigma G'``; its first block row holds ``Gamma(0)..Gamma(p-1)``,
        and ``Gamma(h) = sum_i A_i Gamma(h - i)`` extends them.

        Raises
        ------
        UnstableModelError
            If the model is not stable.

        Examples
        --------
        >>> import numpy as np
        >>> VARModel(0.5 * np.eye(1)[None], np.eye(1)).acov(2)[:, 0, 0]
        array([1.33333333, 0.66666667, 0.33333333])
        """
        nlags = check_order(nlags, "nlags")
        if not self.is_stable:
            raise UnstableModelError("acov needs a stable model; this one has a root of modulus "
                                     f"{np.abs(self._roots).max():.6g} >= 1")
        p, k = self.order, self.k
        G = np.zeros((max(nlags, p - 1) + 1, k, k))
        if p == 0:
            G[0] = self.sigma
            return G[: nlags + 1]
        from ..statespace import companion

        F = companion(self.coef)
        Q = np.zeros((k * p, k * p))
        Q[:k, :k] = self.sigma
        P = sla.solve_discrete_lyapunov(F, Q)
        P = 0.5 * (P + P.T)
        for h in range(p):
            G[h] = P[:k, h * k : (h + 1) * k]   # E[y_t y_{t-h}'] = Gamma(h)
        for h in range(p, nlags + 1):
            G[h] = sum(self.coef[i] @ G[h - 1 - i] for i in range(p))
        return G[: nlags + 1]

    def simulate(self, n: int, *, seed=None, burn: int = 500) -> np.ndarray:
        """A sample path of shape (n, k) after a burn-in, for teaching and tests.

        Examples
        --------
        >>> import numpy as np
        >>> Y = VARModel(0.9 * np.eye(2)[None], np.eye(2), mean=[5.0, 0.0]).simulate(1000, seed=0)
        >>> Y.shape
        (1000, 2)
        """
        n = check_order(n, "n", minimum=1)
        burn = check_order(burn, "burn")
        rng = make_rng(seed)
        p, k = self.order, self.k
        E = rng.standard_normal((n + burn, k)) @ _sqrt_psd(self.sigma).T
        if p == 0:
            return E[burn:] + self.mean
        A = np.concatenate(list(self.coef), axis=1)     # (k, k p): [A_1 ... A_p]
        Y = np.zeros((n + burn + p, k))
        with np.errstate(over="ignore", invalid="ignore"):
            for t in range(p, n + burn + p):
                Y[t] = A @ Y[t - p : t][::-1].ravel() + E[t - p]
            Y = Y[p + burn :] + self.mean
        if not np.all(np.isfinite(Y)):
            raise UnstableModelError(
                f"simulate overflowed: the model is explosive (a root has modulus "
                f"{np.abs(self._roots).max():.6g} > 1), so a path of n + burn = {n + burn} steps "
                "exceeds float64; simulate fewer steps or use a stable model")
        return Y

    def to_statespace(self, obs_var=0.0, dt: float | None = None):
        """The block-companion state-space form (eqs. 5-9), see :class:`arkit.StateSpace`.

        State ``x_n = (y_n', ..., y_{n-p+1}')'`` of the zero-mean process; ``F`` has
        ``A_1..A_p`` in its first block row and identities below (eq. 7),
        ``G = [I_k; 0]`` (eq. 8), ``H = [I_k, 0]`` (eq. 9), ``Q = sigma`` and
        ``R = obs_var I_k`` (a scalar) or ``obs_var`` itself (a (k, k) matrix). A
        VAR(0) gets a k-dimensional state with ``F = 0``.

        Examples
        --------
        >>> import numpy as np
        >>> ss = VARModel(np.zeros((2, 3, 3)), np.eye(3)).to_statespace(obs_var=0.1)
        >>> ss.F.shape, ss.G.shape, ss.H.shape, float(ss.R[1, 1])
        ((6, 6), (6, 3), (3, 6), 0.1)
        """
        from ..statespace import StateSpace

        return StateSpace.from_coefficients(self.coef, self.sigma, self.mean, obs_var, dt)
