"""Order selection speed: arkit against statsmodels, in the same run.

    python benchmarks/bench_order_selection.py [--quick]

For a synthetic AR(8) series and max_order 40 at N = 1e3 .. 1e6 it times
* lsq: ``arkit.fit_ar(method="lsq")`` against ``ar_select_order(maxlag=40, ic="aic")``,
  and checks that the AIC vectors agree (up to statsmodels' likelihood constant)
  with per-order ``AutoReg(trend="n")`` fits on the same common sample;
* burg: ``arkit.fit_ar(method="burg")`` (all orders) against ``pacf_burg(nlags=40)``;
* levinson: ``arkit.fit_ar(method="levinson")`` against ``acovf`` + ``levinson_durbin``;
then a 60-channel DataFrame (N = 1e4 each) through ``arkit.select_order`` against
looping the fastest statsmodels route of each method over the columns.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from statsmodels.tsa.ar_model import AutoReg, ar_select_order
from statsmodels.tsa.stattools import acovf, levinson_durbin, pacf_burg

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import arkit  # noqa: E402
from _timing import fmt, median_time  # noqa: E402

MAX_ORDER = 40
AR8 = arkit.ARModel([0.9, -0.3, 0.25, -0.2, 0.15, -0.1, 0.08, -0.05], sigma2=1.0)


def aic_check(y: np.ndarray, fit: arkit.ARFit, M: int, orders=(1, 2, 8, 20, 40)) -> float:
    """Largest deviation of arkit's AIC differences from per-order AutoReg fits (common sample)."""
    x = y - y.mean()
    sm = np.array([AutoReg(x[M - k:], lags=k, trend="n").fit().aic for k in orders])
    ours = fit.criteria["aic"].to_numpy()[list(orders)]
    return float(np.max(np.abs(np.diff(sm) - np.diff(ours))))


def univariate(sizes) -> None:
    print(f"AR(8) series, max_order={MAX_ORDER}; median wall times, ratio = statsmodels / arkit")
    print(f"{'N':>8} {'method':<9} {'arkit':>12} {'statsmodels':>12} {'ratio':>8}  check")
    for n in sizes:
        y = AR8.simulate(n, seed=1)
        x = y - y.mean()
        reps = 7 if n <= 1e4 else (5 if n <= 1e5 else 2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fit = arkit.fit_ar(y, method="lsq", max_order=MAX_ORDER)
            t_ark = median_time(lambda: arkit.fit_ar(y, method="lsq", max_order=MAX_ORDER), repeat=reps)
            t_sm = median_time(lambda: ar_select_order(y, maxlag=MAX_ORDER, ic="aic"), repeat=min(reps, 3),
                               budget=60)
            sel = ar_select_order(y, maxlag=MAX_ORDER, ic="aic")
            dev = aic_check(y, fit, MAX_ORDER)
            print(f"{n:>8.0e} {'lsq':<9} {fmt(t_ark)} {fmt(t_sm)} {t_sm / t_ark:8.1f}  order {fit.order} "
                  f"(statsmodels {max(sel.ar_lags, default=0)}), AIC diff dev {dev:.1e}")
            t_ark = median_time(lambda: arkit.fit_ar(y, method="burg", max_order=MAX_ORDER), repeat=reps)
            t_sm = median_time(lambda: pacf_burg(x, nlags=MAX_ORDER, demean=False), repeat=reps)
            pacf, _ = pacf_burg(x, nlags=MAX_ORDER, demean=False)
            ours = arkit.fit_ar(y, method="burg", order=MAX_ORDER).reflection
            print(f"{n:>8.0e} {'burg':<9} {fmt(t_ark)} {fmt(t_sm)} {t_sm / t_ark:8.1f}  "
                  f"max |pacf diff| {np.abs(pacf[1:] - ours).max():.1e}")
            t_ark = median_time(lambda: arkit.fit_ar(y, method="levinson", max_order=MAX_ORDER), repeat=reps)
            t_sm = median_time(lambda: levinson_durbin(acovf(x, nlag=MAX_ORDER, fft=True), MAX_ORDER,
                                                       isacov=True), repeat=reps)
            sm = levinson_durbin(acovf(x, nlag=MAX_ORDER, fft=True), MAX_ORDER, isacov=True)
            ours = arkit.fit_ar(y, method="levinson", order=MAX_ORDER)
            print(f"{n:>8.0e} {'levinson':<9} {fmt(t_ark)} {fmt(t_sm)} {t_sm / t_ark:8.1f}  "
                  f"max |coef diff| {np.abs(sm[1] - ours.coef).max():.1e}")


def many_channels(n: int = 10_000, k: int = 60, max_order: int = MAX_ORDER) -> None:
    rng = np.random.default_rng(3)
    cols = {}
    for j in range(k):
        scale = rng.uniform(0.5, 1.0)
        model = arkit.ARModel(AR8.coef * scale ** np.arange(1, 9), 1.0)
        cols[f"ch{j:02d}"] = model.simulate(n, seed=j)
    frame = pd.DataFrame(cols)

    def statsmodels_loop():
        for c in frame:
            x = frame[c].to_numpy()
            xc = x - x.mean()
            levinson_durbin(acovf(xc, nlag=max_order, fft=True), max_order, isacov=True)
            pacf_burg(xc, nlags=max_order, demean=False)
            ar_select_order(x, maxlag=max_order, ic="aic")

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t_ark = median_time(lambda: arkit.select_order(frame, max_order=max_order), repeat=5)
        t_sm = median_time(statsmodels_loop, repeat=2, budget=120)
    print(f"\n{k} channels x N={n:.0e}, max_order={max_order}, all three methods:")
    print(f"  arkit.select_order(frame) {fmt(t_ark)}; statsmodels loop over columns {fmt(t_sm)}; "
          f"arkit / statsmodels = {t_ark / t_sm:.3f} (target < 0.5)")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    univariate([1_000, 10_000] if quick else [1_000, 10_000, 100_000, 1_000_000])
    many_channels(n=2_000 if quick else 10_000)
