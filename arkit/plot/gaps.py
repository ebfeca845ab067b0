"""Figures of prediction through gaps: error against gap length, and one gap forecast with its band."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._validate import check_positive, check_probability, two_sided_z
from ..errors import ArkitTypeError, ArkitValueError, ShapeError
from ._axes import _axes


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
        from ..io.channels import resolve_channel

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
    from .._validate import _numeric_array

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
