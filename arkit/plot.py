"""Diagnostic plots (matplotlib). Each function draws on an ``Axes`` and returns it.

Plots never compute what the numerics already give: they draw ``select_order``
tables, ``ARFit`` results, forecasts and evaluation tables. Every axis is
labelled with its units.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ._validate import as_series_1d, check_not_constant, check_order, check_positive, check_probability, two_sided_z, unit_scale
from .errors import ArkitTypeError, ArkitValueError, ShapeError

__all__ = ["plot_criteria", "plot_acf", "plot_pacf", "plot_roots", "plot_residuals",
           "plot_residual_hist", "plot_ljungbox", "plot_error_horizon", "plot_gap_forecast", "plot_overlay"]

_METHOD_STYLE = {"levinson": ("tab:blue", "o"), "lsq": ("tab:orange", "s"), "burg": ("tab:green", "^")}
_LABEL = {"levinson": "Levinson-Durbin (Yule-Walker)", "lsq": "least squares", "burg": "Burg (PARCOR)"}


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    return ax


def _integer_ticks(ax) -> None:
    """Whole-number ticks on an axis of orders or lags (no tick at 2.5)."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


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
    from .ar.levinson import acovf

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
    from .ar.burg import burg_path
    from .ar.levinson import levinson_path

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
    from .ar.fit import ARFit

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


def plot_error_horizon(summary_or_errors: pd.DataFrame, ax=None, *, fps: float | None = None,
                       predictors=None):
    """Pooled RMSE against gap length, one line per predictor, with its bootstrap interval.

    Parameters
    ----------
    summary_or_errors : DataFrame
        ``OcclusionResult.summary`` (columns ``predictor, gap, rmse`` and, when present,
        ``rmse_lo, rmse_hi``, drawn as a band), or ``OcclusionResult.errors`` (per-window
        ``mse``, pooled here as ``sqrt(mean mse)``, without intervals).
    fps : float, optional
        The frame rate the gaps are counted in: the x axis is then in seconds, else in frames.
    predictors : sequence of str, optional
        Which predictors to draw, in this order (default: all, in order of appearance).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> summary = pd.DataFrame({"predictor": ["zero", "zero", "AR", "AR"], "gap": [6, 15, 6, 15],
    ...                         "rmse": [3.0, 9.0, 2.0, 6.0]})
    >>> ax = plot_error_horizon(summary, fps=30)
    >>> [line.get_label() for line in ax.lines], ax.get_xlabel()
    (['zero', 'AR'], 'gap length (s)')
    """
    table = summary_or_errors
    if not isinstance(table, pd.DataFrame) or not {"predictor", "gap"} <= set(table.columns):
        raise ArkitTypeError("plot_error_horizon needs an occlusion summary or errors DataFrame "
                             "(columns predictor, gap, rmse or mse)")
    if "rmse" not in table.columns or "window" in table.columns:
        if "mse" not in table.columns:
            raise ArkitTypeError("the errors DataFrame has no 'mse' column")
        table = (table.groupby(["predictor", "gap"], sort=False)["mse"].mean().pow(0.5)
                 .rename("rmse").reset_index())
    scale = 1.0 / check_positive(fps, "fps", strict=True) if fps is not None else 1.0
    names = list(dict.fromkeys(table["predictor"])) if predictors is None else list(predictors)
    ax = _axes(ax)
    for name in names:
        part = table[table["predictor"] == name].sort_values("gap")
        if part.empty:
            raise ArkitValueError(f"no predictor {name!r} in the table")
        x = part["gap"].to_numpy(dtype=float) * scale
        (line,) = ax.plot(x, part["rmse"].to_numpy(), marker="o", ms=4, lw=1.5, label=str(name))
        if {"rmse_lo", "rmse_hi"} <= set(part.columns):
            ax.fill_between(x, part["rmse_lo"].to_numpy(), part["rmse_hi"].to_numpy(),
                            color=line.get_color(), alpha=0.12, lw=0)
    ax.set_xlabel("gap length (s)" if fps is not None else "gap length (frames)")
    ax.set_ylabel("pooled RMSE (deg)")
    ax.set_title("Prediction error through occlusion")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return ax


def _seconds(index) -> tuple[np.ndarray, str]:
    if isinstance(index, pd.TimedeltaIndex):
        return index.total_seconds().to_numpy(), "time (s)"
    return np.asarray(index, dtype=float), "frame"


def _is_gap_prediction(obj) -> bool:
    return all(hasattr(obj, a) for a in ("values", "variance", "mask", "models")) and not isinstance(
        obj, (pd.Series, pd.DataFrame))


def _one_channel(value, channel, name: str):
    """One channel of a Series or DataFrame (by ``channel``; a one-column frame needs none)."""
    if isinstance(value, pd.Series):
        return value
    if isinstance(value, pd.DataFrame):
        if channel is None:
            if value.shape[1] != 1:
                raise ArkitValueError(f"{name} has {value.shape[1]} channels; pass channel= (one of "
                                      f"{[str(c) for c in value.columns[:6]]}{' ...' if value.shape[1] > 6 else ''})")
            return value.iloc[:, 0]
        from .io.channels import resolve_channel

        found = resolve_channel(value.columns, channel)  # any spelling; UnknownNameError suggests names
        if len(found) != 1:
            raise ArkitValueError(f"channel {channel!r} names {len(found)} columns of {name} "
                                  f"({[str(c) for c in found]}); pass one of them")
        return value[found[0]]
    raise ArkitTypeError(f"{name} must be a Series or DataFrame, got {type(value).__name__}")


def _from_gap_prediction(gp, truth, channel):
    """(truth, prediction, variance, mask) of one channel of a GapPrediction."""
    values = _one_channel(gp.values, channel, "the GapPrediction")
    channel = values.name if channel is None else channel
    mask = _one_channel(gp.mask, channel, "the GapPrediction")
    variance = _one_channel(gp.variance, channel, "the GapPrediction")
    if truth is None:
        truth = values.where(~mask.astype(bool))  # what was observed
        truth.name = values.name
    else:
        truth = _one_channel(truth, channel, "truth")
    return truth, values, variance, mask


def plot_gap_forecast(truth, prediction=None, variance=None, mask=None, ax=None, *, channel=None,
                      label: str = "AR-Kalman prediction", alpha: float = 0.05, units: str = "degrees",
                      context: float | None = None):
    """A prediction through occlusion gaps: the truth, the prediction with its band, the gaps shaded.

    Call it with a :class:`arkit.GapPrediction` (``plot_gap_forecast(gp, channel=...)``, and
    optionally the true values as the second argument, ``plot_gap_forecast(gp, walk, channel=...)``),
    or with the four series of one channel.

    Parameters
    ----------
    truth : Series or GapPrediction
        The true angles (known everywhere in an evaluation; NaN where unknown), or the result of
        :func:`arkit.predict_gaps`.
    prediction, variance, mask : Series
        As in :class:`arkit.GapPrediction` for one channel. With a GapPrediction first,
        ``prediction`` may hold the true values (a Series, or a DataFrame with ``channel``).
    channel : column label, optional
        The channel to draw from a multi-channel GapPrediction.
    context : float, optional
        Zoom on the gaps: show them with this much time (seconds on a time index, else frames)
        before the first and after the last, with the y range of what is shown.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np, pandas as pd
    >>> t = pd.Series(np.sin(np.arange(100) / 8))
    >>> m = pd.Series(np.arange(100) >= 60) & pd.Series(np.arange(100) < 80)
    >>> ax = plot_gap_forecast(t, t.where(~m, 0.0), m * 0.01, m)
    >>> [l.get_label() for l in ax.lines]
    ['truth', 'AR-Kalman prediction']
    >>> from arkit import ARModel, predict_gaps
    >>> y = pd.Series(ARModel([1.5, -0.7], 1.0).simulate(100, seed=1))
    >>> ax = plot_gap_forecast(predict_gaps(y.where(~m), method="burg"), y, context=10)
    >>> [float(v) for v in ax.get_xlim()]
    [50.0, 89.0]
    """
    from ._validate import _numeric_array

    if _is_gap_prediction(truth):
        truth, prediction, variance, mask = _from_gap_prediction(truth, prediction, channel)
    elif prediction is None or variance is None or mask is None:
        raise ArkitTypeError("pass a GapPrediction, or truth, prediction, variance and mask of one channel")
    if not isinstance(truth, pd.Series):
        raise ArkitTypeError(f"truth must be a Series (one channel on its time index), got {type(truth).__name__}")
    alpha = check_probability(alpha, "alpha")
    n = len(truth)
    arrays = {}
    for name, value in (("truth", truth), ("prediction", prediction), ("variance", variance), ("mask", mask)):
        arr = _numeric_array(value, name)
        if arr.shape != (n,):
            raise ShapeError(f"{name} must have the {n} entries of truth, got shape {arr.shape}")
        arrays[name] = arr
    m = arrays["mask"].astype(bool)
    if np.any(arrays["variance"][m] < 0) or not np.all(np.isfinite(arrays["variance"][m])):
        raise ArkitValueError("variance must be finite and non-negative where mask is True")
    if context is not None:
        context = check_positive(context, "context")
    ax = _axes(ax)
    x, xlabel = _seconds(truth.index)
    ax.plot(x, arrays["truth"], color="k", lw=1.3, label="truth")
    pred = np.where(m, arrays["prediction"], np.nan)
    sd = np.sqrt(np.where(m, arrays["variance"], 0.0))
    z = two_sided_z(alpha)
    line, = ax.plot(x, pred, lw=2, label=label)
    ax.fill_between(x, pred - z * sd, pred + z * sd, where=m, color=line.get_color(), alpha=0.2,
                    label=f"{100 * (1 - alpha):.0f}% band")
    d = np.diff(np.r_[0, m.astype(int), 0])
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    for k, (s, e) in enumerate(zip(starts, ends)):
        ax.axvspan(x[s], x[e - 1], color="0.85", zorder=0, label="occluded" if k == 0 else None)
    if context is not None and starts.size:
        lo, hi = x[starts[0]] - context, x[ends[-1] - 1] + context
        ax.set_xlim(max(lo, x[0]), min(hi, x[-1]))
        shown = (x >= lo) & (x <= hi)
        ys = np.r_[arrays["truth"][shown], (pred - z * sd)[shown & m], (pred + z * sd)[shown & m]]
        ys = ys[np.isfinite(ys)]
        if ys.size:
            pad = 0.08 * (ys.max() - ys.min()) + 1e-9
            ax.set_ylim(ys.min() - pad, ys.max() + pad)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"angle ({units})")
    name = getattr(truth, "name", None)
    ax.set_title(f"Prediction through occlusion{': ' + str(name) if name is not None else ''}")
    ax.legend(fontsize=8)
    return ax


def _predicted_segments(body, predicted) -> set[str]:
    """Segment names from a list of names, or from a status row: every segment with a DOF that is not
    ``"tracked"`` (predicted, lost or unobservable)."""
    if predicted is None:
        return set()
    if isinstance(predicted, pd.Series):
        return {key[0] if isinstance(key, tuple) else str(key).split("/")[0]
                for key, value in predicted.items() if value != "tracked"} & set(body.segments)
    return set(predicted)


def _ellipse_polygon(row, n: int = 48) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    a = np.radians(row.angle)
    e1, e2 = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    return (np.array([row.u, row.v]) + np.outer(row.major * np.cos(t), e1)
            + np.outer(row.minor * np.sin(t), e2))


def plot_overlay(frame_image, body, camera, pose, ax=None, *, predicted=None, segments=None,
                 title: str | None = None):
    """The tracker's overlay: the body model drawn over a video frame, axes in pixels.

    The frame is shown as it is (greyscale, or BGR as OpenCV reads it); over it,
    each segment's outline (the exact image of its ellipsoids,
    :meth:`arkit.tracking.Body.outlines`, the same outlines as the tracker's
    overlay frames) as a closed line, green where the segment is tracked and red
    where it is predicted; the bones (parent to child joint) as thin lines and the
    joints as dots.

    Parameters
    ----------
    frame_image : (H, W) or (H, W, 3) uint8 array
        The video frame (greyscale, or BGR).
    body : arkit.tracking.Body
        The body model.
    camera : arkit.tracking.Camera
        The camera the frame was taken with.
    pose : Series or array
        The pose to draw (every channel of the body), e.g. a row of
        :func:`arkit.tracking.full_poses`.
    predicted : list of str or Series, optional
        The segments to draw in red: their names, or a row of ``TrackResult.status``
        (segments whose joint has a DOF that is not ``"tracked"``).
    segments : list of str, optional
        Draw only these segments' outlines (default all).
    title : str, optional
        The axes title (default "Model over the frame").

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from arkit.tracking import Body, Camera
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> ax = plot_overlay(np.zeros((120, 160), np.uint8), body, cam, body.rest_pose(), predicted=["RightLeg"])
    >>> [c.get_label() for c in ax.collections]
    ['segments (tracked)', 'segments (predicted)', 'bones', 'joints']
    """
    from matplotlib.collections import LineCollection

    ax = _axes(ax)
    image = np.asarray(frame_image)
    if image.ndim == 3 and image.shape[2] == 3:
        ax.imshow(image[..., ::-1], interpolation="nearest")
    elif image.ndim == 2:
        ax.imshow(image, cmap="gray", vmin=0, vmax=255 if image.dtype == np.uint8 else None,
                  interpolation="nearest")
    else:
        from .errors import ShapeError

        raise ShapeError(f"frame_image must be (H, W) greyscale or (H, W, 3) BGR, got shape {image.shape}")
    h, w = image.shape[:2]
    hidden = _predicted_segments(body, predicted)
    table = body.outlines(pose, camera, segments=segments)
    for state, color, rows in (("tracked", "lime", table[~table["segment"].isin(hidden)]),
                               ("predicted", "red", table[table["segment"].isin(hidden)])):
        if len(rows):
            ax.add_collection(LineCollection([_ellipse_polygon(r) for r in rows.itertuples()], colors=color,
                                             linewidths=1.2, label=f"segments ({state})"))
    joints = body.joint_positions(pose)
    uv = pd.DataFrame(camera.project(joints.to_numpy()), index=joints.index, columns=["u", "v"])
    bones = [uv.loc[[a, b]].to_numpy() for a, b in body.bones]
    bones = [b for b in bones if np.isfinite(b).all() and np.ptp(b, axis=0).max() > 0]
    ax.add_collection(LineCollection(bones, colors="yellow", linewidths=0.8, alpha=0.9, label="bones"))
    ok = np.isfinite(uv.to_numpy()).all(axis=1)
    ax.scatter(uv["u"][ok], uv["v"][ok], s=9, c="yellow", edgecolors="black", linewidths=0.4, zorder=3,
               label="joints")
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_xlabel("u (pixels)")
    ax.set_ylabel("v (pixels)")
    ax.set_title(title if title is not None else "Model over the frame")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.8)
    return ax
