"""The occlusion benchmark: slide windows over real motion, hide a channel group, predict it.

Each window has a *seed* (the frames the predictor may fit on) and a *gap* in
which one group of channels (say the right arm's) is hidden while the rest of
the body stays visible. Errors are in the data's units (degrees).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._validate import (_numeric_array, as_frame_2d, check_flag, check_option, check_order, check_probability,
                         make_rng, two_sided_z)
from ..errors import ArkitTypeError, ArkitValueError, InsufficientDataError, ShapeError, UnknownNameError
from .window import Predictor, Window

__all__ = ["Window", "OcclusionResult", "occlusion_benchmark", "pooled_summary"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class OcclusionResult:
    """Errors per window (``errors``) and their pooled summary (``summary``)."""

    errors: pd.DataFrame
    summary: pd.DataFrame


def _normalise_groups(groups) -> dict[str, list]:
    if isinstance(groups, Mapping):
        if not groups:
            raise ArkitValueError("groups is empty; name at least one group of channels to hide")
        return {str(k): list(v) for k, v in groups.items()}
    if isinstance(groups, Sequence) and not isinstance(groups, str):
        named = {}
        for g in groups:
            cols = list(g) if isinstance(g, list) else [g]
            named[" + ".join(map(str, cols))] = cols
        if not named:
            raise ArkitValueError("groups is empty; name at least one group of channels to hide")
        return named
    raise ArkitTypeError("groups must be a mapping name -> channels or a sequence of channel lists")


def _groups_in(named: dict[str, list], frame: pd.DataFrame, seq: str) -> dict[str, list]:
    """The groups' channels present in one sequence.

    Rigs differ (a channel constant in one file may be dropped from it), so a
    group keeps the channels a sequence has. A group none of whose channels a sequence has (an OpenSim gait model has no arms) is
    skipped for that sequence; a sequence with none of the groups is an error.
    """
    from ..io.channels import resolve_channel

    def found(c) -> list:  # any channel spelling, or a joint for its rotation channels
        try:
            return resolve_channel(frame.columns, c)
        except (UnknownNameError, ArkitTypeError):
            return []

    out = {}
    for name, cols in named.items():
        matches = [(c, found(c)) for c in cols]
        have = list(dict.fromkeys(label for _, labels in matches for label in labels))
        if not have:
            log.info("group %s: sequence %s has none of its channels; skipped", name, seq)
            continue
        lacking = [c for c, labels in matches if not labels]
        if lacking:
            log.info("group %s: sequence %s lacks %s", name, seq, lacking)
        out[name] = have
    if not out:
        name, cols = next(iter(named.items()))
        raise ShapeError(f"group {name!r}: sequence {seq!r} has none of its channels {cols[:4]}")
    return out


def _window_starts(n: int, seed: int, gap: int, step: int) -> range:
    return range(seed, n - gap + 1, step)


def occlusion_benchmark(frames, groups, gaps=(6, 15, 30), seed_frames: int = 60, history: str = "seed",
                        step: int = 15, predictors: Mapping[str, Predictor] | None = None,
                        names: Sequence[str] | None = None, alpha: float = 0.05,
                        n_boot: int = 1000, seed: int = 0, reuse: bool = True,
                        mode: str = "causal") -> OcclusionResult:
    """Measure prediction through occlusion over sliding windows of real motion.

    Parameters
    ----------
    frames : DataFrame or list of DataFrames
        Joint-angle sequences (unwrapped, resampled to the rate the gaps are counted in).
    groups : mapping or sequence
        Channel groups that disappear together, e.g. ``{"right arm": [...]}``.
    gaps : sequence of int
        Gap lengths in frames.
    seed_frames : int
        Frames before the gap in the seed; windows start at ``seed_frames``.
    history : {"seed", "all"}
        Whether predictors see only the seed or every frame before the gap.
    step : int
        Frames between consecutive window starts.
    predictors : mapping name -> predictor, optional
        Default: :func:`arkit.evaluate.default_predictors`.
    names : sequence of str, optional
        A name per sequence (default ``seq0``, ``seq1``...).
    alpha : float
        Interval level for the coverage of predictors that give a variance.
    n_boot, seed : int
        Bootstrap resamples of windows for the summary's intervals, and its seed.
    reuse : bool
        Windows of different gap lengths that start at the same frame share their
        history, and a causal predictor's prediction ``i`` frames into a gap does not
        depend on how long the gap is (it uses the history and, at most, the visible
        channels up to frame ``i``). So each window start is predicted once, for the
        longest gap that fits, and the shorter gaps are scored on its first frames:
        the same numbers as predicting each gap separately, in a fraction of the
        time. Pass ``False`` for a predictor that looks ahead within the gap.
        Offline mode never reuses.
    mode : {"causal", "offline"}
        ``"offline"``: gap *filling*, as when cleaning a recording. The filler also gets
        ``Window.after``, every channel after the gap (``history="seed"``: as many frames
        as the seed; ``"all"``: to the end), on the same windows as causal prediction.

    Returns
    -------
    OcclusionResult
        ``errors``: one row per (predictor, gap, sequence, group, window) with
        ``rmse`` (degrees over the gap and the group's channels), ``end_error``
        (RMSE over the group at the last gap frame), ``coverage``, ``after`` (frames
        the filler saw after the gap) and ``seconds`` (the predictor's time for the
        window; with ``reuse``, the time of the one prediction shared by its gaps).
        ``summary``: :func:`pooled_summary` of it.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from arkit.evaluate import baselines
    >>> t = np.arange(200) / 30
    >>> walk = pd.DataFrame({"arm": 20 * np.sin(2 * np.pi * t), "leg": 30 * np.cos(2 * np.pi * t)})
    >>> preds = {"zero velocity": lambda w: (baselines.zero_velocity(w.history[w.hidden].to_numpy(), w.steps), None)}
    >>> res = occlusion_benchmark([walk], {"arm": ["arm"]}, gaps=(10,), predictors=preds, n_boot=100)
    >>> sorted(res.summary.columns)[:3]
    ['coverage', 'end_error', 'gap']
    """
    if isinstance(frames, pd.DataFrame):
        frames = [frames]
    if not isinstance(frames, Sequence) or not frames:
        raise ArkitTypeError("frames must be a DataFrame or a non-empty list of DataFrames")
    for i, f in enumerate(frames):
        if not isinstance(f, pd.DataFrame):
            raise ArkitTypeError(f"frames[{i}] must be a DataFrame, got {type(f).__name__}")
        as_frame_2d(f, f"frames[{i}]")
    history = check_option(history, "history", ("seed", "all"))
    mode = check_option(mode, "mode", ("causal", "offline"))
    seed_frames = check_order(seed_frames, "seed_frames", minimum=3)
    step = check_order(step, "step", minimum=1)
    if isinstance(gaps, (int, np.integer)) and not isinstance(gaps, (bool, np.bool_)):
        gaps = (gaps,)
    if isinstance(gaps, (str, bytes)) or not isinstance(gaps, Iterable):
        raise ArkitTypeError(f"gaps must be a gap length in frames or a sequence of them, got {gaps!r}")
    gaps = [check_order(g, "gap", minimum=1) for g in gaps]
    if not gaps:
        raise ArkitValueError("gaps is empty; give at least one gap length in frames")
    if predictors is None:
        from .predictors import default_predictors

        predictors = default_predictors()
    if not isinstance(predictors, Mapping) or not predictors:
        raise ArkitValueError("predictors must be a non-empty mapping name -> predictor")
    for pname, predict in predictors.items():
        if not callable(predict):
            raise ArkitTypeError(f"predictor {pname!r} is not callable (got {type(predict).__name__})")
    alpha = check_probability(alpha, "alpha")
    reuse = check_flag(reuse, "reuse") and mode == "causal"
    n_boot = check_order(n_boot, "n_boot", minimum=1)
    make_rng(seed)
    names = list(names) if names is not None else [f"seq{i}" for i in range(len(frames))]
    if len(names) != len(frames):
        raise ShapeError(f"names has {len(names)} entries for {len(frames)} frames")
    named = _normalise_groups(groups)
    rows = []
    z = _z(alpha)
    for seq, frame in zip(names, frames):
        values = frame.to_numpy(dtype=float)
        for gap in gaps:
            if len(_window_starts(len(frame), seed_frames, gap, step)) == 0:
                log.info("sequence %s is too short for seed %d + gap %d", seq, seed_frames, gap)
        scored = {}
        for gname, cols in _groups_in(named, frame, seq).items():
            idx = [frame.columns.get_loc(c) for c in cols]
            others = [c for c in frame.columns if c not in cols]
            for s in _window_starts(len(frame), seed_frames, min(gaps), step):
                fits = [g for g in gaps if s + g <= len(frame)]
                lo = s - seed_frames if history == "seed" else 0
                w = (s - seed_frames) // step
                for pname, predict in predictors.items():
                    runs = [max(fits)] if reuse else fits
                    for g_run in runs:
                        after = None
                        if mode == "offline":
                            hi = len(frame) if history == "all" else s + g_run + seed_frames
                            after = frame.iloc[s + g_run:hi]
                        window = Window(frame.iloc[lo:s], list(cols), frame[others].iloc[s:s + g_run], g_run, after)
                        t0 = time.perf_counter()
                        mean, var = _checked(pname, predict(window), g_run, len(cols))
                        took = time.perf_counter() - t0
                        for gap in (fits if reuse else [g_run]):
                            truth = values[s:s + gap, idx]
                            row = _score(pname, gap, seq, gname, w, s, truth, mean[:gap],
                                         None if var is None else var[:gap], z)
                            row.update(after=0 if after is None else len(after), seconds=took)
                            scored[gap, gname, w, pname] = row
        for gap in gaps:  # the layout of predicting each gap in turn
            for gname in named:
                for w in range(len(_window_starts(len(frame), seed_frames, gap, step))):
                    for pname in predictors:
                        if (gap, gname, w, pname) in scored:
                            rows.append(scored[gap, gname, w, pname])
    if not rows:
        raise InsufficientDataError(f"no window fits: every sequence is shorter than seed_frames + gap "
                                    f"({seed_frames} + {min(gaps)})")
    errors = pd.DataFrame(rows)
    return OcclusionResult(errors, pooled_summary(errors, n_boot=n_boot, seed=seed))


def _z(alpha: float) -> float:
    return two_sided_z(alpha)


def _as_prediction(value, pname: str, what: str, shape: tuple) -> np.ndarray:
    arr = _numeric_array(value, f"the {what} of predictor {pname!r}")
    if arr.size != int(np.prod(shape)):
        raise ShapeError(f"predictor {pname!r} returned a {what} of shape {arr.shape}; expected "
                         f"{shape} (gap frames, hidden channels)")
    arr = arr.reshape(shape)
    if not np.all(np.isfinite(arr)):
        raise ArkitValueError(f"predictor {pname!r} returned non-finite values in its {what}")
    return arr


def _checked(pname, out, steps: int, k: int):
    """A predictor's ``(mean, var)`` as (steps, k) arrays (var may be None)."""
    if not isinstance(out, (tuple, list)) or len(out) != 2:
        raise ShapeError(f"predictor {pname!r} must return a pair (mean, var) of shape ({steps}, {k}) "
                         f"(var may be None), got {type(out).__name__}")
    mean, var = out
    mean = _as_prediction(mean, pname, "mean", (steps, k))
    var = None if var is None else _as_prediction(var, pname, "variance", (steps, k))
    return mean, var


def _score(pname, gap, seq, gname, w, start, truth, mean, var, z) -> dict:
    mean = _as_prediction(mean, pname, "mean", truth.shape)
    err = mean - truth
    cover = np.nan
    if var is not None:
        var = _as_prediction(var, pname, "variance", truth.shape)
        if np.any(var < 0):
            raise ArkitValueError(f"predictor {pname!r} returned a negative variance")
        cover = float(np.mean(np.abs(err) <= z * np.sqrt(var)))
    return {"predictor": pname, "gap": gap, "sequence": seq, "group": gname, "window": w, "start": start,
            "mse": float(np.mean(err**2)), "rmse": float(np.sqrt(np.mean(err**2))),
            "end_error": float(np.sqrt(np.mean(err[-1] ** 2))), "coverage": cover}


def pooled_summary(errors: pd.DataFrame, n_boot: int = 1000, seed: int = 0) -> pd.DataFrame:
    """Pool the windows per (predictor, gap): RMSE = sqrt(mean MSE), with a bootstrap 95% interval.

    The bootstrap resamples whole windows (the same resample for every
    predictor, so that the intervals of two predictors are comparable), with a
    fixed ``seed``.
    """
    if not isinstance(errors, pd.DataFrame):
        raise ArkitTypeError(f"errors must be the DataFrame of OcclusionResult.errors, got {type(errors).__name__}")
    missing = [c for c in ("predictor", "gap", "sequence", "group", "window", "mse", "end_error", "coverage")
               if c not in errors.columns]
    if missing:
        raise UnknownNameError(f"errors has no column {missing[0]!r}; pass OcclusionResult.errors")
    if errors.empty:
        raise InsufficientDataError("errors is empty: no window to pool")
    n_boot = check_order(n_boot, "n_boot", minimum=1)
    rng = make_rng(seed)
    out = []
    for gap, block in errors.groupby("gap", sort=True):
        keys = block[["sequence", "group", "window"]].drop_duplicates().reset_index(drop=True)
        draws = rng.integers(0, len(keys), size=(n_boot, len(keys)))
        for pname, part in block.groupby("predictor", sort=False):
            part = keys.merge(part, on=["sequence", "group", "window"], how="left")
            mse = part["mse"].to_numpy()
            boot = np.sqrt(mse[draws].mean(axis=1))
            out.append({"predictor": pname, "gap": gap, "windows": len(part),
                        "rmse": float(np.sqrt(mse.mean())),
                        "rmse_lo": float(np.percentile(boot, 2.5)), "rmse_hi": float(np.percentile(boot, 97.5)),
                        "end_error": float(np.sqrt(np.mean(part["end_error"].to_numpy() ** 2))),
                        "coverage": float(part["coverage"].mean()) if part["coverage"].notna().any() else np.nan})
    return pd.DataFrame(out)
