"""The ``arkit`` command line: thin wrappers over the library.

Exit codes: 0 success, 1 a data error (the message says what was wrong with
the input), 2 a usage error.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from .errors import ArkitError

__all__ = ["main"]

DEMO_CHANNEL = "RightUpLeg_Xrotation"


def _demo(args: argparse.Namespace) -> int:
    from . import datasets
    from .ar import fit_ar, select_order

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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="arkit", description="Predict human joint angles through occlusion with AR models and Kalman filters.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    demo = sub.add_parser(
        "demo", help="run the main job on the bundled CMU walk",
        description="Fit Levinson, least-squares and Burg AR models to a bundled CMU walk and compare them by AIC.",
        epilog="example: arkit demo")
    demo.add_argument("--channel", default=DEMO_CHANNEL, help=f"joint-angle channel (default {DEMO_CHANNEL})")
    demo.set_defaults(run=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``arkit`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    try:
        return args.run(args)
    except ArkitError as exc:
        print(f"arkit {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
