"""``arkit demo``: the main job on the bundled CMU walk."""

from __future__ import annotations

import argparse
import warnings

from ..errors import ArkitError

DEMO_CHANNEL = "RightUpLeg_Xrotation"


def add_parser(sub) -> None:
    demo = sub.add_parser(
        "demo", help="run the main job on the bundled CMU walk",
        description="Fit Levinson, least-squares and Burg AR models to a bundled CMU walk and compare them by AIC.",
        epilog="example: arkit demo")
    demo.add_argument("--channel", default=DEMO_CHANNEL, help=f"joint-angle channel (default {DEMO_CHANNEL})")
    demo.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from .. import datasets
    from ..ar import fit_ar, select_order

    frame = datasets.load("cmu_02_01_right_side")
    y = frame[args.channel] if args.channel in frame else None
    if y is None:
        raise ArkitError(f"unknown channel {args.channel!r}; the bundled walk has {list(frame.columns)}")
    print(f"arkit demo: CMU 02_01 walk, channel {args.channel}, {len(y)} frames at "
          f"{frame.attrs['frame_rate']:g} fps\n")
    table = select_order(y, methods=("levinson", "lsq", "burg"), criterion="aic")
    print("AIC by order (n log v_k + 2k) for Levinson-Durbin, least squares and Burg (PARCOR):")
    print(table.to_string(float_format=lambda v: f"{v:10.2f}"))
    print()
    print(f"{'method':<10} {'order':>5} {'sigma2':>12} {'AIC':>10} {'stable':>7}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for method in ("levinson", "lsq", "burg"):
            fit = fit_ar(y, method=method)
            print(f"{method:<10} {fit.order:>5} {fit.sigma2:>12.6g} "
                  f"{fit.criteria['aic'].iloc[fit.order]:>10.2f} {str(fit.is_stable):>7}")
    for w in caught:
        print(f"\nwarning: {w.message}")
    return 0
