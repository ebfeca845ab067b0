"""The CMU-Mocap short-term prediction protocol of Li et al. (CVPR 2018), as reused by LTD.

The protocol of the human-motion-prediction literature on the CMU exponential-map set
(Li, Zhang, Lee and Lee, "Convolutional Sequence to Sequence Model for Human Dynamics",
CVPR 2018; Mao, Liu, Salzmann and Li, "Learning Trajectory Dependencies for Human Motion
Prediction", ICCV 2019 -- "LTD"), written out from how their evaluation code reads:

1. Each file (117 numbers a line: root position, then 38 exponential maps) is read whole and
   down-sampled by 2, keeping the even rows ``0, 2, 4, ...``.
2. For every file, a fresh ``numpy.random.RandomState(1234567890)`` draws 8 window starts
   ``i = randint(0, n - 75)`` over its ``n`` down-sampled frames. Window ``i`` seeds with
   frames ``i .. i + 49`` (50 frames) and is scored on the next 25, ``i + 50 .. i + 74``.
3. The root (columns 0-5: position and orientation) is set to zero in prediction and truth,
   and the channels whose standard deviation over the training set is below ``1e-4`` are
   copied from the truth (they are constant; the published models do not predict them).
4. Every 3-vector is turned into a rotation matrix ``R = exp([r]x)`` (Rodrigues) and into
   Euler angles by :func:`expmap_to_euler`; the error of a window at a frame is the
   Euclidean norm of the difference of the 117 Euler angles, in radians, not wrapped.
5. The error at a horizon is its mean over the windows of an action; the table reports
   the frames ``1, 3, 7, 9, 13, 24`` of the target (80, 160, 320, 400, 560 and 1000 ms at
   the protocol's 25 frames a second), and the average over actions.

A predictor here is a callable ``(seed, steps) -> prediction`` on arrays of shape
(50, 117) and (steps, 117). A predictor that learns from a corpus also has
``fit(sequences) -> predictor``, a fitted copy; :func:`cmu_benchmark` calls it with the
training sequences only (leave-one-sequence-out: never the one being predicted).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ..errors import ArkitTypeError, ArkitValueError, DataFormatError, ShapeError

__all__ = ["LTD_PUBLISHED", "HORIZONS_MS", "load_cmu_sequence", "protocol_windows", "expmap_to_euler",
           "euler_error", "used_channels", "cmu_benchmark", "cmu_table", "action_of", "zero_velocity",
           "ARSeed", "PopulationDirect", "Averaged"]

#: LTD's published CMU-Mocap average (its README), radians, by horizon in ms.
LTD_PUBLISHED = {80: 0.25, 160: 0.39, 320: 0.68, 400: 0.79, 1000: 1.33}
#: The reported horizons (ms) and their frame index in the 25-frame target.
HORIZONS_MS = {80: 1, 160: 3, 320: 7, 400: 9, 560: 13, 1000: 24}
SEED_FRAMES, TARGET_FRAMES, N_WINDOWS, RNG_SEED = 50, 25, 8, 1234567890
WIDTH = 117


def load_cmu_sequence(path: str | os.PathLike) -> np.ndarray:
    """A CMU exponential-map file down-sampled by 2 as the protocol does: rows ``0, 2, 4, ...``.

    The first row (the converter's T-pose frame) is kept, as in the original code.

    Examples
    --------
    >>> from arkit import datasets
    >>> load_cmu_sequence(datasets.path("cmu_expmap_walking_1")).shape[1]
    117
    """
    try:
        data = np.loadtxt(path, delimiter=",", ndmin=2)
    except ValueError as exc:
        raise DataFormatError(f"{os.fspath(path)!r} is not a table of comma-separated numbers: {exc}") from None
    if data.shape[1] != WIDTH or not np.all(np.isfinite(data)):
        raise DataFormatError(f"{os.fspath(path)!r}: expected {WIDTH} finite numbers a line, got {data.shape[1]}")
    return data[::2]


def protocol_windows(n_frames: int, n_windows: int = N_WINDOWS, seed: int = RNG_SEED) -> np.ndarray:
    """The window starts of one sequence: ``n_windows`` draws of ``randint(0, n - 75)``
    from a fresh ``RandomState(seed)``, as the original code draws them.

    Examples
    --------
    >>> protocol_windows(200)
    array([  2, 102,  47,  12,  51,  33,  43, 105])
    """
    span = SEED_FRAMES + TARGET_FRAMES
    if n_frames <= span:
        raise ArkitValueError(f"a sequence of {n_frames} frames is too short for a {span}-frame window")
    rng = np.random.RandomState(seed)
    return np.array([rng.randint(0, n_frames - span) for _ in range(n_windows)])


def expmap_to_euler(r: np.ndarray) -> np.ndarray:
    """Euler angles of the rotations ``exp([r]x)``, as the protocol's ``rotmat2euler`` reads them.

    With ``R = exp([r]x)``: ``e2 = -asin(R[0, 2])``, ``e1 = atan2(R[1, 2], R[2, 2])``,
    ``e3 = atan2(R[0, 1], R[0, 0])`` (the negated intrinsic X-Y-Z angles of ``R``), and at
    gimbal lock (``R[0, 2] = +-1``) ``e3 = 0``, ``e2 = -+pi/2``, ``e1 = atan2(R[0, 1], R[0, 2])``.

    Parameters
    ----------
    r : array, shape (..., 3)
        Rotation vectors (axis times angle, radians).

    Examples
    --------
    >>> np.round(expmap_to_euler(np.array([0.3, 0.0, 0.0])), 6) + 0.0
    array([-0.3,  0. ,  0. ])
    """
    r = np.asarray(r, dtype=float)
    if r.shape[-1:] != (3,):
        raise ShapeError(f"r must end in an axis of 3, got shape {r.shape}")
    theta = np.linalg.norm(r, axis=-1, keepdims=True)
    k = r / (theta + np.finfo(np.float32).eps)          # the protocol's guard at theta = 0
    K = np.zeros(r.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    K = K - np.swapaxes(K, -1, -2)
    s, c = np.sin(theta)[..., None], np.cos(theta)[..., None]
    R = np.eye(3) + s * K + (1 - c) * (K @ K)              # Rodrigues: R = exp([r]x)
    r02 = R[..., 0, 2]
    lock = np.abs(r02) == 1.0
    e2 = -np.arcsin(np.clip(r02, -1.0, 1.0))
    cos2 = np.where(lock, 1.0, np.cos(e2))
    e1 = np.arctan2(R[..., 1, 2] / cos2, R[..., 2, 2] / cos2)
    e3 = np.arctan2(R[..., 0, 1] / cos2, R[..., 0, 0] / cos2)
    dlta = np.arctan2(R[..., 0, 1], R[..., 0, 2])
    e1 = np.where(lock, dlta, e1)
    e2 = np.where(lock, np.where(r02 == -1.0, np.pi / 2, -np.pi / 2), e2)
    e3 = np.where(lock, 0.0, e3)
    return np.stack([e1, e2, e3], axis=-1)


def used_channels(training: Sequence[np.ndarray]) -> np.ndarray:
    """The channels the protocol scores: standard deviation over the training frames at least
    ``1e-4``, the root (0-5) excluded. A boolean mask of length 117."""
    allframes = np.concatenate([np.asarray(s, dtype=float) for s in training])
    mask = allframes.std(axis=0) >= 1e-4
    mask[:6] = False
    return mask


def euler_error(pred: np.ndarray, truth: np.ndarray, used: np.ndarray | None = None) -> np.ndarray:
    """The protocol's error per frame: ``|| euler(pred) - euler(truth) ||_2`` over the 117 angles.

    ``pred`` and ``truth`` have shape (..., steps, 117); the root is zeroed in both and the
    channels outside ``used`` are taken from ``truth``. Returns shape (..., steps), radians.

    Examples
    --------
    >>> truth = np.zeros((2, 117))
    >>> pred = truth.copy(); pred[:, 6] = 0.1
    >>> np.round(euler_error(pred, truth), 6)
    array([0.1, 0.1])
    """
    pred = np.array(pred, dtype=float)
    truth = np.array(truth, dtype=float)
    if pred.shape != truth.shape or pred.shape[-1] != WIDTH:
        raise ShapeError(f"pred and truth must both be (..., steps, {WIDTH}), got {pred.shape} and {truth.shape}")
    if used is not None:
        pred[..., ~np.asarray(used, dtype=bool)] = truth[..., ~np.asarray(used, dtype=bool)]
    pred[..., :6] = 0.0
    truth[..., :6] = 0.0
    shape = pred.shape[:-1] + (WIDTH // 3, 3)
    d = expmap_to_euler(pred.reshape(shape)) - expmap_to_euler(truth.reshape(shape))
    return np.linalg.norm(d.reshape(pred.shape), axis=-1)


def action_of(name: str) -> str:
    """``"walking_3"`` -> ``"walking"``: the action a CMU file name belongs to."""
    return re.sub(r"_\d+$", "", os.path.splitext(os.path.basename(str(name)))[0])


def _predict(predictor, seed: np.ndarray, pname: str) -> np.ndarray:
    out = np.asarray(predictor(seed.copy(), TARGET_FRAMES), dtype=float)
    if out.shape != (TARGET_FRAMES, WIDTH) or not np.all(np.isfinite(out)):
        raise ArkitValueError(f"predictor {pname!r} returned shape {out.shape} or non-finite values; "
                              f"expected finite ({TARGET_FRAMES}, {WIDTH})")
    return out


def cmu_benchmark(sequences: Mapping[str, np.ndarray], predictors: Mapping[str, object], *,
                  held_out: Sequence[str] | None = None, training: Mapping[str, np.ndarray] | None = None
                  ) -> pd.DataFrame:
    """Score predictors on the protocol's windows of ``held_out`` sequences.

    Leave-one-sequence-out by default: each sequence of ``sequences`` is predicted by
    predictors fitted (``fit``) on the others, and the used channels are computed on the
    others. With ``training`` given, predictors are fitted once on it and every sequence of
    ``sequences`` is a test sequence (the standard split: fit on train, score on test).

    Parameters
    ----------
    sequences : mapping name -> array (frames, 117)
        Down-sampled sequences (:func:`load_cmu_sequence`); names like ``"walking_1"``.
    predictors : mapping name -> predictor
        Callables ``(seed, steps) -> (steps, 117)``; those with ``fit(list of arrays)`` are fitted.
    held_out : sequence of str, optional
        Score only these names (default all).
    training : mapping name -> array, optional
        A separate training corpus.

    Returns
    -------
    DataFrame
        One row per predictor, sequence, window and horizon: ``predictor, action, sequence,
        window, horizon_ms, error`` (radians).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> seqs = {f"walking_{i}": np.cumsum(0.01 * rng.standard_normal((120, 117)), axis=0) for i in (1, 2)}
    >>> hold = lambda seed, steps: np.repeat(seed[-1:], steps, axis=0)
    >>> e = cmu_benchmark(seqs, {"zero velocity": hold})
    >>> sorted(e["horizon_ms"].unique().tolist())[:3], len(e)
    ([80, 160, 320], 96)
    """
    if not isinstance(sequences, Mapping) or not sequences:
        raise ArkitTypeError("sequences must be a non-empty mapping name -> array")
    names = list(sequences) if held_out is None else list(held_out)
    unknown = [n for n in names if n not in sequences]
    if unknown:
        raise ArkitValueError(f"held_out names not in sequences: {unknown}")
    rows = []
    fitted_once = None
    if training is not None:
        train = [np.asarray(s, dtype=float) for s in training.values()]
        fitted_once = ({p: (q.fit(train) if hasattr(q, "fit") else q) for p, q in predictors.items()},
                       used_channels(train))
    for name in names:
        seq = np.asarray(sequences[name], dtype=float)
        if seq.ndim != 2 or seq.shape[1] != WIDTH:
            raise ShapeError(f"sequence {name!r} must be (frames, {WIDTH}), got {seq.shape}")
        if fitted_once is None:
            train = [np.asarray(s, dtype=float) for n, s in sequences.items() if n != name]
            if not train:
                raise ArkitValueError("leave-one-sequence-out needs at least two sequences")
            fitted = {p: (q.fit(train) if hasattr(q, "fit") else q) for p, q in predictors.items()}
            used = used_channels(train)
        else:
            fitted, used = fitted_once
        starts = protocol_windows(len(seq))
        truth = np.stack([seq[i + SEED_FRAMES:i + SEED_FRAMES + TARGET_FRAMES] for i in starts])
        for pname, p in fitted.items():
            pred = np.stack([_predict(p, seq[i:i + SEED_FRAMES], pname) for i in starts])
            err = euler_error(pred, truth, used)
            for w in range(len(starts)):
                for ms, j in HORIZONS_MS.items():
                    rows.append((pname, action_of(name), name, w, ms, float(err[w, j])))
    return pd.DataFrame(rows, columns=["predictor", "action", "sequence", "window", "horizon_ms", "error"])


def cmu_table(errors: pd.DataFrame) -> pd.DataFrame:
    """Mean error per predictor and action at each horizon, with the average over actions
    (the protocol's ``"average"`` row: the mean of the per-action means).

    Examples
    --------
    >>> e = pd.DataFrame({"predictor": "p", "action": ["a", "a", "b"], "sequence": "s", "window": 0,
    ...                   "horizon_ms": 80, "error": [1.0, 3.0, 4.0]})
    >>> cmu_table(e)["80"].tolist()
    [2.0, 4.0, 3.0]
    """
    per = errors.groupby(["predictor", "action", "horizon_ms"])["error"].mean().unstack("horizon_ms")
    avg = per.groupby(level="predictor").mean()
    avg.index = pd.MultiIndex.from_arrays([avg.index, ["average"] * len(avg)], names=["predictor", "action"])
    table = pd.concat([per, avg]).sort_index(level="predictor", sort_remaining=False)
    table.columns = [str(c) for c in table.columns]
    return table


def zero_velocity(seed: np.ndarray, steps: int) -> np.ndarray:
    """The protocol's zero-velocity baseline: the last seed frame, held."""
    return np.repeat(np.asarray(seed, dtype=float)[-1:], steps, axis=0)


class ARSeed:
    """Univariate AR per channel (:func:`arkit.fit_ar`, order by AIC), fitted on each window's
    50-frame seed alone and iterated; constant channels are held. Learns nothing across
    sequences: the paper's model as a baseline."""

    def __init__(self, method: str = "burg"):
        self.method = method

    def __repr__(self) -> str:
        return f"ARSeed({self.method!r})"

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        import warnings

        from ..ar.fit import fit_ar
        out = zero_velocity(seed, steps)
        for j in range(6, seed.shape[1]):
            x = seed[:, j]
            if np.ptp(x) < 1e-12:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                m = fit_ar(x, method=self.method).model
            out[:, j] = _iterate(m.coef, m.mean, x, steps)
        return out


def _iterate(coef: np.ndarray, mean: float, x: np.ndarray, steps: int) -> np.ndarray:
    """The AR recursion run past the data: the Kalman prediction (eqs. 16-17) of a fully
    observed history, ``x_{n+h} - mu = sum_i a_i (x_{n+h-i} - mu)``."""
    p = len(coef)
    z = list(np.asarray(x, dtype=float)[len(x) - p:] - mean) if p else []
    out = np.empty(steps)
    for h in range(steps):
        nxt = float(np.dot(coef, z[::-1][:p])) if p else 0.0
        z.append(nxt)
        out[h] = nxt + mean
    return out


class PopulationDirect:
    """A direct multi-step ridge model of all channels' displacements on their recent
    velocities (:func:`arkit.var.direct.fit_direct`), learned on the training sequences;
    lags and penalty by leave-one-sequence-out inside them. The T-pose first frame of each
    training file is dropped; the root and the constant channels are held."""

    def __init__(self, lags=(1, 2, 4, 8), model=None, used=None):
        self.lags = tuple(lags)
        self.model, self.used = model, used

    def __repr__(self) -> str:
        return f"PopulationDirect(lags={self.lags})" if self.model is None else \
            f"PopulationDirect(lags={self.model.lags}, penalty={self.model.penalty:g})"

    def fit(self, sequences) -> "PopulationDirect":
        from ..var.direct import fit_direct
        used = used_channels(sequences)
        model = fit_direct([np.asarray(s)[1:, used] for s in sequences], TARGET_FRAMES, self.lags)
        return PopulationDirect(self.lags, model, used)

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        if self.model is None:
            raise ArkitValueError("PopulationDirect must be fitted first (fit(sequences))")
        out = zero_velocity(seed, steps)
        out[:, self.used] = self.model.predict(np.asarray(seed, dtype=float)[:, self.used], steps)
        return out


class Averaged:
    """The equal-weight mean of several predictors' forecasts (each fitted when it can be):
    the simplest combination, with nothing to tune (Clemen 1989: hard to beat)."""

    def __init__(self, *members):
        if not members:
            raise ArkitValueError("Averaged needs at least one predictor")
        self.members = tuple(members)

    def __repr__(self) -> str:
        return f"Averaged{self.members!r}"

    def fit(self, sequences) -> "Averaged":
        return Averaged(*[m.fit(sequences) if hasattr(m, "fit") else m for m in self.members])

    def __call__(self, seed: np.ndarray, steps: int) -> np.ndarray:
        return np.mean([np.asarray(m(seed, steps), dtype=float) for m in self.members], axis=0)
