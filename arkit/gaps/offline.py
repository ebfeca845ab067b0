"""Offline gap filling: model-based candidate fills of each channel, stacked by pseudo-gaps.

Each hidden channel gets several candidate fills (:mod:`arkit.gaps.smoother`), each the
Rauch-Tung-Striebel smoother of a linear model observed exactly, so each uses the frames before
and after the gap and the visible channels in it:

* ``"velocity"``: the integrated VAR of the channel's velocities alone (order by AICc); with no
  persistence its fill is the straight line between the gap's ends;
* ``"velocity + d donors"``: the same with the ``d`` visible channels whose velocities correlate
  best with the channel's (:func:`rank_donors`), so the fill bends like them, as a donor pattern
  fill does;
* ``"AR"``: the stationary AR of the channel's angles (Burg, order by AIC, the paper's model),
  which returns to the motion's own cycle where an integrated model drifts;
* ``"spline"`` (not in the default :data:`DEFAULT_CANDIDATES`): the cubic spline through the
  channel's observed frames, the curvature-minimising bridge; it needs no model, and it blows up
  inside long gaps in a way the pseudo-gaps elsewhere do not see.

Which to trust is decided inside the data, per channel, never by a benchmark: gaps as long as
the channel's longest are hidden in its own observed frames (:func:`pseudo_gaps`), every
candidate is refitted without them and fills them, and the fill is the convex combination of the
candidates with the least squared error there (:func:`stack_weights`, stacking in Breiman's
sense: non-negative least squares, normalised). Its variance is the weighted variance of the
model candidates, scaled so that the 95% intervals cover 95% of the pseudo-gaps' frames (never
narrowed: :func:`interval_scale`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._validate import as_frame_2d, check_option, check_order, check_positive, two_sided_z
from ..errors import ArkitValueError, GapWarning, InsufficientDataError
from . import flips as fl
from .result import GapPrediction
from .smoother import fit_stationary_ar, fit_velocity_var, levels_coef, runs, smooth_exact, smooth_integrated

__all__ = ["runs", "fit_velocity_var", "levels_coef", "smooth_integrated", "rank_donors", "pseudo_gaps",
           "stack_weights", "interval_scale", "OfflineFit", "fill_channel", "check_candidates", "CANDIDATES",
           "DEFAULT_CANDIDATES"]

#: The candidate families of :func:`fill_channel` (the velocity family with 0 to ``max_donors`` donors).
CANDIDATES = ("velocity", "AR", "spline")
#: The default: the two model families. The spline is left out because its failure, blowing up
#: inside a long gap whose ends curve, is local to that gap and the pseudo-gaps elsewhere do not
#: see it (on protocol v2 it drew weight on pseudo-gaps and then missed real 1 s gaps by up to
#: 230 deg); the velocity model with persistent velocities already gives smooth bridges.
DEFAULT_CANDIDATES = ("velocity", "AR")


@dataclass(frozen=True)
class OfflineFit:
    """How one channel's gaps were filled offline (``GapPrediction.models[channel]`` lists
    ``(start, stop, OfflineFit)`` per gap).

    Attributes
    ----------
    weights : dict candidate -> float
        The stacking weights (they sum to 1); candidates that could not be fitted are absent.
    scores : dict candidate -> float
        Each candidate's mean squared error on the pseudo-gaps (empty without room for one).
    donors : list
        The donors of the velocity model with the most donors among those used (``[]`` if none).
    velocity_order, ar_order : int or None
        The order of that velocity VAR, and of the stationary AR (None where not used).
    pseudo_gaps : int
        How many pseudo-gaps were scored.
    scale : float
        The factor applied to the standard deviation (>= 1).
    """

    weights: dict
    scores: dict = field(default_factory=dict)
    donors: list = field(default_factory=list)
    velocity_order: int | None = None
    ar_order: int | None = None
    pseudo_gaps: int = 0
    scale: float = 1.0


class _Fits(list):
    """A channel's ``[(start, stop, OfflineFit)]``; the former dict keys still work, deprecated."""

    _OLD = {"donors": "donors", "order": "velocity_order", "scores": "scores", "pseudo_gaps": "pseudo_gaps"}

    def __getitem__(self, key):
        if isinstance(key, str) and key in self._OLD:
            warnings.warn(f"models[channel][{key!r}] is deprecated: models[channel] lists (start, stop, "
                          f"OfflineFit) like the causal path; use models[channel][0][2].{self._OLD[key]}",
                          DeprecationWarning, stacklevel=2)
            return getattr(super().__getitem__(0)[2], self._OLD[key])
        return super().__getitem__(key)


def rank_donors(Y: np.ndarray, target: int, candidates: list[int]) -> list[int]:
    """Candidates ordered by the absolute correlation of their velocities with the target's,
    over the frames where both are observed (ties keep the given order)."""
    dv = np.diff(Y, axis=0)
    ok = np.isfinite(dv[:, target])
    scores = []
    for c in candidates:
        both = ok & np.isfinite(dv[:, c])
        x, y = dv[both, c], dv[both, target]
        sx, sy = x.std(), y.std()
        scores.append(abs(float(np.mean((x - x.mean()) * (y - y.mean())) / (sx * sy))) if both.sum() > 2 and sx * sy > 0 else 0.0)
    order = np.argsort(-np.asarray(scores), kind="stable")
    return [candidates[i] for i in order]


def pseudo_gaps(observed: np.ndarray, length: int, guard: int, count: int) -> list[tuple[int, int]]:
    """Up to ``count`` gaps of ``length`` frames inside the observed frames, each with ``guard``
    observed frames on either side, spread evenly over the places where one fits.

    Examples
    --------
    >>> pseudo_gaps(np.r_[np.ones(30, bool), np.zeros(5, bool), np.ones(30, bool)], 4, 3, 2)
    [(3, 7), (58, 62)]
    """
    fits = []
    for a, b in runs(observed):
        fits += list(range(a + guard, b - guard - length + 1))
    if not fits:
        return []
    picks = np.unique(np.linspace(0, len(fits) - 1, count).round().astype(int))
    out, last = [], -np.inf
    for i in picks:  # keep them apart: a pseudo-gap's guard never overlaps another
        if fits[i] >= last:
            out.append((fits[i], fits[i] + length))
            last = fits[i] + length + 2 * guard
    return out


def stack_weights(fills: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Convex weights of candidate fills (columns of ``fills``) with the least squared error
    against ``truth``: non-negative least squares, normalised to sum to 1 (Breiman's stacking).

    Examples
    --------
    >>> t = np.linspace(0, 1, 20)
    >>> stack_weights(np.column_stack([t, t ** 2, np.ones(20)]), 0.3 * t + 0.7 * t ** 2).round(6).tolist()
    [0.3, 0.7, 0.0]
    """
    from scipy.optimize import nnls

    w, _ = nnls(fills, truth)
    if w.sum() <= 0:  # no positive combination helps: the best single candidate
        w = np.zeros(fills.shape[1])
        w[int(np.argmin(((fills - truth[:, None]) ** 2).mean(axis=0)))] = 1.0
    return w / w.sum()


def interval_scale(errors: np.ndarray, variances: np.ndarray, alpha: float = 0.05) -> float:
    """The factor (>= 1) on the standard deviation that makes the ``1 - alpha`` Gaussian interval
    cover ``1 - alpha`` of ``errors``: the conformal quantile of the standardised errors (on
    pseudo-gaps that also chose the stacking weights, so not a split-conformal guarantee).

    Examples
    --------
    >>> e = np.random.default_rng(0).normal(0, 2, 4000)  # errors twice the stated deviation
    >>> round(interval_scale(e, np.ones(4000)), 1)
    2.0
    """
    ok = variances > 0
    if not ok.any():
        return 1.0
    z = np.abs(errors[ok]) / np.sqrt(variances[ok])
    n = z.size
    q = np.quantile(z, min(1.0, np.ceil((n + 1) * (1 - alpha)) / n), method="higher")
    return float(max(1.0, q / two_sided_z(alpha)))


def _candidates(Y: np.ndarray, target: int, ranked: list[int], max_order: int, max_donors: int):
    """Every candidate's fill and variance of column ``target`` (``var`` None for the spline), by name."""
    y = Y[:, target]
    out = {}
    for d in range(min(max_donors, len(ranked)) + 1):
        cols = [target] + ranked[:d]
        try:
            A, sigma, mu = fit_velocity_var(Y[:, cols], max_order)
        except InsufficientDataError:
            continue
        mean, var = smooth_integrated(Y[:, cols], A, sigma, mu)
        name = "velocity" if d == 0 else f"velocity + {d} donor" + ("s" if d > 1 else "")
        out[name] = (mean[:, 0], var[:, 0], {"donors": ranked[:d], "velocity_order": A.shape[0]})
    try:
        B, sigma2, m = fit_stationary_ar(y)
        mean, var = smooth_exact(y[:, None], B, np.array([[sigma2]]), m)
        out["AR"] = (mean[:, 0], var[:, 0], {"ar_order": B.shape[0]})
    except (InsufficientDataError, ArkitValueError):  # no run to fit, or a model the data contradict
        pass
    seen = np.flatnonzero(np.isfinite(y))
    if seen.size >= 4:
        from scipy.interpolate import CubicSpline

        fill = y.copy()
        hidden = np.flatnonzero(~np.isfinite(y) & (np.arange(len(y)) > seen[0]) & (np.arange(len(y)) < seen[-1]))
        fill[hidden] = CubicSpline(seen, y[seen])(hidden)
        out["spline"] = (fill, None, {})
    return out


def fill_channel(Y: np.ndarray, target: int, donors: list[int], *, max_order: int = 8, max_donors: int = 1,
                 n_pseudo: int = 8, candidates=DEFAULT_CANDIDATES, alpha: float = 0.05
                 ) -> tuple[np.ndarray, np.ndarray, OfflineFit]:
    """Fill the hidden frames of one channel with the stacked offline candidates (module docstring).

    Parameters
    ----------
    Y : (n, k)
        The channels, NaN where hidden; column ``target`` is filled.
    donors : list of int
        Columns observed wherever the target is hidden (ranked by :func:`rank_donors`).
    max_order, max_donors : int
        The largest velocity-VAR order and number of donors.
    n_pseudo : int
        Pseudo-gaps to score the candidates on.
    candidates : sequence of {"velocity", "AR", "spline"}
        The families to stack (default :data:`DEFAULT_CANDIDATES`). Without room for a pseudo-gap the fill is the velocity model
        with ``min(1, max_donors)`` donors (or the first candidate that fits).

    Returns
    -------
    mean, var : (n,)
        The target's values with its gaps filled, and the fill's variance (0 where observed).
    fit : OfflineFit
    """
    observed = np.isfinite(Y[:, target])
    length = max((b - a for a, b in runs(~observed)), default=0)
    ranked = rank_donors(Y, target, donors)[:max_donors]
    keep = lambda found: {n: c for n, c in found.items() if n.split(" ")[0] in candidates}  # noqa: E731
    full = keep(_candidates(Y, target, ranked, max_order, max_donors))
    if not full:
        raise InsufficientDataError("no candidate fill could be fitted")
    cv = pseudo_gaps(observed, length, max_order + 2, n_pseudo) if length else []
    scores, weights, scale = {}, {}, 1.0
    if cv:
        hide = np.zeros(len(Y), bool)
        for a, b in cv:
            hide[a:b] = True
        Ycv = Y.copy()
        Ycv[hide, target] = np.nan
        trial = {n: c for n, c in keep(_candidates(Ycv, target, ranked, max_order, max_donors)).items()
                 if n in full and np.all(np.isfinite(c[0][hide]))}
        if trial:
            names = list(trial)
            truth = Y[hide, target]
            P = np.column_stack([trial[n][0][hide] for n in names])
            scores = {n: float(np.mean((P[:, i] - truth) ** 2)) for i, n in enumerate(names)}
            w = stack_weights(P, truth)
            weights = {n: float(wi) for n, wi in zip(names, w) if wi > 0}
            v_cv = _stacked_variance(trial, weights, hide)
            scale = interval_scale(P @ w - truth, v_cv, alpha)
    if not weights:
        default = "velocity" + (" + 1 donor" if ranked and max_donors else "")
        weights = {default if default in full else next(iter(full)): 1.0}
    mean, var = _combine(full, weights)
    var = scale**2 * var
    used = max((n for n in weights if n.startswith("velocity")), key=lambda n: len(full[n][2]["donors"]), default=None)
    fit = OfflineFit(weights, scores, full[used][2]["donors"] if used else [],
                     full[used][2]["velocity_order"] if used else None,
                     full["AR"][2]["ar_order"] if "AR" in weights else None, len(cv), scale)
    return mean, var, fit


def _stacked_variance(found: dict, weights: dict, rows) -> np.ndarray:
    """The variance of the stacked fill on ``rows``: the model candidates' variances, weighted as
    the mean is (the stacking weights, renormalised frame by frame over the models that fill that
    frame). A spline alone is no model: then the models it beat count equally. A frame that no
    model fills (too near the series' start for every order) gets the largest variance any model
    states on ``rows``, never 0."""
    models = [n for n in weights if found[n][1] is not None and weights[n] > 0]
    base = np.array([weights[n] for n in models], dtype=float)
    if not models:
        models = [n for n in found if found[n][1] is not None]
        base = np.ones(len(models))
    if not models:
        raise InsufficientDataError("no model candidate (velocity or AR) could be fitted, so the fill "
                                    "has no variance")
    V = np.column_stack([np.asarray(found[n][1], dtype=float)[rows] for n in models])
    M = np.column_stack([np.asarray(found[n][0], dtype=float)[rows] for n in models])
    ok = np.isfinite(V) & np.isfinite(M)
    w = base * ok
    total = w.sum(axis=1)
    var = (w * np.where(ok, V, 0.0)).sum(axis=1) / np.where(total > 0, total, 1.0)
    if not (total > 0).all():
        if not ok.any():
            raise InsufficientDataError("no model candidate states a variance for these frames")
        var = np.where(total > 0, var, V[ok].max())
    return var


def _combine(found: dict, weights: dict) -> tuple[np.ndarray, np.ndarray]:
    """The stacked fill and variance; a frame one candidate leaves NaN (too near the series'
    start for its order) gets the others' combination, renormalised (the variance likewise)."""
    means = np.column_stack([found[n][0] for n in weights])
    w = np.broadcast_to(np.array(list(weights.values())), means.shape) * np.isfinite(means)
    total = w.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(total > 0, np.nansum(w * np.nan_to_num(means), axis=1) / total, np.nan)
    return mean, _stacked_variance(found, weights, slice(None))


def check_candidates(candidates) -> tuple[str, ...]:
    """The candidate families to stack, validated: names of :data:`CANDIDATES`, at least one a
    model (``"velocity"`` or ``"AR"``; the spline states no variance).

    Examples
    --------
    >>> check_candidates(["ar", "spline"])
    ('AR', 'spline')
    """
    if isinstance(candidates, str):
        candidates = (candidates,)
    found = tuple(dict.fromkeys(check_option(c, "candidates", {n.lower(): n for n in CANDIDATES})
                                for c in candidates))
    if not found:
        raise ArkitValueError(f"candidates is empty; name at least one of {list(CANDIDATES)}")
    if not set(found) & {"velocity", "AR"}:
        raise ArkitValueError(f"candidates={found!r} has no model for the intervals: add 'velocity' or 'AR' "
                              "(the spline is stacked with them, not alone)")
    return found


def fill_offline(frame, *, max_order: int = 8, max_donors: int = 1, flips: str = "auto",
                 threshold: float = 90.0, candidates=DEFAULT_CANDIDATES):
    """The work of ``predict_gaps_var(frame, causal=False)``: see its docstring."""
    max_order = check_order(max_order, "max_order")
    max_donors = check_order(max_donors, "max_donors")
    candidates = check_candidates(candidates)
    flips = check_option(flips, "flips", ("auto", "off"))
    threshold = check_positive(threshold, "threshold", strict=True)
    arr, df = as_frame_2d(frame, "frame", allow_nan=True)
    n, k = arr.shape
    names = list(df.columns) if df is not None else list(range(k))
    observed = np.isfinite(arr)
    empty = ~observed.any(axis=0)
    if empty.any():
        raise InsufficientDataError(f"channel {names[int(np.argmax(empty))]!r} has no observed values")
    report = {"whole_turns": {}, "branch_changes": {}, "filled_as_rotation": []}
    work = arr.copy()
    angle = [j for j, c in enumerate(names) if not _is_position(c)]
    if flips == "auto":
        for j in angle:  # whole turns: unwrap the observed samples (exact)
            rows = np.flatnonzero(observed[:, j])
            turns = int(np.sum(np.abs(np.diff(arr[rows, j])) > 180.0))
            if turns:
                work[rows, j] = np.unwrap(arr[rows, j], period=360.0)
                report["whole_turns"][names[j]] = turns
    # joints whose triples still jump after unwrapping are filled as rotation vectors
    triples = fl.joint_triples(names) if flips == "auto" and df is not None else {}
    rotation = {}
    for joint, (cols, order) in triples.items():
        idx = [names.index(c) for c in cols]
        jumps = [f for f in fl.detect_flips(work[:, idx], threshold)]
        hidden_together = np.array_equal(observed[:, idx[0]], observed[:, idx[1]]) and \
            np.array_equal(observed[:, idx[0]], observed[:, idx[2]])
        if jumps and hidden_together and not observed[:, idx[0]].all():
            report["branch_changes"][joint] = len({row for row, _, _ in jumps})
            ok = np.flatnonzero(observed[:, idx[0]])
            reference = work[ok[len(ok) // 2], idx]
            rotation[joint] = (idx, order, reference)
            work[:, idx] = np.degrees(fl.to_rotation_vectors(work[:, idx], order, reference))
            report["filled_as_rotation"].append(joint)
    values, var, mask = work.copy(), np.zeros_like(work), np.zeros(work.shape, dtype=bool)
    models = {name: _Fits() for name in names}
    for j in range(k):
        miss = ~observed[:, j]
        if not miss.any():
            continue
        donors = [c for c in range(k) if c != j and observed[miss, c].all()]
        try:
            m, v, fit = fill_channel(work, j, donors, max_order=max_order, max_donors=max_donors,
                                     candidates=candidates)
        except InsufficientDataError as exc:
            warnings.warn(f"channel {names[j]!r} was not filled: {exc}", GapWarning, stacklevel=3)
            continue
        done = miss & np.isfinite(m)
        if (miss & ~done).any():
            warnings.warn(f"channel {names[j]!r}: {int((miss & ~done).sum())} hidden frame(s) before its first "
                          "observed frames (too near the start for its models) were not filled", GapWarning,
                          stacklevel=3)
        values[done, j], var[done, j], mask[done, j] = m[done], v[done], True
        fit = OfflineFit(**{**fit.__dict__, "donors": [names[c] for c in fit.donors]})
        models[names[j]] = _Fits((a, b, fit) for a, b in runs(done))
    for joint, (idx, order, reference) in rotation.items():
        whole = mask[:, idx].all(axis=1)  # a rotation needs all three of its vector's components
        partial = np.flatnonzero(mask[:, idx].any(axis=1) & ~whole)
        for j in idx:
            mask[partial, j] = False
            values[partial, j] = np.nan
            var[partial, j] = 0.0
        rows = np.flatnonzero(whole)
        if rows.size:
            near = _nearest_triples(arr, observed[:, idx[0]], idx, rows)
            values[np.ix_(rows, idx)] = fl.from_rotation_vectors(np.radians(values[np.ix_(rows, idx)]), order,
                                                                reference, near)
    # back to the data's own convention: observed entries exactly as given; a channel whose
    # observed values all lie within +-180 gets its filled values wrapped there too
    in_rotation = {j for idx, _, _ in rotation.values() for j in idx}
    for j in angle:
        if names[j] in report["whole_turns"] and j not in in_rotation:
            fill = mask[:, j]
            if np.all(np.abs(arr[observed[:, j], j]) <= 180.0):
                values[fill, j] = (values[fill, j] + 180.0) % 360.0 - 180.0
            else:
                values[fill, j] = _nearest_turn(values[:, j], arr[:, j], observed[:, j], fill)
    values[observed] = arr[observed]
    if report["whole_turns"] or report["branch_changes"]:
        warnings.warn(f"Euler-angle flips: whole turns unwrapped in {sorted(map(str, report['whole_turns']))}; "
                      f"branch changes in {sorted(map(str, report['branch_changes']))}, filled as rotation "
                      f"vectors and converted back; see values.attrs['flips']", GapWarning, stacklevel=3)
    if df is None:
        out = GapPrediction(values, var, mask, models)
    else:
        wrap = lambda x: pd.DataFrame(x, index=df.index, columns=df.columns)  # noqa: E731
        out = GapPrediction(wrap(values), wrap(var), wrap(mask), models)
        out.values.attrs.update(df.attrs)
    if df is not None:
        out.values.attrs["flips"] = report
    return out


def _is_position(label) -> bool:
    last = label[-1] if isinstance(label, tuple) else str(label).rsplit("/", 1)[-1]
    return isinstance(last, str) and "position" in last.lower()


def _nearest_turn(filled: np.ndarray, original: np.ndarray, observed: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Filled values moved by whole turns to lie nearest the nearest observed original value."""
    ok = np.flatnonzero(observed)
    where = np.flatnonzero(rows)
    nearest = ok[np.abs(ok[None, :] - where[:, None]).argmin(axis=1)]
    ref = original[nearest]
    return filled[where] + 360.0 * np.round((ref - filled[where]) / 360.0)


def _nearest_triples(arr: np.ndarray, observed: np.ndarray, idx: list, rows: np.ndarray) -> np.ndarray:
    """For each filled row, the original triple of the nearest observed frame (the whole turns to keep)."""
    ok = np.flatnonzero(observed)
    nearest = ok[np.abs(ok[None, :] - rows[:, None]).argmin(axis=1)]
    return arr[np.ix_(nearest, idx)]
