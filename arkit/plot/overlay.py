"""The tracked body drawn over a video frame."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ._axes import _axes


def _predicted_segments(body, predicted) -> set[str]:
    """Segment names from a list of names, or from a status row: every segment with a DOF that is not
    ``"tracked"`` (predicted, lost or unobservable)."""
    if predicted is None:
        return set()
    if isinstance(predicted, pd.Series):
        return {key[0] if isinstance(key, tuple) else str(key).split("/")[0]
                for key, value in predicted.items() if value != "tracked"} & set(body.segments)
    return set(predicted)


def _ellipse_polygon(row, n: int = 48) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    a = np.radians(row.angle)
    e1, e2 = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    return (np.array([row.u, row.v]) + np.outer(row.major * np.cos(t), e1)
            + np.outer(row.minor * np.sin(t), e2))


def plot_overlay(frame_image, body, camera, pose, ax=None, *, predicted=None, segments=None,
                 title: str | None = None):
    """The tracker's overlay: the body model drawn over a video frame, axes in pixels.

    The frame is shown as it is (greyscale, or BGR as OpenCV reads it); over it,
    each segment's outline (the exact image of its ellipsoids,
    :meth:`arkit.tracking.Body.outlines`, the same outlines as the tracker's
    overlay frames) as a closed line, green where the segment is tracked and red
    where it is predicted; the bones (parent to child joint) as thin lines and the
    joints as dots.

    Parameters
    ----------
    frame_image : (H, W) or (H, W, 3) uint8 array
        The video frame (greyscale, or BGR).
    body : arkit.tracking.Body
        The body model.
    camera : arkit.tracking.Camera
        The camera the frame was taken with.
    pose : Series or array
        The pose to draw (every channel of the body), e.g. a row of
        :func:`arkit.tracking.full_poses`.
    predicted : list of str or Series, optional
        The segments to draw in red: their names, or a row of ``TrackResult.status``
        (segments whose joint has a DOF that is not ``"tracked"``).
    segments : list of str, optional
        Draw only these segments' outlines (default all).
    title : str, optional
        The axes title (default "Model over the frame").

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from arkit.tracking import Body, Camera
    >>> body = Body.human()
    >>> cam = Camera.side_view(body, (160, 120))
    >>> ax = plot_overlay(np.zeros((120, 160), np.uint8), body, cam, body.rest_pose(), predicted=["RightLeg"])
    >>> [c.get_label() for c in ax.collections]
    ['segments (tracked)', 'segments (predicted)', 'bones', 'joints']
    """
    from matplotlib.collections import LineCollection

    ax = _axes(ax)
    image = np.asarray(frame_image)
    if image.ndim == 3 and image.shape[2] == 3:
        ax.imshow(image[..., ::-1], interpolation="nearest")
    elif image.ndim == 2:
        ax.imshow(image, cmap="gray", vmin=0, vmax=255 if image.dtype == np.uint8 else None,
                  interpolation="nearest")
    else:
        from ..errors import ShapeError

        raise ShapeError(f"frame_image must be (H, W) greyscale or (H, W, 3) BGR, got shape {image.shape}")
    h, w = image.shape[:2]
    hidden = _predicted_segments(body, predicted)
    table = body.outlines(pose, camera, segments=segments)
    for state, color, rows in (("tracked", "lime", table[~table["segment"].isin(hidden)]),
                               ("predicted", "red", table[table["segment"].isin(hidden)])):
        if len(rows):
            ax.add_collection(LineCollection([_ellipse_polygon(r) for r in rows.itertuples()], colors=color,
                                             linewidths=1.2, label=f"segments ({state})"))
    joints = body.joint_positions(pose)
    uv = pd.DataFrame(camera.project(joints.to_numpy()), index=joints.index, columns=["u", "v"])
    bones = [uv.loc[[a, b]].to_numpy() for a, b in body.bones]
    bones = [b for b in bones if np.isfinite(b).all() and np.ptp(b, axis=0).max() > 0]
    ax.add_collection(LineCollection(bones, colors="yellow", linewidths=0.8, alpha=0.9, label="bones"))
    ok = np.isfinite(uv.to_numpy()).all(axis=1)
    ax.scatter(uv["u"][ok], uv["v"][ok], s=9, c="yellow", edgecolors="black", linewidths=0.4, zorder=3,
               label="joints")
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_xlabel("u (pixels)")
    ax.set_ylabel("v (pixels)")
    ax.set_title(title if title is not None else "Model over the frame")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.8)
    return ax
