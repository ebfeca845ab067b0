"""The protocol every Kalman engine implements (dense, exact R = 0, steady state).

An engine filters ``c`` series at once. The results (:class:`~arkit.kalman.KalmanResult`,
:class:`~arkit.kalman.BatchResult`) read the observation-space arrays directly and ask for
the states, covariances and smoothed states of one series ``j`` when first needed.
The models are embedded in one state dimension ``M`` (zero-padded); the per-series
methods return each series' own dimension ``m_j``. Every array is of the zero-mean
process: the model mean is added back by the results.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

__all__ = ["Engine"]


class Engine(Protocol):
    """What :mod:`arkit.kalman.filter` gets back from an engine, and the results use."""

    F: np.ndarray  #: (c, M, M) transition matrices, embedded
    GQG: np.ndarray  #: (c, M, M) state-noise covariances ``G Q G'``
    H: np.ndarray  #: (k, M) the shared observation matrix
    R: np.ndarray  #: (c, k, k) observation-noise covariances
    predicted_obs: np.ndarray  #: (c, n, k) ``H x_{t|t-1}``
    innov: np.ndarray  #: (c, n, k) innovations ``e_t``, NaN where missing (eq. 15)
    S: np.ndarray  #: (c, n, k, k) innovation covariances ``S_t`` (eq. 15)
    loglike: np.ndarray  #: (c,) exact Gaussian log-likelihoods
    x_last: np.ndarray  #: (c, M) ``x_{n|n}`` at the last step, the start of a forecast
    P_last: np.ndarray  #: (c, M, M) ``V_{n|n}`` at the last step

    def means(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """``x_{t|t-1}`` and ``x_{t|t}`` of series j, (n, m_j) each (eqs. 10, 13)."""
        ...

    def covs(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """``V_{t|t-1}`` and ``V_{t|t}`` of series j, (n, m_j, m_j) each (eqs. 11, 14)."""
        ...

    def smooth(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """``x_{t|n}`` and ``V_{t|n}`` of series j (the Rauch-Tung-Striebel smoother)."""
        ...
