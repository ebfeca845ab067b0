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
observed samples. :func:`branch_changes` finds a joint's branch changes where they can be told from motion:
a step that large between adjacent frames is no motion, but across a gap it may be (a fast arm
swings more than 90 degrees in a second), so steps across gaps are not counted. :func:`to_rotation_vectors` turns a joint's Euler triples into rotation
vectors relative to a reference rotation, made continuous over time, in which such a joint can be
filled like any other channel; :func:`from_rotation_vectors` turns the filled vectors back into
Euler triples on the branch the data use (middle angle within +-90 degrees) and the whole turn
nearest to the neighbouring observed frames.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["detect_flips", "branch_changes", "joint_triples", "to_rotation_vectors",
           "from_rotation_vectors", "FlipPlan", "prepare_flips", "restore_flips"]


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


def branch_changes(euler: np.ndarray, threshold: float = 90.0) -> list[int]:
    """Rows where a joint's Euler triple (n, 3), NaN rows allowed, changes branch in the data.

    A step of ``threshold`` degrees or more in any angle between two *adjacent* observed frames is
    no motion (a branch change, or a whole turn not yet unwrapped). Across a gap the same step may
    be motion (a fast arm swings more than 90 degrees in a second), and near gimbal lock a real
    swing and a hidden branch change leave the same two ends, so steps across gaps are not counted:
    a joint is treated as one that changes branch only where its observed frames show it.

    Returns
    -------
    list of int
        The observed row after each change.

    Examples
    --------
    A 120-degree swing over a 10-frame gap is not counted; a 170-degree step between adjacent
    frames is:

    >>> e = np.array([[0.0, 10.0, 0.0]] + [[np.nan] * 3] * 10 + [[120.0, 30.0, 0.0]])
    >>> branch_changes(e)
    []
    >>> branch_changes(np.array([[0.0, 80.0, 0.0], [175.0, 95.0, 178.0]]))
    [1]
    """
    euler = np.asarray(euler, dtype=float)
    rows = np.flatnonzero(np.isfinite(euler).all(axis=1))
    steps = np.abs(np.diff(euler[rows], axis=0)).max(axis=1) if rows.size > 1 else np.zeros(0)
    adjacent = np.diff(rows) == 1
    return [int(r) for r in rows[1:][(steps >= threshold) & adjacent]]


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
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # gimbal lock: scipy still returns one valid triple
            euler = R.as_euler(order, degrees=True)
    return euler + 360.0 * np.round((near - euler) / 360.0)


@dataclass
class FlipPlan:
    """What :func:`prepare_flips` did to a frame, for :func:`restore_flips` to undo.

    Attributes
    ----------
    work : (n, k) ndarray
        The values to fill: whole turns unwrapped, joints with branch changes as rotation vectors
        (degrees).
    report : dict
        ``whole_turns`` (channel -> turns removed), ``branch_changes`` (joint -> frames) and
        ``filled_as_rotation`` (joints), as ``values.attrs["flips"]`` reports it.
    rotation : dict
        joint -> (its columns, its axis order, the reference triple).
    """

    work: np.ndarray
    report: dict = field(default_factory=lambda: {"whole_turns": {}, "branch_changes": {}, "filled_as_rotation": []})
    rotation: dict = field(default_factory=dict)


def prepare_flips(arr: np.ndarray, names: list, threshold: float = 90.0, triples: bool = True) -> FlipPlan:
    """Unwrap whole turns of every angle channel and turn the three-angle joints that change
    branch (:func:`branch_changes`; hidden together) into rotation vectors.

    Parameters
    ----------
    arr : (n, k)
        Angles in degrees, NaN where hidden.
    names : list
        The column names (positions, named ``...position``, are left alone).
    threshold : float
    triples : bool
        Look for branch changes (needs names of the ``joint/Zrotation`` kind).

    Returns
    -------
    FlipPlan

    Examples
    --------
    >>> plan = prepare_flips(np.array([[170.0], [np.nan], [-170.0]]), ["hip/Yrotation"])
    >>> plan.work[:, 0].tolist(), plan.report["whole_turns"]
    ([170.0, nan, 190.0], {'hip/Yrotation': 1})
    """
    observed = np.isfinite(arr)
    plan = FlipPlan(arr.copy())
    work, report = plan.work, plan.report
    for j in [j for j, c in enumerate(names) if not _is_position(c)]:  # whole turns: unwrap (exact)
        rows = np.flatnonzero(observed[:, j])
        turns = int(np.sum(np.abs(np.diff(arr[rows, j])) > 180.0))
        if turns:
            work[rows, j] = np.unwrap(arr[rows, j], period=360.0)
            report["whole_turns"][names[j]] = turns
    for joint, (cols, order) in (joint_triples(names) if triples else {}).items():
        idx = [names.index(c) for c in cols]
        changes = branch_changes(work[:, idx], threshold)
        together = all(np.array_equal(observed[:, idx[0]], observed[:, i]) for i in idx[1:])
        if changes and together and not observed[:, idx[0]].all():
            report["branch_changes"][joint] = len(changes)
            ok = np.flatnonzero(observed[:, idx[0]])
            reference = work[ok[len(ok) // 2], idx]
            plan.rotation[joint] = (idx, order, reference)
            work[:, idx] = np.degrees(to_rotation_vectors(work[:, idx], order, reference))
            report["filled_as_rotation"].append(joint)
    return plan


def restore_flips(plan: FlipPlan, values: np.ndarray, var: np.ndarray, mask: np.ndarray, arr: np.ndarray,
                  names: list) -> None:
    """Bring filled ``values`` (in the plan's ``work`` space) back to the data's convention, in place.

    Rotation vectors become Euler triples on the data's branch and nearest whole turn (a frame
    where only some of a vector's components were filled is left unfilled: a rotation needs all
    three); unwrapped channels are wrapped back into +-180 when all their observed values lie
    there, else moved by whole turns to lie nearest the nearest observed value.

    Parameters
    ----------
    plan : FlipPlan
    values, var, mask : (n, k)
        The fill, its variance and where it was made (updated in place).
    arr : (n, k)
        The original data.
    names : list

    Returns
    -------
    None

    Examples
    --------
    >>> arr = np.array([[170.0], [np.nan], [-170.0]])
    >>> plan = prepare_flips(arr, ["hip/Yrotation"])
    >>> values, mask = np.array([[170.0], [180.0], [190.0]]), np.array([[False], [True], [False]])
    >>> restore_flips(plan, values, np.zeros((3, 1)), mask, arr, ["hip/Yrotation"])
    >>> float(values[1, 0])
    -180.0
    """
    observed = np.isfinite(arr)
    for idx, order, reference in plan.rotation.values():
        whole = mask[:, idx].all(axis=1)
        partial = np.flatnonzero(mask[:, idx].any(axis=1) & ~whole)
        for j in idx:
            mask[partial, j] = False
            values[partial, j] = np.nan
            var[partial, j] = 0.0
        rows = np.flatnonzero(whole)
        if rows.size:
            near = arr[np.ix_(_nearest(observed[:, idx[0]], rows), idx)]
            values[np.ix_(rows, idx)] = from_rotation_vectors(np.radians(values[np.ix_(rows, idx)]), order,
                                                             reference, near)
    in_rotation = {j for idx, _, _ in plan.rotation.values() for j in idx}
    for j, name in enumerate(names):
        if name in plan.report["whole_turns"] and j not in in_rotation:
            fill = np.flatnonzero(mask[:, j])
            if np.all(np.abs(arr[observed[:, j], j]) <= 180.0):
                values[fill, j] = (values[fill, j] + 180.0) % 360.0 - 180.0
            else:
                ref = arr[_nearest(observed[:, j], fill), j]
                values[fill, j] += 360.0 * np.round((ref - values[fill, j]) / 360.0)


def _is_position(label) -> bool:
    last = label[-1] if isinstance(label, tuple) else str(label).rsplit("/", 1)[-1]
    return isinstance(last, str) and "position" in last.lower()


def _nearest(observed: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """For each of ``rows``, the nearest observed row."""
    ok = np.flatnonzero(observed)
    return ok[np.abs(ok[None, :] - rows[:, None]).argmin(axis=1)]
