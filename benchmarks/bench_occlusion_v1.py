"""The acceptance protocol of issue 4: prediction through occlusion on real motion capture.

    python benchmarks/bench_occlusion_v1.py [--figures DIR] [--errors CSV]

Protocol v1, kept to reproduce the v1 section of docs/evaluation.md; protocol v2 (issue 15)
is benchmarks/bench_occlusion.py.

Protocol (fixed before any number was looked at, as the issue states it):

* data, read from the shared folder (``../shared/datasets/mocap`` next to the clone; files
  that are missing are skipped with a note): the CMU BVH walks ``02_01`` and ``131_01``, the
  CMU exponential-map ``walking_1..5`` and ``running_1..5`` (T-pose frame dropped), the Bandai
  Namco walks ``dataset-1_walk_normal_001`` and ``dataset-2_walk_normal_001`` (non-commercial:
  read in place, never copied);
* each unwrapped (:func:`arkit.unwrap_angles`), resampled to 30 fps
  (:func:`arkit.resample`), reduced to the limbs' rotation channels
  (:func:`arkit.evaluate.limb_frame`), channels that never move dropped;
* the right arm and the left leg occluded in turn; seed 2 s (60 frames); gaps 0.2, 0.5 and
  1 s (6, 15, 30 frames); a window every 15 frames;
* every predictor of :func:`arkit.evaluate.default_predictors` in the same run on the same
  windows, plus the best AR and the VAR with their raw (uncalibrated) Kalman variances,
  for the coverage before/after; ``history="seed"`` and ``history="all"``.

Prints, per history, the pooled RMSE (deg) with bootstrap 95% intervals, the end-of-gap
error and the 95% coverage, then the relative improvements at 0.5 s with paired bootstrap
intervals: the best univariate AR against zero and constant velocity, and the VAR updating
with the visible channel against the best univariate AR. A benchmark, not a test: it takes
a few minutes.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
import arkit  # noqa: E402
from arkit.evaluate import limb_frame, limb_groups, occlusion_benchmark  # noqa: E402
from arkit.evaluate.predictors import ARKalman, VARKalman, default_predictors  # noqa: E402

SHARED = REPO.parent / "shared" / "datasets" / "mocap"
FPS, SEED, GAPS, STEP = 30, 60, (6, 15, 30), 15
LIMBS = ("right arm", "left leg")
N_BOOT = 2000

SOURCES = (
    [("cmu_bvh", f"cmu_bvh/{name}.bvh") for name in ("02_01", "131_01")]
    + [("cmu_expmap walk", f"cmu_expmap/train/walking_{i}.txt") for i in range(1, 6)]
    + [("cmu_expmap run", f"cmu_expmap/train/running_{i}.txt") for i in range(1, 6)]
    + [("bandai walk", f"bandai_namco/dataset-{i}_walk_normal_001.bvh") for i in (1, 2)]
)

UNIVARIATE = ["AR levinson", "AR lsq", "AR burg", "AR levinson on velocity", "AR lsq on velocity",
              "AR burg on velocity"]


def load(relative: str) -> pd.DataFrame:
    path = SHARED / relative
    frame = (arkit.read_expmap(path, euler="ZYX", drop_tpose=True) if path.suffix == ".txt"
             else arkit.read_bvh(path))
    limbs = limb_frame(arkit.unwrap_angles(frame))
    if limbs.attrs["frame_rate"] != FPS:
        limbs = arkit.resample(limbs, FPS)
    return limbs[[c for c in limbs.columns if np.ptp(limbs[c].to_numpy()) > 1e-6]]


def load_all() -> tuple[list[str], list[pd.DataFrame], dict[str, str]]:
    names, frames, kinds = [], [], {}
    for kind, relative in SOURCES:
        if not (SHARED / relative).is_file():
            print(f"  skipped (not found): {SHARED / relative}")
            continue
        frame = load(relative)
        name = Path(relative).stem
        names.append(name)
        frames.append(frame)
        kinds[name] = kind
        fits = len(frame) >= SEED + min(GAPS)
        print(f"  {kind:16s} {name:26s} {len(frame):4d} frames at {FPS} fps ({len(frame) / FPS:4.1f} s)"
              + ("" if fits else f"  -> no window: shorter than seed + shortest gap ({SEED + min(GAPS)})"))
    return names, frames, kinds


def predictors() -> dict:
    preds = default_predictors()
    preds["AR burg, raw variance"] = ARKalman("burg", calibrate=False)
    preds["VAR updating, raw variance"] = VARKalman(update=True, calibrate=False)
    return preds


def paired_ratio(errors: pd.DataFrame, gap: int, a: str, b: str, n_boot: int = N_BOOT, seed: int = 1):
    """Pooled RMSE of ``a`` over that of ``b`` at one gap, with a paired bootstrap 95% interval
    (the same resampled windows for both)."""
    part = errors[errors["gap"] == gap]
    keys = ["sequence", "group", "window"]
    wide = part.pivot_table(index=keys, columns="predictor", values="mse")
    ma, mb = wide[a].to_numpy(), wide[b].to_numpy()
    draws = np.random.default_rng(seed).integers(0, len(wide), size=(n_boot, len(wide)))
    boot = np.sqrt(ma[draws].mean(axis=1) / mb[draws].mean(axis=1))
    return float(np.sqrt(ma.mean() / mb.mean())), *np.percentile(boot, [2.5, 97.5])


def table(summary: pd.DataFrame, order: list[str]) -> str:
    lines = []
    gaps = sorted(summary["gap"].unique())
    head = f"{'predictor':28s}" + "".join(f" | {f'{g / FPS:.1f} s RMSE [95% CI]':>22s}  end   cov" for g in gaps)
    lines += [head, "-" * len(head)]
    s = summary.set_index(["predictor", "gap"])
    for name in order:
        row = f"{name:28s}"
        for g in gaps:
            r = s.loc[(name, g)]
            cov = "   - " if np.isnan(r["coverage"]) else f"{100 * r['coverage']:4.1f}%"
            row += (f" | {r['rmse']:7.2f} [{r['rmse_lo']:6.2f}, {r['rmse_hi']:6.2f}]"
                    f" {r['end_error']:6.2f} {cov}")
        lines.append(row)
    return "\n".join(lines)


def report(history: str, res, kinds: dict[str, str]) -> dict:
    summary, errors = res.summary, res.errors
    windows = summary.groupby("gap")["windows"].first()
    print(f"\n=== history={history!r}: pooled over {', '.join(f'{w} windows at {g / FPS:.1f} s' for g, w in windows.items())}"
          " (both limbs) ===")
    order = list(dict.fromkeys(summary["predictor"]))
    print(table(summary, order))
    mid = 15
    s = summary[summary["gap"] == mid].set_index("predictor")
    best = min(UNIVARIATE, key=lambda p: s.loc[p, "rmse"])
    out = {"best": best}
    print(f"\nat {mid / FPS:.1f} s (RMSE ratio, paired bootstrap 95% CI; reduction = 1 - ratio):")
    for a, b, target in ((best, "zero velocity", 0.20), (best, "constant velocity", 0.40),
                         ("VAR updating", best, 0.20)):
        r, lo, hi = paired_ratio(errors, mid, a, b)
        met = "met" if 1 - r >= target else "NOT met"
        print(f"  {a:22s} vs {b:22s}: ratio {r:.3f} [{lo:.3f}, {hi:.3f}], reduction {100 * (1 - r):5.1f}%"
              f" (target >= {100 * target:.0f}%: {met})")
        out[(a, b)] = (r, lo, hi)
    cov = summary[summary["coverage"].notna()].pivot(index="predictor", columns="gap", values="coverage")
    print("\n95% interval coverage (target 90-98%):")
    print((100 * cov).round(1).rename(columns=lambda g: f"{g / FPS:.1f} s").to_string())
    errors = errors.assign(source=errors["sequence"].map(kinds))
    by = (errors[errors["predictor"].isin(["zero velocity", "constant velocity", best, "VAR updating"])]
          .groupby(["source", "group", "predictor", "gap"])["mse"].mean().pow(0.5).unstack("gap"))
    print("\nRMSE by source and limb (deg):")
    print(by.round(2).rename(columns=lambda g: f"{g / FPS:.1f} s").to_string())
    return out


def figures(results: dict, names, frames, kinds: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from arkit import plot

    folder.mkdir(parents=True, exist_ok=True)
    show = ["zero velocity", "constant velocity", "damped velocity", "AR burg", "AR burg on velocity",
            "VAR forecast", "VAR updating"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained", sharey=True)
    for ax, (history, res) in zip(axes, results.items()):
        plot.plot_error_horizon(res.summary, ax=ax, fps=FPS, predictors=show)
        ax.set_title(f"history = {history!r}")
        ax.set_ylabel("pooled RMSE (deg, log scale)")
    axes[0].set_yscale("log")  # the y axis is shared
    axes[0].set_ylim(4, 200)
    fig.savefig(folder / "occlusion_error_horizon.png", dpi=110)
    # the same, per source (history="all"), pooled over the windows of each source
    errors = results["all"].errors.assign(source=lambda e: e["sequence"].map(kinds))
    sources = list(dict.fromkeys(errors["source"]))
    fig, axes = plt.subplots(1, len(sources), figsize=(5 * len(sources), 4.2), layout="constrained", sharey=True)
    for ax, source in zip(np.atleast_1d(axes), sources):
        part = errors[errors["source"] == source]
        plot.plot_error_horizon(part, ax=ax, fps=FPS, predictors=["zero velocity", "AR burg", "VAR updating"])
        ax.set_title(f"{source}: {part['sequence'].nunique()} sequences, {part[part.gap == 15].groupby(['sequence', 'group', 'window']).ngroups} windows at 0.5 s", fontsize=10)
    fig.savefig(folder / "occlusion_by_source.png", dpi=110)
    # the window at frame 150 (fixed in advance, not picked) of a Bandai walk and of CMU 131_01,
    # the limb hidden for 1 s
    cases = [("dataset-2_walk_normal_001", "left leg", "l_knee/Yrotation", "Bandai walk"),
             ("131_01", "right arm", "r_elbow/Yrotation", "CMU 131_01")]
    cases = [c for c in cases if c[0] in names and c[2] in frames[names.index(c[0])].columns]
    if not cases:
        return
    fig, axes = plt.subplots(len(cases), 2, figsize=(12, 4 * len(cases)), layout="constrained", squeeze=False)
    s, gap = 150, 30
    for row, (name, limb, col, label) in zip(axes, cases):
        frame = frames[names.index(name)]
        hidden = limb_groups(list(frame.columns), (limb,))[limb]
        others = [c for c in frame.columns if c not in hidden]
        window = arkit.evaluate.Window(frame.iloc[:s], hidden, frame[others].iloc[s:s + gap], gap)
        span = slice(s - 60, s + gap + 15)
        truth = frame[col].iloc[span]
        mask = pd.Series(np.arange(len(truth)) >= 60, index=truth.index) & (np.arange(len(truth)) < 60 + gap)
        j = hidden.index(col)
        for ax, (what, pred) in zip(row, (("AR burg", ARKalman("burg")), ("VAR updating", VARKalman()))):
            mean, var = pred(window)
            m, v = truth.copy(), pd.Series(0.0, index=truth.index)
            m[mask], v[mask] = mean[:, j], var[:, j]
            plot.plot_gap_forecast(truth, m, v, mask, ax=ax, label=what)
            ax.set_title(f"{what}: {label}, {limb} hidden for {gap / FPS:.0f} s")
    fig.suptitle(f"history='all', the window starting at frame {s} (fixed in advance)")
    fig.savefig(folder / "occlusion_gap_forecast.png", dpi=110)
    plt.close("all")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--figures", type=Path, help="save the docs' figures (PNG) to this folder")
    parser.add_argument("--errors", type=Path, help="save the per-window errors of both histories (CSV)")
    args = parser.parse_args()
    print(f"shared data: {SHARED}")
    names, frames, kinds = load_all()
    if not frames:
        print("no shared data found; nothing to measure")
        return
    names, frames = zip(*[(n, f) for n, f in zip(names, frames) if len(f) >= SEED + min(GAPS)])
    names, frames = list(names), list(frames)
    columns = list(dict.fromkeys(c for f in frames for c in f.columns))
    groups = limb_groups(columns, LIMBS)
    results = {}
    for history in ("seed", "all"):
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = occlusion_benchmark(frames, groups, gaps=GAPS, seed_frames=SEED, history=history, step=STEP,
                                      predictors=predictors(), names=names, n_boot=N_BOOT, seed=0)
        results[history] = res
        report(history, res, kinds)
        print(f"(history={history!r}: {time.perf_counter() - t0:.0f} s)")
    if args.errors:
        pd.concat([r.errors.assign(history=h) for h, r in results.items()]).to_csv(args.errors, index=False)
    if args.figures:
        figures(results, names, frames, kinds, args.figures)


if __name__ == "__main__":
    main()
