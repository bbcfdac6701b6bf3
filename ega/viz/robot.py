"""The robot from its URDF's visual geometry (Pinocchio), drawn at a configuration.

Primitive shapes (box, cylinder, sphere, capsule) are drawn as such, meshes through trimesh; the
colours are the URDF materials'. The first draw into a recording creates ``/ega/robot/<geom>``;
later draws only move the geoms (cheap enough to stream a trajectory to a live viewer).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.errors import EgaError, InputError
from ega.viz import shapes
from ega.viz.recording import SceneRecording

ROBOT = "/ega/robot"


class RobotVisual:
    """A URDF's visual model, drawable at arm configurations.

    Args:
        urdf_path: the robot's URDF.
        arm_joints: joint names, in the order of the configurations passed to :meth:`draw`.
        base_pose: (4, 4) T_world_base [m].
        package_dirs: roots for ``package://`` mesh paths.
    """

    def __init__(self, urdf_path: str | Path, arm_joints: Sequence[str],
                 base_pose: ArrayLike | None = None, package_dirs: Sequence[str] = ()) -> None:
        import pinocchio as pin

        self.urdf_path = Path(urdf_path)
        try:
            self.model, _, self.visual = pin.buildModelsFromUrdf(
                str(self.urdf_path), package_dirs=list(package_dirs))
        except Exception as exc:
            raise InputError(str(self.urdf_path), "urdf", f"Pinocchio cannot load it: {exc}") \
                from None
        self.data = self.model.createData()
        self.vdata = pin.GeometryData(self.visual)
        self.base_pose = np.eye(4) if base_pose is None else np.asarray(base_pose, float)
        names = [self.model.names[i] for i in range(1, self.model.njoints)]
        missing = [j for j in arm_joints if j not in names]
        if missing:
            raise EgaError(f"{self.urdf_path.name}: no joint {missing[0]!r}; valid: "
                           f"{', '.join(names)}")
        self._arm_idx = [self.model.joints[self.model.getJointId(j)].idx_q for j in arm_joints]
        self.q_neutral = np.clip(pin.neutral(self.model), self.model.lowerPositionLimit,
                                 self.model.upperPositionLimit)
        self._drawn: set[int] = set()
        self._lengthwise: set[str] = set()  # drawn as meshcat's y-axis cylinders: turn them

    @classmethod
    def of(cls, embodiment: Any) -> RobotVisual:
        """The visual model of an embodiment with ``urdf_path``, ``arm_joints``, ``base_pose``
        and (for ``package://`` meshes) ``package_dirs``, or its ``kinematics.package_dirs``."""
        for attr in ("urdf_path", "arm_joints"):
            if not hasattr(embodiment, attr):
                raise EgaError(f"embodiment {getattr(embodiment, 'name', '?')!r} has no "
                               f"{attr}: cannot draw its robot")
        dirs = getattr(embodiment, "package_dirs", None)
        if dirs is None:
            kin = embodiment.__dict__.get("kinematics")  # only if already built
            dirs = getattr(kin, "package_dirs", ())
        return cls(embodiment.urdf_path, embodiment.arm_joints,
                   getattr(embodiment, "base_pose", None), package_dirs=list(dirs or ()))

    def full_configuration(self, q: ArrayLike,
                           other: Mapping[str, float] | None = None) -> NDArray[np.float64]:
        """The URDF's configuration with the arm at ``q`` [rad] and ``other`` joints by name
        (the rest at neutral, clipped to their limits)."""
        full = self.q_neutral.copy()
        q = np.asarray(q, float).reshape(-1)
        if len(q) != len(self._arm_idx):
            raise EgaError(f"expected {len(self._arm_idx)} arm joint values, got {len(q)}")
        full[self._arm_idx] = q
        for name, value in (other or {}).items():
            if not self.model.existJointName(name):
                raise EgaError(f"{self.urdf_path.name}: no joint {name!r}")
            full[self.model.joints[self.model.getJointId(name)].idx_q] = value
        return full

    def geom_poses(self, q: ArrayLike, other: Mapping[str, float] | None = None
                   ) -> list[NDArray[np.float64]]:
        """(4, 4) world pose of every visual geom at arm configuration ``q`` [m]."""
        import pinocchio as pin

        full = self.full_configuration(q, other)
        pin.forwardKinematics(self.model, self.data, full)
        pin.updateGeometryPlacements(self.model, self.data, self.visual, self.vdata)
        return [self.base_pose @ M.homogeneous for M in self.vdata.oMg]

    def draw(self, rec: SceneRecording, q: ArrayLike,
             other: Mapping[str, float] | None = None) -> list[str]:
        """Draw (first time) or move the robot to ``q`` in ``rec``. Returns the geom paths."""
        poses = self.geom_poses(q, other)
        first = id(rec) not in self._drawn or not rec.has(ROBOT)
        paths = []
        for go, T in zip(self.visual.geometryObjects, poses, strict=True):
            path = f"{ROBOT}/{go.name}"
            paths.append(path)
            if first:
                self._draw_geom(rec, path, go, T)
            elif go.name in self._lengthwise:
                rec.set_transform(path, T @ shapes.ROT_Y_TO_Z)
            else:
                rec.set_transform(path, T)
        self._drawn.add(id(rec))
        return paths

    def _draw_geom(self, rec: SceneRecording, path: str, go: Any, T: NDArray) -> None:
        g, rgba = go.geometry, np.asarray(go.meshColor, float)
        kind = type(g).__name__
        if kind == "Box":
            shapes.draw_box(rec, path, 2 * np.asarray(g.halfSide), rgba, T)
        elif kind == "Cylinder":
            shapes.draw_cylinder(rec, path, g.radius, 2 * g.halfLength, rgba, T)
            self._lengthwise.add(go.name)
        elif kind == "Sphere":
            shapes.draw_sphere(rec, path, g.radius, rgba, T)
        elif kind == "Capsule":
            shapes.draw_capsule(rec, path, g.radius, 2 * g.halfLength, rgba, T)
        elif go.meshPath and Path(go.meshPath).is_file():
            import trimesh

            mesh: Any = trimesh.load(go.meshPath, force="mesh")
            v = np.asarray(mesh.vertices) * np.asarray(go.meshScale)
            shapes.draw_mesh(rec, path, v, mesh.faces, rgba, T)
        else:
            raise EgaError(f"{self.urdf_path.name}: cannot draw visual geom {go.name!r} "
                           f"({kind})")
