"""``arkit track``: follow a body through a video with the gradient tracker and write the angles.

Reads the camera, the initial pose, the tracked DOFs and the tracker's options
from an initialisation file (:func:`arkit.tracking.read_init`), tracks the video
(``cv2.VideoCapture``) and writes, into ``--out``. With ``--calibration`` it takes
one synchronised video per camera of the calibration file; without ``--init`` the
pose initialiser (:func:`arkit.tracking.initial_pose`) finds the first pose and
``init.json`` in ``--out`` records it. It writes:

* ``angles.csv``: a ``time`` column (seconds, on the video's clock) and one column per
  tracked DOF (``joint/channel``, degrees); ``arkit.io.read_angles_csv`` reads it;
* ``status.csv``: ``tracked``, ``predicted``, ``lost`` or ``unobservable`` per frame and DOF;
* ``variance.csv``: the variance of each value (degrees squared);
* ``overlay/frame_NNNN.png`` every ``--every`` frames, or ``overlay.mp4``: the model drawn
  over the video (green: tracked, red: predicted, lost or unobservable).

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

Four calibrated cameras (Pose2Sim's demo), the first pose found automatically:
  arkit track cam01.mp4 cam02.mp4 cam03.mp4 cam04.mp4 --calibration Calib.qca.txt --out run --scale 0.25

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
                    "(or an overlay video) into --out. Several synchronised videos take --calibration (one\n"
                    "camera per video); without --init the pose initialiser finds the first pose and writes\n"
                    "it to init.json in --out.",
        epilog=EXAMPLE, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("video", nargs="+", help="the video file (anything OpenCV reads: .mp4, .avi, ...); with "
                   "--calibration one video per camera, in the calibration's order")
    p.add_argument("--calibration", default=None, metavar="CALIB",
                   help="the cameras of several synchronised videos: Qualisys .qca.txt, Pose2Sim .toml, "
                        "OpenCV .yml/.json (their lens distortion is undone before tracking)")
    p.add_argument("--body", default=None, metavar="{human|BVH_PATH}",
                   help="the body model: the built-in human, or the skeleton of a BVH file "
                        "(default: the init file's 'body', else human)")
    p.add_argument("--init", default=None, metavar="INIT.json",
                   help="camera, initial pose, tracked DOFs, limits and options (JSON); without it (and with "
                        "--calibration) the pose initialiser finds the first pose and writes it to init.json")
    p.add_argument("--near", default=None, metavar="X,Y,Z",
                   help="without --init: fit the person nearest this world point (the calibration's units), "
                        "when several people are in view")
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
    p.add_argument("--every", type=jobs_arg, default=None, metavar="K",
                   help="with --overlay png: every K-th frame (default 10)")
    p.set_defaults(run=run, parser=p)


class _Throttled:
    """Pass at most ~100 updates (and the last) on to a Progress bar."""

    def __init__(self, bar: Progress, total: int):
        self.bar, self.step = bar, max(1, total // 100)

    def __call__(self, done: int, total: int) -> None:
        if done == total or done % self.step == 0:
            self.bar(done, total)


#: DOFs tracked after the initialiser: the root, and the limbs it fitted
INIT_DOFS = [("Hips", c) for c in ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + [
    (j, c) for j in ("LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg") for c in ("Zrotation", "Xrotation")] + [
    (j, "Xrotation") for j in ("LeftForeArm", "RightForeArm", "LeftLeg", "RightLeg")]


def _near(text):
    """``--near X,Y,Z`` as a point (None when not given)."""
    if text is None:
        return None
    from ..errors import ArkitValueError

    try:
        point = [float(v) for v in text.split(",")]
    except ValueError:
        point = []
    if len(point) != 3 or not all(abs(v) < float("inf") for v in point):
        raise ArkitValueError(f"--near must be three numbers X,Y,Z (a world point), got {text!r}")
    return point


def _cameras(args, init):
    """The cameras: the calibration's (several videos), or the init file's one camera."""
    from ..errors import ArkitValueError
    from ..tracking import read_calibration

    videos = args.video
    if args.calibration is not None:
        cameras = read_calibration(args.calibration)
        if len(cameras) != len(videos):
            raise ArkitValueError(f"{len(videos)} video(s) but {len(cameras)} camera(s) in {args.calibration}; "
                                  "give one video per camera, in the calibration's order "
                                  f"({', '.join(c.name or str(i + 1) for i, c in enumerate(cameras))})")
        return cameras
    if init is not None and init.calibration is not None:
        return _cameras_from(init.calibration, videos)
    if len(videos) > 1:
        raise ArkitValueError(f"{len(videos)} videos need --calibration (the cameras of the videos)")
    if init is None:
        raise ArkitValueError("give --init INIT.json (camera and first pose), or --calibration CALIB to find "
                              "the first pose automatically")
    return [init.camera]


def _cameras_from(calibration, videos):
    from ..errors import ArkitValueError
    from ..tracking import read_calibration

    cameras = read_calibration(calibration)
    if len(cameras) != len(videos):
        raise ArkitValueError(f"{len(videos)} video(s) but {len(cameras)} camera(s) in {calibration}")
    return cameras


def run(args: argparse.Namespace) -> int:
    from ..errors import ArkitValueError, ShapeError
    from ..tracking import GradientTracker, make_body, read_init
    from ..tracking.initfile import write_init
    from ..tracking.video import check_seen, full_poses, read_views, write_overlay_video, write_overlays
    from ._output import OutputPlan

    videos = list(args.video)
    inputs = tuple(v for v in (*videos, args.init, args.calibration) if v is not None)
    if args.every is not None and args.overlay != "png":
        args.parser.error(f"--every applies to --overlay png only, not --overlay {args.overlay}")
    args.every = 10 if args.every is None else args.every
    plan = OutputPlan(force=args.force, inputs=inputs)
    out = plan.add_folder(args.out, "--out")
    plan.check()
    init = read_init(args.init) if args.init is not None else None
    cameras = _cameras(args, init)
    scale = init.scale if init is not None else 1.0
    body = make_body(args.body if args.body is not None else (init.body if init else None), scale)
    start, stop = (init.start, init.stop) if init is not None else (0, None)
    if args.max_frames is not None:
        stop = start + args.max_frames if stop is None else min(stop, start + args.max_frames)
    frames, cameras, rate = read_views(videos, cameras, scale=args.scale, start=start, stop=stop)
    if len(frames[0]) < 2:
        raise ShapeError(f"{videos[0]}: only {len(frames[0])} frame(s) from frame {start}; need at least 2")
    found = None
    if init is None:
        from ..tracking.initialise import initial_pose

        print(f"finding the first pose in {len(videos)} view(s) ...", flush=True)
        found = initial_pose(body, cameras, frames, near=_near(args.near))
        if max(found.iou) < 0.2:
            raise ArkitValueError(f"no camera sees a body that fits: the best silhouette overlap is "
                                  f"{max(found.iou):.2f} (is anyone in the first frame?)")
        print(found.summary(), flush=True)
        dofs = [d for d in INIT_DOFS if d in found.body.channels] or None  # another body: all its channels
        body, initial, known, limits, options = found.body, found.pose, None, None, {}
    else:
        initial, known, dofs, limits, options = init.initial, init.known, init.dofs, init.limits, init.options
    if known is not None:
        if len(known) < len(frames[0]):
            raise ShapeError(f"{init.source}: 'known' has {len(known)} values per channel but {len(frames[0])} "
                             f"frames are tracked (from frame {start}); give one per frame or use --max-frames")
        known = known.iloc[:len(frames[0])]
    check_seen(body, initial, cameras)
    tracker = GradientTracker(body, cameras if len(cameras) > 1 else cameras[0], dofs=dofs,
                              predictor=args.predictor, limits=limits, **options)
    w, h = cameras[0].size
    print(f"{', '.join(videos)}: frames {start}..{start + len(frames[0]) - 1} at {rate:g} fps, tracked at {w}x{h}; "
          f"{len(tracker.dofs)} DOF(s), predictor {args.predictor}", flush=True)
    progress = _Throttled(Progress("tracking"), len(frames[0])) if len(frames[0]) >= LONG_VIDEO else None
    result = tracker.track(frames if len(frames) > 1 else frames[0], initial, known=known, frame_rate=rate,
                           progress=progress)

    seconds = start / rate + result.angles.index.total_seconds().to_numpy()
    with plan:
        stage = plan.path(out)
        for name, table, fmt in (("angles", result.angles, "%.4f"), ("status", result.status, None),
                                 ("variance", result.variance, "%.6g")):
            flat = flatten(table).copy()
            flat.insert(0, "time", [f"{t:.6f}" for t in seconds])  # its own precision, whatever fmt is
            flat.to_csv(stage / f"{name}.csv", index=False, float_format=fmt)
        if found is not None:
            from pathlib import Path

            write_init(stage / "init.json", found.pose, dofs=dofs, calibration=Path(args.calibration).resolve(),
                       scale=found.scale, start=start, stop=stop, videos=[Path(v).resolve() for v in videos],
                       how=f"found by arkit's pose initialiser ({found.summary()}); edit and rerun with --init")
        if args.overlay != "none":
            poses = full_poses(body, initial, known, result)
            for k, camera in enumerate(cameras):
                prefix = "frame" if len(cameras) == 1 else f"{camera.name or f'cam{k + 1}'}_frame"
                if args.overlay == "video":
                    name = "overlay.mp4" if len(cameras) == 1 else f"overlay_{camera.name or k + 1}.mp4"
                    write_overlay_video(frames[k], body, poses, camera, stage / name, rate=rate, result=result)
                else:
                    write_overlays(frames[k], body, poses, camera, stage / "overlay", every=args.every,
                                   result=result, first_frame=start, prefix=prefix)
    print(result.summary())
    what = {"png": f"overlay/ (every {args.every} frames)", "video": "overlay video(s)", "none": "no overlay"}
    extra = ", init.json (the initialiser's pose)" if found is not None else ""
    print(f"wrote {out}/angles.csv, status.csv, variance.csv{extra} and {what[args.overlay]}")
    return 0
