"""The robot from its URDF's visual geometry, drawn at a configuration.

Pinocchio reads the kinematics (no meshes); :mod:`ega.viz.urdf` reads the visuals (primitive
shapes as such, meshes through trimesh, an unreadable mesh replaced by its link's collision
geometry with a one-line warning). The first draw into a recording creates
``/ega/robot/<link>_<k>``; later draws only move the geoms (cheap enough to stream a
trajectory to a live viewer).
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
from ega.viz.urdf import VisualGeom, read_visuals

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
            self.model = pin.buildModelFromUrdf(str(self.urdf_path))
        except Exception as exc:
            raise InputError(str(self.urdf_path), "urdf", f"Pinocchio cannot load it: {exc}") \
                from None
        self.data = self.model.createData()
        self.visuals: list[VisualGeom] = read_visuals(self.urdf_path, package_dirs)
        """The pieces drawn, in path order (:class:`~ega.viz.urdf.VisualGeom`)."""
        missing_links = sorted({v.link for v in self.visuals
                                if not self.model.existFrame(v.link)})
        if missing_links:
            raise InputError(str(self.urdf_path), "link", f"a link Pinocchio knows, not "
                             f"{missing_links[0]!r}")
        self._frames = [self.model.getFrameId(v.link) for v in self.visuals]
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
        pin.updateFramePlacements(self.model, self.data)
        return [self.base_pose @ self.data.oMf[f].homogeneous @ v.origin
                for f, v in zip(self._frames, self.visuals, strict=True)]

    def draw(self, rec: SceneRecording, q: ArrayLike,
             other: Mapping[str, float] | None = None) -> list[str]:
        """Draw (first time) or move the robot to ``q`` in ``rec``. Returns the geom paths."""
        poses = self.geom_poses(q, other)
        first = id(rec) not in self._drawn or not rec.has(ROBOT)
        paths = []
        for v, T in zip(self.visuals, poses, strict=True):
            path = f"{ROBOT}/{v.name}"
            paths.append(path)
            if first:
                self._draw_geom(rec, path, v, T)
            elif v.kind == "cylinder":  # meshcat's cylinders are along y
                rec.set_transform(path, T @ shapes.ROT_Y_TO_Z)
            else:
                rec.set_transform(path, T)
        self._drawn.add(id(rec))
        return paths

    @staticmethod
    def _draw_geom(rec: SceneRecording, path: str, v: VisualGeom, T: NDArray) -> None:
        if v.kind == "box":
            shapes.draw_box(rec, path, v.size, v.rgba, T)
        elif v.kind == "cylinder":
            shapes.draw_cylinder(rec, path, v.size[0], v.size[1], v.rgba, T)
        elif v.kind == "sphere":
            shapes.draw_sphere(rec, path, v.size[0], v.rgba, T)
        elif v.kind == "capsule":
            shapes.draw_capsule(rec, path, v.size[0], v.size[1], v.rgba, T)
        else:
            assert v.vertices is not None and v.faces is not None
            shapes.draw_mesh(rec, path, v.vertices, v.faces, v.rgba, T)
