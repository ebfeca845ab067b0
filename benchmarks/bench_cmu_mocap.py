"""The CMU-Mocap short-term protocol of Li et al. (CVPR 2018), as reused by LTD (ICCV 2019).

    python benchmarks/bench_cmu_mocap.py [--test DIR] [--errors CSV]

Protocol: :mod:`arkit.evaluate.cmu_mocap` (50 seed frames, 8 fixed-seed windows per file,
every second frame, the Euler-angle error in radians at 80/160/320/400/560/1000 ms).

* Leave-one-sequence-out on ``../shared/datasets/mocap/cmu_expmap/train``: each file is
  predicted by models fitted on the other 25 (the learned model never sees the file it
  predicts; its lags and penalty are chosen by cross-validation inside those 25).
* ``--test DIR``: the standard test split (a folder of ``action_N.txt`` files), scored once
  with models fitted on every training file. Not used for any choice.

Predictors: zero velocity (the protocol's baseline); univariate AR (Burg, AIC) fitted on each
window's seed, no training (the paper's model); the population direct ridge model
(:class:`arkit.evaluate.cmu_mocap.PopulationDirect`), linear, learned on the training files; and
the equal-weight mean of the AR and the population model (:class:`~arkit.evaluate.cmu_mocap.Averaged`).
LTD's published average row is printed beside them, with the ratio of each to it. Set
``OPENBLAS_NUM_THREADS=1`` on a shared machine: the fits are small and BLAS threads only contend.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
from arkit.evaluate.cmu_mocap import (LTD_PUBLISHED, ARSeed, Averaged, PopulationDirect,  # noqa: E402
                                      cmu_benchmark, cmu_table, load_cmu_sequence, zero_velocity)


def shared_train() -> Path:
    for base in (REPO.parent, REPO.parent.parent):
        p = base / "shared" / "datasets" / "mocap" / "cmu_expmap" / "train"
        if p.is_dir():
            return p
    raise SystemExit("the CMU training files (../shared/datasets/mocap/cmu_expmap/train) were not found")


def load(folder: Path) -> dict:
    return {p.stem: load_cmu_sequence(p) for p in sorted(folder.glob("*.txt"))}


def show(errors: pd.DataFrame, title: str) -> None:
    tab = cmu_table(errors)
    cols = [str(h) for h in LTD_PUBLISHED]
    print(f"\n=== {title} (mean Euler-angle error, rad) ===")
    print(tab[cols + ["560"]].round(3).to_string())
    avg = tab.xs("average", level="action")[cols]
    ltd = pd.Series({str(k): v for k, v in LTD_PUBLISHED.items()})
    print("\naverage over actions, with LTD's published row (its test split) and the ratios:")
    out = pd.concat([avg, ltd.to_frame("LTD (published)").T])
    print(out.round(3).to_string())
    print((avg / ltd).round(2).rename(index=lambda s: f"{s} / LTD").to_string())
    zv = avg.loc["zero velocity"]
    print((avg / zv).round(2).rename(index=lambda s: f"{s} / zero velocity").to_string())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--test", type=Path, help="folder of the standard test split, scored once")
    ap.add_argument("--errors", type=Path, help="write the per-window errors here (CSV)")
    args = ap.parse_args()
    train = load(shared_train())
    preds = {"zero velocity": zero_velocity, "AR burg (seed only)": ARSeed("burg"),
             "population direct ridge": PopulationDirect(),
             "mean of the two": Averaged(ARSeed("burg"), PopulationDirect())}
    t0 = time.perf_counter()
    errors = cmu_benchmark(train, preds)
    print(f"{len(train)} training files, {errors.groupby('predictor').size().iloc[0] // 6} windows "
          f"({time.perf_counter() - t0:.0f} s)")
    show(errors, "leave-one-sequence-out on the training files")
    if args.errors:
        errors.to_csv(args.errors, index=False)
    if args.test:
        test = load(args.test)
        errors = cmu_benchmark(test, preds, training=train)
        show(errors, f"standard test split ({len(test)} files), fitted on all training files")


if __name__ == "__main__":
    main()
