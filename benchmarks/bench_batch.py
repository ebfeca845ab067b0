"""Batch fitting: serial, local processes and a Dask LocalCluster (2 workers), in one run.

    python benchmarks/bench_batch.py [--repeat K]

Fits Levinson, least squares and Burg AR models (order by AIC) to every rotation
channel of every BVH file in ../shared/datasets/mocap/ (the bundled CMU files
when that folder is absent), ``--repeat`` times over (default 3) so that there
is enough work to share, and checks that the three engines give identical tables.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from arkit import datasets  # noqa: E402
from arkit.batch import fit_many  # noqa: E402


def sources(repeat: int) -> list:
    shared = ROOT.parent / "shared" / "datasets" / "mocap"
    files = sorted(shared.rglob("*.bvh")) if shared.is_dir() else []
    files = files or [datasets.path("cmu_02_01"), datasets.path("cmu_131_01")]
    return files * repeat


def timed(label: str, func):
    t0 = time.perf_counter()
    out = func()
    dt = time.perf_counter() - t0
    return out, dt


def _serial_one_blas_thread(src, methods):
    """The serial run in a fresh process with one BLAS thread, as the pool's workers have."""
    from concurrent.futures import ProcessPoolExecutor
    from functools import partial

    from arkit.batch import _single_threaded_blas, _spawn

    with _single_threaded_blas(), ProcessPoolExecutor(1, mp_context=_spawn()) as pool:
        return pool.submit(partial(fit_many, src, method=methods, n_jobs=1)).result()


def main() -> None:
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    src = sources(repeat)
    methods = ("levinson", "lsq", "burg")
    serial, t_serial = timed("serial", lambda: fit_many(src, method=methods, n_jobs=1))
    single, t_single = timed("serial 1 thread", lambda: _serial_one_blas_thread(src, methods))
    pd.testing.assert_frame_equal(serial, single)
    procs, t_procs = timed("processes", lambda: fit_many(src, method=methods, n_jobs=2))
    pd.testing.assert_frame_equal(serial, procs)
    lines = [f"{len(src)} sequences ({len(serial)} channel rows), methods {', '.join(methods)}",
             f"  serial (this process)       {t_serial:7.2f} s",
             f"  serial, one BLAS thread     {t_single:7.2f} s   speed-up {t_serial / t_single:4.2f}x",
             f"  local processes (2)         {t_procs:7.2f} s   speed-up {t_serial / t_procs:4.2f}x"]
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        lines.append("  Dask LocalCluster            skipped (pip install 'arkit[dask]')")
    else:
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as client:
            fit_many(src[:2], method=methods, client=client)  # warm the workers' imports
            dask, t_dask = timed("dask", lambda: fit_many(src, method=methods, client=client))
        pd.testing.assert_frame_equal(serial, dask)
        lines.append(f"  Dask LocalCluster (2 workers){t_dask:7.2f} s   speed-up {t_serial / t_dask:4.2f}x")
    lines.append("  tables identical across engines: True (speed-ups are against the first line)")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
