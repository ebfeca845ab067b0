"""Shared timing helper for the benchmark scripts (not part of the package)."""

from __future__ import annotations

import time

import numpy as np


def median_time(func, *, repeat: int = 5, budget: float = 20.0) -> float:
    """Median wall time of ``func()`` over up to ``repeat`` runs (fewer if a run is slow)."""
    times = []
    start = time.perf_counter()
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
        if time.perf_counter() - start > budget:
            break
    return float(np.median(times))


def fmt(seconds: float) -> str:
    return f"{seconds * 1e3:9.2f} ms"
