"""The public API for plugin authors: everything an embodiment, a vision backend or a ranker
needs from ega, and nothing else.

The built-in plugins (``ega.embodiments.*``, ``ega.vision_backends.*``) and the third-party
example (``examples/ega-panda``) import from here only; an import-linter contract in the
tests keeps it so. Names are loaded on first use, so a vision backend that never touches the
simulator does not import MuJoCo::

    from ega.api import EmbodimentSpec, GraspCapabilities, Kinematics, hookimpl

Sections:

- **plugins** — :data:`hookimpl` (decorate the ``ega_register_*`` hooks), :class:`Registry`;
- **errors** — :class:`EgaError` (a one-line message for the user), :class:`InputError`
  (names the file and the field), :class:`UnknownNameError`;
- **what plugins register and receive** — the protocols :class:`Embodiment`,
  :class:`VisionBackend`, :class:`Ranker`, their specs, :class:`GraspCapabilities`,
  :class:`Capture`, :class:`RankingContext`;
- **data** — :class:`PrimitiveSet`, :class:`SeenSurface`, :class:`CameraModel`,
  :class:`StereoCalibration`, :class:`Oppositions` (grasps as two virtual fingers),
  :class:`StageTimer`;
- **robot** — :class:`Kinematics` (Pinocchio model + TCP frame; IK), :class:`IKOptions`,
  :class:`IKResult`, :class:`SurfaceBox` and :data:`FLOOR` (fixed obstacles for the filters),
  :func:`parallel_gripper_grasps` (the EGAs of a parallel gripper), :func:`composite_inertial`
  (mass properties for a generated model);
- **simulation** (imports MuJoCo) — :class:`SimulatedEmbodiment`, :class:`SimulationInterface`,
  :class:`HandInterface`, :class:`RobotAttachment`, :class:`RigConfig`, :class:`TableConfig`,
  :class:`CollisionThresholds`, :func:`region_of_box`, :func:`texture_mean`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ega.camera import CameraModel, StereoCalibration
    from ega.errors import EgaError, InputError, UnknownNameError
    from ega.execution.ftmonitor import CollisionThresholds
    from ega.geometry.oppositions import Oppositions
    from ega.grasping.virtual_fingers import parallel_gripper_grasps
    from ega.plugins.hookspecs import hookimpl
    from ega.plugins.registry import Registry
    from ega.primitives import PrimitiveSet
    from ega.robot.collision import FLOOR, SurfaceBox
    from ega.robot.ik import IKOptions, IKResult
    from ega.robot.kinematics import Kinematics
    from ega.robot.rigid_body import composite_inertial
    from ega.sim.builder import RobotAttachment
    from ega.sim.embodiment import HandInterface, SimulatedEmbodiment, SimulationInterface
    from ega.sim.place_on import region_of_box
    from ega.sim.rig import RigConfig
    from ega.sim.scene import TableConfig
    from ega.sim.textures import texture_mean
    from ega.specs import (
        Capture,
        Embodiment,
        EmbodimentSpec,
        GraspCapabilities,
        Ranker,
        RankerSpec,
        RankingContext,
        VisionBackend,
        VisionBackendSpec,
    )
    from ega.surfaces import SeenSurface
    from ega.timing import StageTimer

_EXPORTS: dict[str, str] = {
    # plugins
    "hookimpl": "ega.plugins.hookspecs",
    "Registry": "ega.plugins.registry",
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
