"""The CMU-Mocap short-term protocol of Li et al. (CVPR 2018), as reused by LTD (ICCV 2019).

    python benchmarks/bench_cmu_mocap.py [--test DIR] [--errors CSV] [--weighted] [--population]

Protocol: :mod:`arkit.evaluate.cmu_mocap` (50 seed frames, 8 fixed-seed windows per file,
every second frame, the Euler-angle error in radians at 80/160/320/400/560/1000 ms).

* Leave-one-sequence-out on ``../shared/datasets/mocap/cmu_expmap/train``: each file is
  predicted by models fitted on the other 25 (the learned model never sees the file it
  predicts; its lags and penalty are chosen by cross-validation inside those 25).
* ``--test DIR``: the standard test split (``action_N.txt`` files, flat or in per-action folders), scored once
  with models fitted on every training file. Not used for any choice.

Predictors: zero velocity (the protocol's baseline); univariate AR (Burg, AIC) fitted on each
window's seed, no training (the paper's model); three models learned on the training files: the
per-joint direct ridge model on densely sampled windows
(:class:`arkit.evaluate.cmu_learned.PerJointDirect`, linear), the mean future of the nearest
training windows (:class:`arkit.evaluate.cmu_neighbours.NearestNeighbours`, the method of
analogues) and the ridge model corrected by its out-of-fold errors on the nearest training windows
(:class:`arkit.evaluate.cmu_residual.ResidualNeighbours`); and two equal-weight means
(:class:`~arkit.evaluate.cmu_mocap.Averaged`): of the AR, the ridge model and the analogues, and of
the AR, the corrected ridge model and the analogues. ``--weighted`` adds per-step weights over zero
velocity, the AR, the ridge model and the analogues chosen by nested grouped cross-validation
(:class:`arkit.evaluate.cmu_combination.HorizonWeighted`; its members are refitted on 5 inner
folds, about an hour more on a loaded machine). ``--population`` adds the earlier population
direct ridge model of all channels' velocities
(:class:`arkit.evaluate.cmu_mocap.PopulationDirect`; about 10 minutes more on a loaded machine).
Each member's forecasts are computed once per fold and shared by the means.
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
from arkit.evaluate.cmu_combination import HorizonWeighted  # noqa: E402
from arkit.evaluate.cmu_learned import PerJointDirect  # noqa: E402
from arkit.evaluate.cmu_mocap import (LTD_PUBLISHED, ARSeed, Averaged, PopulationDirect,  # noqa: E402
                                      cmu_benchmark, cmu_table, load_cmu_sequence, zero_velocity)
from arkit.evaluate.cmu_neighbours import NearestNeighbours  # noqa: E402
from arkit.evaluate.cmu_residual import ResidualNeighbours  # noqa: E402


class Shared:
    """A predictor whose fits (per training set) and forecasts (per seed) are memoised, so
    that a mean of several predictors costs no more than its members. Benchmark-only: the
    training set is recognised by the identity of its arrays within one run."""

    def __init__(self, predictor, fits=None):
        self.predictor, self.fits, self.memo = predictor, ({} if fits is None else fits), {}

    def __repr__(self) -> str:
        return repr(self.predictor)

    def __getattr__(self, name):             # e.g. PerJointDirect.forecast_windows, not memoised
        if name == "predictor":
            raise AttributeError(name)
        return getattr(self.predictor, name)

    def fit(self, sequences) -> "Shared":
        if not hasattr(self.predictor, "fit"):
            return self
        key = tuple(id(s) for s in sequences)
        if key not in self.fits:
            self.fits[key] = Shared(self.predictor.fit(sequences))
        return self.fits[key]

    def __call__(self, seed, steps):
        key = (seed.tobytes(), steps)
        if key not in self.memo:
            self.memo[key] = self.predictor(seed, steps)
        return self.memo[key]


def shared_train() -> Path:
    for base in (REPO.parent, REPO.parent.parent):
        p = base / "shared" / "datasets" / "mocap" / "cmu_expmap" / "train"
        if p.is_dir():
            return p
    raise SystemExit("the CMU training files (../shared/datasets/mocap/cmu_expmap/train) were not found")


def load(folder: Path) -> dict:
    """Every ``action_N.txt`` in ``folder`` or its subfolders (the source repository keeps
    ``test/<action>/<action>_N.txt``; ../shared keeps the training files flat)."""
    files = sorted(folder.rglob("*.txt"))
    if not files:
        raise SystemExit(f"no .txt files in {folder}")
    return {p.stem: load_cmu_sequence(p) for p in files}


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
    ap.add_argument("--population", action="store_true", help="add the (slow) PopulationDirect model")
    ap.add_argument("--weighted", action="store_true",
                    help="add the (slow: members refitted on 5 inner folds) horizon-weighted combination")
    args = ap.parse_args()
    train = load(shared_train())
    ar, pjd, nn = Shared(ARSeed("burg")), Shared(PerJointDirect()), Shared(NearestNeighbours())
    rn = Shared(ResidualNeighbours(pjd))
    preds = {"zero velocity": zero_velocity, "AR burg (seed only)": ar, "per-joint direct ridge": pjd,
             "nearest neighbours": nn, "per-joint ridge + neighbours' errors": rn,
             "mean of AR, per-joint and neighbours": Averaged(ar, pjd, nn),
             "mean of AR, ridge + errors and neighbours": Averaged(ar, rn, nn)}
    if args.weighted:
        preds["horizon-weighted ZV, AR, per-joint, neighbours"] = HorizonWeighted(
            {"zero velocity": zero_velocity, "AR": ar, "per-joint": pjd, "neighbours": nn})
    if args.population:
        preds["population direct ridge"] = PopulationDirect()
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
