"""``arkit demo``: the main job on the bundled CMU walk.

1. load a real CMU walk (bundled, 120 fps);
2. hide the right arm for 0.5 s at several places;
3. compare Levinson, least squares and PARCOR by AIC for each hidden channel;
4. predict through the gaps with the Kalman filter, univariate and with vector AR;
5. print the errors next to zero and constant velocity;
6. write figures and a Markdown report to ``--out``.
"""

from __future__ import annotations

import argparse
import shutil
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


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo", help="run the main job on the bundled CMU walk",
        description="Hide the right arm of a real CMU walk for 0.5 s at three places, compare Levinson, "
                    "least squares and Burg by AIC, predict through the gaps with the Kalman filter "
                    "(univariate and vector AR), compare with zero and constant velocity, and write "
                    "figures and a report.",
        epilog="example: arkit demo --out arkit-demo --force")
    p.add_argument("--out", default="arkit-demo", help="output folder (default ./arkit-demo/)")
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.set_defaults(run=run)


class _Steps:
    def __init__(self):
        self.t0 = time.perf_counter()

    def __call__(self, k: int, text: str) -> None:
        print(f"[{k}/6 {time.perf_counter() - self.t0:5.1f}s] {text}", flush=True)


def _baseline(truth: pd.DataFrame, mask: pd.DataFrame, rule: str) -> pd.DataFrame:
    """Zero or constant velocity from the last two observed frames before each gap."""
    values, m = truth.to_numpy(dtype=float).copy(), mask.to_numpy()
    for j in range(values.shape[1]):
        d = np.diff(np.r_[0, m[:, j].astype(int), 0])
        for s, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
            last, prev = values[s - 1, j], values[s - 2, j]
            velocity = last - prev if rule == "constant" else 0.0
            values[s:e, j] = last + np.arange(1, e - s + 1) * velocity
    return pd.DataFrame(values, index=truth.index, columns=truth.columns)


def _rmse(pred: pd.DataFrame, truth: pd.DataFrame, mask: pd.DataFrame) -> float:
    err = (pred - truth).to_numpy()[mask.to_numpy()]
    return float(np.sqrt(np.mean(err**2)))


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from .._files import prepare_out_dir

    existed = Path(args.out).exists()
    out = prepare_out_dir(Path(args.out), force=args.force)
    staged: list[Path] = []
    try:
        return _run(args, out, staged)
    except BaseException:
        # a failed run leaves nothing behind: not its staged files, nor a folder it created
        for stage in staged:
            shutil.rmtree(stage, ignore_errors=True)
        if not existed and out.is_dir() and not any(out.iterdir()):
            out.rmdir()
        raise


def _run(args: argparse.Namespace, out: Path, staged: list) -> int:
    """The job; files are written into a staged folder (listed in ``staged``), moved into ``out`` last."""
    import matplotlib.pyplot as plt

    from .. import datasets, plot
    from .._files import commit_dir, staged_dir
    from ..ar import select_order
    from ..gaps import predict_gaps, predict_gaps_var
    from ..io import unwrap_angles
    from ._common import flatten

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
    observed = truth.where(~mask)
    step(2, "gaps of 0.5 s at " + ", ".join(f"{s / rate:.1f}-{e / rate:.1f} s" for s, e in gaps))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = select_order(truth[hidden].iloc[: gaps[0][0]], methods=METHODS)
    chosen = pd.DataFrame({m: [table.attrs["selected"][(c, m)] for c in hidden] for m in METHODS}, index=hidden)
    chosen.index.name = "channel"
    best_aic = pd.DataFrame({m: [table[(c, m)].min() for c in hidden] for m in METHODS}, index=hidden)
    step(3, f"AIC over orders 0..{len(table) - 1} on the {gaps[0][0]} frames before the first gap; "
            "chosen orders:")
    print(chosen.to_string())

    preds, variances = {}, {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for m in METHODS:
            gp = predict_gaps(observed[hidden], method=m)
            preds[f"AR {m}"], variances[f"AR {m}"] = gp.values, gp.variance
        gp = predict_gaps_var(observed, method="burg", max_order=3)
        preds["VAR burg (visible joints)"] = gp.values[hidden]
        variances["VAR burg (visible joints)"] = gp.variance[hidden]
    hmask = mask[hidden]
    preds["zero velocity"] = _baseline(truth[hidden], hmask, "zero")
    preds["constant velocity"] = _baseline(truth[hidden], hmask, "constant")
    step(4, "predicted through the gaps: univariate AR-Kalman by each method, and a vector AR updated "
            "with the visible joints")

    rows = []
    for name, pred in preds.items():
        row = {"predictor": name, "all gaps": _rmse(pred, truth[hidden], hmask)}
        for s, e in gaps:
            part = slice(s, e)
            row[f"{s / rate:.1f} s"] = _rmse(pred.iloc[part], truth[hidden].iloc[part], hmask.iloc[part])
        if name in variances:
            sd = np.sqrt(variances[name].to_numpy()[hmask.to_numpy()])
            err = np.abs((pred - truth[hidden]).to_numpy()[hmask.to_numpy()])
            row["95% coverage"] = float(np.mean(err <= 1.96 * sd))
        rows.append(row)
    errors = pd.DataFrame(rows).set_index("predictor")
    step(5, "RMSE through the gaps (degrees):")
    print(errors.to_string(float_format=lambda v: f"{v:8.2f}"))

    stage = staged_dir(out)
    staged.append(stage)
    figs = []
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    ch0 = hidden[int(np.argmax(truth[hidden].std().to_numpy()))]
    one = table[ch0].copy()
    one.attrs = {"criterion": "aic", "selected": {m: table.attrs["selected"][(ch0, m)] for m in METHODS}}
    plot.plot_criteria(one, ax=ax)
    ax.set_title(f"Order selection by AIC: {ch0}")
    fig.savefig(stage / "aic.png", dpi=110)
    figs.append(("aic.png", f"AIC against order for {ch0}, the three estimators"))
    plt.close(fig)
    for ch in hidden[:3]:
        fig, ax = plt.subplots(figsize=(8, 3.8), layout="constrained")
        plot.plot_gap_forecast(truth[ch], preds["AR burg"][ch], variances["AR burg"][ch], hmask[ch], ax=ax,
                               label="AR burg (Kalman)")
        ax.plot(truth.index.total_seconds(), preds["VAR burg (visible joints)"][ch].where(hmask[ch]),
                lw=1.5, ls="--", label="VAR with visible joints")
        ax.plot(truth.index.total_seconds(), preds["constant velocity"][ch].where(hmask[ch]), lw=1, ls=":",
                color="tab:red", label="constant velocity")
        ax.set_ylim(*_limits(truth[ch]))
        ax.legend(fontsize=8, ncol=3)
        name = ch.replace("/", "_") + ".png"
        fig.savefig(stage / name, dpi=110)
        figs.append((name, f"prediction through the gaps, {ch}"))
        plt.close(fig)
    (stage / "report.md").write_text(_report(walk, hidden, gaps, rate, chosen, best_aic, errors, figs))
    errors.to_csv(stage / "errors.csv")
    table.to_csv(stage / "aic_table.csv")
    commit_dir(stage, out)
    step(6, f"wrote {out}/report.md, {len(figs)} figures and the tables as CSV")
    return 0


def _limits(series: pd.Series) -> tuple[float, float]:
    lo, hi = float(series.min()), float(series.max())
    pad = 0.6 * (hi - lo) + 1.0
    return lo - pad, hi + pad


def _report(walk, hidden, gaps, rate, chosen, best_aic, errors, figs) -> str:
    ar_best = errors.loc[[f"AR {m}" for m in METHODS], "all gaps"].idxmin()
    lines = [
        "# arkit demo: predicting a hidden arm through occlusion", "",
        f"Data: CMU motion capture, subject 2 trial 1 (walk), {len(walk)} frames at {rate:g} fps "
        "(bundled with arkit; CMU Graphics Lab Motion Capture Database).", "",
        f"The right arm ({', '.join(hidden)}) is hidden for 0.5 s at "
        + ", ".join(f"{s / rate:.1f} s" for s, _ in gaps) + "; the rest of the body stays visible.", "",
        "## Order selection (AIC, on the frames before the first gap)", "",
        "Chosen orders:", "", chosen.to_markdown() if _has_tabulate() else "```\n" + chosen.to_string() + "\n```",
        "", "Minimum AIC (`n log v_k + 2k`):", "",
        "```\n" + best_aic.to_string(float_format=lambda v: f"{v:.1f}") + "\n```", "",
        "## Errors through the gaps (RMSE, degrees)", "",
        "```\n" + errors.to_string(float_format=lambda v: f"{v:.2f}") + "\n```", "",
        f"The best univariate AR-Kalman predictor here is **{ar_best}** "
        f"({errors.loc[ar_best, 'all gaps']:.2f} deg against {errors.loc['zero velocity', 'all gaps']:.2f} for zero "
        f"velocity and {errors.loc['constant velocity', 'all gaps']:.2f} for constant velocity). "
        "One short walk is an illustration, not an evaluation: see docs/evaluation.md for the pooled benchmark.",
        "", "## Figures", ""]
    lines += [f"![{text}]({name})" for name, text in figs]
    return "\n".join(lines) + "\n"


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True
