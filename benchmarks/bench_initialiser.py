"""Speed of arkit's pose initialiser on 4 views (issue 11 target: under 5 s), against a brute-force peer.

The frames (Pose2Sim's 4-camera demo at 272x480, all 100 frames, undistorted) are read first and
not timed. The peer is the same silhouette cost minimised by scipy's differential evolution over the
same parameters (root place, heading, the 12 limb angles): the generic global optimiser a user
would reach for. Both are timed in this one run and the ratio printed.

    PYTHONPATH=. python benchmarks/bench_initialiser.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from arkit.tracking import Body, read_calibration  # noqa: E402
from arkit.tracking.initialise import _HUMAN_LIMBS, _Objective, _working_views, initial_pose  # noqa: E402
from arkit.tracking.video import read_views  # noqa: E402


def main() -> None:
    data = next(b / "shared" / "datasets" / "video" / "pose2sim_multiperson" for b in (REPO.parent, REPO.parent.parent)
                if (b / "shared" / "datasets").is_dir())
    cams = read_calibration(data / "Calib.qca.txt")
    frames, cams, _ = read_views([data / f"cam0{k}.mp4" for k in range(1, 5)], cams, scale=0.25)
    body = Body.human()
    t = time.perf_counter()
    found = initial_pose(body, cams, frames)
    ours = time.perf_counter() - t
    print(f"arkit initial_pose, 4 views 272x480: {ours:.2f} s ({found.evaluations} cost evaluations), "
          f"IoU {[round(v, 2) for v in found.iou]}; target < 5 s: {'met' if ours < 5 else 'NOT met'}")

    from scipy.optimize import differential_evolution

    views = _working_views(cams, frames, [0], 160)[0]
    objective = _Objective(found.body, views, 0.5)
    q0 = found.pose.to_numpy().copy()
    ids = [found.body.channels.index((j, c)) for j, c, _, _ in _HUMAN_LIMBS]
    pos = [found.body.channels.index(("Hips", f"{a}position")) for a in "XYZ"]
    bounds = [(q0[i] - 0.5, q0[i] + 0.5) for i in pos] + [(lo, hi) for _, _, lo, hi in _HUMAN_LIMBS]
    free = pos + ids

    def cost(x):
        q = q0.copy()
        q[free] = x
        return objective(q)

    t = time.perf_counter()
    peer = differential_evolution(cost, bounds, maxiter=5, popsize=6, seed=0, polish=False, tol=0)
    theirs = time.perf_counter() - t
    print(f"peer scipy differential_evolution (given arkit's heading and scale, 5 generations): {theirs:.2f} s, "
          f"cost {peer.fun:.3f} vs arkit {found.cost:.3f}")
    print(f"ratio peer / arkit time: {theirs / ours:.2f}")


if __name__ == "__main__":
    main()
