"""``arkit track``: follow a body through a video with the gradient tracker and write the angles.

Reads the camera, the initial pose, the tracked DOFs and the tracker's options
from an initialisation file (:func:`arkit.tracking.read_init`), tracks the video
(``cv2.VideoCapture``) and writes, into ``--out``:

* ``angles.csv``: a ``time`` column (seconds, on the video's clock) and one column per
  tracked DOF (``joint/channel``, degrees); ``arkit.io.read_angles_csv`` reads it;
* ``status.csv``: ``tracked`` or ``predicted`` per frame and DOF;
* ``variance.csv``: the variance of each value (degrees squared);
* ``overlay/frame_NNNN.png`` every ``--every`` frames, or ``overlay.mp4``: the model drawn
  over the video (green: tracked, red: predicted).

Everything is written to a staging folder first and moved into ``--out`` at the
end, so a failed run leaves no partial output.
"""

from __future__ import annotations

import argparse

from . import COMMANDS
from ._common import Progress, flatten, jobs_arg

#: show a progress bar from this many frames on
LONG_VIDEO = 60

EXAMPLE = """\
example: the Sports2D demo video (BSD-3-Clause; not bundled, 4 MB; get it with
  pip download sports2d==0.8.34 --no-deps -d . && unzip -j sports2d-0.8.34-*.whl Sports2D/Demo/demo.mp4):
  arkit track demo.mp4 --body human --init "$(python -c 'import arkit.datasets as d; \\
      print(d.data_dir() / "sports2d_walker_init.json")')" --out walker --max-frames 60 --scale 0.5

The init file (JSON) gives the camera, the initial pose and the DOFs to track; the one above ships
with arkit (datasets/sports2d_walker_init.json in a clone); see the docs ("The gradient tracker")."""


def _scale(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 < value <= 4:
        raise argparse.ArgumentTypeError(f"must be in (0, 4], got {value:g}")
    return value


def add_parser(sub) -> None:
    p = sub.add_parser(
        "track", help=COMMANDS["track"],
        description="Track an articulated body through VIDEO by the spatio-temporal gradient method, from\n"
                    "the camera and initial pose of --init; occluded limbs are predicted by AR models and\n"
                    "the Kalman filter until they can be tracked again. Writes angles.csv (time in seconds,\n"
                    "one column per tracked DOF, degrees), status.csv, variance.csv and overlay frames\n"
                    "(or an overlay video) into --out.",
        epilog=EXAMPLE, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("video", help="the video file (anything OpenCV reads: .mp4, .avi, ...)")
    p.add_argument("--body", default=None, metavar="{human|BVH_PATH}",
                   help="the body model: the built-in human, or the skeleton of a BVH file "
                        "(default: the init file's 'body', else human)")
    p.add_argument("--init", required=True, metavar="INIT.json",
                   help="camera, initial pose, tracked DOFs, limits and options (JSON)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.add_argument("--predictor", choices=("burg", "levinson", "lsq"), default="burg",
                   help="AR estimator of the prediction through occlusions (default burg)")
    p.add_argument("--max-frames", type=jobs_arg, default=None, metavar="N",
                   help="track at most N frames from the init file's start frame")
    p.add_argument("--scale", type=_scale, default=1.0, metavar="S",
                   help="track at S times the init file's image size (0.5: half width and height; "
                        "the camera is scaled to match)")
    p.add_argument("--overlay", choices=("png", "video", "none"), default="png",
                   help="overlay PNG frames (default), one overlay.mp4, or none")
    p.add_argument("--every", type=jobs_arg, default=10, metavar="K",
                   help="with --overlay png: every K-th frame (default 10)")
    p.set_defaults(run=run)


class _Throttled:
    """Pass at most ~100 updates (and the last) on to a Progress bar."""

    def __init__(self, bar: Progress, total: int):
        self.bar, self.step = bar, max(1, total // 100)

    def __call__(self, done: int, total: int) -> None:
        if done == total or done % self.step == 0:
            self.bar(done, total)


def run(args: argparse.Namespace) -> int:
    import dataclasses

    from ..errors import ShapeError
    from ._output import OutputPlan
    from ..tracking import GradientTracker, make_body, read_init, video_info
    from ..tracking.video import full_poses, read_video_for, write_overlay_video, write_overlays

    plan = OutputPlan(force=args.force, inputs=(args.video, args.init))
    out = plan.add_folder(args.out, "--out")
    plan.check()
    init = read_init(args.init)
    body = make_body(args.body if args.body is not None else init.body)
    camera = init.camera
    if camera.size is None:  # a camera given by cx, cy without a size is for the video's own size
        w, h, _, _ = video_info(args.video)
        camera = dataclasses.replace(camera, size=(w, h))
    if args.scale != 1.0:
        camera = camera.scaled(args.scale)
    start, stop = init.start, init.stop
    if args.max_frames is not None:
        stop = start + args.max_frames if stop is None else min(stop, start + args.max_frames)
    frames, rate = read_video_for(args.video, camera, start=start, stop=stop)
    if len(frames) < 2:
        raise ShapeError(f"{args.video}: only {len(frames)} frame(s) from frame {start}; need at least 2")
    known = init.known
    if known is not None:
        if len(known) < len(frames):
            raise ShapeError(f"{init.source}: 'known' has {len(known)} values per channel but {len(frames)} "
                             f"frames are tracked (from frame {start}); give one per frame or use --max-frames")
        known = known.iloc[:len(frames)]
    tracker = GradientTracker(body, camera, dofs=init.dofs, predictor=args.predictor, limits=init.limits,
                              **init.options)
    w, h = camera.size
    print(f"{args.video}: frames {start}..{start + len(frames) - 1} at {rate:g} fps, tracked at {w}x{h}; "
          f"{len(tracker.dofs)} DOF(s), predictor {args.predictor}", flush=True)
    progress = _Throttled(Progress("tracking"), len(frames)) if len(frames) >= LONG_VIDEO else None
    result = tracker.track(frames, init.initial, known=known, frame_rate=rate, progress=progress)

    seconds = start / rate + result.angles.index.total_seconds().to_numpy()
    with plan:
        stage = plan.path(out)
        for name, table, fmt in (("angles", result.angles, "%.4f"), ("status", result.status, None),
                                 ("variance", result.variance, "%.6g")):
            flat = flatten(table).copy()
            flat.insert(0, "time", [f"{t:.6f}" for t in seconds])  # its own precision, whatever fmt is
            flat.to_csv(stage / f"{name}.csv", index=False, float_format=fmt)
        if args.overlay != "none":
            poses = full_poses(body, init.initial, known, result)
            if args.overlay == "video":
                write_overlay_video(frames, body, poses, camera, stage / "overlay.mp4", rate=rate, result=result)
            else:
                write_overlays(frames, body, poses, camera, stage / "overlay", every=args.every, result=result,
                               first_frame=start)
    print(result.summary())
    what = {"png": f"overlay/ (every {args.every} frames)", "video": "overlay.mp4", "none": "no overlay"}
    print(f"wrote {out}/angles.csv, status.csv, variance.csv and {what[args.overlay]}")
    return 0
