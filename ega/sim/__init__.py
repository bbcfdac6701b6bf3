"""The simulated world: MuJoCo scene with a foam floor, an object library, a stereo rig.

Rendering needs an OpenGL context. On a machine without a display set ``MUJOCO_GL=egl``
(Mesa EGL on the CPU) before ``mujoco`` is first imported; the ``ega`` command and the test
plugin ``ega.testing`` do that when it is unset. Importing this package changes nothing.
"""

from ega.sim.builder import RobotAttachment
from ega.sim.presets import load_scene, preset_names
from ega.sim.rig import RigConfig, StereoImages, StereoRig
from ega.sim.scene import Placement, Scene, TableConfig, Workspace
from ega.sim.world import PlacedObject, World, build_world

__all__ = [
    "PlacedObject", "Placement", "RigConfig", "RobotAttachment", "Scene", "StereoImages",
    "StereoRig", "TableConfig", "Workspace", "World", "build_world", "load_scene",
    "preset_names",
]
