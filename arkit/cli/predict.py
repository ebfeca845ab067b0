"""``arkit predict``: hide channels over a time span and predict them through it."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ArkitValueError
from ._common import load_angles, order_arg, pick_channels


def _span(text: str) -> tuple[float, float]:
    try:
        start, end = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--gap must be START:END in seconds, e.g. 1.2:1.7; got {text!r}") from None
    if not (np.isfinite(start) and np.isfinite(end)) or end <= start or start < 0:
        raise argparse.ArgumentTypeError(f"--gap {text!r}: need 0 <= START < END")
    return start, end


def add_parser(sub) -> None:
    p = sub.add_parser(
        "predict", help="predict channels through a gap (causal AR-Kalman or vector AR)",
        description="Hide the chosen channels between START and END seconds, predict them causally "
                    "through the gap with an AR model and the Kalman filter (or one vector AR model "
                    "updated by the other channels with --var), and write the predictions with 95%% "
                    "intervals as CSV, plus a plot.",
        epilog="example: arkit predict walk.bvh --gap 1.2:1.7 --channels RightArm --out arm.csv")
    p.add_argument("file", help="a .bvh, .csv (with a 'time' column in seconds) or .mot file")
    p.add_argument("--gap", type=_span, required=True, metavar="START:END", help="the hidden span, seconds")
    p.add_argument("--channels", nargs="+", required=True, metavar="CH",
                   help="channels (e.g. RightArm/Xrotation) or joints (e.g. RightArm) to hide")
    p.add_argument("--method", choices=("levinson", "lsq", "burg"), default="burg")
    p.add_argument("--max-order", type=order_arg, default=None, metavar="N")
    p.add_argument("--var", action="store_true",
                   help="one vector AR model of the hidden channels and --visible ones, updated by the visible")
    p.add_argument("--visible", nargs="*", default=None, metavar="CH",
                   help="visible channels that inform the prediction with --var (default: none)")
    p.add_argument("--out", default="prediction.csv", help="output CSV (a PNG plot is written beside it)")
    p.add_argument("--force", action="store_true", help="overwrite existing output")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import plot
    from .._files import OutputExistsError, atomic_write
    from ..gaps import predict_gaps, predict_gaps_var

    out = Path(args.out)
    png = out.with_suffix(".png")
    for path in (out, png):
        if path.exists() and not args.force:
            raise OutputExistsError(f"{path} exists; pass --force to overwrite it")
    frame = load_angles(args.file)
    hidden = pick_channels(frame, args.channels)
    visible = pick_channels(frame, args.visible) if args.var and args.visible else []
    seconds = np.round(frame.index.total_seconds().to_numpy(), 6)  # nanosecond index steps, whole microseconds
    start, end = args.gap
    inside = (seconds >= start) & (seconds < end)
    if not inside.any():
        raise ArkitValueError(f"--gap {start}:{end} s holds no frame (the data span 0-{seconds[-1]:.3f} s)")
    if inside[0]:
        raise ArkitValueError("--gap starts at the first frame: a causal prediction needs frames before it")
    data = frame[hidden + [c for c in visible if c not in hidden]].copy()
    data.loc[inside, hidden] = np.nan
    if args.var:
        gp = predict_gaps_var(data, method=args.method, max_order=args.max_order)
    else:
        gp = predict_gaps(data[hidden], method=args.method, max_order=args.max_order)
    values, variance = gp.values[hidden], gp.variance[hidden]
    sd = np.sqrt(variance)
    table = pd.DataFrame({"time": seconds})
    for c in hidden:
        table[c] = values[c].to_numpy()
        table[f"{c} lower95"] = (values[c] - 1.96 * sd[c]).to_numpy()
        table[f"{c} upper95"] = (values[c] + 1.96 * sd[c]).to_numpy()
        table[f"{c} predicted"] = gp.mask[c].to_numpy()
    atomic_write(out, lambda p: table.to_csv(p, index=False, float_format="%.6f"), force=args.force)
    fig, axes = plt.subplots(len(hidden), 1, figsize=(8, 2.8 * len(hidden)), layout="constrained", squeeze=False)
    for ax, c in zip(axes[:, 0], hidden):
        plot.plot_gap_forecast(frame[c], values[c], variance[c], gp.mask[c], ax=ax,
                               label=("VAR" if args.var else "AR") + f" {args.method} (Kalman)")
    atomic_write(png, lambda p: fig.savefig(p, format="png", dpi=100), force=args.force)
    plt.close(fig)
    err = (values - frame[hidden]).to_numpy()[gp.mask[hidden].to_numpy()]
    print(f"predicted {len(hidden)} channel(s) over {inside.sum()} frames ({start:g}-{end:g} s); "
          f"RMSE against the hidden truth {np.sqrt(np.mean(err**2)):.3f}; wrote {out} and {png}")
    return 0
