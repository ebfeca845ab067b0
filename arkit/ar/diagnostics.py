"""Residual diagnostics of an AR fit: the Ljung-Box test and the four-panel diagnostic figure.

Ljung and Box (1978): with ``rho_k`` the lag-k autocorrelation of the residuals,
``Q_h = n (n + 2) sum_{k=1}^h rho_k^2 / (n - k)``, compared with a chi-square
of ``h - model_df`` degrees of freedom (statsmodels' ``acorr_ljungbox``).
matplotlib and scipy.stats are imported only when these run.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._validate import check_order
from .levinson import acovf

__all__ = ["ljung_box", "plot_diagnostics", "residual_acf"]


def residual_acf(resid: np.ndarray, lags: int) -> np.ndarray:
    """Sample autocorrelations ``rho_0..rho_lags`` of the demeaned residuals."""
    e = np.asarray(resid, dtype=float)
    e = e - e.mean()
    r = acovf(e, min(lags, e.size - 1))
    out = np.zeros(lags + 1)
    out[: r.size] = r / r[0] if r[0] > 0 else 0.0
    return out


def ljung_box(resid: np.ndarray, lags: int = 10, model_df: int = 0) -> pd.DataFrame:
    """Ljung-Box statistics and p-values at lags ``1..lags``.

    Examples
    --------
    >>> import numpy as np
    >>> lb = ljung_box(np.random.default_rng(0).standard_normal(500), lags=5)
    >>> list(lb.columns), bool((lb["lb_pvalue"] > 0.01).all())
    (['lb_stat', 'lb_pvalue'], True)
    """
    from scipy.stats import chi2

    lags = check_order(lags, "lags", minimum=1)
    model_df = check_order(model_df, "model_df")
    e = np.asarray(resid, dtype=float)
    n = e.size
    rho = residual_acf(e, lags)[1:]
    k = np.arange(1, lags + 1)
    q = n * (n + 2) * np.cumsum(rho**2 / np.maximum(n - k, 1))
    df = k - model_df
    with np.errstate(invalid="ignore"):
        p = np.where(df > 0, chi2.sf(q, np.maximum(df, 1)), np.nan)
    return pd.DataFrame({"lb_stat": q, "lb_pvalue": p}, index=pd.Index(k, name="lag"))


def plot_diagnostics(fit, lags: int = 20, fig=None):
    """Standardised residuals, their ACF (with +-1.96/sqrt(n) bands), a normal Q-Q plot and
    Ljung-Box p-values, as statsmodels' ``plot_diagnostics``. Returns the figure."""
    import matplotlib.pyplot as plt
    from scipy.special import ndtri

    lags = check_order(lags, "lags", minimum=1)
    resid = fit.resid
    e = np.asarray(resid, dtype=float)
    z = (e - e.mean()) / (e.std() if e.std() > 0 else 1.0)
    if fig is None:
        fig = plt.figure(figsize=(10, 7))
    axes = fig.subplots(2, 2)
    ax = axes[0, 0]
    x = resid.index if isinstance(resid, pd.Series) else np.arange(fit.order, fit.order + e.size)
    ax.plot(x, z, lw=0.6)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_title("standardised residuals")
    ax = axes[0, 1]
    rho = residual_acf(e, lags)
    ax.vlines(np.arange(1, lags + 1), 0, rho[1:])
    band = 1.96 / np.sqrt(e.size)
    ax.axhspan(-band, band, alpha=0.2)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_title("residual ACF")
    ax.set_xlabel("lag")
    ax = axes[1, 0]
    q = ndtri((np.arange(1, e.size + 1) - 0.5) / e.size)
    ax.plot(q, np.sort(z), ".", ms=2)
    ax.plot(q[[0, -1]], q[[0, -1]], "r-", lw=1)
    ax.set_title("normal Q-Q")
    ax.set_xlabel("theoretical quantiles")
    ax = axes[1, 1]
    lb = ljung_box(e, lags)
    ax.plot(lb.index, lb["lb_pvalue"], "o")
    ax.axhline(0.05, color="r", ls="--", lw=1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("Ljung-Box p-values")
    ax.set_xlabel("lag")
    for a in axes[0, 1], axes[1, 1]:
        a.xaxis.get_major_locator().set_params(integer=True)
    fig.suptitle(f"AR({fit.order}) fit by {fit.method}: residual diagnostics")
    fig.tight_layout()
    return fig
