"""The public API for plugin authors: everything an embodiment, a vision backend, a ranker or a
grasp source needs from ega, and nothing else.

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
  :class:`VisionBackend`, :class:`Ranker`, :class:`GraspSource` (with its
  :class:`Proposal`), their specs, :class:`GraspCapabilities`,
  :class:`Capture`, :class:`RankingContext`; a backend's optional features, each a protocol
  the core checks with ``isinstance``: :class:`ConfigurableBackend` (``-o KEY=VALUE``),
  :class:`SeededBackend` (noise seeded per run), :class:`DebugViewsBackend` (debug images);
- **data** — :class:`PrimitiveSet`, :class:`SeenSurface`, :class:`CameraModel`,
  :class:`StereoCalibration`, :class:`Oppositions` (grasps as two virtual fingers),
  :class:`StageTimer`;
- **robot** — :class:`Kinematics` (Pinocchio model + TCP frame; IK), :class:`IKOptions`,
  :class:`IKResult`, :class:`SurfaceBox` and :data:`FLOOR` (fixed obstacles for the filters),
  :func:`parallel_gripper_grasps` (the EGAs of a parallel gripper), :func:`composite_inertial`
  (mass properties for a generated model), :class:`FilteredKinematics` (self-collision without
  the link pairs that touch by design), :class:`ParallelGripper` (a generic gripper's numbers
  and links, to put on an arm-only URDF);
- **model description** — a robot as a tree of :class:`Link`, :class:`Joint`, :class:`Geom`
  and :class:`Site` (numpy :func:`frame_poses`, :func:`as_rotation`) written as URDF
  (:func:`urdf_text`) and MJCF (:func:`mjcf_text`, :func:`mjcf_bodies`; the robot's classes
  and attributes as data in :class:`MjcfStyle`, the names the core looks up in it
  (:class:`MjcfNames`), values :data:`AttrValue`; an arm's servos by
  :func:`position_servos`), numbers by :class:`NumberFormat`; :func:`write_or_check` is a
  model generator's ``main`` (write, or ``--check``);
- **simulation** (imports MuJoCo) — :class:`SimulatedEmbodiment`, :class:`SimulationInterface`,
  :class:`HandInterface`, :class:`RobotAttachment`, :class:`RigConfig`, :class:`TableConfig`,
  :class:`CollisionThresholds`, :func:`region_of_box`, :func:`texture_mean`,
  :func:`tool_inertia`; :class:`UrdfArm` with :class:`ArmServos` (an arm URDF plus a
  :class:`ParallelGripper` as a whole embodiment: what ``ega new embodiment`` generates);
- **debug images** — :func:`draw_primitives`, :func:`draw_contours`, :func:`draw_matches`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names for type checkers and IDEs (`X as X`: re-exported)
    from ega.camera import CameraModel as CameraModel
    from ega.camera import StereoCalibration as StereoCalibration
    from ega.errors import EgaError as EgaError
    from ega.errors import InputError as InputError
    from ega.errors import UnknownNameError as UnknownNameError
    from ega.execution.ftmonitor import CollisionThresholds as CollisionThresholds
    from ega.geometry.oppositions import Oppositions as Oppositions
    from ega.grasping.virtual_fingers import parallel_gripper_grasps as parallel_gripper_grasps
    from ega.plugins.hookspecs import hookimpl as hookimpl
    from ega.plugins.manager import PluginManager as PluginManager
    from ega.plugins.registry import Registry as Registry
    from ega.primitives import PrimitiveSet as PrimitiveSet
    from ega.robot.collision import FLOOR as FLOOR
    from ega.robot.collision import SurfaceBox as SurfaceBox
    from ega.robot.description.mjcf import MjcfNames as MjcfNames
    from ega.robot.description.mjcf import MjcfStyle as MjcfStyle
    from ega.robot.description.mjcf import mjcf_bodies as mjcf_bodies
    from ega.robot.description.mjcf import mjcf_text as mjcf_text
    from ega.robot.description.mjcf import position_servos as position_servos
    from ega.robot.description.output import AttrValue as AttrValue
    from ega.robot.description.output import NumberFormat as NumberFormat
    from ega.robot.description.output import write_or_check as write_or_check
    from ega.robot.description.tree import Geom as Geom
    from ega.robot.description.tree import Joint as Joint
    from ega.robot.description.tree import Link as Link
    from ega.robot.description.tree import Site as Site
    from ega.robot.description.tree import as_rotation as as_rotation
    from ega.robot.description.tree import frame_poses as frame_poses
    from ega.robot.description.urdf import urdf_text as urdf_text
    from ega.robot.filtered_kinematics import FilteredKinematics as FilteredKinematics
    from ega.robot.ik import IKOptions as IKOptions
    from ega.robot.ik import IKResult as IKResult
    from ega.robot.kinematics import Kinematics as Kinematics
    from ega.robot.parallel_gripper import ParallelGripper as ParallelGripper
    from ega.robot.rigid_body import composite_inertial as composite_inertial
    from ega.sim.builder import RobotAttachment as RobotAttachment
    from ega.sim.embodiment import HandInterface as HandInterface
    from ega.sim.embodiment import SimulatedEmbodiment as SimulatedEmbodiment
    from ega.sim.embodiment import SimulationInterface as SimulationInterface
    from ega.sim.embodiment import tool_inertia as tool_inertia
    from ega.sim.place_on import region_of_box as region_of_box
    from ega.sim.rig import RigConfig as RigConfig
    from ega.sim.scene import TableConfig as TableConfig
    from ega.sim.textures import texture_mean as texture_mean
    from ega.sim.urdf_arm import ArmServos as ArmServos
    from ega.sim.urdf_arm import UrdfArm as UrdfArm
    from ega.specs import Capture as Capture
    from ega.specs import ConfigurableBackend as ConfigurableBackend
    from ega.specs import DebugViewsBackend as DebugViewsBackend
    from ega.specs import Embodiment as Embodiment
    from ega.specs import EmbodimentSpec as EmbodimentSpec
    from ega.specs import GraspCapabilities as GraspCapabilities
    from ega.specs import GraspSource as GraspSource
    from ega.specs import GraspSourceSpec as GraspSourceSpec
    from ega.specs import Proposal as Proposal
    from ega.specs import Ranker as Ranker
    from ega.specs import RankerSpec as RankerSpec
    from ega.specs import RankingContext as RankingContext
    from ega.specs import SeededBackend as SeededBackend
    from ega.specs import VisionBackend as VisionBackend
    from ega.specs import VisionBackendSpec as VisionBackendSpec
    from ega.surfaces import SeenSurface as SeenSurface
    from ega.timing import StageTimer as StageTimer
    from ega.viz.images import draw_contours as draw_contours
    from ega.viz.images import draw_matches as draw_matches
    from ega.viz.images import draw_primitives as draw_primitives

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
    "GraspSource": "ega.specs",
    "GraspSourceSpec": "ega.specs",
    "Proposal": "ega.specs",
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
    "FilteredKinematics": "ega.robot.filtered_kinematics",
    "ParallelGripper": "ega.robot.parallel_gripper",
    # model description
    "AttrValue": "ega.robot.description.output",
    "Geom": "ega.robot.description.tree",
    "Joint": "ega.robot.description.tree",
    "Link": "ega.robot.description.tree",
    "Site": "ega.robot.description.tree",
    "as_rotation": "ega.robot.description.tree",
    "frame_poses": "ega.robot.description.tree",
    "urdf_text": "ega.robot.description.urdf",
    "MjcfStyle": "ega.robot.description.mjcf",
    "mjcf_bodies": "ega.robot.description.mjcf",
    "mjcf_text": "ega.robot.description.mjcf",
    "position_servos": "ega.robot.description.mjcf",
    "NumberFormat": "ega.robot.description.output",
    "write_or_check": "ega.robot.description.output",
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
    "tool_inertia": "ega.sim.embodiment",
    "MjcfNames": "ega.robot.description.mjcf",
    "UrdfArm": "ega.sim.urdf_arm",
    "ArmServos": "ega.sim.urdf_arm",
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
