"""Offline gap filling: model-based candidate fills of each channel, stacked by pseudo-gaps.

Each hidden channel gets several candidate fills (:mod:`arkit.gaps.smoother`), each the
Rauch-Tung-Striebel smoother of a linear model observed exactly, so each uses the frames before
and after the gap and the visible channels in it:

* ``"velocity"``: the integrated VAR of the channel's velocities alone (order by AICc); with no
  persistence its fill is the straight line between the gap's ends;
* ``"velocity + d donors"``: the same with the ``d`` visible channels whose velocities correlate
  best with the channel's (:func:`~arkit.gaps.stacking.rank_donors`), so the fill bends like them, as a donor pattern
  fill does;
* ``"AR"``: the stationary AR of the channel's angles (Burg, order by AIC, the paper's model,
  on the longest observed run: exactly ``predict_gaps(causal=False)``), which returns to the
  motion's own cycle where an integrated model drifts;
* ``"AR all runs"``: the same family fitted by least squares on every observed run (order by
  AICc), so that both sides of a gap count; refitted around pseudo-gaps it keeps most of its data,
  where the longest-run fit is left with the longest stretch between two pseudo-gaps;
* ``"spline"`` (not in the default :data:`DEFAULT_CANDIDATES`): the cubic spline through the
  channel's observed frames, the curvature-minimising bridge; it needs no model, and it blows up
  inside long gaps in a way the pseudo-gaps elsewhere do not see.

Which to trust is decided inside the data, never by a benchmark (:mod:`arkit.gaps.stacking`):
gaps as long as the channel's longest are hidden in its own observed frames, every candidate is
refitted without them and fills them, and the fill is the convex combination of the candidates
with the least squared error there (stacking in Breiman's sense). The channels hidden together (a
limb: :func:`fill_offline` groups the channels whose hidden frames are the same) share one set of
weights, fitted on all their pseudo-gaps, and the weights are shrunk toward equal weights when the
pseudo-gaps are few (:func:`~arkit.gaps.stacking.pooled_weights`). The fill's variance is the
model candidates' variance under the same weights, scaled so that the 95% intervals cover 95% of
the pseudo-gaps' frames (never narrowed: :func:`~arkit.gaps.stacking.interval_scale`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._validate import as_frame_2d, check_option, check_order, check_positive, check_probability
from ..errors import ArkitTypeError, ArkitValueError, GapWarning, InsufficientDataError, ShapeError, UnknownNameError
from . import flips as fl
from .result import GapPrediction
from .smoother import (fit_stationary_ar, fit_stationary_var, fit_velocity_var, levels_coef, runs, smooth_exact,
                       smooth_integrated)
from .stacking import PRIOR_GAPS, interval_scale, pooled_weights, pseudo_gaps, rank_donors, stack_weights
from . import velocity_fill

# the names of arkit.gaps.smoother and arkit.gaps.stacking stay importable from here (they lived here)
__all__ = ["runs", "fit_velocity_var", "levels_coef", "smooth_integrated", "rank_donors", "pseudo_gaps",
           "stack_weights", "pooled_weights", "interval_scale", "OfflineFit", "fill_channels", "fill_channel",
           "fill_offline", "check_candidates", "CANDIDATES", "DEFAULT_CANDIDATES"]

#: The candidate families of :func:`fill_channels` (the velocity family with 0 to ``max_donors`` donors).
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
    group : list
        The channels that share the weights and the scale (this one among them).

    Examples
    --------
    >>> fit = OfflineFit({"velocity": 0.25, "AR": 0.75}, pseudo_gaps=8, scale=1.3)
    >>> max(fit.weights, key=fit.weights.get), fit.scale
    ('AR', 1.3)
    """

    weights: dict
    scores: dict = field(default_factory=dict)
    donors: list = field(default_factory=list)
    velocity_order: int | None = None
    ar_order: int | None = None
    pseudo_gaps: int = 0
    scale: float = 1.0
    group: list = field(default_factory=list)


class _Fits(list):
    """A channel's ``[(start, stop, OfflineFit)]``; the former dict keys still work, deprecated."""

    _OLD = {"donors": "donors", "order": "velocity_order", "scores": "scores", "pseudo_gaps": "pseudo_gaps"}

    def __getitem__(self, key):
        if isinstance(key, str) and key in self._OLD:
            warnings.warn(f"models[channel][{key!r}] is deprecated: models[channel] lists (start, stop, "
                          f"OfflineFit) like the causal path; use models[channel][0][2].{self._OLD[key]}",
                          DeprecationWarning, stacklevel=2)
            if not len(self):  # the old dict had no entry for a channel without gaps
                raise UnknownNameError(f"models[channel][{key!r}]: the channel has no gap, so no offline fit")
            return getattr(super().__getitem__(0)[2], self._OLD[key])
        return super().__getitem__(key)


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
    try:  # the same family on every observed run (the plain one sees only the longest)
        B, sigma, m = fit_stationary_var(y[:, None], max_order + 1)
        if B.shape[0]:
            mean, var = smooth_exact(y[:, None], B, sigma, m)
            out["AR all runs"] = (mean[:, 0], var[:, 0], {"ar_order": B.shape[0]})
    except (InsufficientDataError, ArkitValueError):
        pass
    seen = np.flatnonzero(np.isfinite(y))
    if seen.size >= 4:
        from scipy.interpolate import CubicSpline

        fill = y.copy()
        hidden = np.flatnonzero(~np.isfinite(y) & (np.arange(len(y)) > seen[0]) & (np.arange(len(y)) < seen[-1]))
        fill[hidden] = CubicSpline(seen, y[seen])(hidden)
        out["spline"] = (fill, None, {})
    return out


@dataclass
class _Channel:
    """One target's candidates: on all frames (``full``) and refitted without its pseudo-gaps."""

    target: int
    full: dict
    cv: list
    hide: np.ndarray | None = None
    trial: dict = field(default_factory=dict)
    ranked: list = field(default_factory=list)


def _prepare(Y, target, donors, max_order, max_donors, n_pseudo, candidates) -> _Channel:
    observed = np.isfinite(Y[:, target])
    length = max((b - a for a, b in runs(~observed)), default=0)
    ranked = rank_donors(Y, target, donors)[:max_donors]
    keep = lambda found: {n: c for n, c in found.items() if n.split(" ")[0] in candidates}  # noqa: E731
    full = keep(_candidates(Y, target, ranked, max_order, max_donors))
    if not full:
        raise InsufficientDataError("no candidate fill could be fitted")
    cv = pseudo_gaps(observed, length, max_order + 2, n_pseudo) if length else []
    ch = _Channel(target, full, cv, ranked=ranked)
    if cv:
        ch.hide = np.zeros(len(Y), bool)
        for a, b in cv:
            ch.hide[a:b] = True
        Ycv = Y.copy()
        Ycv[ch.hide, target] = np.nan
        ch.trial = {n: c for n, c in keep(_candidates(Ycv, target, ranked, max_order, max_donors)).items()
                    if n in full and np.all(np.isfinite(c[0][ch.hide]))}
    return ch


def fill_channels(Y: np.ndarray, targets: list[int], donors: list[int], *, max_order: int = 8,
                  max_donors: int = 1, n_pseudo: int = 8, candidates=DEFAULT_CANDIDATES, alpha: float = 0.05,
                  prior: float = PRIOR_GAPS) -> list[tuple[np.ndarray, np.ndarray, OfflineFit]]:
    """Fill the hidden frames of several channels with one set of stacking weights (module docstring).

    Each target gets its candidate fills and its own pseudo-gaps; the weights are those of the
    whole group (:func:`~arkit.gaps.stacking.pooled_weights` over every target's pseudo-gap
    frames, shrunk toward equal weights by ``prior`` pseudo-gaps), and so is the interval scale.
    Give the channels hidden together (one limb): they share the motion, so their pseudo-gaps are
    evidence about the same choice. A single target is stacked alone.

    Parameters
    ----------
    Y : (n, k)
        The channels, NaN where hidden; the columns ``targets`` are filled.
    targets : list of int
        The columns to fill, stacked together.
    donors : list of int
        Columns observed wherever the targets are hidden (ranked per target by :func:`~arkit.gaps.stacking.rank_donors`).
    max_order, max_donors : int
        The largest velocity-VAR order and number of donors.
    n_pseudo : int
        Pseudo-gaps per target to score the candidates on.
    candidates : sequence of {"velocity", "AR", "spline"}
        The families to stack (default :data:`DEFAULT_CANDIDATES`).
    alpha : float
        The intervals' level that the scale is fitted for (``1 - alpha`` coverage).
    prior : float
        The equal-weight prior's strength in pseudo-gaps (:data:`~arkit.gaps.stacking.PRIOR_GAPS`);
        without room for any pseudo-gap the weights are equal.

    Returns
    -------
    list of (mean, var, OfflineFit), one per target
        ``mean`` and ``var`` (n,): the target's values with its gaps filled, and the fill's
        variance (0 where observed).

    Examples
    --------
    Two channels hidden together, with a visible third as donor: one set of weights, and
    variances only where a value was filled:

    >>> rng = np.random.default_rng(0)
    >>> Y = rng.standard_normal((300, 3)).cumsum(axis=0)
    >>> Y[150:165, :2] = np.nan
    >>> (m0, v0, fit0), (m1, v1, fit1) = fill_channels(Y, [0, 1], [2])
    >>> fit0.weights == fit1.weights, fit0.group, fit0.pseudo_gaps
    (True, [0, 1], 4)
    >>> bool(np.all(v0[150:165] > 0) and np.all(v0[:150] == 0))
    True
    """
    Y, targets, donors = _check_columns(Y, targets, donors)
    max_order, max_donors = check_order(max_order, "max_order"), check_order(max_donors, "max_donors")
    n_pseudo = check_order(n_pseudo, "n_pseudo")
    candidates, alpha = check_candidates(candidates), check_probability(alpha, "alpha")
    prior = check_positive(prior, "prior")
    chans = [_prepare(Y, j, donors, max_order, max_donors, n_pseudo, candidates) for j in targets]
    names = [n for n in chans[0].trial if all(n in c.trial for c in chans)] if all(c.trial for c in chans) else []
    if names:
        groups = [chans]
    else:  # nothing every target can be scored on: each is stacked on its own
        groups = [[c] for c in chans]
    out = {}
    for group in groups:
        out.update(_stack(Y, group, names or None, alpha, prior))
    return [out[j] for j in targets]


def _check_columns(Y, targets, donors) -> tuple[np.ndarray, list[int], list[int]]:
    """``fill_channels``' data and column choices, validated: a 2-D float array, distinct targets
    and donors (no target among the donors), each an integer position of a column of ``Y``."""
    try:
        Y = np.asarray(Y, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ArkitTypeError(f"Y must be a 2-D array of numbers: {exc}") from None
    if Y.ndim != 2:
        raise ShapeError(f"Y must be 2-D (frames x channels), got {Y.ndim}-D")
    cols = {}
    for name, given in (("targets", targets), ("donors", donors)):
        if isinstance(given, (str, bytes)) or not np.iterable(given):
            raise ArkitTypeError(f"{name} must be a list of column positions, got {given!r}")
        cols[name] = [check_order(j, name) for j in given]
        bad = [j for j in cols[name] if j >= Y.shape[1]]
        if bad:
            raise ArkitValueError(f"{name} {bad} out of range: Y has {Y.shape[1]} columns")
        if len(set(cols[name])) < len(cols[name]):
            raise ArkitValueError(f"{name} {cols[name]} repeats a column")
    if not cols["targets"]:
        raise ArkitValueError("targets is empty: name at least one column to fill")
    if set(cols["targets"]) & set(cols["donors"]):
        raise ArkitValueError(f"columns {sorted(set(cols['targets']) & set(cols['donors']))} are both targets "
                              "and donors: a donor must be observed where the targets are hidden")
    return Y, cols["targets"], cols["donors"]


def _stack(Y, group: list, names, alpha: float, prior: float) -> dict:
    """Fill every channel of ``group`` with the weights of their pooled pseudo-gaps."""
    if names is None:  # one channel alone
        names = list(group[0].trial)
    scores, weights, scale = {}, {}, 1.0
    if names:
        P = np.concatenate([np.column_stack([c.trial[n][0][c.hide] for n in names]) for c in group])
        truth = np.concatenate([Y[c.hide, c.target] for c in group])
        n_gaps = len({g for c in group for g in c.cv})
        w = pooled_weights(P, truth, n_gaps, prior)
        weights = {n: float(wi) for n, wi in zip(names, w) if wi > 0}
        v_cv = np.concatenate([_stacked_variance(c.trial, weights, c.hide) for c in group])
        scale = interval_scale(P @ w - truth, v_cv, alpha)
        for c in group:
            scores[c.target] = {n: float(np.mean((c.trial[n][0][c.hide] - Y[c.hide, c.target]) ** 2)) for n in names}
    else:  # no pseudo-gap anywhere: equal weights over what every channel has
        common = [n for n in group[0].full if all(n in c.full for c in group)]
        weights = {n: 1.0 / len(common) for n in common} if common else {}
    out = {}
    members = [c.target for c in group]
    for c in group:
        w = weights if weights and all(n in c.full for n in weights) else {n: 1.0 / len(c.full) for n in c.full}
        mean, var = _combine(c.full, w)
        used = max((n for n in w if n.startswith("velocity")), key=lambda n: len(c.full[n][2]["donors"]),
                   default=None)
        info = c.full[used][2] if used else {}
        fit = OfflineFit(dict(w), scores.get(c.target, {}), info.get("donors", []), info.get("velocity_order"),
                         next((c.full[n][2]["ar_order"] for n in ("AR", "AR all runs") if n in w), None), len(c.cv),
                         scale, members)
        out[c.target] = (mean, scale**2 * var, fit)
    return out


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


def fill_channel(Y: np.ndarray, target: int, donors: list[int], *, max_order: int = 8, max_donors: int | None = None,
                 n_pseudo: int = 8, candidates=None, alpha: float | None = None):
    """Deprecated: one channel's offline fill, in either form of the releases before. Use :func:`fill_channels`.

    Called with ``candidates=`` or ``alpha=`` (the release before), it is
    ``fill_channels(Y, [target], donors, ...)[0]``: ``(mean, var, OfflineFit)``, ``max_donors`` 1 by
    default. Otherwise it is the first offline filler, the velocity VARs alone
    (:func:`arkit.gaps.velocity_fill.fill_velocity`, ``max_donors`` 2 by default): ``(mean, var,
    info)`` with ``info`` a dict.

    Examples
    --------
    >>> y = np.r_[np.arange(10.0), np.nan, np.nan, np.arange(12.0, 30.0)]
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", DeprecationWarning)
    ...     mean, var, fit = fill_channel(y[:, None], 0, [], candidates=("AR",))
    >>> type(fit).__name__, bool(np.all(var[10:12] > 0))
    ('OfflineFit', True)
    """
    warnings.warn("fill_channel is deprecated and will be removed in the next release: use "
                  "fill_channels(Y, [target], donors)[0] (stacked candidates, an OfflineFit per channel; "
                  "candidates=('velocity',) for the velocity models alone)", DeprecationWarning, stacklevel=2)
    if candidates is None and alpha is None:
        return velocity_fill.fill_velocity(Y, target, donors, max_order=max_order, n_pseudo=n_pseudo,
                                           max_donors=2 if max_donors is None else max_donors)
    return fill_channels(Y, [target], donors, max_order=max_order, n_pseudo=n_pseudo,
                         max_donors=1 if max_donors is None else max_donors,
                         candidates=DEFAULT_CANDIDATES if candidates is None else candidates,
                         alpha=0.05 if alpha is None else alpha)[0]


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
    if not np.iterable(candidates):
        raise ArkitTypeError(f"candidates must be a sequence of names of {list(CANDIDATES)}, got {candidates!r}")
    found = tuple(dict.fromkeys(check_option(c, "candidates", {n.lower(): n for n in CANDIDATES})
                                for c in candidates))
    if not found:
        raise ArkitValueError(f"candidates is empty; name at least one of {list(CANDIDATES)}")
    if not set(found) & {"velocity", "AR"}:
        raise ArkitValueError(f"candidates={found!r} has no model for the intervals: add 'velocity' or 'AR' "
                              "(the spline is stacked with them, not alone)")
    return found


def fill_offline(frame, *, max_order: int = 8, max_donors: int = 1, flips: str = "auto",
                 threshold: float = 90.0, candidates=DEFAULT_CANDIDATES, prior: float = PRIOR_GAPS
                 ) -> GapPrediction:
    """The work of ``predict_gaps_var(frame, causal=False)``: see its docstring.

    The channels whose hidden frames are the same (a hidden limb) are filled together by
    :func:`fill_channels`, with one set of stacking weights; ``prior`` is the strength of its
    equal-weight prior in pseudo-gaps.

    Examples
    --------
    >>> t = np.arange(300.0)
    >>> frame = pd.DataFrame({"elbow": 20 * np.sin(t / 9), "wrist": 10 * np.cos(t / 9),
    ...                       "knee": 15 * np.sin(t / 9 + 1)})
    >>> frame.iloc[120:140, :2] = np.nan
    >>> gp = fill_offline(frame)
    >>> gp.models["elbow"][0][2].group
    ['elbow', 'wrist']
    >>> bool(gp.mask["elbow"].iloc[120:140].all())
    True
    """
    max_order = check_order(max_order, "max_order")
    max_donors = check_order(max_donors, "max_donors")
    candidates = check_candidates(candidates)
    flips = check_option(flips, "flips", ("auto", "off"))
    threshold = check_positive(threshold, "threshold", strict=True)
    prior = check_positive(prior, "prior")
    arr, df = as_frame_2d(frame, "frame", allow_nan=True)
    n, k = arr.shape
    names = list(df.columns) if df is not None else list(range(k))
    observed = np.isfinite(arr)
    empty = ~observed.any(axis=0)
    if empty.any():
        raise InsufficientDataError(f"channel {names[int(np.argmax(empty))]!r} has no observed values")
    prep = fl.prepare_flips(arr, names, threshold, triples=flips == "auto" and df is not None) \
        if flips == "auto" else fl.FlipPlan(arr.copy())
    work = prep.work
    values, var, mask = work.copy(), np.zeros_like(work), np.zeros(work.shape, dtype=bool)
    models = {name: _Fits() for name in names}
    groups: dict[tuple[bool, bytes], list[int]] = {}
    for j in range(k):  # the channels hidden on the same frames, of one kind, are stacked together
        if not observed[:, j].all():
            kind = fl._is_position(names[j])  # positions and angles differ in units: stacked apart
            groups.setdefault((kind, np.packbits(~observed[:, j]).tobytes()), []).append(j)
    for group in groups.values():
        miss = ~observed[:, group[0]]
        donors = [c for c in range(k) if c not in group and observed[miss, c].all()]
        options = dict(max_order=max_order, max_donors=max_donors, candidates=candidates, prior=prior)
        try:
            filled = dict(zip(group, fill_channels(work, group, donors, **options)))
        except InsufficientDataError:  # a channel no candidate fits: the others stacked without it
            filled = {}
            for j in group:
                try:
                    filled[j] = fill_channels(work, [j], donors, **options)[0]
                except InsufficientDataError as exc:
                    warnings.warn(f"channel {names[j]!r} was not filled: {exc}", GapWarning, stacklevel=3)
        for j, (m, v, fit) in filled.items():
            done = miss & np.isfinite(m)
            if (miss & ~done).any():
                warnings.warn(f"channel {names[j]!r}: {int((miss & ~done).sum())} hidden frame(s) before its "
                              "first observed frames (too near the start for its models) were not filled",
                              GapWarning, stacklevel=3)
            values[done, j], var[done, j], mask[done, j] = m[done], v[done], True
            fit = OfflineFit(**{**fit.__dict__, "donors": [names[c] for c in fit.donors],
                                "group": [names[c] for c in fit.group]})
            models[names[j]] = _Fits((a, b, fit) for a, b in runs(done))
    fl.restore_flips(prep, values, var, mask, arr, names)
    values[observed] = arr[observed]
    report = prep.report
    if report["whole_turns"] or report["branch_changes"]:
        warnings.warn(f"Euler-angle flips: whole turns unwrapped in {sorted(map(str, report['whole_turns']))}; "
                      f"branch changes in {sorted(map(str, report['branch_changes']))}, filled as rotation "
                      f"vectors and converted back; see values.attrs['flips']", GapWarning, stacklevel=3)
    if df is None:
        return GapPrediction(values, var, mask, models)
    wrap = lambda x: pd.DataFrame(x, index=df.index, columns=df.columns)  # noqa: E731
    out = GapPrediction(wrap(values), wrap(var), wrap(mask), models)
    out.values.attrs.update(df.attrs)
    out.values.attrs["flips"] = report
    return out
