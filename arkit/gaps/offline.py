"""Offline gap filling with an integrated vector AR model and the fixed-interval smoother.

The angles ``y_t`` (k channels: the hidden ones and the visible donors that inform them) are
modelled through their frame-to-frame changes, the angular velocities ``v_t = y_t - y_{t-1}``:

    v_t - mu = A_1 (v_{t-1} - mu) + ... + A_p (v_{t-p} - mu) + e_t,   e_t ~ N(0, Sigma)

an integrated VAR, VARIMA(p, 1, 0). In levels this is the VAR(p + 1) with a unit root

    y_t = B_1 y_{t-1} + ... + B_{p+1} y_{t-p-1} + mu + e_t,
    B_1 = I + A_1,  B_i = A_i - A_{i-1} (1 < i <= p),  B_{p+1} = -A_p,

whose block-companion form (eqs. 5-9) the Kalman filter runs with exact observations
(R = 0, the paper's ``w_n = 0``) and the Rauch-Tung-Striebel smoother runs back, so each hidden
frame is estimated from every frame: before the gap, after it, and the visible channels during it.

Why through the velocities. The model family nests what practitioners use: with ``p = 0`` and no
donor the smoother's mean is the straight line between the gap's ends (the bridge of a random
walk); with a donor whose velocity correlates with the hidden one it bends the line like the
donor, as a pattern fill does; and velocities that persist (``p >= 1``) give smooth, spline-like
bridges. The order is chosen by AICc on the observed frames, so the data decide how far the
fill departs from the straight line.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from .._validate import as_frame_2d, check_option, check_order, check_positive
from ..errors import GapWarning, InsufficientDataError
from ..kalman._recursions import backward, forward
from ..statespace import companion
from . import flips as fl
from .result import GapPrediction

__all__ = ["runs", "fit_velocity_var", "levels_coef", "smooth_integrated", "rank_donors", "pseudo_gaps",
           "fill_channel"]


def runs(complete: np.ndarray) -> list[tuple[int, int]]:
    """The maximal runs ``[a, b)`` of True in a boolean vector.

    Examples
    --------
    >>> runs(np.array([True, True, False, True]))
    [(0, 2), (3, 4)]
    """
    d = np.diff(np.r_[0, complete.astype(int), 0])
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def _regression(v_runs: list[np.ndarray], p: int, skip: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``(v_t, [v_{t-1} ... v_{t-p}])`` whose lags lie in one run; the first ``skip - p`` rows
    of each run are dropped so that every order is fitted on the same targets."""
    ys, xs = [], []
    for v in v_runs:
        if len(v) <= skip:
            continue
        ys.append(v[skip:])
        lags = [v[skip - i - 1:len(v) - i - 1] for i in range(p)]  # v_{t-1}, ..., v_{t-p}
        xs.append(np.concatenate(lags, axis=1) if p else np.zeros((len(v) - skip, 0)))
    k = v_runs[0].shape[1]
    if not ys:
        return np.zeros((0, k)), np.zeros((0, k * p))
    return np.concatenate(ys), np.concatenate(xs)


def fit_velocity_var(Y: np.ndarray, max_order: int = 6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares VAR(p) of the velocities of ``Y`` over every run of complete frames.

    The order (0 to ``max_order``, clipped to what the data support) has the least AICc,
    ``log det Sigma + 2 k q / (n - q - 1)`` with ``q = k p + 1`` coefficients per equation, every
    order fitted on the same ``n`` targets; orders whose model is explosive are passed over.

    Returns
    -------
    A : (p, k, k), Sigma : (k, k), mu : (k,)
        The coefficients, the innovation covariance (maximum likelihood) and the mean velocity.
    """
    complete = np.isfinite(Y).all(axis=1)
    v_runs = [np.diff(Y[a:b], axis=0) for a, b in runs(complete) if b - a >= 2]
    n_v = sum(len(v) for v in v_runs)
    k = Y.shape[1]
    if n_v < k + 2:
        raise InsufficientDataError(f"{n_v} velocities in complete frames; at least {k + 2} are needed "
                                    f"to fit {k} channel(s)")
    mu = np.concatenate(v_runs).mean(axis=0)
    v_runs = [v - mu for v in v_runs]
    cap = max_order
    while cap > 0 and sum(max(len(v) - cap, 0) for v in v_runs) < 2 * (k * cap + 1) + 2:
        cap -= 1
    best = None
    for p in range(cap + 1):
        A, sigma, n = _least_squares(v_runs, p, cap, k)
        sign, logdet = np.linalg.slogdet(sigma)
        q = k * p + 1
        if sign <= 0 or (p and np.max(np.abs(np.linalg.eigvals(companion(A)))) >= 1):
            continue
        aicc = logdet + 2 * k * q / (n - q - 1)
        if best is None or aicc < best[0]:
            best = (aicc, p)
    if best is None:
        raise InsufficientDataError("no stable velocity model could be fitted to the complete frames")
    A, sigma, _ = _least_squares(v_runs, best[1], best[1], k)  # the chosen order on all its targets
    return A, sigma, mu


def _least_squares(v_runs, p: int, skip: int, k: int) -> tuple[np.ndarray, np.ndarray, int]:
    target, lags = _regression(v_runs, p, skip)
    if p:
        coef, *_ = np.linalg.lstsq(lags, target, rcond=None)
        resid = target - lags @ coef
        A = coef.reshape(p, k, k).transpose(0, 2, 1)  # A[i] maps v_{t-i-1} to v_t
    else:
        resid, A = target, np.zeros((0, k, k))
    sigma = resid.T @ resid / len(target)
    # a floor far below any measurement's precision keeps Sigma invertible when a channel moves
    # deterministically (a straight line: its velocity never changes), whose fill is then exact
    floor = 1e-12 * max(1.0, float(np.mean(np.diag(sigma))))
    return A, sigma + floor * np.eye(k), len(target)


def levels_coef(A: np.ndarray) -> np.ndarray:
    """The VAR(p + 1) coefficients of the levels of an integrated VAR(p) of velocities.

    Examples
    --------
    >>> levels_coef(np.array([[[0.5]]]))[:, 0, 0].tolist()  # (1 - L)(1 - 0.5 L) = 1 - 1.5 L + 0.5 L^2
    [1.5, -0.5]
    """
    p = A.shape[0]
    k = A.shape[-1]
    B = np.zeros((p + 1, k, k))
    B[0] = np.eye(k)
    B[:p] += A
    B[1:] -= A
    return B


def smooth_integrated(Y: np.ndarray, A: np.ndarray, sigma: np.ndarray, mu: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed mean and variance of every entry of ``Y`` (NaN where hidden) under the model.

    Observations are exact (R = 0), so ``p + 1`` complete frames fix the state: the frames
    before and after a gap that matter are its ``p + 1`` neighbours on either side (and the
    visible channels in it). Each *episode* (gaps closer than ``p + 1`` frames merged) is
    smoothed on that stretch alone, the filter started from the exact state before it; this
    gives the same values as running through the whole series, in a fraction of the time.
    An episode without ``p + 1`` complete frames before it keeps its NaN.

    Returns
    -------
    mean, var : (n, k)
        ``Y`` with its hidden entries filled, and their variance (0 where observed).
    """
    n, k = Y.shape
    B = levels_coef(A)
    s = B.shape[0]  # state lags
    t = np.arange(n, dtype=float)[:, None]
    Z = Y - t * mu  # the drift of the angles, removed
    complete = np.isfinite(Z).all(axis=1)
    F = companion(B)
    G = np.zeros((F.shape[0], k))
    G[:k] = np.eye(k)
    GQG = G @ sigma @ G.T
    H = G.T.copy()
    mean, var = Y.copy(), np.zeros((n, k))
    spans = [(a, b, min(b + s, n)) for a, b in _episodes(complete, s) if a >= s and complete[a - s:a].all()]
    if not spans:
        return mean, var
    # every episode is one instance of a batched filter, started from its own exact state
    b_n, T = len(spans), max(stop - a for a, _, stop in spans)
    Zb = np.full((b_n, T, k), np.nan)
    x0 = np.empty((b_n, F.shape[0]))
    for i, (a, _, stop) in enumerate(spans):
        Zb[i, :stop - a] = Z[a:stop]
        x0[i] = F @ Z[a - s:a][::-1].ravel()  # (y_{a-1}, ..., y_{a-s}) are known exactly
    lengths = np.array([stop - a for a, _, stop in spans])
    rep = lambda m: np.repeat(m[None], b_n, axis=0)  # noqa: E731
    fw = forward(rep(F), rep(GQG), H, np.zeros((b_n, k, k)), x0, rep(GQG), Zb, lengths,
                 keep_cov=True, r_zero=True, companion=True)
    xs, Vs = backward(F, H, fw)
    for i, (a, b, _) in enumerate(spans):
        filled = xs[i, :b - a, :k] + t[a:b] * mu
        fvar = np.maximum(np.diagonal(Vs[i, :b - a, :k, :k], axis1=1, axis2=2), 0.0)
        hidden = ~np.isfinite(Y[a:b])
        mean[a:b][hidden] = filled[hidden]
        var[a:b][hidden] = fvar[hidden]
    return mean, var


def _episodes(complete: np.ndarray, s: int) -> list[tuple[int, int]]:
    """Runs of incomplete frames, merged when fewer than ``s`` complete frames separate them."""
    out: list[list[int]] = []
    for a, b in runs(~complete):
        if out and a - out[-1][1] < s:
            out[-1][1] = b
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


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


def _smooth_fill(Y: np.ndarray, max_order: int) -> tuple[np.ndarray, np.ndarray, int]:
    A, sigma, mu = fit_velocity_var(Y, max_order)
    mean, var = smooth_integrated(Y, A, sigma, mu)
    return mean[:, 0], var[:, 0], A.shape[0]


def fill_channel(Y: np.ndarray, target: int, donors: list[int], *, max_order: int = 8, max_donors: int = 2,
                 n_pseudo: int = 8) -> tuple[np.ndarray, np.ndarray, dict]:
    """Fill the hidden frames of one channel with the integrated-VAR smoother.

    The model is the target with its ``d`` best donors (:func:`rank_donors`). ``d`` runs from 0
    to ``max_donors`` and is chosen by the predictive score inside the data: gaps as long as the
    target's longest are hidden in its observed frames (:func:`pseudo_gaps`), each candidate is
    fitted without them and fills them, and the least squared error wins. Without room for a
    pseudo-gap, ``d = 1`` (or 0 without donors).

    Returns
    -------
    mean, var : (n,)
        The target's values with its gaps filled, and the fill's variance (0 where observed).
    info : dict
        ``donors`` (positions used), ``order``, ``scores`` (pseudo-gap MSE per ``d``) and
        ``pseudo_gaps`` (how many).
    """
    observed = np.isfinite(Y[:, target])
    gap_runs = runs(~observed)
    length = max((b - a for a, b in gap_runs), default=0)
    ranked = rank_donors(Y, target, donors)[:max_donors]
    choices = list(range(len(ranked) + 1))
    scores = {}
    cv = pseudo_gaps(observed, length, max_order + 2, n_pseudo) if length and len(choices) > 1 else []
    if cv:
        hide = np.zeros(len(Y), bool)
        for a, b in cv:
            hide[a:b] = True
        for d in choices:
            cols = [target] + ranked[:d]
            Ycv = Y[:, cols].copy()
            Ycv[hide, 0] = np.nan
            try:
                fill, _, _ = _smooth_fill(Ycv, max_order)
            except InsufficientDataError:
                continue
            err = fill[hide] - Y[hide, target]
            if np.all(np.isfinite(err)):
                scores[d] = float(np.mean(err**2))
    d = min(scores, key=scores.get) if scores else min(1, len(ranked))
    cols = [target] + ranked[:d]
    mean, var, order = _smooth_fill(Y[:, cols], max_order)
    return mean, var, {"donors": ranked[:d], "order": order, "scores": scores, "pseudo_gaps": len(cv)}


def fill_offline(frame, *, max_order: int = 8, max_donors: int = 1, flips: str = "auto",
                 threshold: float = 90.0):
    """The work of ``predict_gaps_var(frame, causal=False)``: see its docstring."""
    max_order = check_order(max_order, "max_order")
    max_donors = check_order(max_donors, "max_donors")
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
    models = {}
    for j in range(k):
        miss = ~observed[:, j]
        if not miss.any():
            continue
        donors = [c for c in range(k) if c != j and observed[miss, c].all()]
        try:
            m, v, info = fill_channel(work, j, donors, max_order=max_order, max_donors=max_donors)
        except InsufficientDataError as exc:
            warnings.warn(f"channel {names[j]!r} was not filled: {exc}", GapWarning, stacklevel=3)
            continue
        done = miss & np.isfinite(m)
        if (miss & ~done).any():
            warnings.warn(f"channel {names[j]!r}: {int((miss & ~done).sum())} hidden frame(s) before its first "
                          f"{info['order'] + 1} observed frames were not filled", GapWarning, stacklevel=3)
        values[done, j], var[done, j], mask[done, j] = m[done], v[done], True
        models[names[j]] = dict(info, donors=[names[c] for c in info["donors"]])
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
