"""The Kalman filter, forecasts and smoother of a state-space model (the paper's eqs. 10-17).

:class:`KalmanFilter` runs the recursions of eqs. (10)-(15) through a series
with missing entries (NaN: for example frames in which a limb was hidden);
:class:`KalmanResult` holds the filtered and predicted states, the innovations
and the exact Gaussian log-likelihood, and gives :meth:`KalmanResult.forecast`
(eqs. 16-17) and :meth:`KalmanResult.smooth` (the Rauch-Tung-Striebel
smoother). :func:`filter_batch` filters many independent series, each with its
own model, in one vectorised pass.

The data enter in their own units; the model's mean is subtracted internally.
Every observation-space result (predictions, forecasts, smoothed values) is
reported back in the data's units, while the state results (``*_mean``,
``*_cov``) describe the zero-mean process.

What is exploited
-----------------
* **Exact observations in companion form** (``R = 0``, ``H = [I, 0]``,
  ``G = [I; 0]``, the paper's AR models and the block-companion VAR): the state
  is known exactly after p consecutive observed rows. From then on, each
  observed row is a *trivial* step (``V_{n|n} = 0``; the prediction is the
  companion shift ``sum_i a_i y_{n-i}``), computed for all such rows at once.
  Only the segments from a gap to the p-th observed row after it run the full
  recursions, and all segments of all series run together as one batch. See
  :mod:`arkit.kalman._exact`.
* **Lazy covariances**: the (n, m, m) covariance arrays are built only when
  read (the trivial steps need none), and the smoother reuses the segments.
* **Observation noise** (``R > 0``) with a stable model: between gaps the
  covariance settles to the steady state of the Riccati recursion, and the
  steady steps run as one time-invariant linear filter in blocks of rows. See
  :mod:`arkit.kalman._steady`.
* Any other model (a general ``F``, or a Riccati recursion that does not
  settle) runs the plain recursions at every step, vectorised over series in
  :func:`filter_batch` but sequential in time (:mod:`arkit.kalman._dense`).

Where the parts live
--------------------
``filter.py`` (:class:`KalmanFilter`, :func:`filter_batch`: the start state and
the choice of engine); ``results.py`` (:class:`KalmanResult`,
:class:`BatchResult`, :class:`Forecast`, :class:`SmootherResult`);
``_recursions.py`` (eqs. 10-17 and the smoother's backward pass, written once);
the engines ``_dense.py``, ``_exact.py`` and ``_steady.py``, which implement the
protocol of ``_engine.py``, with the segment bookkeeping they share in
``_segments.py``.
"""

from .filter import DIFFUSE_VAR, INITS, MAX_VARIANCE, KalmanFilter, filter_batch
from .results import BatchResult, Forecast, KalmanResult, SmootherResult, continue_index

__all__ = ["KalmanFilter", "KalmanResult", "BatchResult", "Forecast", "SmootherResult", "filter_batch",
           "continue_index", "INITS", "DIFFUSE_VAR", "MAX_VARIANCE"]
