"""``arkit batch``: AR fits for every motion file in a folder, locally or on a Dask cluster."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import DataFormatError
from . import COMMANDS
from ._common import Progress, jobs_arg, order_arg, rate_arg


FORMATS = {".csv": "CSV", ".parquet": "Parquet"}


def add_parser(sub) -> None:
    p = sub.add_parser(
        "batch", help=COMMANDS["batch"],
        description="Fit AR models by each method to every channel of every motion file under DIR and write "
                    "one table, in the format --out names: .parquet (needs pyarrow: pip install "
                    "\"arkit[parquet]\") or .csv. Files that arkit itself wrote (predict outputs, demo "
                    "tables, track status and variance tables) are skipped, and listed.",
        epilog="example: arkit batch mocap/ --out results.parquet --scheduler tcp://scheduler:8786")
    p.add_argument("dir", help="folder searched recursively for .bvh, .csv and .mot files")
    p.add_argument("--out", required=True, help="output table: a .parquet or .csv path")
    p.add_argument("--method", nargs="+", default=["levinson", "lsq", "burg"])
    p.add_argument("--max-order", type=order_arg, default=None, metavar="N")
    p.add_argument("--fps", type=rate_arg, default=None, help="resample every sequence to this rate first")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler address (needs pip install 'arkit[dask]'); default: local processes")
    p.add_argument("--jobs", type=jobs_arg, default=None, help="local processes (default: one per core)")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(run=run, parser=p)


def run(args: argparse.Namespace) -> int:
    from ._own import arkit_output_kind
    from ._output import OutputPlan

    if args.scheduler and args.jobs is not None:
        args.parser.error("--jobs sets local processes; with --scheduler the Dask cluster's workers run the fits")
    out = Path(args.out)
    fmt = FORMATS.get(out.suffix.lower())
    if fmt is None:
        args.parser.error(f"--out {args.out}: name a .parquet or .csv file (the format is the extension)")
    if fmt == "Parquet" and not _has_pyarrow():
        raise DataFormatError(f"--out {out}: writing Parquet needs pyarrow: pip install \"arkit[parquet]\" "
                              "(or name a .csv file)")
    root = Path(args.dir)
    if not root.is_dir():
        raise DataFormatError(f"{root}: not a folder")
    found = sorted(p for p in root.rglob("*") if p.suffix.lower() in (".bvh", ".csv", ".mot") and p.is_file())
    own = {p: arkit_output_kind(p) for p in found}
    files = [p for p in found if own[p] is None]
    plan = OutputPlan(force=args.force, inputs=files)
    target = plan.add_file(out, "--out")
    plan.check()  # before any work; --out may not be one of the files it reads
    skipped = [p for p in found if own[p] is not None]
    if skipped:
        shown = ", ".join(f"{p.relative_to(root)} ({own[p]})" for p in skipped[:5])
        print(f"skipping {len(skipped)} file(s) that arkit wrote: {shown}{' ...' if len(skipped) > 5 else ''}",
              file=sys.stderr)
    if not files:
        raise DataFormatError(f"{root}: no .bvh, .csv or .mot files" + (" besides arkit's own outputs" if skipped
                                                                         else ""))
    from ..batch import fit_many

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
    with plan:
        if fmt == "Parquet":
            table.to_parquet(plan.path(target), index=False)
        else:
            table.to_csv(plan.path(target), index=False)
    failed = int(table["error"].notna().sum())
    print(f"wrote {out} ({fmt}): {len(table)} rows from {len(files)} files ({failed} with errors)")
    return 0


def _has_pyarrow() -> bool:
    import importlib.util

    return importlib.util.find_spec("pyarrow") is not None
