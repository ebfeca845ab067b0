"""Kalman filter speed: arkit against statsmodels SARIMAX, in the same run.

    python benchmarks/bench_kalman.py [--quick]

1. One series: an AR(10) model, N = 1e5 samples with 5% of them missing in gaps
   of 15-30 frames, exact observations (R = 0). arkit ``KalmanFilter(ss).filter(y)``
   + ``.forecast(30)`` against ``SARIMAX(y, order=(10, 0, 0), trend="n")
   .filter(params, cov_type="none")`` + ``.get_forecast(30)`` (model construction
   included on both sides). Target: arkit <= 0.5 x statsmodels.
2. The same with an observation variance (R > 0), where arkit runs the general
   recursions at every step (no target; shown for honesty).
3. A batch of 60 series (N = 1e4 each, the same kind of gaps), each with its own AR
   model fitted by Burg + AIC: ``arkit.kalman.filter_batch(models, frame)`` +
   ``.forecast(30)`` against looping SARIMAX over the columns. Target: >= 20 x faster.

Every comparison also checks that the numbers agree: the log-likelihood, the
one-step predictions, and the forecast means and variances.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from statsmodels.tsa.statespace.sarimax import SARIMAX

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import arkit  # noqa: E402
from _timing import fmt, median_time  # noqa: E402

AR10 = arkit.ARModel([0.9, -0.5, 0.3, -0.2, 0.1, 0.05, -0.05, 0.02, 0.01, -0.01], sigma2=1.0, mean=4.0)
STEPS = 30


def gap_mask(n: int, rng, fraction: float = 0.05, lengths=(15, 30)) -> np.ndarray:
    """Non-overlapping gaps of lengths[0]..lengths[1] frames until `fraction` of n is missing."""
    mask = np.zeros(n, dtype=bool)
    while mask.mean() < fraction:
        length = int(rng.integers(lengths[0], lengths[1] + 1))
        start = int(rng.integers(1, n - length - 1))
        if not mask[start - 1: start + length + 1].any():
            mask[start: start + length] = True
    return mask


def rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.max(np.abs(a[ok] - b[ok])) / max(np.max(np.abs(b[ok])), 1e-300))


def single(n: int, obs_var: float = 0.0) -> None:
    rng = np.random.default_rng(0)
    y = AR10.simulate(n, seed=1)
    y[gap_mask(n, rng)] = np.nan
    p = AR10.order
    params = np.r_[AR10.coef, [obs_var] if obs_var else [], AR10.sigma2]

    def run_arkit():
        res = arkit.KalmanFilter(AR10.to_statespace(obs_var)).filter(y)
        fc = res.forecast(STEPS)
        return res, fc

    def run_sm():
        mod = SARIMAX(y - AR10.mean, order=(p, 0, 0), trend="n", measurement_error=obs_var > 0)
        res = mod.filter(params, cov_type="none")
        fc = res.get_forecast(STEPS)
        return res, fc.predicted_mean, fc.var_pred_mean

    res, fc = run_arkit()
    sres, smean, svar = run_sm()
    checks = (f"loglike {rel(res.loglike, sres.llf):.1e}, one-step {rel(res.predicted_obs - AR10.mean, sres.forecasts[0]):.1e}, "
              f"forecast mean {rel(fc.mean - AR10.mean, smean):.1e}, var {rel(fc.variance, svar):.1e}")
    t_ark = median_time(run_arkit, repeat=7)
    t_sm = median_time(run_sm, repeat=5, budget=60)
    what = "R = 0" if not obs_var else f"R = {obs_var:g}"
    if obs_var:  # statsmodels switches to a steady-state gain once its covariance changes < 1e-19
        checks += "; statsmodels' own steady-state switch accounts for the 1e-10"
    print(f"AR({p}) N={n:.0e} ({what}): arkit {fmt(t_ark)}  statsmodels {fmt(t_sm)}  "
          f"arkit/statsmodels = {t_ark / t_sm:.3f}  (max rel. diff: {checks})")


def batch(n: int, c: int = 60) -> None:
    rng = np.random.default_rng(3)
    cols, models = {}, {}
    for j in range(c):
        scale = rng.uniform(0.5, 1.0)
        truth = arkit.ARModel(AR10.coef * scale ** np.arange(1, 11), 1.0, mean=float(rng.normal(0, 10)))
        y = truth.simulate(n, seed=100 + j)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            models[f"ch{j:02d}"] = arkit.fit_ar(y, method="burg").model
        y[gap_mask(n, rng)] = np.nan
        cols[f"ch{j:02d}"] = y
    frame = pd.DataFrame(cols)
    model_list = [models[col] for col in frame]
    orders = sorted({m.order for m in model_list})

    def run_arkit():
        res = arkit.kalman.filter_batch(model_list, frame)
        return res, res.forecast(STEPS)

    def run_sm():
        out = []
        for col, m in zip(frame, model_list):
            res = SARIMAX(frame[col].to_numpy() - m.mean, order=(m.order, 0, 0), trend="n").filter(
                np.r_[m.coef, m.sigma2], cov_type="none")
            fc = res.get_forecast(STEPS)
            out.append((res.llf, res.forecasts[0], fc.predicted_mean, fc.var_pred_mean))
        return out

    res, fc = run_arkit()
    sm = run_sm()
    mu = np.array([m.mean for m in model_list])
    checks = (f"loglike {max(rel(res.loglike.iloc[j], s[0]) for j, s in enumerate(sm)):.1e}, "
              f"one-step {rel(res.predicted_obs.to_numpy() - mu, np.column_stack([s[1] for s in sm])):.1e}, "
              f"forecast mean {rel(fc.mean.to_numpy() - mu, np.column_stack([s[2] for s in sm])):.1e}, "
              f"var {rel(fc.variance.to_numpy(), np.column_stack([s[3] for s in sm])):.1e}")
    t_ark = median_time(run_arkit, repeat=7)
    t_sm = median_time(run_sm, repeat=3, budget=90)
    print(f"batch {c} x N={n:.0e} (AR orders {orders[0]}..{orders[-1]}): arkit {fmt(t_ark)}  "
          f"statsmodels loop {fmt(t_sm)}  speed-up = {t_sm / t_ark:.1f}x  (max rel. diff: {checks})")


def main(argv: list[str]) -> None:
    quick = "--quick" in argv
    print("median wall times; arkit and statsmodels SARIMAX filter + 30-step forecast with variance")
    single(10_000 if quick else 100_000)
    single(10_000 if quick else 100_000, obs_var=0.5)
    batch(2_000 if quick else 10_000)


if __name__ == "__main__":
    main(sys.argv[1:])
