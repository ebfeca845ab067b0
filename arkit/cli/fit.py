"""``arkit fit``: order-selection tables and fitted AR models for the channels of a file."""

from __future__ import annotations

import argparse
import json
import warnings

from ..errors import ArkitError, ConstantSeriesError
from . import COMMANDS
from ._common import group_warnings, load_angles, order_arg, pick_channels

METHODS = ("levinson", "lsq", "burg")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "fit", help=COMMANDS["fit"],
        description="Fit AR models to joint-angle channels of a BVH, CSV or OpenSim .mot file and print "
                    "the order-selection table and the fitted models.",
        epilog="example: arkit fit walk.bvh --channels RightArm/Xrotation --method all --max-order 30",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", help="a .bvh, .csv (with a 'time' column in seconds) or .mot file")
    p.add_argument("--channels", nargs="+", metavar="CH",
                   help="channels (e.g. RightArm/Xrotation) or joints (e.g. RightArm); default: all varying")
    p.add_argument("--method", choices=(*METHODS, "all"), default="all")
    p.add_argument("--max-order", type=order_arg, default=None, metavar="N")
    p.add_argument("--criterion", choices=("aic", "bic", "fpe", "aicc"), default="aic")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..ar import fit_ar, select_order

    frame = load_angles(args.file)
    methods = METHODS if args.method == "all" else (args.method,)
    channels = pick_channels(frame, args.channels)
    if not channels:
        raise ConstantSeriesError(f"{args.file}: no varying angle channel to fit (every channel is constant)")
    result = {}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for ch in channels:
            try:
                table = select_order(frame[ch], max_order=args.max_order, methods=methods,
                                     criterion=args.criterion)
                fits = {m: fit_ar(frame[ch], method=m, max_order=args.max_order, criterion=args.criterion)
                        for m in methods}
            except ArkitError as exc:  # say which channel of which file
                raise type(exc)(f"{args.file}, channel {ch}: {exc}") from None
            result[ch] = (table, fits)
    grouped = group_warnings(caught)
    if args.json:
        notes = sorted({str(w.message) for w in caught})
        print(json.dumps(_as_json(args, frame, result, notes), indent=2))
        return 0
    print(f"{args.file}: {len(frame)} frames at {frame.attrs.get('frame_rate', float('nan')):g} fps, "
          f"{len(channels)} channel(s), criterion {args.criterion.upper()}")
    crit = args.criterion.upper()
    at_max = []
    for ch, (table, fits) in result.items():
        print(f"\n== {ch}")
        top = len(table) - 1
        if len(channels) <= 3:  # each method against its own minimum: their levels are not comparable
            print(f"{crit} - min {crit}, per method (compare orders within a column, not across):")
            print((table - table.min()).to_string(float_format=lambda v: f"{v:10.2f}"))
        for m, fit in fits.items():
            coef = " ".join(f"{a:+.4f}" for a in fit.coef[:6]) + (" ..." if fit.order > 6 else "")
            flag = "*" if fit.order == top and top > 0 else " "
            if flag == "*":
                at_max.append(f"{ch} ({m})")
            print(f"  {m:<9} order {fit.order:>3}{flag} sigma2 {fit.sigma2:.5g}  stable {fit.is_stable!s:<5}  {coef}")
    if at_max:
        print(f"\n* chosen at the search maximum (max order {top}): {', '.join(at_max)}; the criterion may "
              "still fall beyond it, so raise --max-order")
    for kind, count, message in grouped:
        print(f"\nwarning: {kind} x{count}, e.g.: {message}")
    return 0


def _as_json(args, frame, result, notes) -> dict:
    out = {"file": args.file, "frames": len(frame), "frame_rate": frame.attrs.get("frame_rate"),
           "criterion": args.criterion, "channels": {}, "warnings": notes}
    for ch, (table, fits) in result.items():
        out["channels"][ch] = {
            "table": {m: table[m].tolist() for m in table.columns},
            "selected": {m: int(v) for m, v in table.attrs["selected"].items()},
            "max_order": len(table) - 1,
            "fits": {m: {"order": f.order, "coef": f.coef.tolist(), "sigma2": f.sigma2, "mean": f.mean,
                         "stable": f.is_stable, "at_max_order": bool(f.order == len(table) - 1 > 0)}
                     for m, f in fits.items()},
        }
    return out
