"""``arkit batch``: AR fits for every motion file in a folder, locally or on a Dask cluster."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DataFormatError
from ._common import Progress, jobs_arg, order_arg, rate_arg


def add_parser(sub) -> None:
    p = sub.add_parser(
        "batch", help="fit AR models to every BVH/CSV/.mot file in a folder",
        description="Fit AR models by each method to every channel of every motion file under DIR and write "
                    "one table (Parquet, or CSV when pyarrow is missing or --out ends in .csv).",
        epilog="example: arkit batch mocap/ --out results.parquet --scheduler tcp://scheduler:8786")
    p.add_argument("dir", help="folder searched recursively for .bvh, .csv and .mot files")
    p.add_argument("--out", required=True, help="output table (.parquet or .csv)")
    p.add_argument("--method", nargs="+", default=["levinson", "lsq", "burg"])
    p.add_argument("--max-order", type=order_arg, default=None, metavar="N")
    p.add_argument("--fps", type=rate_arg, default=None, help="resample every sequence to this rate first")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler address (needs pip install 'arkit[dask]'); default: local processes")
    p.add_argument("--jobs", type=jobs_arg, default=None, help="local processes (default: one per core)")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from .._files import OutputExistsError, atomic_write
    from ..batch import fit_many

    root = Path(args.dir)
    if not root.is_dir():
        raise DataFormatError(f"{root}: not a folder")
    out = Path(args.out)
    if out.exists() and not args.force:
        raise OutputExistsError(f"{out} exists; pass --force to overwrite it")
    files = sorted(p for p in root.rglob("*") if p.suffix.lower() in (".bvh", ".csv", ".mot"))
    if not files:
        raise DataFormatError(f"{root}: no .bvh, .csv or .mot files")
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise DataFormatError("--scheduler needs Dask: pip install 'arkit[dask]'") from None
        client = Client(args.scheduler)
    try:
        table = fit_many(files, method=tuple(args.method), max_order=args.max_order, fps=args.fps,
                         client=client, n_jobs=args.jobs, progress=Progress("fitting"))
    finally:
        if client is not None:
            client.close()
    parquet = out.suffix.lower() != ".csv" and _has_pyarrow()
    if not parquet and out.suffix.lower() != ".csv":
        out = out.with_suffix(".csv")
    if parquet:
        atomic_write(out, lambda p: table.to_parquet(p, index=False), force=args.force)
    else:
        atomic_write(out, lambda p: table.to_csv(p, index=False), force=args.force)
    failed = int(table["error"].notna().sum())
    print(f"wrote {out}: {len(table)} rows from {len(files)} files ({failed} with errors)")
    return 0


def _has_pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True
