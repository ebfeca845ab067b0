"""The Kalman filter's start and the choice of engine.

:class:`KalmanFilter` checks its model and initialisation (``"stationary"``,
``"known"``, ``"diffuse"``) and hands the data to one of three engines, which
compute the same recursions (eqs. 10-15 of :mod:`arkit.kalman._recursions`)
with different shortcuts:

* :mod:`arkit.kalman._exact`: companion models with exact observations (R = 0),
  the paper's case: only the segments around the gaps run the full recursions;
* :mod:`arkit.kalman._steady`: stable models with observation noise (R > 0)
  whose Riccati recursion settles: the steady-state gain between gaps;
* :mod:`arkit.kalman._dense`: anything else, the plain recursions at every step.

:func:`filter_batch` does the same for many univariate series at once.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .._validate import _numeric_array, as_frame_2d, check_finite, check_option, check_order, check_positive
from ..ar.model import yule_walker_acov
from ..errors import (ArkitTypeError, ArkitValueError, InsufficientDataError, ShapeError, UnknownNameError,
                      UnstableModelError)
from ..statespace import StateSpace, _covariance, companion_order
from ._dense import DenseRun
from ._engine import Engine
from ._exact import exact_order, run_exact
from ._recursions import forecast_moments, stationary_cov
from ._steady import run_steady
from .._wrap import Labels
from .results import BatchResult, Forecast, KalmanResult

__all__ = ["KalmanFilter", "filter_batch", "INITS", "DIFFUSE_VAR"]

log = logging.getLogger(__name__)


INITS = {"stationary": "stationary", "known": "known", "diffuse": "diffuse",
         "approximate_diffuse": "diffuse"}


#: The variance of each state component under ``init="diffuse"`` (statsmodels'
#: ``approximate_diffuse`` default).
DIFFUSE_VAR = 1e6


def as_statespace(model, name: str = "model") -> StateSpace:
    """A :class:`StateSpace` from a StateSpace, or from anything with ``to_statespace()``.

    ARModel and VARModel (with exact observations, R = 0), and fit results that
    carry one (ARFit, VARFit: their ``to_statespace()``, else their ``model``'s).
    """
    if isinstance(model, StateSpace):
        return model
    source = model
    if not callable(getattr(source, "to_statespace", None)):
        source = getattr(model, "model", None)
    if callable(getattr(source, "to_statespace", None)):
        ss = source.to_statespace()
        if isinstance(ss, StateSpace):
            return ss
    raise ArkitTypeError(f"{name} must be a StateSpace or a model with to_statespace() (ARModel, "
                         f"VARModel, ARFit, VARFit), got {type(model).__name__}")


def stationary_start(ss: StateSpace) -> np.ndarray:
    """The stationary covariance; for a univariate AR companion form, the Toeplitz matrix of its
    autocovariances (exact and O(p^2)); otherwise the discrete Lyapunov equation."""
    rho = float(np.max(np.abs(ss.poles), initial=0.0))
    if not rho < 1.0:
        raise UnstableModelError(
            f"init='stationary' needs a stable model, but it has a root of modulus {rho:.6g} >= 1 "
            "(a unit or explosive root); use init='diffuse' or init='known'")
    p = companion_order(ss)
    if p is not None and ss.k_obs == 1:
        g = yule_walker_acov(ss.F[0], float(ss.Q[0, 0]))
        idx = np.arange(p)
        P0 = g[np.abs(idx[:, None] - idx[None, :])]
    else:
        P0 = stationary_cov(ss.F, ss.G @ ss.Q @ ss.G.T)
    if not (np.isfinite(P0).all() and np.all(np.diag(P0) >= 0)
            and np.linalg.eigvalsh(P0).min() >= -1e-8 * np.abs(P0).max()):
        raise UnstableModelError(
            f"init='stationary': the model is numerically nonstationary (a root of modulus {rho:.12g}, "
            "so close to 1 that the stationary covariance cannot be computed); use init='diffuse'")
    return P0


#: Variances above this leave too little of float64's range (about 1.8e308) for the filter's
#: products: the covariance updates then lose all precision.
MAX_VARIANCE = 1e250


def _check_range(ss: StateSpace, name: str = "model") -> None:
    """The noise variances (G Q G', R) must leave float64 room for the filter's products."""
    scale = _obs_scale(ss)
    if scale > MAX_VARIANCE:
        raise ArkitValueError(f"the {name}'s variances reach {scale:.3g}, too close to float64's limit "
                              f"(1.8e308) for the Kalman filter (at most {MAX_VARIANCE:g}); rescale the data "
                              "(e.g. to degrees or radians) and refit the model")


def _initial_state(ss: StateSpace, init: str, x0, P0, diffuse_var: float):
    m = ss.k_states
    if init == "stationary":
        return np.zeros(m), stationary_start(ss)
    if init == "diffuse":
        return np.zeros(m), diffuse_var * np.eye(m)
    if x0 is None or P0 is None:
        raise ArkitValueError("init='known' needs both x0 (the state's mean at the first step) and P0 "
                              "(its covariance)")
    x = _numeric_array(x0, "x0").reshape(-1) if np.ndim(x0) <= 1 else None
    if x is None or x.shape != (m,):
        raise ShapeError(f"x0 must have shape ({m},), the state dimension, got {np.shape(x0)}")
    check_finite(x, "x0")
    P = _covariance(P0, "P0", m)
    return x.copy(), P


def _obs_scale(ss: StateSpace) -> float:
    return float(max(np.max(np.diag(ss.G @ ss.Q @ ss.G.T), initial=0.0), np.max(np.diag(ss.R), initial=0.0)))


class KalmanFilter:
    """The Kalman filter of a state-space model (eqs. 10-15).

    Parameters
    ----------
    model : StateSpace, or anything with ``to_statespace()``
        A StateSpace, or an ARModel, VARModel, ARFit or VARFit, which becomes its
        (block-)companion form with exact observations (R = 0).
    init : {"stationary", "known", "diffuse"}
        The state before the first observation: ``"stationary"`` (mean 0, the
        stationary covariance from the discrete Lyapunov equation; needs a
        stable model), ``"known"`` (``x0`` and ``P0`` as given: the predicted
        state and covariance of the first step, ``x_{0|-1}`` and ``V_{0|-1}``),
        ``"diffuse"`` (mean 0, covariance ``diffuse_var * I``, a large-variance
        approximation; ``"approximate_diffuse"`` is an alias).
    x0, P0 : array-like, optional
        Only with ``init="known"``: shapes (m,) and (m, m).
    diffuse_var : float
        The variance of ``init="diffuse"``.

    Raises
    ------
    UnstableModelError
        ``init="stationary"`` for a model with a root on or outside the unit circle.

    Examples
    --------
    >>> import numpy as np, arkit
    >>> model = arkit.ARModel([1.6, -0.8], sigma2=1.0, mean=10.0)
    >>> y = model.simulate(300, seed=1)
    >>> y[100:130] = np.nan                       # an occlusion
    >>> res = arkit.KalmanFilter(model.to_statespace()).filter(y)
    >>> res.predicted_mean.shape, res.filtered_cov.shape
    ((300, 2), (300, 2, 2))
    >>> bool(np.all(np.diff(res.predicted_obs_variance[100:130]) > 0))   # growing through the gap
    True
    """

    def __init__(self, model, init: str = "stationary", x0=None, P0=None, *,
                 diffuse_var: float = DIFFUSE_VAR) -> None:
        self.model = as_statespace(model)
        self.init = check_option(init, "init", INITS)
        if self.init != "known" and (x0 is not None or P0 is not None):
            raise ArkitValueError(f"x0 and P0 are used only with init='known' (got init={init!r})")
        self.diffuse_var = check_positive(diffuse_var, "diffuse_var", strict=True)
        self.x0, self.P0 = _initial_state(self.model, self.init, x0, P0, self.diffuse_var)
        _check_range(self.model)

    def __repr__(self) -> str:
        ss = self.model
        return f"KalmanFilter(m={ss.k_states}, k={ss.k_obs}, init={self.init!r})"

    def filter(self, y) -> "KalmanResult":
        """Filter a series: eqs. (10)-(15) at every step, NaN entries missing.

        Parameters
        ----------
        y : array-like, Series or DataFrame
            Shape (n,) for a univariate model, (n, k) for k observed channels, in
            the data's units. NaN marks a missing entry: a fully missing row is a
            predict-only step, a partly missing row updates with its observed
            entries.

        Returns
        -------
        KalmanResult
        """
        arr, meta = _check_data(y, self.model.k_obs)
        ss = self.model
        Y = arr - ss.mean
        run = run_engine([ss], [(self.x0, self.P0)], Y[None])
        log.debug("KalmanFilter.filter: n=%d k=%d m=%d engine=%s", arr.shape[0], ss.k_obs, ss.k_states,
                  type(run).__name__)
        return KalmanResult._from_run(ss, run, 0, meta, arr)

    def forecast(self, steps: int, index: pd.Index | None = None) -> Forecast:
        """Predict the first ``steps`` observations before any data: the prior predictive.

        The first step is the initial state itself, ``H x0 + mean`` with variance
        ``H P0 H' + R``; later steps apply eqs. (16)-(17). With ``init="known"`` this
        is a forecast from a known state: give ``x0 = F x_n`` and ``P0 = F V_n F' + G Q G'``
        for the step after a state ``x_n`` with covariance ``V_n``.

        Parameters
        ----------
        steps : int
        index : Index, optional
            The forecast's index (default ``RangeIndex(steps)``).

        Examples
        --------
        >>> import numpy as np, arkit
        >>> model = arkit.ARModel([0.5], sigma2=1.0, mean=10.0)
        >>> kf = arkit.KalmanFilter(model, init="known", x0=[2.0], P0=[[1.0]])
        >>> kf.forecast(3).mean
        array([12. , 11. , 10.5])
        """
        steps = check_order(steps, "steps", minimum=1)
        ss = self.model
        GQG = (ss.G @ ss.Q @ ss.G.T)[None]
        mean = np.empty((steps, ss.k_obs))
        cov = np.empty((steps, ss.k_obs, ss.k_obs))
        mean[0] = ss.H @ self.x0
        cov[0] = ss.H @ self.P0 @ ss.H.T + ss.R
        if steps > 1:
            m, c = forecast_moments(ss.F[None], GQG, ss.H, ss.R[None], self.x0[None], self.P0[None], steps - 1)
            mean[1:], cov[1:] = m[0], c[0]
        mean += ss.mean
        if index is not None and (isinstance(index, (str, bytes)) or np.ndim(index) != 1):
            raise ArkitTypeError(f"index must be a sequence of {steps} labels, got {index!r}")
        index = pd.RangeIndex(steps) if index is None else pd.Index(index)
        if len(index) != steps:
            raise ShapeError(f"index has {len(index)} entries for {steps} steps")
        var = np.diagonal(cov, axis1=1, axis2=2).copy()
        meta = Labels(steps, ss.k_obs, 1 if ss.k_obs == 1 else 2, None, None)
        return Forecast(meta.out(mean), meta.out(var), cov, index)


ENGINES = ("exact", "steady", "dense")


def run_engine(sss, inits, Y, engine: str | None = None) -> Engine:
    """Filter the zero-mean data ``Y`` (c, n, k) of c models with the engine that fits them.

    * every model in companion form with exact observations (R = 0): :mod:`arkit.kalman._exact`;
    * else, every model stable with R > 0 and a Riccati recursion that settles:
      :mod:`arkit.kalman._steady`;
    * else the plain recursions at every step: :mod:`arkit.kalman._dense`.

    ``inits`` holds each model's ``(x0, P0)``. ``engine`` (one of :data:`ENGINES`) forces
    one, for tests that hold the engines against each other; ArkitValueError if it does not
    apply.
    """
    orders = [exact_order(ss) for ss in sss]
    if engine in (None, "exact") and all(p is not None for p in orders):
        return run_exact(sss, np.array(orders), Y, [x for x, _ in inits], [P for _, P in inits])
    if engine == "exact":
        raise ArkitValueError("the exact engine needs companion models with R = 0")
    c = len(sss)
    M = max(ss.k_states for ss in sss)
    k = sss[0].k_obs

    def embed(A, shape):
        out = np.zeros(shape)
        out[tuple(slice(0, s) for s in A.shape)] = A
        return out

    Hs = [embed(ss.H, (k, M)) for ss in sss]
    if any(not np.array_equal(H, Hs[0]) for H in Hs):
        raise ArkitValueError("filter_batch needs models with the same observation matrix H "
                              "(for example AR models); filter other models one by one")
    H = Hs[0]
    m = [ss.k_states for ss in sss]
    tol = 1e-13 * max(_obs_scale(ss) for ss in sss)
    F = np.stack([embed(ss.F, (M, M)) for ss in sss])
    GQG = np.stack([embed(ss.G @ ss.Q @ ss.G.T, (M, M)) for ss in sss])
    R = np.stack([ss.R for ss in sss])
    x0 = np.stack([embed(x, (M,)) for x, _ in inits])
    P0 = np.stack([embed(P, (M, M)) for _, P in inits])
    if (engine in (None, "steady") and all(ss.is_stable for ss in sss)
            and np.all(np.diagonal(R, axis1=1, axis2=2) > 0)):
        try:
            P_stat = np.stack([embed(stationary_start(ss), (M, M)) for ss in sss])
        except UnstableModelError:
            P_stat = None
        if P_stat is not None:
            run = run_steady(F, GQG, H, R, x0, P0, Y, m, tol, P_stat)
            if run is not None:
                return run
    if engine == "steady":
        raise ArkitValueError("the steady-state engine needs stable models with R > 0 whose Riccati "
                              "recursion settles")
    companion = all(companion_order(ss) is not None for ss in sss)
    if companion and k == 1 and c > 1:  # pad the coefficients: the companion form of order M
        F = np.zeros((c, M, M))
        F[:, 0] = np.stack([embed(ss.F[0], (M,)) for ss in sss])
        F[:, 1:, :-1] = np.eye(M - 1)
    return DenseRun(F, GQG, H, R, x0, P0, Y, m, tol, companion)


def _check_data(y, k: int) -> tuple[np.ndarray, Labels]:
    arr, _ = as_frame_2d(y, "y", allow_nan=True)
    if arr.shape[1] != k:
        raise ShapeError(f"y has {arr.shape[1]} channel(s) (columns) but the model observes {k}; "
                         f"pass data of shape (n, {k})")
    if not np.isfinite(arr).any():
        raise InsufficientDataError("y has no observed values: every entry is NaN")
    return arr, Labels.of(y, arr)


def filter_batch(models, data, *, init: str = "stationary",
                 diffuse_var: float = DIFFUSE_VAR) -> BatchResult:
    """Filter many independent univariate series at once, each with its own model.

    This is the normal case of a tracked body: a DataFrame of joint angles, one
    AR model per column. The columns run through one vectorised filter (no
    Python loop over columns): with exact observations of AR models (R = 0) the
    segments around the gaps of all columns form one batch (see
    :mod:`arkit._exact`); otherwise all columns step through time together.

    Parameters
    ----------
    models : sequence or mapping
        One StateSpace, ARModel or ARFit per column, univariate (k = 1), in
        column order, or a mapping from column name to model.
    data : (n, c) array-like or DataFrame
        Column j is series j, in its own units, NaN where missing.
    init : {"stationary", "diffuse"}
        The same initialisation for every column (see :class:`KalmanFilter`).

    Returns
    -------
    BatchResult

    Examples
    --------
    >>> import numpy as np, pandas as pd, arkit
    >>> models = [arkit.ARModel([0.5], 1.0), arkit.ARModel([0.9, -0.2], 2.0, mean=3.0)]
    >>> frame = pd.DataFrame({"a": models[0].simulate(100, seed=0), "b": models[1].simulate(100, seed=1)})
    >>> frame.iloc[40:50] = np.nan
    >>> batch = arkit.kalman.filter_batch(models, frame)
    >>> batch.forecast(5).mean.shape
    (5, 2)
    >>> bool(np.isclose(batch["b"].loglike, arkit.KalmanFilter(models[1]).filter(frame["b"]).loglike))
    True
    """
    init = check_option(init, "init", INITS)
    if init == "known":
        raise ArkitValueError("filter_batch supports init='stationary' or 'diffuse'; for a known start "
                              "state filter each series with KalmanFilter(init='known', ...)")
    diffuse_var = check_positive(diffuse_var, "diffuse_var", strict=True)
    if isinstance(data, pd.Series):
        data = data.to_frame()
    arr, frame = as_frame_2d(data, "data", allow_nan=True)
    n, c = arr.shape
    names = list(frame.columns) if frame is not None else list(range(c))
    if isinstance(models, Mapping):
        missing = [col for col in names if col not in models]
        if missing:
            raise UnknownNameError(f"models has no entry for column(s) {missing[:5]}")
        models = [models[col] for col in names]
    elif not isinstance(models, Sequence) or isinstance(models, (str, bytes)):
        raise ArkitTypeError("models must be a sequence (one model per column) or a mapping "
                             f"column -> model, got {type(models).__name__}")
    if len(models) != c:
        raise ShapeError(f"got {len(models)} models for {c} columns of data")
    sss = []
    for j, model in enumerate(models):
        ss = as_statespace(model, f"models[{j}]")
        if ss.k_obs != 1:
            raise ShapeError(f"filter_batch filters univariate series; the model of column {names[j]!r} "
                             f"observes {ss.k_obs} channels")
        if not np.isfinite(arr[:, j]).any():
            raise InsufficientDataError(f"column {names[j]!r} has no observed values: every entry is NaN")
        sss.append(ss)
    inits = []
    for j, ss in enumerate(sss):
        try:
            inits.append(_initial_state(ss, init, None, None, diffuse_var))
        except UnstableModelError as exc:
            raise UnstableModelError(f"column {names[j]!r}: {exc}") from None
        _check_range(ss, f"model of column {names[j]!r}")
    mean = np.array([ss.mean[0] for ss in sss])
    Y = (arr - mean).T[:, :, None]
    run = run_engine(sss, inits, Y)
    meta = Labels(n, c, 2, frame.index if frame is not None else None,
                 frame.columns if frame is not None else None)
    return BatchResult(tuple(sss), run, meta, arr)
