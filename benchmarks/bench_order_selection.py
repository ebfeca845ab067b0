"""Order selection speed: arkit against statsmodels, in the same run.

    python benchmarks/bench_order_selection.py [--quick] [--acceptance]

For a synthetic AR(8) series and max_order 40 at N = 1e3 .. 1e6 it times
* lsq: ``arkit.fit_ar(method="lsq")`` against ``ar_select_order(maxlag=40, ic="aic")``,
  and checks that the AIC vectors agree (up to statsmodels' likelihood constant)
  with per-order ``AutoReg(trend="n")`` fits on the same common sample;
* burg: ``arkit.fit_ar(method="burg")`` (all orders) against ``pacf_burg(nlags=40)``;
* levinson: ``arkit.fit_ar(method="levinson")`` against ``acovf(fft=False)`` + ``levinson_durbin``;
then a 60-channel DataFrame (N = 1e4 each) through ``arkit.select_order`` against
looping the fastest statsmodels route of each method over the columns.

Then the acceptance of issue 12 ("fast single calls") at N = 1e5, max_order 40,
timed alternately (arkit, peer, arkit, ...) so that both see the same machine load:
burg <= 0.5x ``pacf_burg``, levinson <= 1.0x ``acovf(fft=False)`` + ``levinson_durbin``,
lsq >= 50x faster than ``ar_select_order``; and the orders and criteria of the
code before that work (tests/fixtures/ar_baseline_6e40194.json) are asserted. Last,
the direct-versus-FFT autocovariance crossover that ``arkit.ar.levinson.use_fft`` encodes.
"""

from __future__ import annotations

import json
import os
import sys
import time
import warnings
from pathlib import Path

# One BLAS thread for arkit and statsmodels alike: on the shared, oversubscribed 2-core machine
# threaded BLAS-1 calls spin against the load and their times vary 10-100x between runs.
# Set OPENBLAS_NUM_THREADS yourself to measure otherwise.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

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
            t_sm = median_time(lambda: levinson_durbin(acovf(x, nlag=MAX_ORDER, fft=False), MAX_ORDER,
                                                       isacov=True), repeat=reps)
            sm = levinson_durbin(acovf(x, nlag=MAX_ORDER, fft=False), MAX_ORDER, isacov=True)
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


def alternate(ours, peer, repeat: int) -> tuple[float, float]:
    """Median times of ``ours`` and ``peer``, run in turn so that load spikes hit both."""
    t_ours, t_peer = [], []
    for _ in range(repeat):
        for f, out in ((ours, t_ours), (peer, t_peer)):
            t0 = time.perf_counter()
            f()
            out.append(time.perf_counter() - t0)
    return float(np.median(t_ours)), float(np.median(t_peer))


def acceptance(n: int = 100_000, max_order: int = MAX_ORDER) -> bool:
    """Issue 12's targets at N = 1e5, and the orders and AICs of the code before the speed work."""
    y = AR8.simulate(n, seed=1)
    x = y - y.mean()
    base = json.loads((Path(__file__).resolve().parents[1] / "tests" / "fixtures"
                       / "ar_baseline_6e40194.json").read_text())
    print(f"\nacceptance (issue 12), N={n:.0e}, max_order={max_order}, alternating medians, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}:")
    ok = True
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for case in base["cases"]:
            if case["series"] != f"ar8_n{n}_seed1":
                continue
            fit = arkit.fit_ar(y, method=case["method"], max_order=max_order, criterion=case["criterion"])
            old = np.asarray(case["criteria"][case["criterion"]])
            new = fit.criteria[case["criterion"]].to_numpy()
            dev = float(np.abs(new - old).max() / np.abs(old).max())
            same = fit.order == case["order"] and dev <= 1e-12
            ok &= same
            print(f"  {case['method']:<9} {case['criterion']}: order {fit.order} (before {case['order']}), "
                  f"max |{case['criterion']} - before| / max |{case['criterion']}| = {dev:.1e}  "
                  f"{'same' if same else 'DIFFERENT'}")
        rows = [
            ("burg", lambda: arkit.fit_ar(y, method="burg", max_order=max_order),
             lambda: pacf_burg(x, nlags=max_order, demean=False), "pacf_burg(nlags=40)", "<=", 0.5, 21),
            ("levinson", lambda: arkit.fit_ar(y, method="levinson", max_order=max_order),
             lambda: levinson_durbin(acovf(x, nlag=max_order, fft=False), max_order, isacov=True),
             "acovf(fft=False) + levinson_durbin", "<=", 1.0, 41),
            ("lsq", lambda: arkit.fit_ar(y, method="lsq", max_order=max_order),
             lambda: ar_select_order(y, maxlag=max_order, ic="aic"), "ar_select_order", ">=", 50.0, 3),
        ]
        for name, ours, peer, what, op, target, repeat in rows:
            ours(), peer()
            t_ours, t_peer = alternate(ours, peer, repeat)
            if op == "<=":
                value, met = t_ours / t_peer, t_ours / t_peer <= target
                text = f"arkit / peer = {value:.2f}x (target <= {target}x)"
            else:
                value, met = t_peer / t_ours, t_peer / t_ours >= target
                text = f"peer / arkit = {value:.0f}x faster (target >= {target:.0f}x)"
            ok &= met
            print(f"  fit_ar(method={name!r}) {fmt(t_ours)}; {what} {fmt(t_peer)}; {text}  "
                  f"{'met' if met else 'NOT MET'}")
    return ok


def crossover(sizes=(1_000, 10_000, 100_000), lags=(40, 200, 1000)) -> None:
    """Direct lag sums against the FFT autocovariance, and what ``use_fft`` chooses."""
    from arkit.ar import levinson

    print("\nautocovariance: direct (np.correlate) / FFT time, and use_fft's choice")
    rng = np.random.default_rng(0)
    for n in sizes:
        x = rng.standard_normal(n)
        cells = []
        for m in lags:
            if m >= n:
                continue
            nfft = 1 << max(2 * n - 2, 1).bit_length()

            def fft():
                spec = np.fft.rfft(x, nfft)
                return np.fft.irfft(spec * spec.conj(), nfft)[: m + 1]

            def direct_sums():
                r = np.correlate(x, x[: n - m], "valid")
                tail = x[n - m:]
                r[:m] += np.correlate(tail, tail, "full")[m - 1:]
                return r

            direct = median_time(direct_sums, repeat=7)
            ratio = direct / median_time(fft, repeat=7)
            cells.append(f"M={m}: {ratio:5.2f} ({'fft' if levinson.use_fft(n, m) else 'direct'})")
        print(f"  N={n:>7}: " + "  ".join(cells))


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    if "--acceptance" not in sys.argv:
        univariate([1_000, 10_000] if quick else [1_000, 10_000, 100_000, 1_000_000])
        many_channels(n=2_000 if quick else 10_000)
    met = acceptance()
    crossover()
    print("\nall acceptance items met" if met else "\nSOME ACCEPTANCE ITEMS NOT MET")
