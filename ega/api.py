"""The public API for plugin authors: everything an embodiment, a vision backend or a ranker
needs from ega, and nothing else.

The built-in plugins (``ega.embodiments.*``, ``ega.vision_backends.*``) and the third-party
example (``examples/ega-panda``) import from here only; an import-linter contract in the
tests keeps it so. Names are loaded on first use, so a vision backend that never touches the
simulator does not import MuJoCo::

    from ega.api import EmbodimentSpec, GraspCapabilities, Kinematics, hookimpl

Sections:

- **plugins** — :data:`hookimpl` (decorate the ``ega_register_*`` hooks), :class:`Registry`,
  :class:`PluginManager` (for a plugin's own tests: load the entry points, look a name up);
- **errors** — :class:`EgaError` (a one-line message for the user), :class:`InputError`
  (names the file and the field), :class:`UnknownNameError`;
- **what plugins register and receive** — the protocols :class:`Embodiment`,
  :class:`VisionBackend`, :class:`Ranker`, their specs, :class:`GraspCapabilities`,
  :class:`Capture`, :class:`RankingContext`; a backend's optional features, each a protocol
  the core checks with ``isinstance``: :class:`ConfigurableBackend` (``-o KEY=VALUE``),
  :class:`SeededBackend` (noise seeded per run), :class:`DebugViewsBackend` (debug images);
- **data** — :class:`PrimitiveSet`, :class:`SeenSurface`, :class:`CameraModel`,
  :class:`StereoCalibration`, :class:`Oppositions` (grasps as two virtual fingers),
  :class:`StageTimer`;
- **robot** — :class:`Kinematics` (Pinocchio model + TCP frame; IK), :class:`IKOptions`,
  :class:`IKResult`, :class:`SurfaceBox` and :data:`FLOOR` (fixed obstacles for the filters),
  :func:`parallel_gripper_grasps` (the EGAs of a parallel gripper), :func:`composite_inertial`
  (mass properties for a generated model);
- **simulation** (imports MuJoCo) — :class:`SimulatedEmbodiment`, :class:`SimulationInterface`,
  :class:`HandInterface`, :class:`RobotAttachment`, :class:`RigConfig`, :class:`TableConfig`,
  :class:`CollisionThresholds`, :func:`region_of_box`, :func:`texture_mean`;
- **debug images** — :func:`draw_primitives`, :func:`draw_contours`, :func:`draw_matches`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    pass

_EXPORTS: dict[str, str] = {
    # plugins
    "hookimpl": "ega.plugins.hookspecs",
    "Registry": "ega.plugins.registry",
    "PluginManager": "ega.plugins.manager",
    # errors
    "EgaError": "ega.errors",
    "InputError": "ega.errors",
    "UnknownNameError": "ega.errors",
    # what plugins register and receive
    "Embodiment": "ega.specs",
    "EmbodimentSpec": "ega.specs",
    "GraspCapabilities": "ega.specs",
    "VisionBackend": "ega.specs",
    "VisionBackendSpec": "ega.specs",
    "Ranker": "ega.specs",
    "RankerSpec": "ega.specs",
    "RankingContext": "ega.specs",
    "Capture": "ega.specs",
    # data
    "PrimitiveSet": "ega.primitives",
    "SeenSurface": "ega.surfaces",
    "CameraModel": "ega.camera",
    "StereoCalibration": "ega.camera",
    "Oppositions": "ega.geometry.oppositions",
    "StageTimer": "ega.timing",
    # robot
    "Kinematics": "ega.robot.kinematics",
    "IKOptions": "ega.robot.ik",
    "IKResult": "ega.robot.ik",
    "SurfaceBox": "ega.robot.collision",
    "FLOOR": "ega.robot.collision",
    "parallel_gripper_grasps": "ega.grasping.virtual_fingers",
    "composite_inertial": "ega.robot.rigid_body",
    # simulation (imports MuJoCo)
    "SimulatedEmbodiment": "ega.sim.embodiment",
    "SimulationInterface": "ega.sim.embodiment",
    "HandInterface": "ega.sim.embodiment",
    "RobotAttachment": "ega.sim.builder",
    "RigConfig": "ega.sim.rig",
    "TableConfig": "ega.sim.scene",
    "CollisionThresholds": "ega.execution.ftmonitor",
    "region_of_box": "ega.sim.place_on",
    "texture_mean": "ega.sim.textures",
    # debug images
    "draw_primitives": "ega.viz.images",
    "draw_contours": "ega.viz.images",
    "draw_matches": "ega.viz.images",
    # optional backend features
    "ConfigurableBackend": "ega.specs",
    "SeededBackend": "ega.specs",
    "DebugViewsBackend": "ega.specs",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Load ``name`` from the module that defines it on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'ega.api' has no attribute {name!r}; it offers: "
                             f"{', '.join(__all__)}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
