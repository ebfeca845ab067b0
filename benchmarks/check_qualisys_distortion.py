"""Which reading of Qualisys distortion coefficients straightens straight lines? (plumb-line check)

Straight edges of the static scene (the median of the first 30 frames, so that people vanish) are
found in each of the four views of ../shared/datasets/video/pose2sim_multiperson with Canny and
cv2.HoughLinesP (segments of 350 px or more that reach the outer part of the image). Their edge
pixels are undistorted with the coefficients read as written ("raw") and divided by 64 (Pose2Sim's
reading, arkit's default), and a line is fitted to each; the RMS distance of the pixels from their
line is printed per reading. The reading that describes the lens makes the lines straighter.

    PYTHONPATH=. python benchmarks/check_qualisys_distortion.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from arkit.tracking import read_calibration  # noqa: E402


def straightness(points: np.ndarray) -> float:
    """RMS distance (px) of points from their total-least-squares line."""
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred, full_matrices=False)[2][1]
    return float(np.sqrt(np.mean((centred @ normal) ** 2)))


def main() -> None:
    data = next(b / "shared" / "datasets" / "video" / "pose2sim_multiperson" for b in (REPO.parent, REPO.parent.parent)
                if (b / "shared" / "datasets").is_dir())
    readings = {"raw": read_calibration(data / "Calib.qca.txt", qualisys_distortion="raw"),
                "pose2sim (/64)": read_calibration(data / "Calib.qca.txt")}
    scores: dict[str, list[float]] = {name: [] for name in readings}
    scores["no distortion"] = []
    for k in range(4):
        cap = cv2.VideoCapture(str(data / f"cam0{k + 1}.mp4"))
        grey = []
        for _ in range(30):
            ok, frame = cap.read()
            if ok:
                grey.append(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY))
        cap.release()
        background = np.median(np.array(grey), axis=0).astype(np.uint8)
        h, w = background.shape
        edges = cv2.Canny(cv2.GaussianBlur(background, (5, 5), 0), 50, 150)
        segments = cv2.HoughLinesP(edges, 1, np.pi / 720, 200, minLineLength=350, maxLineGap=6)
        ys, xs = np.nonzero(edges)
        pixels = np.column_stack([xs, ys]).astype(float)
        used = 0
        for x1, y1, x2, y2 in ([] if segments is None else segments.reshape(-1, 4)):
            d = np.array([x2 - x1, y2 - y1], float)
            length = np.linalg.norm(d)
            d /= length
            rel = pixels - [x1, y1]
            along, across = rel @ d, rel @ np.array([-d[1], d[0]])
            P = pixels[(along > 0) & (along < length) & (np.abs(across) < 4)]
            if len(P) < 300 or np.hypot((P[:, 0] - w / 2) / (w / 2), (P[:, 1] - h / 2) / (h / 2)).max() < 0.7:
                continue
            used += 1
            scores["no distortion"].append(straightness(P))
            for name, cams in readings.items():
                scores[name].append(straightness(cams[k].undistort_points(P)))
        print(f"cam0{k + 1}: {used} long straight edges")
    for name, values in scores.items():
        print(f"{name:15s}: mean RMS off the line {np.mean(values):.3f} px, median {np.median(values):.3f} px "
              f"over {len(values)} edges")
    raw, p2s = np.array(scores["raw"]), np.array(scores["pose2sim (/64)"])
    print(f"raw reading straighter than Pose2Sim's on {int((raw < p2s).sum())} of {len(raw)} edges")


if __name__ == "__main__":
    main()
