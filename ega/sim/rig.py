"""The simulated stereo rig: a rectified pair modelled on a Point Grey Bumblebee2 (3.8 mm lens).

Two parallel MuJoCo cameras with the same intrinsics (640 × 480 px, f ≈ 540 px, baseline
0.12 m). MuJoCo cameras look along −z with y up; :class:`~ega.camera.StereoCalibration` uses
the OpenCV camera frame (x right, y down, z forward), so R_opencv = R_mujoco · diag(1, −1, −1).
Rendering reuses one ``mujoco.Renderer`` (shadows, reflections and skybox off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.camera import CameraModel, StereoCalibration
from ega.errors import EgaError
from ega.sim.objects import matrix_to_quat

if TYPE_CHECKING:
    from ega.sim.world import World

LEFT_CAMERA = "rig_left"
RIGHT_CAMERA = "rig_right"
MJ_FROM_CV = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class RigConfig:
    """Pose and optics of the stereo rig.

    Attributes:
        position: (3,) centre of the rig, midway between the optical centres [m].
        look_at: (3,) the point the optical axes aim at [m].
        up: world direction that appears up in the image.
        width, height: image size [px].
        focal: focal length [px] (square pixels; principal point at the image centre).
        baseline: distance between the optical centres [m]; the right camera sits at +x of the
            left one (OpenCV T = (−baseline, 0, 0)).
        depth_range: (near, far) depths the rig is set up to see [m], given with its
            calibration: a table 0.5–1.6 m away, with what lies around and behind it.
    """

    position: tuple[float, float, float] = (1.15, 0.0, 0.75)
    look_at: tuple[float, float, float] = (0.5, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    width: int = 640
    height: int = 480
    focal: float = 540.0
    baseline: float = 0.12
    depth_range: tuple[float, float] = (0.4, 2.0)

    @property
    def fovy(self) -> float:
        """Vertical field of view [deg]: 2·atan(h / 2f)."""
        return math.degrees(2.0 * math.atan(0.5 * self.height / self.focal))

    @property
    def K(self) -> NDArray[np.float64]:
        """(3, 3) intrinsics [px], OpenCV pixel convention (pixel centres at integers)."""
        return np.array([[self.focal, 0.0, 0.5 * self.width - 0.5],
                         [0.0, self.focal, 0.5 * self.height - 0.5],
                         [0.0, 0.0, 1.0]])

    def camera_poses(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``T_world_camera`` (4, 4) of the left and right cameras, OpenCV frames [m]."""
        c = np.asarray(self.position, float)
        z = np.asarray(self.look_at, float) - c
        if np.linalg.norm(z) < 1e-9:
            raise ValueError("camera position and look_at coincide")
        z /= np.linalg.norm(z)
        x = np.cross(z, np.asarray(self.up, float))
        if np.linalg.norm(x) < 1e-9:
            raise ValueError("camera up direction is parallel to the optical axis")
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        poses = []
        for side in (-0.5, 0.5):
            T = np.eye(4)
            T[:3, :3] = np.column_stack([x, y, z])
            T[:3, 3] = c + side * self.baseline * x
            poses.append(T)
        return poses[0], poses[1]

    def calibration(self) -> StereoCalibration:
        """The exact calibration of the simulated pair."""
        T_l, T_r = self.camera_poses()
        K = self.K
        return StereoCalibration(CameraModel(K, self.width, self.height, T_l),
                                 CameraModel(K.copy(), self.width, self.height, T_r),
                                 depth_range=self.depth_range)

    def add_to(self, spec: mujoco.MjSpec) -> None:
        """Add the two cameras to the world body of ``spec`` and size the offscreen buffer."""
        for name, T in zip((LEFT_CAMERA, RIGHT_CAMERA), self.camera_poses(), strict=True):
            spec.worldbody.add_camera(name=name, pos=T[:3, 3].tolist(),
                                      quat=list(matrix_to_quat(T[:3, :3] @ MJ_FROM_CV)),
                                      fovy=self.fovy)
        g = spec.visual.global_
        g.offwidth = max(g.offwidth, self.width)
        g.offheight = max(g.offheight, self.height)


@dataclass(frozen=True, eq=False)
class StereoImages:
    """One rendered stereo pair.

    Attributes:
        left, right: (H, W, 3) uint8 RGB.
        depth: (H, W) float32 metric depth of the left view along its optical axis [m].
        segmentation: (H, W) int32 geom id seen by each left pixel, −1 for none.
    """

    left: NDArray[np.uint8]
    right: NDArray[np.uint8]
    depth: NDArray[np.float32]
    segmentation: NDArray[np.int32]


@dataclass(eq=False)
class StereoRig:
    """The rig in a compiled world; :meth:`render` reuses one renderer per model."""

    config: RigConfig = field(default_factory=RigConfig)
    _renderer: mujoco.Renderer | None = field(default=None, repr=False)
    _model: mujoco.MjModel | None = field(default=None, repr=False)

    @property
    def calibration(self) -> StereoCalibration:
        """Exact :class:`StereoCalibration` (OpenCV frames) of the pair."""
        return self.config.calibration()

    def _renderer_for(self, model: mujoco.MjModel) -> mujoco.Renderer:
        if self._renderer is None or self._model is not model:
            self.close()
            try:
                self._renderer = mujoco.Renderer(model, self.config.height, self.config.width)
            except Exception as exc:  # no OpenGL context: say how to get one
                raise EgaError(
                    f"cannot create MuJoCo's renderer ({type(exc).__name__}: {exc}); on a "
                    "machine without a display set MUJOCO_GL=egl (offscreen on the CPU, "
                    "needs libEGL) before mujoco is imported") from None
            self._model = model
        return self._renderer

    def _update(self, r: mujoco.Renderer, data: mujoco.MjData, camera: str) -> None:
        r.update_scene(data, camera=camera)
        flags = r.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False

    def render(self, world: World) -> StereoImages:
        """Render left/right RGB, left depth [m] and left geom segmentation."""
        return self.render_model(world.model, world.data)

    def render_model(self, model: mujoco.MjModel, data: mujoco.MjData) -> StereoImages:
        """As :meth:`render`, for any model that holds the rig cameras."""
        r = self._renderer_for(model)
        self._update(r, data, LEFT_CAMERA)
        left = r.render()
        r.enable_depth_rendering()
        depth = r.render().astype(np.float32, copy=False)
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        seg2 = r.render()
        r.disable_segmentation_rendering()
        seg = np.where(seg2[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg2[:, :, 0], -1)
        self._update(r, data, RIGHT_CAMERA)
        right = r.render()
        return StereoImages(left, right, depth, seg.astype(np.int32))

    def close(self) -> None:
        """Free the renderer (and its GL context)."""
        if self._renderer is not None:
            self._renderer.close()
        self._renderer = None
        self._model = None
