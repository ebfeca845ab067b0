"""The tracker's initialisation file: camera, initial pose, tracked DOFs and options, as JSON.

``arkit track VIDEO --init INIT.json`` reads it with :func:`read_init`. The file
is a JSON object; ``camera`` and ``initial`` are required, the rest optional::

    {
     "size": [640, 360],                          # the image size the camera is for (width, height)
     "start": 60, "stop": 170,                    # the frames to track (stop excluded)
     "body": "human",                             # or a BVH file (relative to this file)
     "camera": {"f": 470.0, "eye": [-5.5, 1.4, 0.0], "target": [0.0, 1.95, 0.0]},
     "initial": {"Hips/Xposition": 0.0, "LeftLeg/Xrotation": 1.6, ...},
     "dofs": ["LeftUpLeg/Xrotation", "LeftLeg/Xrotation"],
     "limits": {"LeftLeg/Xrotation": [0, 130]},
     "known": {"Hips/Zposition": [2.21, 2.20, ...]},   # per frame from "start"
     "tracker": {"sigma": 1.0, "lose_support": 0.3}    # GradientTracker options
    }

For several synchronised videos, ``"calibration": "Calib.toml"`` (a file that
:func:`arkit.tracking.read_calibration` reads, relative to this file) gives the cameras instead
of ``camera``; ``"scale"`` scales the body (``arkit track`` writes both, with ``"videos"``, when
its pose initialiser made the file).

The camera is either ``f`` with ``eye`` and ``target`` (and optionally ``up``):
:meth:`Camera.look_at`, or ``f``, ``cx``, ``cy`` with optional ``R`` (3x3) and ``t``
(world to camera, ``R X + t``). Channels are named ``"joint/channel"``, as the
columns of ``arkit.io.read_angles_csv`` files and of ``arkit track``'s output.
``initial`` must give every channel of the body that is neither tracked nor in
``known``: the tracker says which are missing. ``"how"`` or ``"note"`` may hold
free text.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ArkitError, DataFormatError
from .body import Body
from .camera import Camera
from .initialise import scale_body
from .options import TrackerOptions

__all__ = ["TrackInit", "read_init", "write_init", "make_body"]

_KEYS = {"video", "size", "start", "stop", "body", "camera", "initial", "dofs", "limits", "known", "tracker",
         "how", "note", "calibration", "scale", "videos"}


@dataclass(frozen=True, eq=False)
class TrackInit:
    """What :func:`read_init` read.

    Attributes
    ----------
    camera : Camera
    initial : Series
        The pose in frame ``start``, on (joint, channel).
    dofs : list of (joint, channel) or None
        The tracked DOFs (None: the tracker's default, every channel).
    limits : dict or None
        ``{(joint, channel): (low, high)}``.
    known : DataFrame or None
        Per-frame values of untracked channels, one row per frame from ``start``.
    options : dict
        Further :class:`GradientTracker` keyword arguments.
    start : int
    stop : int or None
    body : str or None
        ``"human"`` or the path of a BVH file (resolved against the file's folder).
    video : str or None
        The video the file was made for (informative only).
    source : str
        The file's name, for messages.
    calibration : str or None
        A calibration file (resolved against the file's folder) whose cameras replace ``camera``.
    scale : float
        The body's global scale (:func:`arkit.tracking.initialise.scale_body`), default 1.
    """

    camera: Camera
    initial: pd.Series
    dofs: list | None = None
    limits: dict | None = None
    known: pd.DataFrame | None = None
    options: dict = field(default_factory=dict)
    start: int = 0
    stop: int | None = None
    body: str | None = None
    video: str | None = None
    source: str = "init"
    calibration: str | None = None
    scale: float = 1.0


def _fail(source: str, message: str) -> DataFormatError:
    return DataFormatError(f"{source}: {message}")


def _channel(key, source: str, where: str) -> tuple[str, str]:
    if isinstance(key, (list, tuple)) and len(key) == 2 and all(isinstance(k, str) for k in key):
        return (key[0], key[1])
    if not isinstance(key, str) or "/" not in key:
        raise _fail(source, f"{where}: {key!r} is not a channel name like \"LeftLeg/Xrotation\"")
    joint, channel = key.rsplit("/", 1)
    if not joint or not channel:
        raise _fail(source, f"{where}: {key!r} is not a channel name like \"LeftLeg/Xrotation\"")
    return (joint, channel)


def _number(value, source: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _fail(source, f"{where} must be a finite number, got {value!r}")
    return float(value)


def _vector(value, n: int, source: str, where: str) -> list[float]:
    if not isinstance(value, list) or len(value) != n:
        raise _fail(source, f"{where} must be a list of {n} numbers, got {value!r}")
    return [_number(v, source, f"{where}[{i}]") for i, v in enumerate(value)]


def _frame_index(value, source: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise _fail(source, f"{where} must be a frame number (an integer >= 0), got {value!r}")
    return value


def _camera(spec, size, source: str) -> Camera:
    if not isinstance(spec, dict):
        raise _fail(source, "camera must be an object with 'f' and 'eye'/'target' or 'cx'/'cy'")
    allowed = {"f", "eye", "target", "up", "cx", "cy", "R", "t", "size"}
    extra = sorted(set(spec) - allowed)
    if extra:
        raise _fail(source, f"camera: unknown key(s) {extra}; allowed: {sorted(allowed)}")
    if "f" not in spec:
        raise _fail(source, "camera: needs the focal length 'f' (pixels)")
    f = _number(spec["f"], source, "camera f")
    size = spec.get("size", size)
    if size is not None:
        size = tuple(int(v) for v in _vector(size, 2, source, "size"))
    try:
        if "eye" in spec or "target" in spec:
            if "eye" not in spec or "target" not in spec:
                raise _fail(source, "camera: give both 'eye' and 'target'")
            if size is None:
                raise _fail(source, "camera with 'eye' and 'target' needs the image 'size' [width, height]")
            up = _vector(spec.get("up", [0.0, 1.0, 0.0]), 3, source, "camera up")
            return Camera.look_at(_vector(spec["eye"], 3, source, "camera eye"),
                                  _vector(spec["target"], 3, source, "camera target"), up, f=f, size=size)
        if "cx" not in spec or "cy" not in spec:
            raise _fail(source, "camera: needs 'eye' and 'target', or the principal point 'cx' and 'cy'")
        R = spec.get("R", np.eye(3).tolist())
        if not isinstance(R, list) or len(R) != 3:
            raise _fail(source, f"camera R must be 3 rows of 3 numbers, got {R!r}")
        R = [_vector(r, 3, source, f"camera R[{i}]") for i, r in enumerate(R)]
        t = _vector(spec.get("t", [0.0, 0.0, 0.0]), 3, source, "camera t")
        return Camera(f, _number(spec["cx"], source, "camera cx"), _number(spec["cy"], source, "camera cy"),
                      R=np.array(R), t=np.array(t), size=size)
    except DataFormatError:
        raise
    except ArkitError as exc:
        raise _fail(source, f"camera: {exc}") from None


def _tracker_options(spec, source: str) -> dict:
    if not isinstance(spec, dict):
        raise _fail(source, "tracker must be an object of GradientTracker options")
    allowed = set(TrackerOptions.names())
    extra = sorted(set(spec) - allowed)
    if extra:
        raise _fail(source, f"tracker: unknown option(s) {extra}; GradientTracker takes {sorted(allowed)}")
    return dict(spec)


def read_init(path) -> TrackInit:
    """Read a tracker initialisation file (see the module's description of the format).

    Parameters
    ----------
    path : str or Path
        The JSON file.

    Returns
    -------
    TrackInit

    Raises
    ------
    arkit.errors.DataFormatError
        Naming the file and the problem: not JSON (with the line), a missing or
        unknown key, a malformed channel name, camera or number.

    Examples
    --------
    >>> from arkit.datasets import data_dir
    >>> init = read_init(data_dir() / "sports2d_walker_init.json")
    >>> init.camera.size, init.start, init.stop, init.dofs[0]
    ((640, 360), 60, 170, ('LeftUpLeg', 'Xrotation'))
    >>> len(init.known) == init.stop - init.start
    True
    """
    path = Path(path)
    source = path.name
    if not path.is_file():
        raise DataFormatError(f"init file {str(path)!r} does not exist")
    try:
        spec = json.loads(path.read_text())
    except UnicodeDecodeError:
        raise _fail(source, "not a text file (expected JSON)") from None
    except json.JSONDecodeError as exc:
        raise _fail(source, f"not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}") from None
    if not isinstance(spec, dict):
        raise _fail(source, "must hold a JSON object {...} with 'camera' and 'initial'")
    extra = sorted(set(spec) - _KEYS)
    if extra:
        raise _fail(source, f"unknown key(s) {extra}; allowed: {sorted(_KEYS)}")
    if "initial" not in spec:
        raise _fail(source, "no 'initial' entry")
    calibration = spec.get("calibration")
    if calibration is not None:
        if not isinstance(calibration, str) or not calibration:
            raise _fail(source, f"calibration must be the path of a calibration file, got {calibration!r}")
        if not Path(calibration).is_absolute():
            calibration = str(path.parent / calibration)
    if "camera" not in spec and calibration is None:
        raise _fail(source, "no 'camera' entry (or 'calibration' file)")
    camera = _camera(spec["camera"], spec.get("size"), source) if "camera" in spec else None
    scale = _number(spec.get("scale", 1.0), source, "scale")
    if not 0.2 <= scale <= 5.0:
        raise _fail(source, f"scale must be a body scale between 0.2 and 5, got {scale:g}")
    initial = spec["initial"]
    if not isinstance(initial, dict) or not initial:
        raise _fail(source, "initial must be an object {\"joint/channel\": value, ...}")
    pose = {_channel(k, source, "initial"): _number(v, source, f"initial {k}") for k, v in initial.items()}
    index = pd.MultiIndex.from_tuples(list(pose), names=["joint", "channel"])
    initial = pd.Series(list(pose.values()), index=index, name="initial")
    dofs = spec.get("dofs")
    if dofs is not None:
        if not isinstance(dofs, list) or not dofs:
            raise _fail(source, "dofs must be a non-empty list of channel names")
        dofs = [_channel(d, source, "dofs") for d in dofs]
    limits = spec.get("limits")
    if limits is not None:
        if not isinstance(limits, dict):
            raise _fail(source, "limits must be an object {\"joint/channel\": [low, high]}")
        limits = {_channel(k, source, "limits"): tuple(_vector(v, 2, source, f"limits {k}"))
                  for k, v in limits.items()}
    known = spec.get("known")
    if known is not None:
        if not isinstance(known, dict) or not known:
            raise _fail(source, "known must be an object {\"joint/channel\": [value per frame, ...]}")
        columns = {}
        for k, values in known.items():
            if not isinstance(values, list) or not values:
                raise _fail(source, f"known {k} must be a list of numbers, one per frame")
            columns[_channel(k, source, "known")] = [_number(v, source, f"known {k}[{i}]")
                                                     for i, v in enumerate(values)]
        lengths = {len(v) for v in columns.values()}
        if len(lengths) != 1:
            raise _fail(source, f"known: the lists have different lengths {sorted(lengths)}")
        known = pd.DataFrame(columns)
        known.columns = pd.MultiIndex.from_tuples(known.columns, names=["joint", "channel"])
    start = _frame_index(spec.get("start", 0), source, "start")
    stop = spec.get("stop")
    if stop is not None:
        stop = _frame_index(stop, source, "stop")
        if stop <= start:
            raise _fail(source, f"stop ({stop}) must be after start ({start})")
    options = _tracker_options(spec.get("tracker", {}), source)
    body = spec.get("body")
    if body is not None:
        if not isinstance(body, str) or not body:
            raise _fail(source, f"body must be \"human\" or the path of a BVH file, got {body!r}")
        if body != "human" and not Path(body).is_absolute():
            body = str(path.parent / body)
    video = spec.get("video")
    return TrackInit(camera, initial, dofs, limits, known, options, start, stop, body,
                     video if isinstance(video, str) else None, source, calibration, scale)


def write_init(path, initial: pd.Series, *, dofs=None, calibration=None, camera: Camera | None = None,
               body: str = "human", scale: float = 1.0, start: int = 0, stop: int | None = None,
               videos=None, how: str | None = None) -> Path:
    """Write an init file that :func:`read_init` reads back (the pose the initialiser found, say).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> body = Body.human()
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> cam = Camera.look_at([-5, 1, 0], [0, 1, 0], f=300, size=(320, 240))
    >>> path = write_init(folder / "init.json", body.rest_pose(), camera=cam, dofs=[("RightLeg", "Xrotation")])
    >>> back = read_init(path)
    >>> back.dofs, bool(np.allclose(back.camera.project([[0, 1, 0]]), cam.project([[0, 1, 0]])))
    ([('RightLeg', 'Xrotation')], True)
    """
    path = Path(path)
    spec: dict = {}
    if how:
        spec["how"] = how
    if videos:
        spec["videos"] = [str(v) for v in videos]
    spec["body"] = body
    if scale != 1.0:
        spec["scale"] = round(float(scale), 6)
    spec["start"] = int(start)
    if stop is not None:
        spec["stop"] = int(stop)
    if calibration is not None:
        spec["calibration"] = str(calibration)
    if camera is not None:
        spec["camera"] = {"f": camera.f, "cx": camera.cx, "cy": camera.cy, "R": np.asarray(camera.R).tolist(),
                          "t": np.asarray(camera.t).tolist()}
        if camera.size is not None:
            spec["size"] = list(camera.size)
    spec["initial"] = {f"{j}/{c}": round(float(v), 4) for (j, c), v in initial.items()}
    if dofs is not None:
        spec["dofs"] = [f"{j}/{c}" for j, c in dofs]
    path.write_text(json.dumps(spec, indent=1) + "\n")
    return path


def make_body(spec: str | None, scale: float = 1.0) -> Body:
    """``"human"`` (or None): :meth:`Body.human`; otherwise the path of a BVH file: :meth:`Body.from_bvh`.

    Examples
    --------
    >>> make_body("human").segments[:2]
    ('Hips', 'LeftUpLeg')
    >>> make_body("no-such.bvh")
    Traceback (most recent call last):
    ...
    arkit.errors.DataFormatError: body: 'no-such.bvh' is neither "human" nor an existing BVH file
    """
    if spec is None or spec == "human":
        body = Body.human()
    else:
        path = Path(spec)
        if not path.is_file():
            raise DataFormatError(f"body: {spec!r} is neither \"human\" nor an existing BVH file")
        body = Body.from_bvh(path)
    return body if scale == 1.0 else scale_body(body, scale)
