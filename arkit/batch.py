"""Many sequences: AR fits and the occlusion benchmark, serially, in local processes, or on Dask.

Each task reads its own sequence (a BVH or CSV path, or a DataFrame), so nothing large
travels through a scheduler, and a failure stays with its sequence:

- a source that cannot be read or fitted (a malformed or unreadable file, a DataFrame with
  a non-numeric cell, a channel it lacks) becomes an error row of :func:`fit_many`, or an
  entry of :func:`evaluate_many`'s ``failed`` list, naming the sequence and the error, while
  the other sequences complete. From sources the batch catches arkit's errors
  (:class:`arkit.errors.ArkitError`) and the built-in ``ValueError``, ``TypeError``,
  ``ArithmeticError``, ``numpy.linalg.LinAlgError`` and ``OSError``;
- a user-supplied predictor is user code: whatever it raises (any ``Exception``; not
  ``KeyboardInterrupt`` or ``SystemExit``) fails that predictor on that sequence only;
- a task that dies outside its own handling (a worker process killed, a Dask worker lost)
  fails its own sequence only.

Bad *settings* (an unknown method, a negative order, predictors that cannot be sent to
worker processes) are refused before any task runs. arkit has no scheduler of its own.
With ``client=None`` tasks run in local processes (``concurrent.futures``, from the
standard library); with a ``dask.distributed.Client`` they run on that cluster. Dask is
an optional extra (``pip install "arkit[dask]"``) and is only imported when a client or a
``dask.bag`` is passed.
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from ._validate import as_numeric, check_columns, check_option, check_order, check_positive
from .ar.criteria import CRITERIA
from .ar.fit import METHODS
from .errors import (ArkitError, ArkitTypeError, ArkitValueError, ArkitWarning, BatchFailedError,
                     UnknownOptionError)

__all__ = ["fit_many", "evaluate_many", "load_source"]

log = logging.getLogger(__name__)


def load_source(source, *, fps: float | None = None, unwrap: bool = True) -> tuple[str, pd.DataFrame]:
    """Read one sequence: a BVH or CSV path, or a DataFrame. Returns ``(name, frame)``.

    BVH and CSV angles are unwrapped (``unwrap=True``) and resampled to ``fps``
    when given. Multi-level columns are flattened to ``"joint/channel"``.
    """
    from .io import read_angles, resample, unwrap_angles

    if isinstance(source, pd.DataFrame):
        name, frame = str(source.attrs.get("source", "frame")), source
        check_columns(frame.columns, name)
    elif isinstance(source, (str, os.PathLike)):
        name, frame = Path(source).stem, read_angles(source)
        if unwrap:
            frame = unwrap_angles(frame)
    else:
        raise ArkitTypeError(f"a source must be a path or a DataFrame, got {type(source).__name__}")
    if fps is not None and frame.attrs.get("frame_rate") not in (None, fps):
        frame = resample(frame, fps)
    if isinstance(frame.columns, pd.MultiIndex):
        attrs = dict(frame.attrs)
        frame = frame.set_axis(["/".join(map(str, c)) for c in frame.columns], axis=1)
        frame.attrs.update(attrs)
    return name, frame


#: What a bad source can raise, caught per sequence (and per channel): arkit's own errors, and
#: the built-in families a reader or a numerical routine may raise on data no check foresaw.
SOURCE_ERRORS = (ArkitError, ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError, OSError)


def _message(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _rotations(frame: pd.DataFrame, channels) -> list:
    if channels is not None:
        return list(channels)
    return [c for c in frame.columns if "rotation" in str(c).lower() and _varies(frame[c])]


def _varies(column) -> bool:
    """Some finite values differ. A channel with NaN or a non-numeric cell is kept, so that its
    fit reports the problem (as an error row) instead of the channel vanishing without a word."""
    try:
        x = as_numeric(column, "channel")
    except ArkitError:
        return True
    x = x[np.isfinite(x)]
    return x.size == 0 or x.max() > x.min()


def _fit_task(item, methods, max_order, channels, criterion, fps) -> list[dict]:
    """Fit every method to every channel of one sequence (runs in a worker)."""

    from .ar.fit import fit_ar
    from .io.channels import resolve_channel

    label, source = item
    try:
        name, frame = load_source(source, fps=fps)
        chosen = _rotations(frame, channels)
    except SOURCE_ERRORS as exc:
        return [{"sequence": label, "channel": None, "error": _message(exc)}]
    rows = []
    if not chosen:
        return [{"sequence": label, "channel": None, "nobs": len(frame),
                 "error": "ShapeError: no varying rotation channel to fit (name channels to fit others)"}]
    for want in chosen:
        try:
            found = resolve_channel(frame.columns, want) if channels is not None else [want]
        except SOURCE_ERRORS as exc:
            rows.append({"sequence": label, "channel": _name(want), "nobs": len(frame),
                         "error": f"{type(exc).__name__}: no channel {_name(want)!r} in this sequence ({exc})"})
            continue
        for ch in found:
            row = {"sequence": label, "channel": str(ch), "nobs": len(frame), "error": None}
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    for m in methods:
                        fit = fit_ar(frame[ch], method=m, max_order=max_order, criterion=criterion)
                        row.update({f"{m}_order": fit.order, f"{m}_sigma2": fit.sigma2,
                                    f"{m}_coef": fit.coef.tolist(), f"{m}_stable": fit.is_stable})
            except SOURCE_ERRORS as exc:
                row["error"] = _message(exc)
            row["warnings"], row["_raise"] = _sort_warnings(caught)
            rows.append(row)
    return rows


def _sort_warnings(caught) -> tuple[str | None, list]:
    """arkit's own warnings of one fit as the row's text, and the others (category, message) to
    raise again in the caller's process (a worker's warnings would not reach the caller)."""
    kept, other = [], []
    for w in caught:
        if issubclass(w.category, ArkitWarning):
            text = f"{w.category.__name__}: {w.message}"
            if text not in kept:
                kept.append(text)
        else:
            other.append((w.category, str(w.message)))
    return "; ".join(kept) or None, other


def _name(want) -> str:
    return "/".join(map(str, want)) if isinstance(want, tuple) else str(want)


def _eval_task(item, fps, kwargs) -> tuple[pd.DataFrame | None, str | None]:
    """One sequence's per-window errors, and what failed (None when nothing did).

    A source that cannot be read fails the sequence. A predictor that raises anything
    (but KeyboardInterrupt or SystemExit) is user code: the sequence is then run once per
    predictor, so the other predictors' errors are kept and the failed one is named.
    """
    from .evaluate import occlusion_benchmark

    label, source = item
    try:
        _, frame = load_source(source, fps=fps)
    except SOURCE_ERRORS as exc:
        return None, _message(exc)
    try:
        return occlusion_benchmark([frame], names=[label], n_boot=1, **kwargs).errors, None
    except Exception as exc:  # noqa: BLE001 -- user predictors may raise anything
        first = exc
    predictors = kwargs.get("predictors")
    if predictors is None:
        from .evaluate import default_predictors

        predictors = default_predictors()
    if not isinstance(predictors, dict) or len(predictors) < 2:
        return None, _message(first)
    parts, failed = [], {}
    for pname, predictor in predictors.items():
        try:
            parts.append(occlusion_benchmark([frame], names=[label], n_boot=1,
                                             **{**kwargs, "predictors": {pname: predictor}}).errors)
        except Exception as exc:  # noqa: BLE001
            failed[pname] = _message(exc)
    if len(set(failed.values())) == 1 and len(failed) == len(predictors):
        return None, next(iter(failed.values()))  # a problem of the sequence, not of a predictor
    message = "; ".join(f"predictor {k!r}: {v}" for k, v in failed.items()) or None
    return (pd.concat(parts, ignore_index=True) if parts else None), message


def _labels(sources: Sequence) -> list[tuple[str, object]]:
    items, seen = [], {}
    for i, s in enumerate(sources):
        base = Path(s).stem if isinstance(s, (str, os.PathLike)) else str(
            s.attrs.get("source", f"seq{i}")) if isinstance(s, pd.DataFrame) else f"seq{i}"
        seen[base] = seen.get(base, 0) + 1
        items.append((base if seen[base] == 1 else f"{base}#{seen[base]}", s))
    return items


def _run(task: Callable, items: list, client, n_jobs: int | None, progress: Callable | None,
         on_error: Callable[[tuple, BaseException], object]) -> list:
    """Map ``task`` over ``items`` in order: serially, in processes, or on a Dask client.

    A task that dies outside its own error handling (a worker killed, a result that cannot
    be sent back) becomes ``on_error(item, exc)`` for that item alone.
    """
    def done(i: int) -> None:
        if progress:
            progress(i + 1, len(items))

    out = []
    if client is not None:
        futures = client.map(task, items, pure=False)
        for i, (item, fut) in enumerate(zip(items, futures)):
            try:
                out.append(fut.result())
            except Exception as exc:  # noqa: BLE001 -- a lost worker, a task that could not run
                out.append(on_error(item, exc))
            done(i)
        return out
    workers = n_jobs if n_jobs is not None else min(len(items), os.cpu_count() or 1)
    if workers <= 1:
        for i, item in enumerate(items):
            out.append(task(item))
            done(i)
        return out
    _check_picklable(task)
    with _single_threaded_blas(), ProcessPoolExecutor(max_workers=workers, mp_context=_spawn(),
                                                      initializer=_ignore_interrupts) as pool:
        futures = [pool.submit(task, item) for item in items]
        try:
            for i, (item, fut) in enumerate(zip(items, futures)):
                try:
                    out.append(fut.result())
                except Exception as exc:  # noqa: BLE001 -- a worker that died, an unpicklable result
                    out.append(on_error(item, exc))
                done(i)
        except KeyboardInterrupt:  # stop now: do not wait for the running tasks
            running = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in running:
                proc.terminate()
            raise
    return out


def _check_picklable(task) -> None:
    import pickle

    try:
        pickle.dumps(task)
    except Exception as exc:  # noqa: BLE001 -- pickle raises many types
        raise ArkitTypeError(f"the batch's settings cannot be sent to worker processes ({exc}); pass "
                             "n_jobs=1 to run in this process, or use module-level functions (not "
                             "lambdas) as predictors") from None


_BLAS_THREADS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")


def _ignore_interrupts() -> None:
    """Workers leave Ctrl-C to the parent, which stops the batch (no traceback from each worker)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _spawn():
    import multiprocessing

    return multiprocessing.get_context("spawn")


class _single_threaded_blas:
    """Start worker processes with one BLAS thread each (as Dask's workers do).

    The tasks are small linear algebra on one sequence; with a multi-threaded
    BLAS in every worker, the threads of two workers spin against each other
    and a pool of two was measured slower than one process. Spawned workers
    read these variables when they import numpy; the parent's are restored.
    """

    def __enter__(self):
        self.saved = {k: os.environ.get(k) for k in _BLAS_THREADS}
        os.environ.update({k: "1" for k in _BLAS_THREADS})

    def __exit__(self, *exc):
        for k, v in self.saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _as_items(sources) -> list:
    if type(sources).__module__.startswith("dask.bag"):
        sources = sources.compute()
    if isinstance(sources, (str, os.PathLike, pd.DataFrame)) or not isinstance(sources, Iterable):
        raise ArkitTypeError("sources must be a list of paths or DataFrames, or a dask.bag of them")
    sources = list(sources)
    if not sources:
        raise ArkitTypeError("sources is empty")
    return _labels(sources)


def fit_many(sources, *, method=("levinson", "lsq", "burg"), max_order: int | None = None,
             channels: Sequence | None = None, criterion: str = "aic", fps: float | None = None,
             client=None, n_jobs: int | None = None, progress: Callable | None = None) -> pd.DataFrame:
    """Fit AR models by each method to every channel of many sequences.

    Parameters
    ----------
    sources : list of paths or DataFrames, or a ``dask.bag``
        BVH or CSV files (each task reads its own), or frames.
    method : str or tuple of str
        One estimator or several.
    max_order, criterion :
        As in :func:`arkit.fit_ar`.
    channels : str, tuple or list of them, optional
        Channels to fit (default: every varying rotation channel), each named in any of the
        forms :func:`arkit.io.resolve_channel` accepts: ``("RightArm", "Xrotation")``,
        ``"RightArm/Xrotation"``, ``"RightArm_Xrotation"``, or a joint for all of its
        rotation channels. A name a sequence lacks is an error row for that sequence.
    fps : float, optional
        Resample every sequence to this rate first.
    client : dask.distributed.Client, optional
        Run on this cluster; ``None`` runs in local processes.
    n_jobs : int, optional
        Local processes (default: one per core; 1 runs serially in this process).
    progress : callable, optional
        Called as ``progress(done, total)`` after each sequence.

    Returns
    -------
    DataFrame
        One row per (sequence, channel): ``{method}_order`` (nullable ``Int64``),
        ``_sigma2``, ``_coef`` and ``_stable`` (nullable ``boolean``) per method, and ``error`` (None, or the
        message of what failed: a sequence that could not be read has one row
        with ``channel = None``) and ``warnings`` (None, or arkit's warnings of
        that row's fits, e.g. an order chosen at ``max_order`` or an unstable
        model, joined by ``"; "``; other warnings are raised again in the caller, from worker processes too).

    Examples
    --------
    >>> from arkit import datasets
    >>> walk = datasets.load("cmu_02_01_right_side")
    >>> table = fit_many([walk], method="burg", channels=["RightUpLeg_Xrotation"], n_jobs=1)
    >>> int(table.loc[0, "burg_order"])
    25
    """
    if not isinstance(method, str) and not isinstance(method, Iterable):
        raise UnknownOptionError(f"method must be a method name or a sequence of them, got {method!r}")
    methods = (method,) if isinstance(method, str) else tuple(method)
    methods = tuple(dict.fromkeys(check_option(m, "method", METHODS) for m in methods))
    if not methods:
        raise UnknownOptionError("method is empty; name at least one of levinson, lsq, burg")
    # refuse bad settings here, not in every task (a typo would fill the table with error rows)
    max_order = check_order(max_order, "max_order", allow_none=True)
    criterion = check_option(criterion, "criterion", CRITERIA)
    fps = None if fps is None else check_positive(fps, "fps", strict=True)
    n_jobs = check_order(n_jobs, "n_jobs", allow_none=True, minimum=1)
    if isinstance(channels, (str, tuple)):  # one name; a tuple is a (joint, channel) label, as in pandas
        channels = [channels]
    elif channels is not None:
        channels = list(channels)
        if not channels:
            raise ArkitValueError("channels is empty; pass None for every varying rotation channel")
    items = _as_items(sources)
    task = partial(_fit_task, methods=methods, max_order=max_order, channels=channels,
                   criterion=criterion, fps=fps)
    def lost(item, exc):
        return [{"sequence": item[0], "channel": None, "error": _message(exc)}]

    rows = [r for part in _run(task, items, client, n_jobs, progress, lost) for r in part]
    for r in rows:
        for category, message in r.pop("_raise", ()):
            warnings.warn(message, category, stacklevel=2)
    table = pd.DataFrame(rows)
    cols = (["sequence", "channel", "nobs"] + [c for c in table.columns if c.split("_")[0] in methods]
            + ["error", "warnings"])
    table = table.reindex(columns=[c for c in cols if c in table.columns or c == "warnings"])
    for col in ("error", "warnings"):  # the same dtype with or without errors
        table[col] = pd.Series([e if isinstance(e, str) else None for e in table[col]],
                               index=table.index, dtype=object)
    if "nobs" in table:
        table["nobs"] = table["nobs"].astype("Int64")  # a file that could not be read has none
    for m in methods:  # an error row leaves these empty: nullable types keep orders integers
        if f"{m}_order" in table:
            table[f"{m}_order"] = table[f"{m}_order"].astype("Int64")
            table[f"{m}_stable"] = table[f"{m}_stable"].astype("boolean")
    return table


def evaluate_many(sources, groups, *, fps: float | None = 30.0, client=None, n_jobs: int | None = None,
                  progress: Callable | None = None, n_boot: int = 1000, seed: int = 0, **kwargs):
    """Run :func:`arkit.evaluate.occlusion_benchmark` over many sequences, one task each.

    Each task reads its sequence and runs the benchmark on it; the per-window errors
    are gathered in the order of ``sources`` and pooled once (:func:`arkit.evaluate.
    pooled_summary` with ``n_boot`` and ``seed``), so the summary is identical whichever
    engine ran the tasks.

    Parameters
    ----------
    sources : sequence or mapping
        BVH or CSV paths or DataFrames (a mapping gives each its name), or a ``dask.bag``.
    groups : mapping
        The channel groups to hide, as in ``occlusion_benchmark``.
    fps : float or None
        Resample every sequence to this rate first (None: keep each one's own).
    client : dask.distributed.Client, optional
        Run the tasks on this cluster; None runs them in local processes.
    n_jobs : int, optional
        Local processes (None: one per core, at most one per sequence; 1: in this process).
    progress : callable, optional
        Called as ``progress(done, total)`` after each task.
    n_boot, seed : the pooled summary's bootstrap.
    **kwargs
        Further options of ``occlusion_benchmark`` (``gaps``, ``seed_frames``,
        ``predictors``, ...); an unknown one raises UnknownOptionError before any task runs.

    Returns
    -------
    arkit.evaluate.OcclusionResult
        What failed is listed in ``result.errors.attrs["failed"]`` (sequence name ->
        message): a sequence that could not be read, or the predictors that raised on it
        (``"predictor 'mine': ZeroDivisionError: ..."``; the other predictors' results on
        that sequence are kept). See the module's docstring for what is caught.

    Raises
    ------
    BatchFailedError
        If every sequence failed (the message lists why).
    """
    import inspect

    from .evaluate import OcclusionResult, occlusion_benchmark, pooled_summary

    fps = None if fps is None else check_positive(fps, "fps", strict=True)
    n_jobs = check_order(n_jobs, "n_jobs", allow_none=True, minimum=1)
    n_boot = check_order(n_boot, "n_boot", minimum=1)
    accepted = set(inspect.signature(occlusion_benchmark).parameters) - {"frames", "groups", "names", "n_boot"}
    unknown = sorted(set(kwargs) - accepted)
    if unknown:
        raise UnknownOptionError(f"unknown option {unknown[0]!r} for occlusion_benchmark; choose from "
                                 f"{sorted(accepted)}")
    items = _as_items(sources)
    task = partial(_eval_task, fps=fps, kwargs=dict(groups=groups, **kwargs))
    parts = _run(task, items, client, n_jobs, progress, lambda item, exc: (None, _message(exc)))
    failed = {label: message for (label, _), (_, message) in zip(items, parts) if message is not None}
    frames = [errors for errors, _ in parts if errors is not None]
    if not frames:
        raise BatchFailedError(f"every sequence failed: {failed}")
    errors = pd.concat(frames, ignore_index=True)
    errors.attrs["failed"] = failed
    return OcclusionResult(errors, pooled_summary(errors, n_boot=n_boot, seed=seed))
