"""Figures of AR fits and order selection: AIC by order, ACF/PACF, roots, residual diagnostics."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._validate import as_series_1d, check_not_constant, check_order, check_probability, two_sided_z, unit_scale
from ..errors import ArkitTypeError
from ._axes import _LABEL, _METHOD_STYLE, _axes, _integer_ticks


def plot_criteria(table: pd.DataFrame, ax=None, *, relative: bool = True):
    """A criterion against order for each method, with the chosen orders marked.

    Parameters
    ----------
    table : DataFrame
        The output of :func:`arkit.select_order` for one series.
    relative : bool
        Subtract each method's minimum (R's presentation), so the curves share a scale.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from arkit import ARModel, select_order
    >>> ax = plot_criteria(select_order(ARModel([0.5, 0.3], 1).simulate(500, seed=0), max_order=10))
    >>> len(ax.lines)
    6
    """
    if not isinstance(table, pd.DataFrame) or table.shape[1] == 0 or len(table) == 0:
        raise ArkitTypeError("table must be the non-empty DataFrame that select_order returns for one series")
    if not all(pd.api.types.is_numeric_dtype(t) for t in table.dtypes):
        raise ArkitTypeError("table must hold numeric criterion values (the output of select_order)")
    from matplotlib.legend_handler import HandlerTuple

    ax = _axes(ax)
    crit = table.attrs.get("criterion", "aic").upper()
    selected = table.attrs.get("selected", {})
    handles, labels = [], []
    for method in table.columns:
        values = table[method].to_numpy(dtype=float)
        if relative:
            values = values - values.min()
        color, marker = _METHOD_STYLE.get(str(method), (None, "o"))
        label = _LABEL.get(str(method), str(method))
        (line,) = ax.plot(table.index, values, marker=marker, ms=3, lw=1.2, color=color, label=label)
        handle = line
        if method in selected:
            p = selected[method]
            (chosen,) = ax.plot([p], [values[p]], marker=marker, ms=11, mfc="none", mec=line.get_color(), mew=2,
                                ls="none", label=f"_chosen {method}")
            top = " (the search maximum)" if p == table.index.max() and p > 0 else ""
            handle, label = (line, chosen), f"{label}: chosen p = {p}{top}"
        handles.append(handle)
        labels.append(label)
    ax.set_xlabel("AR order p")
    _integer_ticks(ax)
    ax.set_ylabel(f"{crit} - min {crit} (symlog scale)" if relative else crit)
    if relative:
        ax.set_yscale("symlog", linthresh=10)
    ax.set_title(f"Order selection by {crit}")
    ax.legend(handles, labels, handler_map={tuple: HandlerTuple(ndivide=None)}, fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def _band(ax, n: int, nlags: int, alpha: float = 0.05) -> None:
    z = two_sided_z(alpha) / np.sqrt(n)
    ax.fill_between([0.5, nlags + 0.5], -z, z, color="tab:blue", alpha=0.15,
                    label=f"{100 * (1 - alpha):.0f}% band, white noise")
    ax.axhline(0, color="k", lw=0.8)


def plot_acf(y, nlags: int = 40, ax=None, *, alpha: float = 0.05):
    """The sample autocorrelation (biased autocovariance over ``r_0``) with a white-noise band.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = plot_acf([1.0, 2.0, 0.0, 1.0, 3.0, 2.0, 1.0, 0.0], nlags=3)
    >>> ax.get_xlabel()
    'lag (frames)'
    """
    from ..ar.levinson import acovf

    x, _ = as_series_1d(y, "y")
    nlags = min(check_order(nlags, "nlags", minimum=1), x.size - 1)
    alpha = check_probability(alpha, "alpha")
    check_not_constant(x, "y")
    r = acovf(unit_scale(x - x.mean(), "y")[0], nlags)
    ax = _axes(ax)
    _band(ax, x.size, nlags, alpha)
    ax.vlines(np.arange(1, nlags + 1), 0, r[1:] / r[0], color="k", lw=1.5, label="ACF")
    ax.set_xlabel("lag (frames)")
    _integer_ticks(ax)
    ax.set_ylabel("autocorrelation")
    ax.set_title("Autocorrelation")
    ax.set_xlim(0, nlags + 1)
    ax.legend(fontsize=8)
    return ax


def plot_pacf(y, nlags: int = 40, ax=None, *, alpha: float = 0.05):
    """PACF by Levinson-Durbin, with Burg's reflection coefficients beside it.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from arkit import ARModel
    >>> ax = plot_pacf(ARModel([0.6], 1).simulate(300, seed=0), nlags=10)
    >>> [t.get_text() for t in ax.get_legend().get_texts()][1:]
    ['Levinson (Yule-Walker) PACF', 'Burg reflection k_m']
    """
    from ..ar.burg import burg_path
    from ..ar.levinson import levinson_path

    x, _ = as_series_1d(y, "y")
    nlags = min(check_order(nlags, "nlags", minimum=1), x.size - 1)
    alpha = check_probability(alpha, "alpha")
    check_not_constant(x, "y")
    xc = unit_scale(x - x.mean(), "y")[0]
    yw, bg = levinson_path(xc, nlags).reflection, burg_path(xc, nlags).reflection
    lags = np.arange(1, nlags + 1)
    ax = _axes(ax)
    _band(ax, x.size, nlags, alpha)
    ax.vlines(lags - 0.15, 0, yw, color="tab:blue", lw=2, label="Levinson (Yule-Walker) PACF")
    ax.vlines(lags + 0.15, 0, bg, color="tab:green", lw=2, label="Burg reflection k_m")
    ax.set_xlabel("lag (frames)")
    _integer_ticks(ax)
    ax.set_ylabel("partial autocorrelation")
    ax.set_title("PACF and PARCOR")
    ax.set_xlim(0, nlags + 1)
    ax.set_ylim(-1.05, 1.05)
    ax.legend(fontsize=8)
    return ax


def plot_roots(model, ax=None):
    """The AR model's poles against the unit circle (stable inside).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from arkit import ARModel
    >>> ax = plot_roots(ARModel([1.5, -0.75], 1.0))
    >>> ax.get_aspect()
    1.0
    """
    model = getattr(model, "model", model)  # an ARFit or VARFit plots its model
    if not hasattr(model, "roots") or not hasattr(model, "is_stable"):
        raise ArkitTypeError(f"model must be an ARModel, VARModel or their fit, got {type(model).__name__}")
    ax = _axes(ax)
    roots = np.asarray(model.roots)
    t = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(t), np.sin(t), color="0.5", lw=1, label="unit circle")
    stable = np.abs(roots) < 1
    ax.plot(roots.real[stable], roots.imag[stable], "x", color="tab:green", ms=8, mew=2,
            label="pole (stable)")
    if (~stable).any():
        ax.plot(roots.real[~stable], roots.imag[~stable], "x", color="tab:red", ms=8, mew=2,
                label="pole (unstable)")
    ax.axhline(0, color="0.8", lw=0.8)
    ax.axvline(0, color="0.8", lw=0.8)
    ax.set_aspect("equal")
    lim = max(1.1, 1.05 * np.abs(roots).max(initial=0))
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("real part")
    ax.set_ylabel("imaginary part")
    ax.set_title(f"AR({len(roots)}) poles")
    ax.legend(fontsize=8, loc="upper right")
    return ax


def _resid(fit) -> pd.Series:
    from ..ar.fit import ARFit

    if not isinstance(fit, ARFit):
        raise ArkitTypeError(f"fit must be an ARFit (the result of fit_ar), got {type(fit).__name__}")
    r = fit.resid
    return r if isinstance(r, pd.Series) else pd.Series(r, index=pd.RangeIndex(fit.order, fit.order + len(r)))


def plot_residuals(fit, ax=None):
    """The one-step residuals of an :class:`~arkit.ARFit` over time, with +-2 sigma lines."""
    r = _resid(fit)
    ax = _axes(ax)
    x = r.index.total_seconds() if isinstance(r.index, pd.TimedeltaIndex) else r.index
    ax.plot(x, r.to_numpy(), lw=0.8, color="k", label="residual")
    s = np.sqrt(fit.sigma2)
    for sign in (-2, 2):
        ax.axhline(sign * s, color="tab:red", ls="--", lw=1, label="±2 sigma" if sign > 0 else None)
    ax.set_xlabel("time (s)" if isinstance(r.index, pd.TimedeltaIndex) else "frame")
    ax.set_ylabel(f"residual{' (' + str(r.name) + ')' if r.name else ''}")
    ax.set_title(f"AR({fit.order}) {fit.method} residuals")
    ax.legend(fontsize=8)
    return ax


def plot_residual_hist(fit, ax=None, bins: int = 30):
    """Histogram of the standardised residuals against the standard normal density."""
    from scipy.stats import norm

    bins = check_order(bins, "bins", minimum=1)
    z = _resid(fit).to_numpy() / np.sqrt(fit.sigma2)
    ax = _axes(ax)
    ax.hist(z, bins=bins, density=True, color="0.7", edgecolor="0.4", label="residuals / sigma")
    t = np.linspace(min(-4, z.min()), max(4, z.max()), 300)
    ax.plot(t, norm.pdf(t), color="tab:red", lw=2, label="N(0, 1)")
    ax.set_xlabel("standardised residual")
    ax.set_ylabel("density")
    ax.set_title("Residual distribution")
    ax.legend(fontsize=8)
    return ax


def plot_ljungbox(fit, ax=None, lags: int | None = None, alpha: float = 0.05):
    """Ljung-Box p-values of the residuals (statsmodels ``acorr_ljungbox``), lag by lag.

    Degrees of freedom are reduced by the model order, as usual for AR residuals,
    so p-values start at lag ``order + 1``; ``lags`` defaults to ``order + 20``.
    """
    from statsmodels.stats.diagnostic import acorr_ljungbox

    r = _resid(fit).to_numpy()
    alpha = check_probability(alpha, "alpha")
    lags = fit.order + 20 if lags is None else check_order(lags, "lags", minimum=1)
    lags = min(lags, r.size - 1)
    lb = acorr_ljungbox(r, lags=lags, model_df=fit.order)
    ks = np.arange(1, lags + 1)
    ok = ks > fit.order
    ax = _axes(ax)
    ax.plot(ks[ok], lb["lb_pvalue"].to_numpy()[ok], "o-", color="k", ms=4, label="Ljung-Box p-value")
    ax.axhline(alpha, color="tab:red", ls="--", label=f"p = {alpha}")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlim(0, lags + 1)
    ax.set_xlabel("lag (frames)")
    _integer_ticks(ax)
    ax.set_ylabel("p-value")
    ax.set_title("Residual whiteness")
    ax.legend(fontsize=8)
    return ax
