"""The robot moving along a joint path, as a meshcat animation (played by the browser).

:func:`robot_animation` turns a joint path into one meshcat ``set_animation`` command: per
robot geom a clip of its pose at every frame. The browser plays it once and the robot stays at
the last frame (``clampWhenFinished``), on a live page as soon as it arrives, on a static page
when it opens; meshcat's "Animations" controls replay it. Sending nothing back to Python, it
costs the run loop only the forward kinematics of the frames.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.viz import shapes
from ega.viz.robot import ROBOT, RobotVisual

FPS = 30
"""Animation frames per second."""


def joint_frames(waypoints: ArrayLike, fps: int = FPS, speed: float = 1.0,
                 min_segment: float = 0.2) -> NDArray[np.float64]:
    """(F, n) configurations [rad] at ``fps`` through (K, n) ``waypoints``: each segment linear
    in joint space, as long as its largest joint move at ``speed`` [rad/s] takes (at least
    ``min_segment`` [s])."""
    w = np.asarray(waypoints, float)
    if w.ndim != 2 or len(w) == 0:
        raise ValueError(f"waypoints must be (K, n), got {w.shape}")
    frames = [w[:1]]
    for a, b in zip(w[:-1], w[1:], strict=True):
        seconds = max(float(np.abs(b - a).max()) / speed, min_segment)
        s = np.arange(1, max(int(round(seconds * fps)), 1) + 1)[:, None] / max(
            int(round(seconds * fps)), 1)
        frames.append(a + (b - a) * s)
    return np.vstack(frames)


def robot_animation(visual: RobotVisual, frames: ArrayLike, fps: int = FPS) -> dict[str, Any]:
    """The lowered ``set_animation`` command moving ``visual``'s geoms through (F, n) arm
    configurations [rad], played once and held at the end."""
    from meshcat.animation import js_position, js_quaternion

    q = np.asarray(frames, float)
    tracks: dict[str, tuple[list[list[float]], list[list[float]]]] = {
        v.name: ([], []) for v in visual.visuals}
    for qk in q:
        for v, T in zip(visual.visuals, visual.geom_poses(qk), strict=True):
            if v.kind == "cylinder":  # meshcat's cylinders are along y
                T = T @ shapes.ROT_Y_TO_Z
            tracks[v.name][0].append([float(x) for x in js_position(T)])
            tracks[v.name][1].append([float(x) for x in js_quaternion(T)])
    animations = []
    for name, (pos, quat) in tracks.items():
        keys = range(len(pos))
        animations.append({"path": f"{ROBOT}/{name}", "clip": {"fps": fps, "name": "default",
                           "tracks": [
            {"name": ".position", "type": "vector3",
             "keys": [{"time": k, "value": pos[k]} for k in keys]},
            {"name": ".quaternion", "type": "quaternion",
             "keys": [{"time": k, "value": quat[k]} for k in keys]}]}})
    return {"type": "set_animation", "path": "", "animations": animations,
            "options": {"play": True, "repetitions": 1, "clampWhenFinished": True}}
