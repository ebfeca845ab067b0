"""The state-space form of AR and vector AR models (the paper's eqs. 5-9).

    x_n = F x_{n-1} + G v_n,    v_n ~ N(0, Q)      (5)
    y_n = H x_n + w_n,          w_n ~ N(0, R)      (6)

For an AR(m) model the state is ``x_n = (y_n, ..., y_{n-m+1})'`` of the
zero-mean process, ``F`` is the companion matrix with ``a_1..a_m`` in its
first row and ones on the subdiagonal (7), ``G = e_1`` (8) and ``H = e_1'``
(9); ``Q = sigma2`` and ``R = obs_var`` (0: an exact observation, the paper's
``w_n = 0``). A vector AR(p) in k channels has the block-companion form with
``A_1..A_p`` in the first block row, ``G = [I_k; 0]`` and ``H = [I_k, 0]``.
The matrices describe the zero-mean process; the process mean travels with
them as ``mean``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import _numeric_array, check_finite, check_positive
from .errors import ArkitTypeError, ArkitValueError, ShapeError

__all__ = ["StateSpace", "companion", "companion_order"]


def companion(blocks: np.ndarray) -> np.ndarray:
    """The (block-)companion matrix of AR coefficients.

    ``blocks`` is (p,) for a univariate AR(p) or (p, k, k) for a VAR(p); the
    result is (p k, p k) with ``A_1..A_p`` in the first block row and identity
    blocks on the block subdiagonal (eq. 7).

    Examples
    --------
    >>> companion(np.array([0.5, 0.2]))
    array([[0.5, 0.2],
           [1. , 0. ]])
    """
    A = _numeric_array(blocks, "blocks")
    if A.ndim == 1:
        A = A[:, None, None]
    if A.ndim != 3 or A.shape[1] != A.shape[2]:
        raise ShapeError(f"blocks must have shape (p,) or (p, k, k), got {np.shape(blocks)}")
    check_finite(A, "blocks")
    p, k = A.shape[0], A.shape[1]
    F = np.zeros((p * k, p * k))
    if p:
        F[:k, :] = np.concatenate(list(A), axis=1)
        F[k:, :-k] = np.eye((p - 1) * k)
    return F


def companion_order(ss: "StateSpace") -> int | None:
    """The order p when ``ss`` has the (block-)companion form of eqs. 5-9, else None.

    That is ``H = [I_k, 0]``, ``G = [I_k; 0]`` and ones (identity blocks) on the
    block subdiagonal of ``F``; ``R`` may be anything. The Kalman engines use the
    form's structure where they find it.

    Examples
    --------
    >>> companion_order(StateSpace.from_coefficients(np.zeros((3, 2, 2)), np.eye(2)))
    3
    """
    k, m = ss.k_obs, ss.k_states
    if k == 0 or m == 0 or m % k or ss.k_noise != k:
        return None
    p = m // k
    H = np.zeros((k, m))
    H[:, :k] = np.eye(k)
    if not (np.array_equal(ss.H, H) and np.array_equal(ss.G, H.T)):
        return None
    F = ss.F
    if p > 1 and not (np.array_equal(F[k:, : m - k], np.eye(m - k)) and not np.any(F[k:, m - k:])):
        return None
    return p


def _matrix(value, name: str, shape: tuple[int, int]) -> np.ndarray:
    arr = _numeric_array(value, name)
    if arr.ndim == 0 and shape == (1, 1):
        arr = arr.reshape(1, 1)
    if arr.shape != shape:
        raise ShapeError(f"{name} must have shape {shape}, got {arr.shape}")
    check_finite(arr, name)
    return arr.copy()


def _covariance(value, name: str, size: int) -> np.ndarray:
    C = _matrix(value, name, (size, size))
    if size == 1:  # the common case (sigma2, obs_var): no eigenvalue problem needed
        if C[0, 0] < 0:
            raise ArkitValueError(f"{name} must be a covariance (positive semi-definite); it has a "
                                  f"negative variance ({C[0, 0]:g})")
        return C
    scale = max(1.0, float(np.abs(C).max(initial=0.0)))
    if np.abs(C - C.T).max(initial=0.0) > 1e-10 * scale:
        raise ArkitValueError(f"{name} must be symmetric")
    C = 0.5 * (C + C.T)
    if size and np.linalg.eigvalsh(C).min() < -1e-10 * scale:
        raise ArkitValueError(f"{name} must be a covariance (positive semi-definite); it has a "
                              "negative variance or eigenvalue")
    return C


@dataclass(frozen=True, eq=False)
class StateSpace:
    """A linear Gaussian state-space model ``x_n = F x_{n-1} + G v_n``, ``y_n = H x_n + w_n``.

    Two models are equal when every matrix, the mean and ``dt`` are equal; a model is
    read-only, so it can be hashed (a dict key, a set member).

    Parameters
    ----------
    F : (m, m) transition matrix.
    G : (m, r) noise loading.
    H : (k, m) observation matrix.
    Q : (r, r) state-noise covariance.
    R : (k, k) observation-noise covariance (zeros: exact observations).
    mean : (k,) the observation mean, added back to every observation-space result.
    dt : float, optional, the sample period in seconds (for python-control).

    Examples
    --------
    >>> from arkit import ARModel
    >>> ss = ARModel([0.5, 0.2], sigma2=1.0, mean=10.0).to_statespace()
    >>> ss.F
    array([[0.5, 0.2],
           [1. , 0. ]])
    >>> ss.k_states, ss.k_obs, ss.mean
    (2, 1, array([10.]))
    >>> ss == ARModel([0.5, 0.2], sigma2=1.0, mean=10.0).to_statespace(), len({ss, ss})
    (True, 1)
    """

    F: np.ndarray
    G: np.ndarray
    H: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    mean: np.ndarray
    dt: float | None = None

    def __post_init__(self) -> None:
        F = _numeric_array(self.F, "F")
        if F.ndim != 2 or F.shape[0] != F.shape[1]:
            raise ShapeError(f"F must be a square matrix, got shape {F.shape}")
        m = F.shape[0]
        if m == 0:
            raise ShapeError("F must be at least 1 x 1 (a model needs a state)")
        F = _matrix(F, "F", (m, m))
        G = _numeric_array(self.G, "G")
        G = G[:, None] if G.ndim == 1 else G
        r = G.shape[1] if G.ndim == 2 else -1
        G = _matrix(G, "G", (m, r))
        H = _numeric_array(self.H, "H")
        H = H[None, :] if H.ndim == 1 else H
        k = H.shape[0] if H.ndim == 2 else -1
        H = _matrix(H, "H", (k, m))
        if r == 0 or k == 0:
            raise ShapeError(f"{'G' if r == 0 else 'H'} must have at least one "
                             f"{'noise input (column)' if r == 0 else 'observed channel (row)'}")
        Q = _covariance(np.atleast_2d(self.Q), "Q", r)
        R = _covariance(np.atleast_2d(self.R), "R", k)
        mean = _numeric_array(self.mean, "mean")
        mean = np.broadcast_to(mean, (k,)) if mean.ndim == 0 else mean
        if mean.shape != (k,):
            raise ShapeError(f"mean must have shape ({k},), got {mean.shape}")
        check_finite(mean, "mean")
        dt = None if self.dt is None else check_positive(self.dt, "dt (the sample period)", strict=True)
        for name, val in (("F", F), ("G", G), ("H", H), ("Q", Q), ("R", R), ("mean", mean.copy())):
            val.flags.writeable = False
            object.__setattr__(self, name, val)
        object.__setattr__(self, "dt", dt)

    _MATRICES = ("F", "G", "H", "Q", "R", "mean")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StateSpace):
            return NotImplemented
        return self.dt == other.dt and all(np.array_equal(getattr(self, name), getattr(other, name))
                                           for name in self._MATRICES)

    def __hash__(self) -> int:
        return hash((self.dt,) + tuple((getattr(self, name).shape, (getattr(self, name) + 0.0).tobytes())
                                       for name in self._MATRICES))

    @property
    def k_states(self) -> int:
        """m, the state dimension."""
        return self.F.shape[0]

    @property
    def k_obs(self) -> int:
        """k, the number of observed channels."""
        return self.H.shape[0]

    @property
    def k_noise(self) -> int:
        """r, the state-noise dimension."""
        return self.G.shape[1]

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of F (for an AR model, its roots)."""
        return np.linalg.eigvals(self.F) if self.k_states else np.zeros(0, complex)

    @property
    def is_stable(self) -> bool:
        """True when every eigenvalue of F lies strictly inside the unit circle."""
        return bool(np.all(np.abs(self.poles) < 1.0))

    @classmethod
    def from_coefficients(cls, coef, sigma, mean=0.0, obs_var=0.0, dt: float | None = None) -> "StateSpace":
        """The (block-)companion form of AR or vector AR coefficients (eqs. 5-9).

        The one builder of the paper's state-space form, for AR and VAR models
        alike. For a VAR(p) in k channels the state is
        ``x_n = (y_n', ..., y_{n-p+1}')'`` of the zero-mean process; ``F`` has
        ``A_1..A_p`` in its first block row and identities below (eq. 7),
        ``G = [I_k; 0]`` (eq. 8), ``H = [I_k, 0]`` (eq. 9), ``Q = sigma`` and
        ``R = obs_var I_k`` (a scalar) or ``obs_var`` itself (a (k, k) matrix). An
        AR(p) is the case k = 1 (``G = e_1``, ``H = e_1'``). An order-0 model gets
        a k-dimensional state with ``F = 0``, so that the filter still has a state
        to carry.

        Parameters
        ----------
        coef : array-like (p,) or (p, k, k)
            ``a_1..a_p`` (univariate) or ``A_1..A_p``.
        sigma : float or array-like (k, k)
            The innovation variance (``sigma2``) or covariance.
        mean : float or array-like (k,)
            The process mean.
        obs_var : float or array-like (k, k)
            The observation noise: 0 for exact observations (the paper's ``w_n = 0``).
        dt : float, optional
            The sample period in seconds.

        Examples
        --------
        >>> ss = StateSpace.from_coefficients([0.5, 0.2], 1.0, mean=3.0)
        >>> ss.F, ss.G.ravel(), ss.mean
        (array([[0.5, 0.2],
               [1. , 0. ]]), array([1., 0.]), array([3.]))
        >>> StateSpace.from_coefficients(np.zeros((2, 3, 3)), np.eye(3), obs_var=0.1).F.shape
        (6, 6)
        """
        A = _numeric_array(coef, "coef")
        univariate = A.ndim == 1
        if univariate:
            A = A[:, None, None]
        if A.ndim != 3 or A.shape[1] != A.shape[2] or A.shape[1] == 0:
            raise ShapeError(f"coef must have shape (p,) or (p, k, k) with k >= 1, got {np.shape(coef)}")
        k = A.shape[1]
        if A.shape[0] == 0:
            A = np.zeros((1, k, k))
        m = A.shape[0] * k
        G = np.zeros((m, k))
        G[:k] = np.eye(k)
        if np.ndim(obs_var):
            R = _numeric_array(obs_var, "obs_var")
        else:
            R = check_positive(obs_var, "obs_var") * np.eye(k)
        Q = np.atleast_2d(_numeric_array(sigma, "sigma2" if univariate else "sigma"))
        return cls(companion(A), G, G.T.copy(), Q, R, mean, dt)

    @classmethod
    def from_ar(cls, model, obs_var: float = 0.0, dt: float | None = None) -> "StateSpace":
        """The companion form of an :class:`~arkit.ARModel` (eqs. 5-9); see :meth:`from_coefficients`.

        ``model`` is anything with the AR model's ``coef``, ``sigma2`` and ``mean``
        (an ARModel or an ARFit).
        """
        if not all(hasattr(model, name) for name in ("coef", "sigma2", "mean")):
            raise ArkitTypeError(f"model must be an ARModel (with coef, sigma2 and mean), got "
                                 f"{type(model).__name__}")
        return cls.from_coefficients(np.asarray(model.coef, dtype=float).reshape(-1), model.sigma2,
                                     model.mean, obs_var, dt)

    def to_control(self, dt: float | None = None):
        """A discrete-time ``control.StateSpace`` (python-control) of the zero-mean model.

        With python-control's state ``s[n] = x_{n-1}``, input ``u[n] = v_n`` and
        ``s[n+1] = A s[n] + B u[n]``, ``y[n] = C s[n] + D u[n]``, the matrices are
        ``A = F``, ``B = G``, ``C = H F`` and ``D = H G``: the transfer function
        from the innovation to the observation, ``1 / (1 - sum a_i z^-i)`` for an
        AR model. Its poles are the AR model's roots. The sample time is ``dt``,
        else the model's ``dt``, else 1.

        Examples
        --------
        >>> from arkit import ARModel
        >>> sys = ARModel([0.5], 1.0).to_statespace().to_control(dt=1 / 30)
        >>> float(sys.dt) == 1 / 30
        True
        """
        import control

        if dt is not None:
            dt = check_positive(dt, "dt (the sample period)", strict=True)
        step = dt if dt is not None else (self.dt if self.dt is not None else 1)
        return control.ss(self.F, self.G, self.H @ self.F, self.H @ self.G, step)
