"""Small MJCF worlds with a stereo rig, rendered offscreen, for the oracle tests.

Independent of ``ega.sim``: the camera conversion (MuJoCo camera → OpenCV ``CameraModel``) and
the capture are done here.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from ega.camera import CameraModel, StereoCalibration  # noqa: E402
from ega.specs import Capture  # noqa: E402

WIDTH, HEIGHT = 640, 480
FLIP = np.diag([1.0, -1.0, -1.0])  # MuJoCo camera (y up, looking along −z) → OpenCV


@dataclass
class SimpleWorld:
    """What the oracle reads from a world: ``model`` and ``data``."""

    model: mujoco.MjModel
    data: mujoco.MjData


def look_at_xyaxes(eye, target) -> str:
    """MuJoCo ``xyaxes`` of a camera at ``eye`` looking at ``target`` (world z up)."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    back = eye - target
    back /= np.linalg.norm(back)
    x = np.cross([0.0, 0.0, 1.0], back)
    x /= np.linalg.norm(x)
    y = np.cross(back, x)
    return " ".join(f"{v:.9f}" for v in (*x, *y))


def scene_xml(bodies: str, eye=(0.15, -0.55, 0.6), target=(0.0, 0.0, 0.03),
              baseline: float = 0.12, fovy: float = 45.0, assets: str = "") -> str:
    """A grey floor, a light, ``bodies`` (MJCF), and cameras ``left``/``right`` (right = left
    shifted by ``baseline`` along the left camera's x axis)."""
    xy = look_at_xyaxes(eye, target)
    x_axis = np.array([float(v) for v in xy.split()[:3]])
    right = np.asarray(eye, float) + baseline * x_axis
    return f"""
<mujoco>
  <visual><global offwidth="{WIDTH}" offheight="{HEIGHT}"/></visual>
  <asset>{assets}</asset>
  <worldbody>
    <light pos="0.3 -0.3 1.5" dir="-0.2 0.2 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.6 0.6 0.6 1"/>
    {bodies}
    <camera name="left" pos="{eye[0]} {eye[1]} {eye[2]}" xyaxes="{xy}" fovy="{fovy}"/>
    <camera name="right" pos="{right[0]} {right[1]} {right[2]}" xyaxes="{xy}" fovy="{fovy}"/>
  </worldbody>
</mujoco>"""


def camera_model(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> CameraModel:
    """The OpenCV pinhole model of MuJoCo camera ``name`` (pixel centres at integers)."""
    cam = model.camera(name).id
    f = 0.5 * HEIGHT / np.tan(np.radians(model.cam_fovy[cam]) / 2)
    K = np.array([[f, 0, (WIDTH - 1) / 2], [0, f, (HEIGHT - 1) / 2], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3] = data.cam_xmat[cam].reshape(3, 3) @ FLIP
    T[:3, 3] = data.cam_xpos[cam]
    return CameraModel(K, WIDTH, HEIGHT, T)


def capture(model: mujoco.MjModel, data: mujoco.MjData, shadows: bool = False) -> Capture:
    """Render left/right RGB, left depth and segmentation; the world handle for the oracle."""
    mujoco.mj_forward(model, data)
    images = {}
    with mujoco.Renderer(model, HEIGHT, WIDTH) as r:
        for cam in ("left", "right"):
            r.update_scene(data, camera=cam)
            r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
            images[cam] = r.render().copy()
        r.update_scene(data, camera="left")
        r.enable_depth_rendering()
        depth = r.render().copy()
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        seg = r.render().copy()
    ids = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1).astype(np.int32)
    calib = StereoCalibration(camera_model(model, data, "left"), camera_model(model, data, "right"))
    return Capture(images["left"], images["right"], calib, depth.astype(np.float32), ids,
                   SimpleWorld(model, data))


def build(bodies: str, **kwargs) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Compile ``scene_xml(bodies, **kwargs)`` and run forward kinematics."""
    model = mujoco.MjModel.from_xml_string(scene_xml(bodies, **kwargs))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def box_edges_world(centre, half, R=None) -> list[tuple[np.ndarray, np.ndarray, np.ndarray,
                                                         np.ndarray]]:
    """The 12 ground-truth edges of a box: (a, b, outward normal 1, outward normal 2)."""
    centre, half = np.asarray(centre, float), np.asarray(half, float)
    R = np.eye(3) if R is None else np.asarray(R, float)
    edges = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        for sj in (-1, 1):
            for sk in (-1, 1):
                off = R[:, j] * sj * half[j] + R[:, k] * sk * half[k]
                edges.append((centre + off - R[:, i] * half[i], centre + off + R[:, i] * half[i],
                              sj * R[:, j], sk * R[:, k]))
    return edges


def point_segment_distance(X: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) distances of points X (N, 3) from segment a–b [m]."""
    d = b - a
    t = np.clip((X - a) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(X - (a + t[:, None] * d), axis=1)
