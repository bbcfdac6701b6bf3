"""The simulated world: MuJoCo scene with a foam floor, an object library, a stereo rig.

Importing this package sets ``MUJOCO_GL=egl`` (offscreen rendering on CPU-only machines)
unless the variable is already set; it must happen before ``mujoco`` is first imported.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from ega.sim.builder import RobotAttachment  # noqa: E402
from ega.sim.presets import load_scene, preset_names  # noqa: E402
from ega.sim.rig import RigConfig, StereoImages, StereoRig  # noqa: E402
from ega.sim.scene import Placement, Scene, TableConfig, Workspace  # noqa: E402
from ega.sim.world import PlacedObject, World, build_world  # noqa: E402

__all__ = [
    "PlacedObject", "Placement", "RigConfig", "RobotAttachment", "Scene", "StereoImages",
    "StereoRig", "TableConfig", "Workspace", "World", "build_world", "load_scene",
    "preset_names",
]
