"""Many sequences: AR fits and the occlusion benchmark, serially, in local processes, or on Dask.

Each task reads its own sequence (a BVH or CSV path, or a DataFrame), so
nothing large travels through a scheduler, and a failure stays with its
sequence: a malformed file comes back as a row with its error message while
the other sequences complete. arkit has no scheduler of its own. With
``client=None`` tasks run in local processes (``concurrent.futures``, from the
standard library); with a ``dask.distributed.Client`` they run on that
cluster. Dask is an optional extra (``pip install "arkit[dask]"``) and is only
imported when a client or a ``dask.bag`` is passed.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from ._validate import check_option, check_order, check_positive
from .ar.criteria import CRITERIA
from .ar.fit import METHODS
from .errors import ArkitError, ArkitTypeError, ArkitValueError, UnknownOptionError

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


def _rotations(frame: pd.DataFrame, channels) -> list:
    if channels is not None:
        return list(channels)
    return [c for c in frame.columns if "rotation" in str(c).lower() and _varies(frame[c].to_numpy(dtype=float))]


def _varies(x: np.ndarray) -> bool:
    """Some finite values differ (a channel with NaN is kept, so that its fit reports the NaN)."""
    x = x[np.isfinite(x)]
    return x.size > 0 and x.max() > x.min()


def _fit_task(item, methods, max_order, channels, criterion, fps) -> list[dict]:
    """Fit every method to every channel of one sequence (runs in a worker)."""
    import warnings

    from .ar.fit import fit_ar

    label, source = item
    try:
        name, frame = load_source(source, fps=fps)
    except (ArkitError, OSError) as exc:
        return [{"sequence": label, "channel": None, "error": f"{type(exc).__name__}: {exc}"}]
    rows = []
    chosen = _rotations(frame, channels)
    if not chosen:
        return [{"sequence": label, "channel": None, "nobs": len(frame),
                 "error": "ShapeError: no varying rotation channel to fit (name channels to fit others)"}]
    for ch in chosen:
        row = {"sequence": label, "channel": str(ch), "nobs": len(frame), "error": None}
        if ch not in frame.columns:
            row["error"] = f"ShapeError: no channel {ch!r} in this sequence"
            rows.append(row)
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for m in methods:
                    fit = fit_ar(frame[ch], method=m, max_order=max_order, criterion=criterion)
                    row.update({f"{m}_order": fit.order, f"{m}_sigma2": fit.sigma2,
                                f"{m}_coef": fit.coef.tolist(), f"{m}_stable": fit.is_stable})
        except ArkitError as exc:
            row["error"] = f"{type(exc).__name__}: {exc}"
        rows.append(row)
    return rows


def _eval_task(item, fps, kwargs) -> pd.DataFrame | str:
    from .evaluate import occlusion_benchmark

    label, source = item
    try:
        _, frame = load_source(source, fps=fps)
        res = occlusion_benchmark([frame], names=[label], n_boot=1, **kwargs)
        return res.errors
    except ArkitError as exc:
        return f"{type(exc).__name__}: {exc}"


def _labels(sources: Sequence) -> list[tuple[str, object]]:
    items, seen = [], {}
    for i, s in enumerate(sources):
        base = Path(s).stem if isinstance(s, (str, os.PathLike)) else str(
            s.attrs.get("source", f"seq{i}")) if isinstance(s, pd.DataFrame) else f"seq{i}"
        seen[base] = seen.get(base, 0) + 1
        items.append((base if seen[base] == 1 else f"{base}#{seen[base]}", s))
    return items


def _run(task: Callable, items: list, client, n_jobs: int | None, progress: Callable | None) -> list:
    """Map ``task`` over ``items`` in order: serially, in processes, or on a Dask client."""
    out = []
    if client is not None:
        futures = client.map(task, items, pure=False)
        for i, fut in enumerate(futures):
            out.append(fut.result())
            if progress:
                progress(i + 1, len(items))
        return out
    workers = n_jobs if n_jobs is not None else min(len(items), os.cpu_count() or 1)
    if workers <= 1:
        for i, item in enumerate(items):
            out.append(task(item))
            if progress:
                progress(i + 1, len(items))
        return out
    with _single_threaded_blas(), ProcessPoolExecutor(max_workers=workers, mp_context=_spawn(),
                                                      initializer=_ignore_interrupts) as pool:
        try:
            for i, res in enumerate(pool.map(task, items)):
                out.append(res)
                if progress:
                    progress(i + 1, len(items))
        except KeyboardInterrupt:  # stop now: do not wait for the running tasks
            workers = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in workers:
                proc.terminate()
            raise
    return out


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
    channels : sequence, optional
        Channels to fit (default: every varying rotation channel).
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
        One row per (sequence, channel): ``{method}_order``, ``_sigma2``,
        ``_coef`` and ``_stable`` per method, and ``error`` (None, or the
        message of what failed: a sequence that could not be read has one row
        with ``channel = None``).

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
    if isinstance(channels, str):
        channels = [channels]
    elif channels is not None:
        channels = list(channels)
        if not channels:
            raise ArkitValueError("channels is empty; pass None for every varying rotation channel")
    items = _as_items(sources)
    task = partial(_fit_task, methods=methods, max_order=max_order, channels=channels,
                   criterion=criterion, fps=fps)
    rows = [r for part in _run(task, items, client, n_jobs, progress) for r in part]
    table = pd.DataFrame(rows)
    cols = ["sequence", "channel", "nobs"] + [c for c in table.columns if c.split("_")[0] in methods] + ["error"]
    return table.reindex(columns=[c for c in cols if c in table.columns])


def evaluate_many(sources, groups, *, fps: float | None = 30.0, client=None, n_jobs: int | None = None,
                  progress: Callable | None = None, n_boot: int = 1000, seed: int = 0, **kwargs):
    """Run :func:`arkit.evaluate.occlusion_benchmark` over many sequences, one task each.

    The per-window errors are gathered in the order of ``sources`` and pooled
    once, so the summary is identical whichever engine ran the tasks.
    Sequences that fail are listed in ``result.failed`` (name -> message).

    Returns
    -------
    arkit.evaluate.OcclusionResult
        With an extra attribute-like mapping in ``errors.attrs["failed"]``.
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
    parts = _run(task, items, client, n_jobs, progress)
    failed = {label: p for (label, _), p in zip(items, parts) if isinstance(p, str)}
    frames = [p for p in parts if isinstance(p, pd.DataFrame)]
    if not frames:
        raise ArkitTypeError(f"every sequence failed: {failed}")
    errors = pd.concat(frames, ignore_index=True)
    errors.attrs["failed"] = failed
    return OcclusionResult(errors, pooled_summary(errors, n_boot=n_boot, seed=seed))
