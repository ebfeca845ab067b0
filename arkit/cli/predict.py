"""``arkit predict``: hide channels over a time span and predict them through it."""

from __future__ import annotations

import argparse
import logging
import warnings
import math
from pathlib import Path

from ..errors import ArkitValueError
from . import COMMANDS
from ._common import HISTORY_PER_ORDER, baseline_fill, group_warnings, load_angles, order_arg, pick_channels, rmse

log = logging.getLogger(__name__)


def _span(text: str) -> tuple[float, float]:
    try:
        start, end = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--gap must be START:END in seconds, e.g. 1.2:1.7; got {text!r}") from None
    if not (math.isfinite(start) and math.isfinite(end)) or end <= start or start < 0:
        raise argparse.ArgumentTypeError(f"--gap {text!r}: need 0 <= START < END")
    return start, end


def add_parser(sub) -> None:
    p = sub.add_parser(
        "predict", help=COMMANDS["predict"],
        description="Hide the chosen channels between START and END seconds, predict them causally "
                    "through the gap with an AR model and the Kalman filter (or one vector AR model "
                    "updated by the other channels with --var), print the error against the hidden "
                    "truth next to zero- and constant-velocity baselines on the same gap, and write the "
                    "predictions with 95% intervals as CSV, plus a plot zoomed on the gap.",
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
    p.add_argument("--out", default="prediction.csv",
                   help="output CSV (a .csv path; the PNG plot is written beside it, same name)")
    p.add_argument("--force", action="store_true", help="overwrite existing output")
    p.set_defaults(run=run, parser=p)


def run(args: argparse.Namespace) -> int:
    from ._output import OutputPlan

    if args.visible is not None and not args.var:
        args.parser.error("--visible needs --var (visible channels inform only the vector AR prediction)")
    out = Path(args.out)
    if out.suffix.lower() != ".csv":
        args.parser.error(f"--out {args.out}: name a .csv file (the plot is written beside it as .png)")
    plan = OutputPlan(force=args.force, inputs=(args.file,))
    table_path = plan.add_file(out, "--out")
    png_path = plan.add_file(out.with_suffix(".png"), "the plot")
    plan.check()  # before any work (and before numpy loads)
    import numpy as np
    import pandas as pd

    frame = load_angles(args.file)
    hidden = pick_channels(frame, args.channels)
    visible = pick_channels(frame, args.visible) if args.visible else []
    seconds = np.round(frame.index.total_seconds().to_numpy(), 6)  # nanosecond index steps, whole microseconds
    start, end = args.gap
    duration = seconds[-1] - seconds[0]
    step = float(np.median(np.diff(seconds))) if len(seconds) > 1 else 0.0
    if start >= seconds[-1] or end > seconds[-1] + step:
        raise ArkitValueError(f"--gap {start:g}:{end:g} s lies outside {args.file}, which spans "
                              f"{seconds[0]:g}-{seconds[-1]:.3f} s ({duration:.3f} s, {len(seconds)} frames)")
    inside = (seconds >= start) & (seconds < end)
    if not inside.any():
        raise ArkitValueError(f"--gap {start:g}:{end:g} s holds no frame of {args.file} (frames every {step:g} s)")
    if inside[0]:
        raise ArkitValueError("--gap starts at the first frame: a causal prediction needs frames before it")
    log.info("predicting %d channel(s) of %s through %g-%g s", len(hidden), args.file, start, end)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gp, values, variance = _predict(args, frame, hidden, visible, inside)
    table = pd.DataFrame({"time": seconds})
    sd = np.sqrt(variance)
    for c in hidden:
        table[c] = values[c].to_numpy()
        table[f"{c} lower95"] = (values[c] - 1.96 * sd[c]).to_numpy()
        table[f"{c} upper95"] = (values[c] + 1.96 * sd[c]).to_numpy()
        table[f"{c} predicted"] = gp.mask[c].to_numpy()
    truth, mask = frame[hidden], gp.mask[hidden]
    scores = {("VAR" if args.var else "AR") + f" {args.method} (Kalman)": rmse(values, truth, mask),
              "zero velocity": rmse(baseline_fill(truth, mask, "zero"), truth, mask),
              "constant velocity": rmse(baseline_fill(truth, mask, "constant"), truth, mask)}
    with plan:
        table.to_csv(plan.path(table_path), index=False, float_format="%.6f")
        _plot(args, frame, hidden, values, variance, gp.mask, start, end, plan.path(png_path))
    units = _units(hidden)
    print(f"predicted {len(hidden)} channel(s) over {inside.sum()} frames ({start:g}-{end:g} s); "
          f"RMSE against the hidden truth, {units}:")
    for name, value in scores.items():
        print(f"  {name:<28} {value:8.3f}")
    print(f"wrote {table_path} and {png_path}")
    history = int(np.flatnonzero(inside)[0])
    top = max(_orders(gp.models), default=0)
    if history < HISTORY_PER_ORDER * max(top, 1):
        print(f"note: short history: the AR model (order up to {top}) was fitted on the {history} frame(s) "
              f"({seconds[history] - seconds[0]:.2f} s) before the gap, fewer than {HISTORY_PER_ORDER} per "
              "coefficient, so its coefficients are uncertain")
    for kind, count, message in group_warnings(caught):
        print(f"warning: {kind} x{count}, e.g.: {message}")
    return 0


def _orders(models) -> list[int]:
    """The AR orders of a GapPrediction's models, however they are grouped (per channel, per run)."""
    if hasattr(models, "order"):
        return [int(models.order)]
    if isinstance(models, dict):
        models = list(models.values())
    if isinstance(models, (list, tuple)):
        return [p for m in models for p in _orders(m)]
    return []


def _units(channels: list[str]) -> str:
    kinds = {"mm/cm (positions)" if "position" in c.lower() else "degrees" for c in channels}
    return "degrees" if kinds == {"degrees"} else "in each channel's units (degrees; positions as in the file)"


def _predict(args, frame, hidden, visible, inside):
    import numpy as np

    from ..gaps import predict_gaps, predict_gaps_var

    data = frame[hidden + [c for c in visible if c not in hidden]].copy()
    data.loc[inside, hidden] = np.nan
    if args.var:
        gp = predict_gaps_var(data, method=args.method, max_order=args.max_order)
    else:
        gp = predict_gaps(data[hidden], method=args.method, max_order=args.max_order)
    return gp, gp.values[hidden], gp.variance[hidden]


def _plot(args, frame, hidden, values, variance, mask, start, end, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import plot

    context = max(1.0, end - start)  # seconds shown either side of the gap
    n = len(hidden)
    cols = 1 if n < 4 else 2
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(8 if cols == 1 else 12, 2.8 * rows), layout="constrained",
                             squeeze=False)
    label = ("VAR" if args.var else "AR") + f" {args.method} (Kalman)"
    for ax, c in zip(axes.flat, hidden):
        plot.plot_gap_forecast(frame[c], values[c], variance[c], mask[c], ax=ax, label=label, context=context)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    try:
        fig.savefig(path, format="png", dpi=100)
    finally:
        plt.close(fig)
