"""Synthetic stereo pairs with exact ground truth: flat-coloured 3D polygons rendered with a
known calibration (8× supersampled ``cv2.fillPoly``, area-averaged down)."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ega.camera import CameraModel, StereoCalibration

F = 540.0
W, H = 640, 480
BASELINE = 0.12
SS = 8


def rig(T_world_left: np.ndarray | None = None, R_lr: np.ndarray | None = None,
        T_lr: np.ndarray | None = None, dist: np.ndarray | None = None) -> StereoCalibration:
    """A Bumblebee-like pair; by default rectified (R = I, T = (−0.12, 0, 0))."""
    K = np.array([[F, 0, (W - 1) / 2], [0, F, (H - 1) / 2], [0, 0, 1.0]])
    T_wl = np.eye(4) if T_world_left is None else T_world_left
    T_rl = np.eye(4)
    T_rl[:3, :3] = np.eye(3) if R_lr is None else R_lr
    T_rl[:3, 3] = (-BASELINE, 0, 0) if T_lr is None else T_lr
    T_wr = T_wl @ np.linalg.inv(T_rl)
    return StereoCalibration(CameraModel(K, W, H, T_wl, dist),
                             CameraModel(K.copy(), W, H, T_wr, dist))


@dataclass
class Polygon:
    """A planar polygon (K, 3) [m, world frame] of one RGB colour in [0, 1]."""

    corners: np.ndarray
    color: tuple[float, float, float]

    def edges(self) -> list[tuple[np.ndarray, np.ndarray]]:
        c = self.corners
        return [(c[k], c[(k + 1) % len(c)]) for k in range(len(c))]


def render(camera: CameraModel, polygons: list[Polygon],
           background: tuple[float, float, float] = (0.5, 0.5, 0.5)) -> np.ndarray:
    """(H, W, 3) uint8 RGB view of the polygons (painter's order: later ones on top)."""
    big = np.empty((camera.height * SS, camera.width * SS, 3), np.float32)
    big[:] = background
    for poly in polygons:
        uv = camera.project(poly.corners)
        if camera.distortion is not None and np.any(camera.distortion):
            T_cw = np.linalg.inv(camera.T_world_camera)
            pc = poly.corners @ T_cw[:3, :3].T + T_cw[:3, 3]
            uv, _ = cv2.projectPoints(pc.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), camera.K,
                                      camera.distortion)
            uv = uv.reshape(-1, 2)
        big_uv = (uv * SS + (SS - 1) / 2) * 16  # 4 fractional bits
        cv2.fillPoly(big, [np.round(big_uv).astype(np.int32)], poly.color, lineType=cv2.LINE_8,
                     shift=4)
    small = cv2.resize(big, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    return np.clip(np.round(small * 255), 0, 255).astype(np.uint8)


def quad(center, axis_a, axis_b, color) -> Polygon:
    """A parallelogram centre ± axis_a ± axis_b [m]."""
    c, a, b = (np.asarray(x, float) for x in (center, axis_a, axis_b))
    return Polygon(np.array([c - a - b, c + a - b, c + a + b, c - a + b]), color)


def tilted_quad(depth: float = 1.0, color=(0.85, 0.15, 0.1)) -> Polygon:
    """A 0.3 × 0.2 m quad at ``depth`` in the left camera frame, rotated 30° about the optical
    axis and tilted 25° about its own long axis (so depth varies along two of its edges)."""
    rz = np.radians(30.0)
    a = 0.15 * np.array([np.cos(rz), np.sin(rz), 0.0])
    b0 = 0.10 * np.array([-np.sin(rz), np.cos(rz), 0.0])
    tilt = np.radians(25.0)
    b = np.cos(tilt) * b0 + np.sin(tilt) * np.array([0, 0, 0.10])
    return quad((0.02, 0.0, depth), a, b, color)


def point_segment_distance(X: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) distances of points X (N, 3) to the segment ab [m]."""
    ab = b - a
    t = np.clip(((X - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(X - (a + t[:, None] * ab), axis=1)


def edge_errors(X: np.ndarray, D: np.ndarray, polygons: list[Polygon]
                ) -> tuple[np.ndarray, np.ndarray]:
    """Distance [m] to the nearest polygon edge and angle [deg] to that edge's direction."""
    edges = [e for p in polygons for e in p.edges()]
    dist = np.stack([point_segment_distance(X, a, b) for a, b in edges], axis=1)
    k = np.argmin(dist, axis=1)
    dirs = np.array([(b - a) / np.linalg.norm(b - a) for a, b in edges])
    cosang = np.abs(np.einsum("ij,ij->i", D, dirs[k]))
    return dist[np.arange(len(X)), k], np.degrees(np.arccos(np.clip(cosang, 0, 1)))
