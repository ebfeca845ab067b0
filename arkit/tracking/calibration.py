"""Reading camera calibration files: Qualisys ``.qca.txt``, Pose2Sim/OpenCV ``.toml``, OpenCV yaml/json.

Every reader returns a list of :class:`~arkit.tracking.Camera` in the file's
order, each with its name, image size, intrinsics, OpenCV distortion and the
world-to-camera pose ``R X + t``. What each format stores, and how it is turned
into that convention:

* **Qualisys** (XML, ``.qca.txt``): per camera a ``transform`` (the camera centre
  ``x, y, z`` in millimetres and a rotation ``r11 .. r33``) and an ``intrinsic``
  (focal lengths and principal point in sensor sub-pixels, 64 per pixel, distortion
  ``radialDistortion1-3``, ``tangentalDistortion1-2``), and the video window
  ``fov_video`` (inclusive pixel bounds). The rotation's rows are the camera axes in
  world coordinates, for a camera that looks along its -z axis with y up; OpenCV's
  camera looks along +z with y down, so ``R = diag(1, -1, -1) M`` and
  ``t = -R centre``. Positions become metres (``unit="m"``, the default), the
  principal point is taken relative to the window's corner. The distortion
  coefficients are divided by 64 as Pose2Sim does (``qualisys_distortion="pose2sim"``);
  ``"raw"`` keeps them as written. On Pose2Sim's demo the raw values bend straight edges
  that the /64 reading keeps straight (``benchmarks/check_qualisys_distortion.py``).
* **Pose2Sim / OpenCV toml** (``Calib.toml``): one table per camera with ``name``,
  ``size = [w, h]``, ``matrix`` (K), ``distortions`` (k1, k2, p1, p2[, k3]),
  ``rotation`` (Rodrigues vector) and ``translation`` (world to camera, metres);
  ``fisheye = true`` is not supported. Tables without a ``matrix`` (``[metadata]``)
  are skipped.
* **OpenCV FileStorage** (``.yml``/``.yaml`` read by ``cv2.FileStorage``; ``.json``):
  one camera at the top level, a ``cameras`` list, or one map per camera, each with
  ``K`` (or ``camera_matrix``), ``dist`` (or ``distortion_coefficients``), ``rvec``
  (or a 3x3 ``R``), ``tvec`` (or ``t``) and the size as ``size`` or
  ``image_width``/``image_height``. Matrices may be ``!!opencv-matrix`` nodes (rows,
  cols, data) or nested lists.

A file that cannot be read raises :class:`arkit.errors.DataFormatError` naming
the file and the line (XML, toml, yaml) or the camera and field.
"""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path
from xml.parsers import expat

import numpy as np

from ..errors import ArkitError, DataFormatError
from .camera import Camera

__all__ = ["read_calibration"]

#: sub-pixels per pixel in Qualisys intrinsics
QUALISYS_SUBPIXELS = 64.0
_UNITS = {"m": 1e-3, "mm": 1.0, "cm": 0.1}


def read_calibration(path, *, unit: str = "m", qualisys_distortion: str = "pose2sim") -> list[Camera]:
    """The cameras of a calibration file (Qualisys ``.qca.txt``, Pose2Sim ``.toml``, OpenCV yaml/json).

    Parameters
    ----------
    path : str or Path
        The file. Its format is told by its ending: ``.qca.txt`` or ``.qca`` (Qualisys
        XML), ``.toml``, ``.yml``/``.yaml``, ``.json``; an ``.xml`` file is read as
        Qualisys when its root is ``<calibration>``.
    unit : {"m", "mm", "cm"}
        For Qualisys files (positions in millimetres): the world unit of the cameras.
        Other formats keep the file's own unit.
    qualisys_distortion : {"pose2sim", "raw"}
        How Qualisys distortion coefficients are read: divided by 64 as Pose2Sim's
        converter does (default), or as written.

    Returns
    -------
    list of Camera

    Raises
    ------
    arkit.errors.DataFormatError
        A file that is not there, not in a known format, or malformed; the message
        names the line, or the camera and field.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> toml = pathlib.Path(tempfile.mkdtemp()) / "Calib.toml"
    >>> _ = toml.write_text('''[cam_1]
    ... name = "left"
    ... size = [640, 480]
    ... matrix = [[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]]
    ... distortions = [-0.1, 0.01, 0.0, 0.0]
    ... rotation = [0.0, 0.0, 0.0]
    ... translation = [0.0, 0.0, 3.0]
    ... fisheye = false
    ... ''')
    >>> cams = read_calibration(toml)
    >>> cams[0].name, cams[0].size, cams[0].center.round(3).tolist()
    ('left', (640, 480), [0.0, 0.0, -3.0])
    """
    if not isinstance(path, (str, Path)):
        raise DataFormatError(f"calibration path must be a str or Path, got {type(path).__name__}")
    path = Path(path)
    if not path.is_file():
        raise DataFormatError(f"calibration file {str(path)!r} does not exist"
                               + (" (it is a folder)" if path.is_dir() else ""))
    if unit not in _UNITS:
        raise DataFormatError(f"unit must be one of {sorted(_UNITS)}, got {unit!r}")
    if qualisys_distortion not in ("pose2sim", "raw"):
        raise DataFormatError(f"qualisys_distortion must be 'pose2sim' or 'raw', got {qualisys_distortion!r}")
    name = path.name.lower()
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise DataFormatError(f"{path.name}: not a text file") from None
    if name.endswith((".qca.txt", ".qca")) or (name.endswith(".xml") and "<calibration" in text[:2000]):
        cameras = _read_qualisys(text, path.name, _UNITS[unit],
                                 1.0 / QUALISYS_SUBPIXELS if qualisys_distortion == "pose2sim" else 1.0)
    elif name.endswith(".toml"):
        cameras = _read_toml(text, path.name)
    elif name.endswith((".yml", ".yaml")):
        cameras = _read_filestorage(path)
    elif name.endswith(".json"):
        try:
            spec = json.loads(text)
        except json.JSONDecodeError as exc:
            raise DataFormatError(f"{path.name}: not valid JSON: {exc.msg} at line {exc.lineno}, "
                                   f"column {exc.colno}") from None
        cameras = _read_opencv_tree(spec, path.name)
    else:
        raise DataFormatError(f"{path.name}: unknown calibration format; expected .qca.txt (Qualisys), "
                               ".toml (Pose2Sim), .yml/.yaml or .json (OpenCV)")
    if not cameras:
        raise DataFormatError(f"{path.name}: holds no camera")
    return cameras


# -- Qualisys ------------------------------------------------------------------------------
class _Node:
    __slots__ = ("tag", "attrs", "line", "children")

    def __init__(self, tag: str, attrs: dict, line: int):
        self.tag, self.attrs, self.line, self.children = tag, attrs, line, []

    def find(self, tag: str) -> "_Node | None":
        return next((c for c in self.children if c.tag == tag), None)


def _parse_xml(text: str, source: str) -> _Node:
    """A minimal element tree that remembers each element's line (ElementTree does not)."""
    parser = expat.ParserCreate()
    root = _Node("", {}, 0)
    stack = [root]

    def start(tag, attrs):
        node = _Node(tag, attrs, parser.CurrentLineNumber)
        stack[-1].children.append(node)
        stack.append(node)

    def end(tag):
        stack.pop()

    parser.StartElementHandler, parser.EndElementHandler = start, end
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise DataFormatError(f"{source}: not valid XML: {expat.ErrorString(exc.code)} at line {exc.lineno}, "
                               f"column {exc.offset + 1}") from None
    if not root.children:
        raise DataFormatError(f"{source}: no XML element")
    return root.children[0]


def _attr(node: _Node | None, key: str, source: str, where: str, parent: _Node) -> float:
    if node is None:
        raise DataFormatError(f"{source}, {where} (line {parent.line}): no <{key.split('.')[0]}> element")
    field = key.split(".")[-1]
    if field not in node.attrs:
        raise DataFormatError(f"{source}, {where}: <{node.tag}> at line {node.line} has no '{field}'")
    value = node.attrs[field]
    try:
        number = float(value)
    except ValueError:
        number = float("nan")
    if not np.isfinite(number):
        raise DataFormatError(f"{source}, {where}: <{node.tag}> at line {node.line}: {field}={value!r} is not a "
                               "finite number")
    return number


def _read_qualisys(text: str, source: str, scale: float, dist_scale: float) -> list[Camera]:
    root = _parse_xml(text, source)
    if root.tag != "calibration":
        raise DataFormatError(f"{source}: the root element is <{root.tag}>, not Qualisys' <calibration>")
    group = root.find("cameras")
    if group is None:
        raise DataFormatError(f"{source}: no <cameras> element in <calibration> (line {root.line})")
    cameras = []
    flip = np.diag([1.0, -1.0, -1.0])  # Qualisys camera (looks along -z, y up) to OpenCV's
    for node in (c for c in group.children if c.tag == "camera"):
        serial = node.attrs.get("serial", str(len(cameras) + 1))
        where = f"camera {serial!r}"
        rotation = node.attrs.get("viewrotation", "0")
        if rotation not in ("0", ""):
            raise DataFormatError(f"{source}, {where} (line {node.line}): viewrotation={rotation!r} is not "
                                   "supported (only unrotated views)")
        fov = node.find("fov_video")
        left, top = (_attr(fov, f"fov_video.{k}", source, where, node) for k in ("left", "top"))
        right, bottom = (_attr(fov, f"fov_video.{k}", source, where, node) for k in ("right", "bottom"))
        size = (int(round(right - left)) + 1, int(round(bottom - top)) + 1)
        intr = node.find("intrinsic")
        fu, fv, cu, cv = (_attr(intr, f"intrinsic.{k}", source, where, node) / QUALISYS_SUBPIXELS
                          for k in ("focalLengthU", "focalLengthV", "centerPointU", "centerPointV"))
        dist = [_attr(intr, f"intrinsic.{k}", source, where, node) * dist_scale
                for k in ("radialDistortion1", "radialDistortion2", "tangentalDistortion1", "tangentalDistortion2",
                          "radialDistortion3")]
        tr = node.find("transform")
        M = np.array([[_attr(tr, f"transform.r{i}{j}", source, where, node) for j in (1, 2, 3)] for i in (1, 2, 3)])
        centre = np.array([_attr(tr, f"transform.{k}", source, where, node) for k in "xyz"]) * scale
        R = flip @ M
        try:
            cameras.append(Camera(fu, cu - left, cv - top, R=R, t=-R @ centre, size=size, dist=dist, fy=fv,
                                  name=serial))
        except ArkitError as exc:
            raise DataFormatError(f"{source}, {where} (line {node.line}): {exc}") from None
    return cameras


# -- toml (Pose2Sim) -----------------------------------------------------------------------
def _read_toml(text: str, source: str) -> list[Camera]:
    try:
        spec = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DataFormatError(f"{source}: not valid TOML: {exc}") from None
    cameras = []
    for key, table in spec.items():
        if not isinstance(table, dict) or "matrix" not in table:
            continue  # [metadata] and the like
        where = f"[{key}]"
        if table.get("fisheye", False) is True:
            raise DataFormatError(f"{source}, {where}: fisheye cameras are not supported")
        for field in ("size", "matrix", "rotation", "translation"):
            if field not in table:
                raise DataFormatError(f"{source}, {where}: no '{field}'")
        name = table.get("name", key)
        cameras.append(_camera(source, where, name=str(name), K=table["matrix"], dist=table.get("distortions"),
                               rotation=table["rotation"], t=table["translation"], size=table["size"],
                               fields=("matrix", "distortions", "rotation", "translation", "size")))
    if not cameras:
        raise DataFormatError(f"{source}: no camera table (a table with a 'matrix')")
    return cameras


# -- OpenCV yaml / json --------------------------------------------------------------------
_KEYS = {"K": ("K", "camera_matrix", "cameraMatrix", "matrix"),
         "dist": ("dist", "distortion_coefficients", "distCoeffs", "D", "distortions"),
         "rotation": ("rvec", "R", "rotation"),
         "t": ("tvec", "t", "T", "translation")}


def _read_filestorage(path: Path) -> list[Camera]:
    import cv2  # noqa: PLC0415

    try:
        storage = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    except (cv2.error, SystemError) as exc:
        cause = exc.__cause__ if isinstance(exc, SystemError) and exc.__cause__ is not None else exc
        match = re.search(r"\((\d+)\): ([^'\n]*)", str(cause))
        what = f"{match.group(2).strip()} at line {match.group(1)}" if match else str(cause).strip().splitlines()[-1]
        raise DataFormatError(f"{path.name}: OpenCV cannot read it as YAML: {what}") from None
    try:
        if not storage.isOpened():
            raise DataFormatError(f"{path.name}: OpenCV cannot open it as YAML")
        tree = _node_value(storage.root())
    finally:
        storage.release()
    return _read_opencv_tree(tree, path.name)


def _node_value(node):
    """A cv2.FileNode as Python: dicts, lists, floats, strings; opencv-matrix nodes as nested lists."""
    if node.isMap():
        keys = node.keys()
        if {"rows", "cols", "data"} <= set(keys):
            data = _node_value(node.getNode("data"))
            rows, cols = int(node.getNode("rows").real()), int(node.getNode("cols").real())
            if isinstance(data, list) and len(data) == rows * cols:
                return np.asarray(data, dtype=float).reshape(rows, cols).tolist()
            return {"rows": rows, "cols": cols, "data": data}
        if {"sizes", "data"} <= set(keys):  # an opencv-nd-matrix: keep the data, flat
            return _node_value(node.getNode("data"))
        return {k: _node_value(node.getNode(k)) for k in keys}
    if node.isSeq():
        return [_node_value(node.at(i)) for i in range(node.size())]
    if node.isString():
        return node.string()
    if node.isInt() or node.isReal():
        return node.real()
    return None


def _json_matrix(value):
    if isinstance(value, dict) and {"rows", "cols", "data"} <= set(value):
        data = value["data"]
        if isinstance(data, list) and len(data) == value["rows"] * value["cols"]:
            return np.asarray(data, dtype=float).reshape(int(value["rows"]), int(value["cols"])).tolist()
    return value


def _pick(spec: dict, field: str):
    return next(((k, spec[k]) for k in _KEYS[field] if k in spec), (None, None))


def _read_opencv_tree(tree, source: str) -> list[Camera]:
    if not isinstance(tree, dict):
        raise DataFormatError(f"{source}: expected a map of camera fields or of cameras at the top level")
    if "cameras" in tree:
        items = tree["cameras"]
        if not isinstance(items, list):
            raise DataFormatError(f"{source}: 'cameras' must be a list of cameras")
        entries = [(f"cameras[{i}]", c) for i, c in enumerate(items)]
    elif _pick(tree, "K")[0] is not None:
        entries = [("the camera", tree)]
    else:
        entries = [(f"camera {k!r}", v) for k, v in tree.items() if isinstance(v, dict) and _pick(v, "K")[0]]
        if not entries:
            raise DataFormatError(f"{source}: no camera: expected a 'K' (or 'camera_matrix') at the top level, "
                                   "a 'cameras' list, or one map per camera")
    cameras = []
    for i, (where, spec) in enumerate(entries):
        if not isinstance(spec, dict):
            raise DataFormatError(f"{source}, {where}: must be a map of camera fields")
        fields = {}
        for field in _KEYS:
            key, value = _pick(spec, field)
            fields[field] = _json_matrix(value)
            fields[field + "_key"] = key
        if fields["K"] is None:
            raise DataFormatError(f"{source}, {where}: no 'K' (or 'camera_matrix')")
        size = spec.get("size", spec.get("image_size"))
        if size is None and "image_width" in spec and "image_height" in spec:
            size = [spec["image_width"], spec["image_height"]]
        name = spec.get("name", where.split("'")[1] if "'" in where else f"cam{i + 1}")
        cameras.append(_camera(source, where, name=str(name), K=fields["K"], dist=fields["dist"],
                               rotation=fields["rotation"], t=fields["t"], size=size,
                               fields=(fields["K_key"], fields["dist_key"], fields["rotation_key"], fields["t_key"],
                                       "size")))
    return cameras


def _array(value, source: str, where: str, field: str, sizes: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise DataFormatError(f"{source}, {where}: '{field}' must hold numbers, got {value!r}") from None
    if arr.size not in sizes:
        raise DataFormatError(f"{source}, {where}: '{field}' must have {' or '.join(map(str, sizes))} numbers, "
                               f"got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise DataFormatError(f"{source}, {where}: '{field}' holds a non-finite number")
    return arr


def _camera(source: str, where: str, *, name, K, dist, rotation, t, size, fields) -> Camera:
    k_field, d_field, r_field, t_field, s_field = (f or "?" for f in fields)
    K = _array(K, source, where, k_field, (9,)).reshape(3, 3)
    D = None if dist is None else _array(dist, source, where, d_field, (4, 5))
    rot = np.zeros(3) if rotation is None else _array(rotation, source, where, r_field, (3, 9))
    tv = np.zeros(3) if t is None else _array(t, source, where, t_field, (3,))
    if size is not None:
        s = _array(size, source, where, s_field, (2,))
        if np.any(s < 1) or np.any(s != np.round(s)):
            raise DataFormatError(f"{source}, {where}: '{s_field}' must be two positive whole numbers "
                                   f"[width, height], got {s.tolist()}")
        size = (int(s[0]), int(s[1]))
    try:
        if rot.size == 3:
            return Camera.from_opencv(K, D, rvec=rot, tvec=tv, size=size, name=name)
        return Camera.from_opencv(K, D, R=rot.reshape(3, 3), tvec=tv, size=size, name=name)
    except ArkitError as exc:
        raise DataFormatError(f"{source}, {where}: {exc}") from None
