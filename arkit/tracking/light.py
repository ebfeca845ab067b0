"""Shading: a Lambertian light fitted to the tracked points' brightness changes.

A point's grey level is ``rho (1 + l . n)`` for its (unknown) albedo ``rho``,
its unit normal ``n`` and the light ``l`` (a direction scaled by the strength of
the directional part against the ambient one). From one frame to the next its
log grey level changes by ``log(1 + l . n1) - log(1 + l . n0)``, whatever its
albedo, so ``l`` can be fitted to those changes alone. The tracker divides that
shading out of its templates, so that a limb that turns to the light is not
taken for a limb that moved.
"""

from __future__ import annotations

import numpy as np

from .gradient import robust_weights

__all__ = ["LightModel"]


class LightModel:
    """A running robust fit of the light ``l`` (3,) of the shading model ``1 + l . n``.

    Parameters
    ----------
    memory : float
        Forgetting factor per update of the running normal equations.
    max_strength : float
        Largest ``|l|`` (below 1, so that shading stays positive).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> n0 = rng.normal(size=(500, 3)); n0 /= np.linalg.norm(n0, axis=1, keepdims=True)
    >>> n1 = rng.normal(size=(500, 3)); n1 /= np.linalg.norm(n1, axis=1, keepdims=True)
    >>> truth = np.array([0.3, -0.2, 0.1])
    >>> T = 100 * (1 + n0 @ truth) + 50; I = T * (1 + n1 @ truth) / (1 + n0 @ truth)
    >>> light = LightModel(memory=1.0)
    >>> for _ in range(5):
    ...     light.update([(n0, n1, T, I)])
    >>> np.round(light.light, 2).tolist()
    [0.3, -0.2, 0.1]
    """

    def __init__(self, memory: float = 0.97, max_strength: float = 0.9) -> None:
        self.memory = float(memory)
        self.max_strength = float(max_strength)
        self.light = np.zeros(3)
        self._H = np.zeros((3, 3))
        self._g = np.zeros(3)

    def shading(self, normals: np.ndarray) -> np.ndarray:
        """The shading factor ``1 + l . n`` of each normal (N, 3)."""
        return 1.0 + normals @ self.light

    def update(self, views, max_points: int = 400, min_points: int = 30) -> None:
        """Refine ``l`` from one frame's brightness changes, one ``(n0, n1, T, I)`` per camera.

        ``n0`` and ``n1`` are the points' normals in the previous and the current
        frame, ``T`` and ``I`` their grey levels there (NaN where unknown). Each
        camera's changes are linearised at the current light and added, with
        Huber weights, to the running normal equations (forgetting ``memory``);
        at most ``max_points`` random points of a camera are used.
        """
        rng = np.random.default_rng(int(self._H[0, 0] * 1000) % 1000)
        for n0, n1, T, I in views:
            ok = np.isfinite(T) & np.isfinite(I) & (T > 5.0) & (I > 5.0)
            if ok.sum() < min_points:
                continue
            pick = np.flatnonzero(ok)
            if pick.size > max_points:
                pick = rng.choice(pick, max_points, replace=False)
            a, b, y = n0[pick], n1[pick], np.log(I[pick] / T[pick])
            s0 = np.maximum(1.0 + a @ self.light, 0.05)
            s1 = np.maximum(1.0 + b @ self.light, 0.05)
            r = y - (np.log(s1) - np.log(s0))
            G = b / s1[:, None] - a / s0[:, None]
            w, _ = robust_weights(r, "huber", min_scale=0.01)
            self._H = self.memory * self._H + (G * w[:, None]).T @ G
            self._g = self.memory * self._g + (G * w[:, None]).T @ (r + G @ self.light)
        light = np.linalg.solve(self._H + 1e-2 * np.eye(3), self._g)
        norm = np.linalg.norm(light)
        self.light = light if norm <= self.max_strength else light * (self.max_strength / norm)
