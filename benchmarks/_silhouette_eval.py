"""Shared measures of the real-video evaluations (eval_pose2sim.py, eval_sports2d.py).

The reference is a foreground mask of the tracked person: the clip's median background
subtracted (``foreground_masks``), outside boxes drawn by hand around everyone else.
Boxes are labelled on a few frames; a frame in between uses the union of the boxes of
the labelled frames on either side (the people masked move slowly), a frame after the
last labelled one that frame's boxes.
"""

from __future__ import annotations

import numpy as np

from arkit.tracking.render import segment_map


def boxes_at(labelled: dict, frame: int) -> list:
    """The ignore boxes for ``frame`` from ``{frame: boxes}`` labelled on some frames."""
    keys = sorted(int(k) for k in labelled)
    if frame in keys:
        return list(labelled[str(frame)])
    before = [k for k in keys if k < frame]
    after = [k for k in keys if k > frame]
    out = []
    for k in ([before[-1]] if before else []) + ([after[0]] if after else []):
        out += list(labelled[str(k)])
    return out


def keep_mask(shape, boxes) -> np.ndarray:
    keep = np.ones(shape, dtype=bool)
    for x0, y0, x1, y1 in boxes:
        keep[y0:y1, x0:x1] = False
    return keep


def measure(body, q, cam, fg: np.ndarray, keep: np.ndarray, segments) -> tuple[float, dict]:
    """The silhouette IoU of the model at pose ``q`` against the foreground ``fg`` (outside ``keep``),
    and per segment of ``segments``: (pixels of it in view, pixels of it on the foreground)."""
    labels = segment_map(body, q, cam, (fg.shape[1], fg.shape[0]))
    model = labels >= 0
    iou = np.count_nonzero(model & fg & keep) / max(np.count_nonzero((model | fg) & keep), 1)
    per = {}
    for name in segments:
        s = body.segments.index(name)
        m = (labels == s) & keep
        per[name] = (int(np.count_nonzero(m)), int(np.count_nonzero(m & fg)))
    return float(iou), per


def off_person(status, body, shares: dict, min_pixels: int = 20) -> dict:
    """DOF-frames by status whose segment is mostly off the person: ``shares[frame][segment]`` is a
    list over views of (pixels, on-foreground pixels); a segment is off when, over the views where it
    covers at least ``min_pixels``, under half its pixels are on the foreground."""
    counts: dict = {}
    for frame, per in shares.items():
        for dof in status.columns:
            seg = body.dof_segments(tuple(dof))[0]
            seen = [(n, f) for n, f in per.get(seg, []) if n >= min_pixels]
            if not seen:
                continue
            n = sum(a for a, _ in seen)
            f = sum(b for _, b in seen)
            state = status.iloc[frame][dof]
            total, off = counts.get(state, (0, 0))
            counts[state] = (total + 1, off + int(f < 0.5 * n))
    return counts


def write_small_png(path, image: np.ndarray, colours: int = 48) -> None:
    """Write a BGR overlay as a palette PNG of ``colours`` colours (a few kB for the docs)."""
    from PIL import Image  # matplotlib's dependency

    Image.fromarray(np.ascontiguousarray(image[..., ::-1])).quantize(colours).save(path, optimize=True)
