"""Concave test solids made with trimesh (no downloads): a mug and a bowl, watertight, metres.

Used by the tests of the convex decomposition and by ``benchmarks/bench_decompose.py``.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

MUG_RADIUS, MUG_HEIGHT, MUG_WALL, MUG_BOTTOM = 0.038, 0.09, 0.005, 0.006
"""Outer radius, height, wall and bottom thickness of :func:`mug` [m]."""
BOWL_RIM_HEIGHT = 0.05
"""Rim height of :func:`bowl` [m]."""


def mug(sections: int = 32, handle: bool = True) -> trimesh.Trimesh:
    """A mug: a cylinder with a cylindrical cavity, and a C-shaped handle on +x [m].

    The body is a revolved profile (one watertight part); the handle is a second watertight
    part (half a torus, capped) whose ends sink into the wall.
    """
    r, h, w, b = MUG_RADIUS, MUG_HEIGHT, MUG_WALL, MUG_BOTTOM
    body = trimesh.creation.revolve(np.array([[0, 0], [r, 0], [r, h], [r - w, h], [r - w, b],
                                             [0, b]]), sections=sections)
    _outward(body)
    if not handle:
        return body
    grip = _half_torus(0.025, 0.006, sections // 2, 12)
    grip.apply_translation((r - 0.003, 0.0, 0.05))
    _outward(grip)
    whole: trimesh.Trimesh = trimesh.util.concatenate([body, grip])  # type: ignore[assignment]
    return whole


def bowl(sections: int = 32) -> trimesh.Trimesh:
    """A flared bowl: 70 mm base, 130 mm rim, 50 mm tall, 5 mm wall [m]."""
    z = BOWL_RIM_HEIGHT
    m = trimesh.creation.revolve(np.array([[0, 0], [0.035, 0], [0.065, z], [0.06, z],
                                           [0.031, 0.005], [0, 0.005]]), sections=sections)
    _outward(m)
    return m


def _half_torus(radius: float, tube: float, n: int, k: int) -> trimesh.Trimesh:
    """Half a torus in the x-z plane bulging to +x, ends capped at (0, 0, ±radius) [m]."""
    a = np.linspace(-math.pi / 2, math.pi / 2, n + 1)  # along the arc
    t = np.linspace(0, 2 * math.pi, k + 1)[:-1]  # around the tube
    centre = np.c_[radius * np.cos(a), np.zeros_like(a), radius * np.sin(a)]
    out = np.c_[np.cos(a), np.zeros_like(a), np.sin(a)]  # unit radial direction
    y = np.array([0.0, 1.0, 0.0])
    ring = (centre[:, None] + tube * (np.cos(t)[None, :, None] * out[:, None]
                                      + np.sin(t)[None, :, None] * y))
    v = np.vstack([ring.reshape(-1, 3), centre[[0, -1]]])
    faces = []
    for i in range(n):
        for j in range(k):
            p, q = i * k + j, i * k + (j + 1) % k
            faces += [[p, q, q + k], [p, q + k, p + k]]
    c0, c1 = len(v) - 2, len(v) - 1
    for j in range(k):
        faces += [[c0, (j + 1) % k, j], [c1, n * k + j, n * k + (j + 1) % k]]
    return trimesh.Trimesh(v, np.array(faces))


def _outward(m: trimesh.Trimesh) -> None:
    trimesh.repair.fix_normals(m)
    if m.volume < 0:
        m.invert()
