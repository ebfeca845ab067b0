"""Vector AR order selection speed: arkit against statsmodels, in the same run.

    python benchmarks/bench_var.py [--quick]

A synthetic stable VAR(3) in 12 channels, N = 1e4 (``--quick``: 2e3), maxlags 10. It times

* ``arkit.fit_var(method="lsq", max_order=10)``: every order from one factorisation on the
  common sample, plus the final refit, against ``statsmodels VAR(x).select_order(10,
  trend="n")`` on the demeaned data (which fits orders 1..10 separately on the same common
  sample), and checks that the AIC vectors agree (arkit's AIC is statsmodels' times T) and that
  every criterion selects the same order;
* ``arkit.fit_var(method="levinson")`` (Whittle) and ``method="burg"`` (Nuttall-Strand) over all
  orders, which statsmodels does not offer, against the same ``select_order``.

Prints median wall times and the ratio statsmodels / arkit.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
from statsmodels.tsa.api import VAR

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import arkit  # noqa: E402
from _timing import fmt, median_time  # noqa: E402

K, MAXLAGS = 12, 10


def synthetic_var(k: int = K, seed: int = 0) -> arkit.VARModel:
    rng = np.random.default_rng(seed)
    A = np.array([0.5 * np.eye(k), -0.25 * np.eye(k), 0.1 * np.eye(k)])
    A += 0.04 * rng.standard_normal((3, k, k))
    L = 0.3 * rng.standard_normal((k, k)) + np.eye(k)
    model = arkit.VARModel(A, L @ L.T)
    assert model.is_stable
    return model


def main(n: int) -> None:
    Y = synthetic_var().simulate(n, seed=1)
    X = Y - Y.mean(axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sel = VAR(X).select_order(MAXLAGS, trend="n")
        fits = {c: arkit.fit_var(Y, method="lsq", max_order=MAXLAGS, criterion=c)
                for c in ("aic", "bic", "hq", "fpe")}
        T = fits["aic"].nobs
        dev = np.abs(fits["aic"].criteria["aic"].to_numpy()[1:] / T - np.asarray(sel.ics["aic"])).max()
        same = all(fits[c].order == sel.selected_orders[s]
                   for c, s in (("aic", "aic"), ("bic", "bic"), ("hq", "hqic"), ("fpe", "fpe")))
        t_sm = median_time(lambda: VAR(X).select_order(MAXLAGS, trend="n"), repeat=7)
        print(f"VAR(3), k={K} channels, N={n:.0e}, maxlags={MAXLAGS}; median wall times, "
              "ratio = statsmodels / arkit")
        print(f"  statsmodels VAR.select_order(trend='n')   {fmt(t_sm)}  (orders { {k: int(v) for k, v in sel.selected_orders.items()} })")
        for method in ("lsq", "levinson", "burg"):
            t = median_time(lambda: arkit.fit_var(Y, method=method, max_order=MAXLAGS), repeat=7)
            note = (f"order {fits['aic'].order}, same orders as statsmodels for aic/bic/hq/fpe: {same}, "
                    f"max |AIC/T - statsmodels aic| {dev:.1e}") if method == "lsq" else \
                f"order {arkit.fit_var(Y, method=method, max_order=MAXLAGS).order}"
            print(f"  arkit fit_var(method={method!r:<10})        {fmt(t)}  ratio {t_sm / t:6.1f}  {note}")


if __name__ == "__main__":
    main(2_000 if "--quick" in sys.argv else 10_000)
