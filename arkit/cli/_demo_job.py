"""The job of ``arkit demo`` (see :mod:`arkit.cli.demo`): compute, print, and write the report and
figures into the staging folder that the command's output plan moves into place."""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

HIDDEN_JOINTS = ("RightArm", "RightForeArm")
VISIBLE = ("LeftArm/Xrotation", "LeftArm/Yrotation", "LeftArm/Zrotation", "RightUpLeg/Xrotation",
           "LeftUpLeg/Xrotation")
GAP_STARTS = (0.8, 1.5, 2.2)  # seconds
GAP_LENGTH = 0.5              # seconds
METHODS = ("levinson", "lsq", "burg")
#: the joint predictor's row, and its name when the history is too short for the VAR (it falls back)
VAR_ROW = "VAR burg (visible joints)"
VAR_FALLBACK_ROW = "VAR burg -> own AR (history too short)"
#: coverage of the nominal 95% intervals below this is reported as poor
POOR_COVERAGE = 0.8


class _Steps:
    def __init__(self):
        self.t0 = time.perf_counter()

    def __call__(self, k: int, text: str) -> None:
        print(f"[{k}/6 {time.perf_counter() - self.t0:5.1f}s] {text}", flush=True)


def run_job(stage: Path, out: Path) -> None:
    """The job; every file goes into ``stage``, which the output plan moves to ``out`` at the end."""
    from .. import datasets
    from ..io import unwrap_angles
    from ._common import flatten, group_warnings

    step = _Steps()
    walk = flatten(unwrap_angles(datasets.load("cmu_02_01")))
    rate = walk.attrs["frame_rate"]
    hidden = [c for c in walk.columns if c.split("/")[0] in HIDDEN_JOINTS and "rotation" in c]
    step(1, f"CMU 02_01 walk: {len(walk)} frames at {rate:g} fps; hiding {len(hidden)} right-arm channels")

    truth = walk[hidden + list(VISIBLE)]
    mask = pd.DataFrame(False, index=truth.index, columns=truth.columns)
    n_gap = int(round(GAP_LENGTH * rate))
    gaps = [(int(round(t * rate)), int(round(t * rate)) + n_gap) for t in GAP_STARTS]
    for s, e in gaps:
        mask.iloc[s:e, : len(hidden)] = True
    step(2, "gaps of 0.5 s at " + ", ".join(f"{s / rate:.1f}-{e / rate:.1f} s" for s, e in gaps))

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        table, chosen, flagged = _orders(truth[hidden].iloc[: gaps[0][0]])
        max_order = len(table) - 1
        step(3, f"AIC over orders 0..{max_order} on the {gaps[0][0]} frames before the first gap; "
                "each estimator's chosen order" + (" (* = at the search maximum)" if flagged else "") + ":")
        print(_flag(chosen, max_order).to_string())
        preds, variances = _predict(truth.where(~mask), truth[hidden], mask[hidden])
        step(4, "predicted through the gaps: univariate AR-Kalman by each method, and a vector AR updated "
                "with the visible joints")
    errors = _errors(preds, variances, truth[hidden], mask[hidden], gaps, rate)
    step(5, "RMSE through the gaps (degrees) and the coverage of the 95% intervals:")
    print(_show(errors))
    notes = _notes(errors, chosen, max_order, gaps[0][0], rate)
    grouped = group_warnings(caught)
    for kind, count, message in grouped:
        print(f"library warning: {kind} x{count}, e.g.: {message}")
    for note in notes:
        print(f"note: {note}")

    figs = _figures(stage, table, truth[hidden], mask[hidden], preds, variances, chosen)
    (stage / "report.md").write_text(_report(walk, hidden, gaps, rate, _flag(chosen, max_order), errors, figs,
                                             grouped, notes))
    errors.to_csv(stage / "errors.csv")
    _long_aic(table).to_csv(stage / "aic_table.csv", index=False)
    step(6, f"wrote {out}/report.md, {len(figs)} figures and the tables as CSV")


def _orders(history: pd.DataFrame):
    from ..ar import select_order

    table = select_order(history, methods=METHODS)
    chosen = pd.DataFrame({m: [table.attrs["selected"][(c, m)] for c in history.columns] for m in METHODS},
                          index=history.columns)
    chosen.index.name = "channel"
    return table, chosen, bool((chosen == len(table) - 1).to_numpy().any())


def _flag(chosen: pd.DataFrame, max_order: int) -> pd.DataFrame:
    """The chosen orders as text, with ``*`` on those at the top of the search."""
    return chosen.map(lambda p: f"{p}*" if p == max_order else str(p))


def _predict(observed: pd.DataFrame, truth: pd.DataFrame, hmask: pd.DataFrame):
    from ..errors import ShortHistoryWarning
    from ..gaps import predict_gaps, predict_gaps_var
    from ._common import baseline_fill

    hidden = list(truth.columns)
    preds, variances = {}, {}
    for m in METHODS:
        gp = predict_gaps(observed[hidden], method=m)
        preds[f"AR {m}"], variances[f"AR {m}"] = gp.values, gp.variance
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gp = predict_gaps_var(observed, method="burg", max_order=3)
    for w in caught:  # passed on to the demo's grouped report of library warnings
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    row = VAR_FALLBACK_ROW if any(issubclass(w.category, ShortHistoryWarning) for w in caught) else VAR_ROW
    preds[row], variances[row] = gp.values[hidden], gp.variance[hidden]
    preds["zero velocity"] = baseline_fill(truth, hmask, "zero")
    preds["constant velocity"] = baseline_fill(truth, hmask, "constant")
    return preds, variances


def _errors(preds, variances, truth, hmask, gaps, rate) -> pd.DataFrame:
    from ._common import rmse

    rows = []
    for name, pred in preds.items():
        row = {"predictor": name, "all gaps": rmse(pred, truth, hmask)}
        for s, e in gaps:
            part = slice(s, e)
            row[f"{s / rate:.1f} s"] = rmse(pred.iloc[part], truth.iloc[part], hmask.iloc[part])
        row["95% coverage"] = np.nan  # the baselines give no interval
        if name in variances:
            sd = np.sqrt(variances[name].to_numpy()[hmask.to_numpy()])
            err = np.abs((pred - truth).to_numpy()[hmask.to_numpy()])
            row["95% coverage"] = float(np.mean(err <= 1.96 * sd))
        rows.append(row)
    return pd.DataFrame(rows).set_index("predictor")


def _show(errors: pd.DataFrame, width: int = 8) -> str:
    """The error table as text: 'n/a' where a predictor has no interval, not NaN."""
    text = errors.map(lambda v: "n/a" if pd.isna(v) else f"{v:.2f}")
    return text.to_string(col_space=width)


def _notes(errors, chosen, max_order: int, history: int, rate: float) -> list[str]:
    """What a reader should not miss: poor coverage, orders at the search maximum, a short history."""
    from ._common import HISTORY_PER_ORDER

    notes = []
    for name, cov in errors["95% coverage"].dropna().items():
        if cov < POOR_COVERAGE:
            notes.append(f"the 95% intervals of {name} cover only {cov:.0%} of the hidden frames: "
                         "they are too narrow here, do not read them as 95%")
    at_max = [f"{c} ({m})" for c in chosen.index for m in chosen.columns if chosen.loc[c, m] == max_order]
    if at_max:
        notes.append(f"{len(at_max)} order(s) were chosen at the search maximum p = {max_order}: "
                     f"{', '.join(at_max)}; AIC may still fall beyond it, so these are lower bounds")
    top = int(chosen.to_numpy().max())
    if history < HISTORY_PER_ORDER * max(top, 1):
        notes.append(f"the orders were chosen on {history} frames ({history / rate:.2f} s) before the first "
                     f"gap, fewer than {HISTORY_PER_ORDER} per coefficient of the largest order ({top}): "
                     "the order choice is uncertain on so short a history")
    return notes


def _long_aic(table: pd.DataFrame) -> pd.DataFrame:
    """The AIC table in long form: channel, method, order, aic."""
    long = table.stack(list(range(table.columns.nlevels)), future_stack=True).rename("aic").reset_index()
    long.columns = ["order", "channel", "method", "aic"]
    return long[["channel", "method", "order", "aic"]]


def _figures(stage: Path, table, truth, hmask, preds, variances, chosen) -> list[tuple[str, str]]:
    import matplotlib.pyplot as plt

    from .. import plot

    hidden = list(truth.columns)
    figs = []
    ch0 = hidden[int(np.argmax(truth.std().to_numpy()))]
    one = table[ch0].copy()
    one.attrs = {"criterion": "aic", "selected": {m: int(chosen.loc[ch0, m]) for m in METHODS}}
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    plot.plot_criteria(one, ax=ax)
    ax.set_title(f"Order selection by AIC: {ch0}\n(each curve relative to its own minimum)", fontsize=10)
    fig.savefig(stage / "aic.png", dpi=110)
    plt.close(fig)
    figs.append(("aic.png", f"AIC against order for {ch0}, each estimator relative to its own minimum"))

    cols = 2
    rows = -(-len(hidden) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(12, 2.9 * rows), layout="constrained", squeeze=False,
                             sharex=True)
    x = truth.index.total_seconds()
    for k, (ax, ch) in enumerate(zip(axes.flat, hidden)):
        plot.plot_gap_forecast(truth[ch], preds["AR burg"][ch], variances["AR burg"][ch], hmask[ch], ax=ax,
                               label="AR burg (Kalman)")
        var_row = VAR_ROW if VAR_ROW in preds else VAR_FALLBACK_ROW
        ax.plot(x, preds[var_row][ch].where(hmask[ch]), lw=1.5, ls="--", color="tab:purple", label=var_row)
        ax.plot(x, preds["constant velocity"][ch].where(hmask[ch]), lw=1, ls=":", color="tab:red",
                label="constant velocity")
        ax.set_ylim(*_limits(truth[ch]))
        ax.set_title(ch, fontsize=10)
        ax.legend().remove()
        if k < len(hidden) - cols:
            ax.set_xlabel("")
    for ax in list(axes.flat)[len(hidden):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncol=len(labels), fontsize=9)
    fig.savefig(stage / "gaps.png", dpi=100)
    plt.close(fig)
    figs.append(("gaps.png", f"prediction through the gaps, all {len(hidden)} hidden channels"))
    return figs


def _limits(series: pd.Series) -> tuple[float, float]:
    lo, hi = float(series.min()), float(series.max())
    pad = 0.35 * (hi - lo) + 1.0
    return lo - pad, hi + pad


def _report(walk, hidden, gaps, rate, chosen, errors, figs, grouped, notes) -> str:
    ar_best = errors.loc[[f"AR {m}" for m in METHODS], "all gaps"].idxmin()
    lines = [
        "# arkit demo: predicting a hidden arm through occlusion", "",
        f"Data: CMU motion capture, subject 2 trial 1 (walk), {len(walk)} frames at {rate:g} fps "
        "(bundled with arkit; CMU Graphics Lab Motion Capture Database).", "",
        f"The right arm ({', '.join(hidden)}) is hidden for 0.5 s at "
        + ", ".join(f"{s / rate:.1f} s" for s, _ in gaps) + "; the rest of the body stays visible.", "",
        "## Order selection (AIC, on the frames before the first gap)", "",
        "The order each estimator chose by its own AIC (`*`: at the top of the search, so a lower bound). "
        "The AIC values of different estimators are not compared: each estimator's innovation "
        "variance is its own kind of estimate, so their AICs are on different scales (see "
        "docs/conventions.md). The estimators are compared below by their errors through the gaps.", "",
        "```\n" + chosen.to_string() + "\n```", "",
        "## Errors through the gaps (RMSE, degrees)", "",
        "`95% coverage` is the share of hidden frames inside the 95% interval (n/a: the baselines "
        "give no interval).", "",
        "```\n" + _show(errors) + "\n```", "",
        f"The best univariate AR-Kalman predictor here is **{ar_best}** "
        f"({errors.loc[ar_best, 'all gaps']:.2f} deg against {errors.loc['zero velocity', 'all gaps']:.2f} for zero "
        f"velocity and {errors.loc['constant velocity', 'all gaps']:.2f} for constant velocity). "
        "One short walk is an illustration, not an evaluation: see docs/evaluation.md for the pooled benchmark.",
        ""]
    if notes or grouped:
        lines += ["## Warnings", ""]
        lines += [f"- {note}" for note in notes]
        lines += [f"- the library warned {count} time(s) with `{kind}`, e.g.: {message}"
                  for kind, count, message in grouped]
        lines.append("")
    lines += ["## Figures", ""]
    lines += [f"![{text}]({name})" for name, text in figs]
    return "\n".join(lines) + "\n"
