"""Euler-angle discontinuities ("flips") in joint-angle series with gaps, and how to fill across them.

Two kinds of jump are no motion at all:

* a **whole turn**: an angle that crosses +-180 degrees is written 360 degrees away
  (``179 -> -179``). Unwrapping removes it exactly (:func:`arkit.unwrap_angles`).
* a **branch change** of a three-angle joint: the same rotation has two Euler triples,
  ``(a, b, c)`` and ``(a + 180, 180 - b, c + 180)`` for Tait-Bryan orders, and a converter that
  keeps the middle angle within +-90 degrees switches between them when the joint passes that
  limit. All three channels then jump by about 180 degrees in one frame, and no unwrapping can
  remove it, because it is not a whole turn.

:func:`detect_flips` finds frame-to-frame steps of at least ``threshold`` degrees between
observed samples. :func:`to_rotation_vectors` turns a joint's Euler triples into rotation
vectors relative to a reference rotation, made continuous over time, in which such a joint can be
filled like any other channel; :func:`from_rotation_vectors` turns the filled vectors back into
Euler triples on the branch the data use (middle angle within +-90 degrees) and the whole turn
nearest to the neighbouring observed frames.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["detect_flips", "joint_triples", "to_rotation_vectors", "from_rotation_vectors"]


def detect_flips(values: np.ndarray, threshold: float = 90.0) -> list[tuple[int, int, float]]:
    """Steps of at least ``threshold`` (degrees) between consecutive observed samples of a channel.

    Returns ``(row, column, step)``: the row after the step, and the step's signed size.

    Examples
    --------
    >>> detect_flips(np.array([[170.0], [np.nan], [-175.0], [-170.0]]))
    [(2, 0, -345.0)]
    """
    out = []
    values = np.asarray(values, dtype=float)
    for j in range(values.shape[1]):
        rows = np.flatnonzero(np.isfinite(values[:, j]))
        steps = np.diff(values[rows, j])
        for i in np.flatnonzero(np.abs(steps) >= threshold):
            out.append((int(rows[i + 1]), j, float(steps[i])))
    return sorted(out)


def joint_triples(columns) -> dict[str, tuple[list, str]]:
    """Joints with three rotation channels, from ``(joint, "Zrotation")`` or ``"joint/Zrotation"``
    column names: joint -> (its three columns in file order, the intrinsic axis order).

    Examples
    --------
    >>> joint_triples(["r_elbow/Zrotation", "r_elbow/Xrotation", "r_elbow/Yrotation", "l_knee/Xrotation"])
    {'r_elbow': (['r_elbow/Zrotation', 'r_elbow/Xrotation', 'r_elbow/Yrotation'], 'ZXY')}
    """
    found: dict[str, list] = {}
    for c in columns:
        joint, channel = (c[0], c[-1]) if isinstance(c, tuple) else (str(c).rsplit("/", 1) + [""])[:2]
        channel = str(channel)
        if channel[1:].lower() == "rotation" and channel[:1].upper() in "XYZ":
            found.setdefault(joint, []).append(c)
    out = {}
    for joint, cols in found.items():
        names = [(c[-1] if isinstance(c, tuple) else str(c).rsplit("/", 1)[1])[0].upper() for c in cols]
        if len(cols) == 3 and len(set(names)) == 3:
            out[joint] = (cols, "".join(names))
    return out


def _continuous(rotvec: np.ndarray) -> np.ndarray:
    """Rotation vectors with the jump at |r| = pi removed: each frame takes, of ``r`` and its
    equivalent ``r (1 - 2 pi / |r|)``, the one nearer the previous frame's (NaN rows skipped)."""
    out = rotvec.copy()
    prev = None
    for t in range(len(out)):
        r = out[t]
        if not np.all(np.isfinite(r)):
            continue
        theta = np.linalg.norm(r)
        if prev is not None and theta > 0:
            alt = r * (1 - 2 * np.pi / theta)
            if np.linalg.norm(alt - prev) < np.linalg.norm(r - prev):
                out[t] = alt
        prev = out[t]
    return out


def to_rotation_vectors(euler: np.ndarray, order: str, reference: np.ndarray) -> np.ndarray:
    """Euler triples (n, 3) in degrees, NaN rows allowed, as continuous rotation vectors (radians)
    of ``R_ref^-1 R_t``, the rotation relative to the ``reference`` triple.

    Examples
    --------
    Two triples of one rotation (the two branches) give the same vector:

    >>> a = np.array([[10.0, 100.0, 20.0], [190.0, 80.0, 200.0]])
    >>> r = to_rotation_vectors(a, "ZYX", np.array([0.0, 0.0, 0.0]))
    >>> bool(np.allclose(r[0], r[1]))
    True
    """
    ok = np.isfinite(euler).all(axis=1)
    out = np.full(euler.shape, np.nan)
    ref = Rotation.from_euler(order, reference, degrees=True)
    if ok.any():
        out[ok] = (ref.inv() * Rotation.from_euler(order, euler[ok], degrees=True)).as_rotvec()
    return _continuous(out)


def from_rotation_vectors(rotvec: np.ndarray, order: str, reference: np.ndarray,
                          near: np.ndarray) -> np.ndarray:
    """Rotation vectors relative to ``reference`` back to Euler triples (degrees), each angle
    moved by whole turns to lie nearest the triple ``near`` (n, 3) of the same row.

    Examples
    --------
    >>> e = np.array([[30.0, 20.0, 370.0]])
    >>> r = to_rotation_vectors(e, "ZYX", np.zeros(3))
    >>> from_rotation_vectors(r, "ZYX", np.zeros(3), near=e).round(6).tolist()
    [[30.0, 20.0, 370.0]]
    """
    R = Rotation.from_euler(order, reference, degrees=True) * Rotation.from_rotvec(rotvec)
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # gimbal lock: scipy still returns one valid triple
            euler = R.as_euler(order, degrees=True)
    return euler + 360.0 * np.round((near - euler) / 360.0)
