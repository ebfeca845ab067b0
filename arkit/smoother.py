"""The fixed-interval (Rauch-Tung-Striebel) smoother, for offline gap filling.

The smoothed state ``x_{t|N}`` and covariance ``V_{t|N}`` use every frame,
those after a gap as well as those before it. They are what the
Rauch-Tung-Striebel recursion

    x_{t|N} = x_{t|t} + J_t (x_{t+1|N} - x_{t+1|t}),  J_t = V_{t|t} F' V_{t+1|t}^{-1}
    V_{t|N} = V_{t|t} + J_t (V_{t+1|N} - V_{t+1|t}) J_t'

gives, computed here in its equivalent backward-information form (Bryson-Frazier,
as in de Jong 1989 and Durbin & Koopman 2012, sec. 4.4):

    r_{t-1} = H' S_t^{-1} e_t + L_t' r_t,       L_t = F (I - K_t H)
    N_{t-1} = H' S_t^{-1} H + L_t' N_t L_t
    x_{t|N} = x_{t|t-1} + V_{t|t-1} r_{t-1},    V_{t|N} = V_{t|t-1} - V_{t|t-1} N_{t-1} V_{t|t-1}

with ``r_N = 0``, ``N_N = 0`` and, on a missing row, ``r_{t-1} = F' r_t``,
``N_{t-1} = F' N_t F``. The two forms agree exactly in exact arithmetic; this one
never inverts the predicted covariance, which is singular in the companion
form with exact observations (the known lags have zero variance), and
ill-conditioned for the slow, smooth AR models of joint angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ._filtering import Forward, _sym

__all__ = ["SmootherResult", "backward"]


def backward(F: np.ndarray, H: np.ndarray, fw: Forward) -> tuple[np.ndarray, np.ndarray]:
    """The backward pass over the steps of :func:`arkit._filtering.forward` run with ``keep_cov``.

    Steps beyond an instance's length hold zeros in ``fw`` and leave ``r = 0``,
    ``N = 0``, so each instance starts its backward pass at its own last step.

    Returns
    -------
    xs : (b, T, M) the smoothed states; Vs : (b, T, M, M) their covariances.
    """
    b, T, M = fw.x_pred.shape
    HT = H.T
    r = np.zeros((b, M))
    N = np.zeros((b, M, M))
    xs = np.zeros((b, T, M))
    Vs = np.zeros((b, T, M, M))
    I = np.eye(M)
    e = np.where(np.isfinite(fw.innov), fw.innov, 0.0)
    for t in range(T - 1, -1, -1):
        K, Sinv, P = fw.K[:, t], fw.Sinv[:, t], fw.P_pred[:, t]
        Lt = F @ (I - K @ H)  # (b, M, M)
        LtT = np.swapaxes(Lt, 1, 2)
        r = (HT @ (Sinv @ e[:, t, :, None]))[:, :, 0] + (LtT @ r[:, :, None])[:, :, 0]
        N = _sym(HT @ Sinv @ H + LtT @ N @ Lt)
        xs[:, t] = fw.x_pred[:, t] + (P @ r[:, :, None])[:, :, 0]
        Vs[:, t] = _sym(P - P @ N @ P)
    return xs, Vs


@dataclass(frozen=True, eq=False)
class SmootherResult:
    """The smoothed states and observations of a :class:`~arkit.KalmanResult`.

    Attributes
    ----------
    smoothed_mean : ndarray (n, m)
        ``x_{t|N}``, the zero-mean state given every observation.
    smoothed_cov : ndarray (n, m, m)
        ``V_{t|N}``.
    smoothed_obs : ndarray, Series or DataFrame
        ``H x_{t|N}`` plus the model mean, in the data's units: shape (n,) for a
        univariate series, (n, k) otherwise; pandas on the input's index when the
        input was pandas.
    smoothed_obs_var : same type
        ``diag(H V_{t|N} H' + R)``, the variance of each observation given all the
        others (0 where an exact observation was made).
    """

    smoothed_mean: np.ndarray
    smoothed_cov: np.ndarray
    smoothed_obs: np.ndarray | pd.Series | pd.DataFrame
    smoothed_obs_var: np.ndarray | pd.Series | pd.DataFrame

    def to_frame(self) -> pd.DataFrame:
        """The smoothed observations and their variances as one DataFrame."""
        obs, var = self.smoothed_obs, self.smoothed_obs_var
        if isinstance(obs, pd.DataFrame):
            data = np.stack([obs.to_numpy(), var.to_numpy()], axis=2).reshape(len(obs), -1)
            cols = pd.MultiIndex.from_tuples([(c, s) for c in obs.columns for s in ("smoothed", "smoothed_var")])
            return pd.DataFrame(data, index=obs.index, columns=cols)
        if isinstance(obs, pd.Series):
            return pd.DataFrame({"smoothed": obs, "smoothed_var": var})
        obs, var = np.asarray(obs), np.asarray(var)
        if obs.ndim == 1:
            return pd.DataFrame({"smoothed": obs, "smoothed_var": var})
        cols = pd.MultiIndex.from_product([range(obs.shape[1]), ["smoothed", "smoothed_var"]])
        return pd.DataFrame(np.stack([obs, var], axis=2).reshape(obs.shape[0], -1), columns=cols)
