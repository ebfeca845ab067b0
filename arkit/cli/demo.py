"""``arkit demo``: the main job on the bundled CMU walk.

1. load a real CMU walk (bundled, 120 fps);
2. hide the right arm for 0.5 s at several places;
3. choose each estimator's AR order by AIC (Levinson, least squares, PARCOR), flagging orders
   at the top of the search;
4. predict through the gaps with the Kalman filter, univariate and with vector AR;
5. print the errors next to zero and constant velocity, and the coverage of the 95% intervals;
6. write figures (every hidden channel) and a Markdown report to ``--out``.

The library's warnings are reported, grouped, not silenced. Estimators are compared by their
errors through the gaps, never by their minimum AICs (see docs/conventions.md).
"""

from __future__ import annotations

import argparse

from . import COMMANDS


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo", help=COMMANDS["demo"],
        description="Hide the right arm of a real CMU walk for 0.5 s at three places, compare Levinson, "
                    "least squares and Burg by AIC, predict through the gaps with the Kalman filter "
                    "(univariate and vector AR), compare with zero and constant velocity, and write "
                    "figures and a report.",
        epilog="example: arkit demo --out arkit-demo --force")
    p.add_argument("--out", default="arkit-demo", help="output folder (default ./arkit-demo/)")
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ._output import OutputPlan

    plan = OutputPlan(force=args.force)
    out = plan.add_folder(args.out, "--out")
    plan.check()  # before any work (and before numpy loads): a refusal is immediate
    import matplotlib

    matplotlib.use("Agg")
    from ._demo_job import run_job

    with plan:
        run_job(plan.path(out), out)
    return 0


