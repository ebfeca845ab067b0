"""Occlusion protocol v2 (issue 15): causal prediction and offline filling on every activity.

    python benchmarks/bench_occlusion.py [--jobs 2] [--errors CSV] [--causal-all] [--skip-causal|--skip-offline]

The protocol is :data:`arkit.evaluate.PROTOCOL_V2`, fixed in code before any of its results
was looked at: 36 sequences of the shared motion-capture folder (``../shared/datasets/mocap``
beside the repository; missing files are skipped and said so) in nine activity groups, each
prepared the same way (limbs, unwrapped, 30 fps), seed 2 s, gaps 0.2 / 0.5 / 1.0 s, the right
arm and the left leg hidden in turn, a window every 30 frames (1 s, chosen so that the whole run
takes about 15 minutes on 2 cores).

* **causal** (``history="seed"`` and ``"all"``): zero and constant velocity, the history-calibrated
  ``ARKalman("burg")``, ``VARKalman()`` and the joint stack (``--causal-all``: every predictor of
  ``default_predictors()``), and the plain ``ARKalman("burg")`` ("AR burg, plain", the cost
  reference); then issue 15's causal acceptance lines: the best joint predictor over the best
  univariate AR and the best arkit predictor over zero velocity at 0.5 s, the coverage range of the
  model-based defaults, and the default joint predictor's time per window over the plain AR's;
* **offline** (``mode="offline"``, ``history="all"``: the filler sees every frame before and
  after the gap): the practitioners' fillers (linear, cubic spline, PCHIP, Akima, Pose2Sim's
  Butterworth-filtered spline, the donor pattern fill) and arkit's: ``predict_gaps(causal=False)``
  ("AR smoother"), the velocity VARs alone ("VAR smoother") and the default
  ``predict_gaps_var(causal=False)``, every candidate stacked by pseudo-gaps ("stacked smoother"),
  on the same windows.

Prints pooled RMSE (deg) with bootstrap 95% intervals, the end-of-gap error, the 95% coverage and
the cost per window; per activity group the RMSE of each predictor; and ratios with *paired*
bootstrap 95% intervals (the same resampled windows for both): for offline, arkit's default (the
stacked smoother, named before any result: never the per-cell best of arkit's fillers) over the
best practitioners' filler of each cell (chosen on the full sample of the cell, then held fixed in
the bootstrap) at each gap, pooled, per activity group with at least 20 windows, and on the
sequences with Euler flips. ``--activities`` restricts a development run to some groups.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # one BLAS thread per process:
    os.environ.setdefault(_var, "1")  # with more, the 2 workers' threads spin against each other

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from multiprocessing import get_context  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
from arkit.errors import ArkitWarning  # noqa: E402
from arkit.evaluate import PROTOCOL_V2, load_protocol, occlusion_benchmark  # noqa: E402
from arkit.evaluate.fillers import offline_fillers  # noqa: E402
from arkit.evaluate.predictors import ARKalman, default_predictors  # noqa: E402
from arkit.gaps.flips import detect_flips  # noqa: E402

SHARED = REPO.parent / "shared" / "datasets" / "mocap"
P = PROTOCOL_V2
CAUSAL = ("zero velocity", "constant velocity", "AR burg", "VAR updating", "joint stacked")
#: the cost reference of the acceptance (``ARKalman("burg")`` as the paper has it: no history
#: calibration) and a univariate AR like the others; measured in every causal run
PLAIN_AR = "AR burg, plain"
JOINT = ("VAR forecast", "VAR updating", "joint stacked")
DEFAULT_JOINT = "joint stacked"
BASELINES = ("zero velocity", "constant velocity", "damped velocity")
PRACTITIONERS = ("linear", "cubic spline", "PCHIP", "Akima", "Butterworth spline", "pattern fill")
ARKIT_OFFLINE = ("AR smoother", "VAR smoother", "stacked smoother")
#: arkit's offline default, named before any result was looked at: the acceptance ratio is this
#: filler's, never the per-cell best of arkit's fillers (which would pick the winner after looking)
ARKIT_DEFAULT = "stacked smoother"
KEYS = ["sequence", "group", "window"]


def causal_predictors(everything: bool, only=None) -> dict:
    preds = {**default_predictors(), PLAIN_AR: ARKalman("burg")}
    chosen = preds if everything else {k: preds[k] for k in CAUSAL + (PLAIN_AR,) if k in preds}
    return {k: p for k, p in chosen.items() if not only or k in only}


def offline_predictors(only=None) -> dict:
    fill = offline_fillers(P.fps)
    return {k: fill[k] for k in PRACTITIONERS + ARKIT_OFFLINE if not only or k in only}


def _task(args):
    name, frame, groups, mode, history, everything, only = args
    preds = causal_predictors(everything, only) if mode == "causal" else offline_predictors(only)
    with warnings.catch_warnings():  # arkit's own notes on fits and fills (the benchmark scores them);
        warnings.filterwarnings("ignore", category=ArkitWarning)  # anything else is shown
        res = occlusion_benchmark([frame], groups, gaps=P.gaps, seed_frames=P.seed_frames, history=history,
                                  step=P.step, predictors=preds, names=[name], n_boot=1, seed=0, mode=mode)
    return res.errors.assign(mode=mode, history=history)


def run(data, mode: str, history: str, jobs: int, everything: bool, only=None) -> pd.DataFrame:
    tasks = []
    for name, frame in zip(data.names, data.frames):
        for limb, cols in data.groups.items():
            if any(c in frame.columns for c in cols):
                tasks.append((name, frame, {limb: cols}, mode, history, everything, only))
    tasks.sort(key=lambda t: -len(t[1]))  # longest first, so the pool ends together
    if jobs <= 1:
        parts = [_task(t) for t in tasks]
    else:
        with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as pool:
            parts = list(pool.map(_task, tasks))
    errors = pd.concat(parts, ignore_index=True)
    return errors.assign(activity=errors["sequence"].map(data.activity))


def pooled(errors: pd.DataFrame, order, rng_seed: int = 0) -> pd.DataFrame:
    rows = []
    rng = np.random.default_rng(rng_seed)
    for gap, block in errors.groupby("gap"):
        wide = block.pivot_table(index=KEYS, columns="predictor", values="mse")
        draws = rng.integers(0, len(wide), size=(P.n_boot, len(wide)))
        for name in order:
            if name not in wide:
                continue
            mse = wide[name].to_numpy()
            boot = np.sqrt(mse[draws].mean(axis=1))
            part = block[block["predictor"] == name]
            rows.append({"predictor": name, "gap": gap, "windows": len(wide), "rmse": np.sqrt(mse.mean()),
                         "lo": np.percentile(boot, 2.5), "hi": np.percentile(boot, 97.5),
                         "end": np.sqrt(np.mean(part["end_error"] ** 2)), "coverage": part["coverage"].mean(),
                         "ms": 1000 * part["seconds"].mean()})
    return pd.DataFrame(rows)


def print_pooled(table: pd.DataFrame, title: str) -> None:
    print(f"\n{title}")
    gaps = sorted(table["gap"].unique())
    head = f"{'predictor':22s}" + "".join(f" | {f'{g / P.fps:.1f} s RMSE [95% CI]':>23s}   end   cov" for g in gaps)
    print(head + " |  ms/window")
    print("-" * (len(head) + 13))
    s = table.set_index(["predictor", "gap"])
    for name in dict.fromkeys(table["predictor"]):
        row = f"{name:22s}"
        for g in gaps:
            r = s.loc[(name, g)]
            cov = "   -  " if np.isnan(r["coverage"]) else f"{100 * r['coverage']:5.1f}%"
            row += f" | {r['rmse']:7.2f} [{r['lo']:6.2f}, {r['hi']:6.2f}] {r['end']:6.2f} {cov}"
        print(row + f" | {s.loc[name]['ms'].mean():9.1f}")
    print("windows: " + ", ".join(f"{g / P.fps:.1f} s: {int(s.xs(g, level='gap')['windows'].iloc[0])}" for g in gaps))


def paired_ratio(errors: pd.DataFrame, a: str, b: str, seed: int = 1) -> tuple[float, float, float, int]:
    wide = errors.pivot_table(index=KEYS, columns="predictor", values="mse")[[a, b]].dropna()
    ma, mb = wide[a].to_numpy(), wide[b].to_numpy()
    draws = np.random.default_rng(seed).integers(0, len(wide), size=(P.n_boot, len(wide)))
    boot = np.sqrt(ma[draws].mean(axis=1) / mb[draws].mean(axis=1))
    return float(np.sqrt(ma.mean() / mb.mean())), *np.percentile(boot, [2.5, 97.5]), len(wide)


def best_of(errors: pd.DataFrame, names) -> str:
    rmse = errors[errors["predictor"].isin(names)].groupby("predictor")["mse"].mean()
    return str(rmse.idxmin())


def by_activity(errors: pd.DataFrame, names) -> None:
    part = errors[errors["predictor"].isin(names)]
    table = part.groupby(["activity", "predictor", "gap"])["mse"].mean().pow(0.5).unstack("gap")
    counts = part.groupby(["activity", "gap"])[KEYS].apply(lambda d: len(d.drop_duplicates())).unstack("gap")
    print("\nRMSE (deg) by activity group; windows per gap in brackets:")
    for activity in counts.index:
        n = "/".join(str(int(v)) for v in counts.loc[activity])
        print(f"  {activity} [{n}]")
        t = table.loc[activity].reindex([p for p in names if p in table.loc[activity].index])
        for pname, r in t.iterrows():
            print(f"    {pname:22s} " + "  ".join(f"{r[g]:7.2f}" for g in t.columns))


def offline_acceptance(errors: pd.DataFrame, flip_seqs: list[str]) -> None:
    print(f"\nOFFLINE ACCEPTANCE: arkit's default ({ARKIT_DEFAULT}) / the best practitioners' filler of each"
          " cell (paired bootstrap 95% CI), target <= 0.90 on every activity group with >= 20 windows")
    subsets = [("pooled", errors)] + [(a, errors[errors["activity"] == a]) for a in sorted(errors["activity"].unique())]
    if flip_seqs:
        subsets.append((f"Euler-flip sequences ({', '.join(flip_seqs)})", errors[errors["sequence"].isin(flip_seqs)]))
    for label, part in subsets:
        for gap in P.gaps:
            g = part[part["gap"] == gap]
            if g.empty:
                continue
            a, b = ARKIT_DEFAULT, best_of(g, PRACTITIONERS)
            r, lo, hi, n = paired_ratio(g, a, b)
            judged = n >= 20
            verdict = ("met" if r <= 0.9 else "NOT met") if judged else "fewer than 20 windows: not judged"
            print(f"  {label:24s} {gap / P.fps:.1f} s  {a:16s} / {b:18s} = {r:.3f} [{lo:.3f}, {hi:.3f}]  n={n:4d}  {verdict}")


def causal_ratios(errors: pd.DataFrame) -> None:
    mid = P.gaps[1]
    g = errors[errors["gap"] == mid]
    print(f"\nat {mid / P.fps:.1f} s, paired bootstrap 95% CI:")
    for a, b in (("AR burg", "zero velocity"), ("VAR updating", "AR burg")):
        if {a, b} <= set(g["predictor"]):
            r, lo, hi, n = paired_ratio(g, a, b)
            print(f"  {a:14s} / {b:14s} = {r:.3f} [{lo:.3f}, {hi:.3f}]  ({n} windows)")
    for activity in sorted(g["activity"].unique()):
        part = g[g["activity"] == activity]
        if {"AR burg", "zero velocity"} <= set(part["predictor"]):
            r, lo, hi, n = paired_ratio(part, "AR burg", "zero velocity")
            print(f"    {activity:12s} AR burg / zero velocity = {r:.3f} [{lo:.3f}, {hi:.3f}]  ({n} windows)")


def causal_acceptance(errors: pd.DataFrame, history: str) -> None:
    """Issue 15's causal targets at 0.5 s; the best of each family chosen on the full sample, then
    held fixed in the paired bootstrap."""
    g = errors[errors["gap"] == P.gaps[1]]
    names = set(g["predictor"])
    ars = [n for n in names if n.startswith("AR ")]
    joint = [n for n in JOINT if n in names]
    models = [n for n in names if n not in BASELINES]
    print(f"\nCAUSAL ACCEPTANCE, history={history!r}, at {P.gaps[1] / P.fps:.1f} s (paired bootstrap 95% CI):")
    if joint and ars:
        a, b = best_of(g, joint), best_of(g, ars)
        r, lo, hi, n = paired_ratio(g, a, b)
        ok = "met" if r <= 0.9 and hi < 1.0 else "NOT met"
        print(f"  best joint / best univariate AR: {a} / {b} = {r:.3f} [{lo:.3f}, {hi:.3f}]  n={n}  "
              f"(target <= 0.90, upper < 1.0): {ok}")
    if "zero velocity" in names and models:
        a = best_of(g, models)
        r, lo, hi, n = paired_ratio(g, a, "zero velocity")
        print(f"  best arkit / zero velocity: {a} / zero velocity = {r:.3f} [{lo:.3f}, {hi:.3f}]  n={n}  "
              f"(target <= 0.80): {'met' if r <= 0.8 else 'NOT met'}")
    cov = errors[errors["predictor"].isin(models)].groupby(["predictor", "gap"])["coverage"].mean().unstack("gap")
    bad = [(p, gap, c) for p, row in cov.iterrows() for gap, c in row.items() if not 0.90 <= c <= 0.98]
    defaults = [p for p in cov.index if p != PLAIN_AR]
    print(f"  95% coverage of the model-based defaults ({len(defaults)}), every gap: "
          f"{cov.loc[defaults].min().min():.3f} .. {cov.loc[defaults].max().max():.3f}  (target 0.90-0.98): "
          + ("met" if not [b for b in bad if b[0] != PLAIN_AR] else "NOT met: " + ", ".join(
              f"{p} {gap / P.fps:.1f} s {c:.3f}" for p, gap, c in bad if p != PLAIN_AR)))
    if {DEFAULT_JOINT, PLAIN_AR} <= names:
        sec = errors.drop_duplicates(KEYS + ["predictor"]).groupby("predictor")["seconds"].mean()
        ratio = sec[DEFAULT_JOINT] / sec[PLAIN_AR]
        print(f"  cost per window: {DEFAULT_JOINT} {1000 * sec[DEFAULT_JOINT]:.1f} ms / {PLAIN_AR} "
              f"{1000 * sec[PLAIN_AR]:.1f} ms = {ratio:.2f}x (target <= 3): {'met' if ratio <= 3 else 'NOT met'}")


def reused(errors: pd.DataFrame, path, mode: str, history: str, names) -> pd.DataFrame:
    """``errors`` with the rows of an earlier ``--errors`` CSV (``path``; None: unchanged) for the
    predictors of this mode and history that were not rerun, on the sequences ``names``."""
    if not path:
        return errors
    old = pd.read_csv(path)
    old = old[(old["mode"] == mode) & (old["history"] == history) & old["sequence"].isin(names)
              & ~old["predictor"].isin(errors["predictor"])]
    print(f"reused from {path} ({mode}, history={history!r}): {', '.join(dict.fromkeys(old['predictor'])) or 'nothing'}")
    return pd.concat([old[errors.columns], errors], ignore_index=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--errors", type=Path, help="save every per-window error (CSV)")
    parser.add_argument("--causal-all", action="store_true", help="every predictor of default_predictors()")
    parser.add_argument("--skip-causal", action="store_true", help="offline only")
    parser.add_argument("--fillers", nargs="+", help="only these offline fillers (the others from --reuse)")
    parser.add_argument("--predictors", nargs="+", help="only these causal predictors (the others from --reuse)")
    parser.add_argument("--reuse", type=Path, help="an --errors CSV of an earlier run: its rows of the fillers "
                        "and causal predictors not rerun are reused (the same code and windows for those)")
    parser.add_argument("--skip-offline", action="store_true", help="causal only")
    parser.add_argument("--activities", nargs="+", help="only these activity groups (development runs)")
    parser.add_argument("--shared", type=Path, default=SHARED, help=f"the mocap folder (default {SHARED})")
    args = parser.parse_args()
    t_start = time.perf_counter()
    print(f"protocol v{P.version}: {len(P.sequences)} sequences, {P.fps} fps, seed {P.seed_seconds:g} s, gaps "
          f"{'/'.join(f'{g:g}' for g in P.gap_seconds)} s, limbs {', '.join(P.limbs)}, a window every {P.step} frames")
    print(f"shared data: {args.shared}")
    data = load_protocol(P, root=args.shared)
    if args.activities:
        keep = [i for i, n in enumerate(data.names) if data.activity[n] in args.activities]
        data.names[:], data.frames[:] = [data.names[i] for i in keep], [data.frames[i] for i in keep]
        print(f"  development subset: {', '.join(args.activities)} ({len(keep)} sequences)")
    for note in data.notes:
        print("  " + note)
    for path, why in P.excluded:
        print(f"  excluded: {path}: {why}")
    if not data.frames:
        print("no shared data found; nothing to measure")
        return
    flip_seqs = [n for n, f in zip(data.names, data.frames) if detect_flips(f.to_numpy(), 90.0)]
    print(f"  {len(data.frames)} sequences measured; with Euler flips (steps >= 90 deg after unwrapping): "
          f"{', '.join(flip_seqs) or 'none'}")
    results = []
    if not args.skip_causal:
        for history in P.histories:
            t0 = time.perf_counter()
            errors = reused(run(data, "causal", history, args.jobs, args.causal_all, args.predictors),
                            args.reuse, "causal", history, data.names)
            results.append(errors)
            order = list(dict.fromkeys(errors["predictor"]))
            print_pooled(pooled(errors, order), f"=== CAUSAL, history={history!r} (pooled over every activity) ===")
            causal_ratios(errors)
            by_activity(errors, order)
            causal_acceptance(errors, history)
            print(f"(causal, history={history!r}: {time.perf_counter() - t0:.0f} s)")
    for history in () if args.skip_offline else P.offline_histories:
        t0 = time.perf_counter()
        errors = reused(run(data, "offline", history, args.jobs, False, args.fillers), args.reuse, "offline", history,
                        data.names)
        results.append(errors)
        order = [p for p in PRACTITIONERS + ARKIT_OFFLINE if p in set(errors["predictor"])]
        print_pooled(pooled(errors, order), f"=== OFFLINE, history={history!r} (pooled over every activity) ===")
        by_activity(errors, order)
        offline_acceptance(errors, flip_seqs)
        print(f"(offline, history={history!r}: {time.perf_counter() - t0:.0f} s)")
    if args.errors:
        pd.concat(results).to_csv(args.errors, index=False)
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s with {args.jobs} worker process(es)")


if __name__ == "__main__":
    main()
